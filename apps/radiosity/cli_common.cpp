#include "cli_common.h"

#include <csignal>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "rad/core/format.h"

namespace rad::app {
namespace {
std::atomic<bool> g_cancel{false};
extern "C" void on_sigint(int) {
  if (g_cancel.load()) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  g_cancel.store(true);
}
}  // namespace

meshing::Vec3 parse_vec3(const std::string& flag, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> d = parse_finite(item);
    if (!d) throw CLI::ValidationError(flag, "'" + text + "' is not three finite numbers X,Y,Z");
    v.push_back(*d);
  }
  if (v.size() != 3) throw CLI::ValidationError(flag, "'" + text + "' needs exactly three numbers X,Y,Z");
  return {v[0], v[1], v[2]};
}

std::string visibility_counts(const solver::RowVisibilityStats& v) {
  if (v.clear + v.exact + v.rays + v.hidden == 0) return "";
  return std::to_string(v.clear) + " pairs clear (V = 1), " + std::to_string(v.hidden) + " hidden (V = 0), " +
         std::to_string(v.exact) + " exact past occluders, " + std::to_string(v.rays) + " by rays" +
         (v.rays > 0 ? " (" + format_g(static_cast<double>(v.ray_count) / static_cast<double>(v.rays), 3) +
                           " rays a pair)"
                     : std::string()) +
         "; row error bound max " + format_g(v.max_row_bound, 3);
}

std::string hidden_line(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy) {
  double hidden = 0, visible = 0;
  for (double a : hierarchy.hidden_area) hidden += a;
  if (!(hidden > 0)) return "";
  for (const meshing::Element& e : hierarchy.elements) visible += e.area;
  const double m2 = scene.meters_per_unit * scene.meters_per_unit;
  return "  hidden area       " + format_g(hidden * m2, 4) + " m^2 in " + std::to_string(hierarchy.hidden_pieces) +
         " pieces (" + format_g(100 * hidden / (hidden + visible), 3) +
         "% of the surface area; no elements, radiosity 0)\n";
}

std::atomic<bool>& cancel_flag() { return g_cancel; }

CancelScope::CancelScope() {
  g_cancel.store(false);
  previous_ = std::signal(SIGINT, on_sigint);
}

CancelScope::~CancelScope() { std::signal(SIGINT, previous_); }

}  // namespace rad::app
