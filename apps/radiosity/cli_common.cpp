#include "cli_common.h"

#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "rad/core/format.h"
#include "rad/io/image.h"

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

void add_camera_flags(CLI::App& c, CameraFlags& f) {
  auto* camera_opt = c.add_option("--camera", f.camera, "A camera stored in the solution, by name");
  auto* eye_opt = c.add_option("--eye", f.eye, "Camera position X,Y,Z (scene units)");
  auto* look_opt = c.add_option("--look-at", f.look_at, "Point looked at X,Y,Z");
  camera_opt->excludes(eye_opt)->excludes(look_opt);
  c.add_option("--up", f.up, "Up vector X,Y,Z")->capture_default_str();
  c.add_option("--fov", f.fov, "Vertical field of view, degrees")->check(CLI::Range(0.01, 179.0));
}

std::optional<meshing::Camera> command_line_camera(const CameraFlags& a) {
  if (a.eye.empty() && a.look_at.empty()) return std::nullopt;
  if (a.eye.empty() || a.look_at.empty()) throw CLI::ValidationError("--eye/--look-at", "give both --eye and --look-at");
  meshing::Camera c;
  c.name = "command line";
  c.eye = parse_vec3("--eye", a.eye);
  c.look_at = parse_vec3("--look-at", a.look_at);
  c.up = parse_vec3("--up", a.up);
  c.fov_deg = a.fov > 0 ? a.fov : 45.0;
  return c;
}

meshing::Camera pick_camera(const CameraFlags& a, const io::BakedSolution& s, double aspect) {
  if (std::optional<meshing::Camera> given = command_line_camera(a)) return *given;
  meshing::Camera c;
  if (!a.camera.empty()) {
    try {
      c = io::find_camera(s, a.camera);
    } catch (const std::runtime_error& e) {
      throw CLI::ValidationError("--camera", e.what());  // a name the solution lacks: bad input
    }
  } else if (!s.cameras.empty()) {
    c = s.cameras.front();
  } else {
    c = io::default_camera(s, aspect);
  }
  if (a.fov > 0) c.fov_deg = a.fov;
  return c;
}

void add_exposure_flags(CLI::App& c, ExposureFlags& f) {
  f.relative = c.add_option("--exposure", f.relative_ev, "Exposure in EV stops on top of the automatic one (default 0)");
  f.absolute = c.add_option("--ev", f.absolute_ev,
                            "Fixed exposure: radiance x 2^EV, the same for every bake (pieces baked apart match)");
  f.white_opt = c.add_option("--white", f.white, "Fixed exposure: this radiosity B (W/m^2) is shown as white")
                    ->check(rad::app::positive_number());
  f.scale_opt = c.add_option("--exposure-scale", f.scale, "Fixed exposure: radiance x this factor")
                    ->check(rad::app::non_negative_number());
  f.relative->excludes(f.absolute)->excludes(f.white_opt)->excludes(f.scale_opt);
  f.absolute->excludes(f.white_opt)->excludes(f.scale_opt);
  f.white_opt->excludes(f.scale_opt);
}

io::Exposure exposure_from_flags(const ExposureFlags& f) {
  using Mode = io::Exposure::Mode;
  if (f.absolute && *f.absolute) return {Mode::ev, f.absolute_ev};
  if (f.white_opt && *f.white_opt) return {Mode::white, f.white};
  if (f.scale_opt && *f.scale_opt) return {Mode::scale, f.scale};
  return {Mode::automatic, f.relative_ev};
}


std::atomic<bool>& cancel_flag() { return g_cancel; }

CancelScope::CancelScope() {
  g_cancel.store(false);
  previous_ = std::signal(SIGINT, on_sigint);
}

CancelScope::~CancelScope() { std::signal(SIGINT, previous_); }

namespace {

CLI::Validator number_validator(bool allow_zero) {
  return CLI::Validator(
      [allow_zero](std::string& text) -> std::string {
        double v = 0;
        std::size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::out_of_range&) {
          return "'" + text + "' is out of range";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (used != text.size()) return "'" + text + "' is not a number";
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (allow_zero ? !(v >= 0) : !(v > 0))
          return "must be " + std::string(allow_zero ? ">= 0" : "> 0") + ", got " + text;
        return "";
      },
      allow_zero ? "NUMBER >= 0" : "NUMBER > 0");
}

}  // namespace

CLI::Validator positive_number() { return number_validator(false); }
CLI::Validator non_negative_number() { return number_validator(true); }

}  // namespace rad::app
