// `radiosity bench`: speed against error over a sweep of settings.
//
// Process layout, and why. Every bake (the reference, its convergence check and each timed
// run) happens in a forked child:
//  - peak memory: getrusage's ru_maxrss is a high-water mark of the whole process, so it
//    cannot be reset between runs in one process; a fresh child per run has its own;
//  - TBB is not fork-safe once its worker threads exist, so the parent never solves: it
//    only loads the scene, forks, collects results through a pipe and, at the very end,
//    renders (VTK, X) and writes the reports.
#include "bench_command.h"
#include "commands.h"
#include "cli_common.h"
#include "rad/core/format.h"

#include <CLI/CLI.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <tuple>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/meshing/atomic_file.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factors.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"
#include "rad/io/baked_solution.h"
#include "rad/io/image.h"
#include "rad/io/plot.h"
#include "rad/render/trace.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

using meshing::Hierarchy;
using meshing::Rgb;
using meshing::Scene;
using meshing::Vec3;

using Clock = std::chrono::steady_clock;

// Bump when the reference, the sample points or the metrics change meaning: old caches
// are then recomputed instead of silently reused.
constexpr int kBenchVersion = 4;
// Fixed points on the surfaces for the resampled metric (spread by area, at least
// min_per_polygon on every polygon so small faces are seen too). The self-convergence
// reference reads its fine bake at 20000 of them; the path-traced one spends paths on each,
// so it takes fewer, each better resolved.
// Besides them, up to `contacts` points beside contact lines (add_contact_points), measured
// on their own.
struct PointSpec {
  int total = 20000;
  int min_per_polygon = 16;
  int contacts = 4000;
};
constexpr PointSpec kSelfPoints{20000, 16, 4000};
constexpr PointSpec kPathPoints{2000, 8, 1000};
constexpr PointSpec kPathPointsQuick{400, 4, 200};
// The reference: tightly converged, generously sampled visibility.
constexpr double kReferenceTolerance = 1e-6;
constexpr int kReferenceRays = 64;

std::string g17(double v) { return format_g(v, 17); }
std::string g3(double v) { return std::isfinite(v) ? format_g(v, 3) : "n/a"; }
std::string trim_zeros(double v) { return format_g(v, 6); }

// ------------------------------------------------------------------------- sweep ----
struct MethodConfig {
  solver::FormFactorMethod method = solver::FormFactorMethod::raycast;
  int parameter = 16;  // raycast: visibility rays; hemicube: resolution
  std::string label() const {
    return solver::to_string(method) + (method == solver::FormFactorMethod::raycast
                                            ? " " + std::to_string(parameter) + " rays"
                                            : " " + std::to_string(parameter) + "px");
  }
};
struct SolverConfig {
  solver::SolverKind kind = solver::kDefaultSolver;
  double tolerance = 1e-3;
  std::string label() const {
    return solver::to_string(kind) + (kind == solver::SolverKind::direct ? "" : " " + trim_zeros(tolerance));
  }
};
struct Config {
  double element_size = 0;
  double patch_size = 0;
  MethodConfig method;
  SolverConfig solver;
  std::uint64_t seed = 1;  // the sample patterns (bake --seed)
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

double parse_positive(const std::string& flag, const std::string& text) {
  const std::optional<double> v = parse_finite(text);
  if (!v || !(*v > 0)) throw meshing::InputError(flag, 0, "'" + text + "' is not a positive number");
  return *v;
}

std::vector<MethodConfig> parse_methods(const std::string& text) {
  std::vector<MethodConfig> out;
  for (const std::string& item : split(text, ',')) {
    const auto parts = split(item, ':');
    MethodConfig m;
    try {
      m.method = solver::parse_form_factor_method(parts.empty() ? item : parts[0]);
    } catch (const std::invalid_argument& e) {
      throw meshing::InputError("--methods", 0, e.what());
    }
    m.parameter = m.method == solver::FormFactorMethod::raycast ? 16 : 256;
    if (parts.size() > 1) m.parameter = static_cast<int>(parse_positive("--methods", parts[1]));
    out.push_back(m);
  }
  return out;
}

std::vector<SolverConfig> parse_solvers(const std::string& text) {
  std::vector<SolverConfig> out;
  for (const std::string& item : split(text, ',')) {
    const auto parts = split(item, ':');
    SolverConfig s;
    try {
      s.kind = solver::parse_solver_kind(parts.empty() ? item : parts[0]);
    } catch (const std::invalid_argument& e) {
      throw meshing::InputError("--solvers", 0, e.what());
    }
    if (parts.size() > 1) s.tolerance = parse_positive("--solvers", parts[1]);
    out.push_back(s);
  }
  return out;
}

// ------------------------------------------------------------- sample points ----
// Fixed points on the input polygons, from the input triangulation (which does not depend
// on the element size), so every bake of the scene is evaluated at the same places.
struct SamplePoints {
  std::vector<Vec3> position;
  std::vector<Vec3> normal;  // of the triangle the point lies on (the lit side)
  std::vector<int> polygon;
  std::vector<double> weight;  // polygon area / points on it: the metric is area-weighted (0: a contact point)
  std::vector<double> contact_weight;  // 1 for a contact point, 0 for the others
};

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * length(cross(b - a, c - a)); }

SamplePoints make_sample_points(const Scene& scene, const Hierarchy& h, const PointSpec& spec) {
  const std::size_t n_poly = scene.polygons.size();
  std::vector<std::vector<int>> tris(n_poly);
  std::vector<double> area(n_poly, 0.0);
  for (std::size_t t = 0; t < h.triangle_polygon.size(); ++t) {
    const int p = h.triangle_polygon[t];
    tris[static_cast<std::size_t>(p)].push_back(static_cast<int>(t));
    area[static_cast<std::size_t>(p)] +=
        triangle_area(h.triangle_vertices[3 * t], h.triangle_vertices[3 * t + 1], h.triangle_vertices[3 * t + 2]);
  }
  double total = 0;
  for (double a : area) total += a;
  SamplePoints s;
  for (std::size_t p = 0; p < n_poly; ++p) {
    if (!(area[p] > 0) || tris[p].empty()) continue;
    const int n = std::max(spec.min_per_polygon, static_cast<int>(std::lround(spec.total * area[p] / total)));
    Vec3 newell{0, 0, 0};
    const auto& pv = scene.polygons[p].vertices;
    for (std::size_t k = 0; k < pv.size(); ++k) newell += cross(pv[k], pv[(k + 1) % pv.size()]);
    // Cumulative triangle areas: point k picks its triangle by its stratum (k + 0.5) / n.
    std::vector<double> cum;
    double acc = 0;
    for (int t : tris[p]) {
      const auto ut = static_cast<std::size_t>(t);
      acc += triangle_area(h.triangle_vertices[3 * ut], h.triangle_vertices[3 * ut + 1], h.triangle_vertices[3 * ut + 2]);
      cum.push_back(acc);
    }
    for (int k = 0; k < n; ++k) {
      const double u = (k + 0.5) / n * acc;
      const std::size_t ti = static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), u) - cum.begin());
      const auto t = static_cast<std::size_t>(tris[p][std::min(ti, tris[p].size() - 1)]);
      // R2 low-discrepancy pair (Roberts 2018), folded into the triangle.
      double r1 = std::fmod(0.5 + 0.7548776662466927 * (k + 1), 1.0);
      double r2 = std::fmod(0.5 + 0.5698402909980532 * (k + 1), 1.0);
      if (r1 + r2 > 1) {
        r1 = 1 - r1;
        r2 = 1 - r2;
      }
      const Vec3& a = h.triangle_vertices[3 * t];
      const Vec3& b = h.triangle_vertices[3 * t + 1];
      const Vec3& c = h.triangle_vertices[3 * t + 2];
      s.position.push_back(a + (b - a) * r1 + (c - a) * r2);
      Vec3 tn = cross(b - a, c - a);
      if (dot(tn, newell) < 0) tn = -tn;
      s.normal.push_back(normalized(tn));
      s.contact_weight.push_back(0.0);
      s.polygon.push_back(static_cast<int>(p));
      s.weight.push_back(area[p] / n);
    }
  }
  return s;
}

// Points beside contacts: wherever an edge of one polygon lies in the plane of another (a
// block standing on the floor, a wall meeting the floor or another wall), points at a
// distance delta = 0.5% of the scene's diagonal from the edge, every 2% of the diagonal
// along it: on the polygon the edge lies on, both sides of the edge where they are inside
// it (under a block is one: hidden, its reference 0, so a leak shows), and on the polygon
// the edge belongs to. Those are where light changes fastest and meshes straddle; the
// bench measures them on their own (contact error). At most spec.contacts, evenly thinned.
struct PlaneInfo {
  Vec3 n;
  double d = 0;
  int drop = 2;  // the axis dropped for 2-D tests
};

bool inside_polygon(const std::vector<Vec3>& v, const PlaneInfo& pl, const Vec3& x) {
  const int a = pl.drop == 0 ? 1 : 0, b = pl.drop == 2 ? 1 : 2;
  bool in = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const double xi = v[i][a], yi = v[i][b], xj = v[j][a], yj = v[j][b];
    if ((yi > x[b]) != (yj > x[b]) && x[a] < (xj - xi) * (x[b] - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

void add_contact_points(const Scene& scene, SamplePoints& s, int max_points) {
  if (max_points <= 0 || scene.polygons.empty()) return;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  std::vector<PlaneInfo> planes(scene.polygons.size());
  for (std::size_t p = 0; p < scene.polygons.size(); ++p) {
    const auto& v = scene.polygons[p].vertices;
    Vec3 nw{0, 0, 0}, c{0, 0, 0};
    for (std::size_t k = 0; k < v.size(); ++k) {
      nw += cross(v[k], v[(k + 1) % v.size()]);
      c += v[k];
      lo = {std::min(lo.x, v[k].x), std::min(lo.y, v[k].y), std::min(lo.z, v[k].z)};
      hi = {std::max(hi.x, v[k].x), std::max(hi.y, v[k].y), std::max(hi.z, v[k].z)};
    }
    if (!(dot(nw, nw) > 0) || v.size() < 3) continue;
    planes[p].n = normalized(nw);
    planes[p].d = dot(planes[p].n, c / double(v.size()));
    const Vec3 an{std::fabs(planes[p].n.x), std::fabs(planes[p].n.y), std::fabs(planes[p].n.z)};
    planes[p].drop = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
  }
  const double diag = length(hi - lo);
  if (!(diag > 0)) return;
  const double delta = 0.005 * diag, spacing = 0.02 * diag, tol = 1e-6 * diag;
  SamplePoints c;
  std::set<std::tuple<long long, long long, long long, int>> seen;  // one point per place and polygon
  auto add = [&](std::size_t poly, const Vec3& x) {
    const double q = delta / 4;
    const auto k = std::make_tuple(std::llround(x.x / q), std::llround(x.y / q), std::llround(x.z / q), int(poly));
    if (!seen.insert(k).second) return;
    c.position.push_back(x);
    c.normal.push_back(planes[poly].n);
    c.polygon.push_back(static_cast<int>(poly));
    c.weight.push_back(0.0);
    c.contact_weight.push_back(1.0);
  };
  for (std::size_t a = 0; a < scene.polygons.size(); ++a) {
    const auto& va = scene.polygons[a].vertices;
    if (!(dot(planes[a].n, planes[a].n) > 0)) continue;
    for (std::size_t e = 0; e < va.size(); ++e) {
      const Vec3 p = va[e], q = va[(e + 1) % va.size()];
      const double L = length(q - p);
      if (!(L > 1e-9 * diag)) continue;
      const Vec3 u = (q - p) / L;
      const int K = std::max(2, static_cast<int>(std::ceil(L / spacing)));
      bool touches = false;
      for (std::size_t b = 0; b < scene.polygons.size(); ++b) {
        if (b == a || !(dot(planes[b].n, planes[b].n) > 0)) continue;
        if (std::fabs(dot(planes[b].n, p) - planes[b].d) > tol || std::fabs(dot(planes[b].n, q) - planes[b].d) > tol)
          continue;
        if (std::fabs(dot(planes[b].n, planes[a].n)) > 1 - 1e-9) continue;  // coplanar neighbours: no contact
        const Vec3 side = normalized(cross(planes[b].n, u));
        for (int k = 0; k < K; ++k) {
          const Vec3 x0 = p + u * (L * (k + 0.5) / K);
          for (double sgn : {-1.0, 1.0}) {
            const Vec3 x = x0 + side * (sgn * delta);
            if (inside_polygon(scene.polygons[b].vertices, planes[b], x)) {
              add(b, x);
              touches = true;
            }
          }
        }
      }
      if (!touches) continue;
      const Vec3 in = normalized(cross(planes[a].n, u));  // CCW about n: the inside is to the left
      for (int k = 0; k < K; ++k) {
        const Vec3 x = p + u * (L * (k + 0.5) / K) + in * delta;
        if (inside_polygon(va, planes[a], x)) add(a, x);
      }
    }
  }
  const std::size_t n = c.position.size();
  const std::size_t keep = std::min<std::size_t>(n, static_cast<std::size_t>(max_points));
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t i = k * n / keep;
    s.position.push_back(c.position[i]);
    s.normal.push_back(c.normal[i]);
    s.polygon.push_back(c.polygon[i]);
    s.weight.push_back(0.0);
    s.contact_weight.push_back(1.0);
  }
}

// The metric's fixed points: by area, then beside contacts.
SamplePoints fixed_points(const Scene& scene, const Hierarchy& h, const PointSpec& spec) {
  SamplePoints s = make_sample_points(scene, h, spec);
  add_contact_points(scene, s, spec.contacts);
  return s;
}

// The element of each sample point's own polygon that contains it, found through a 2-D
// grid in the polygon's plane; the nearest centroid when rounding puts the point just
// outside every element.
std::vector<int> locate_samples(const Hierarchy& h, const SamplePoints& s) {
  std::map<int, std::vector<int>> by_polygon;
  for (std::size_t e = 0; e < h.elements.size(); ++e) by_polygon[h.elements[e].polygon].push_back(static_cast<int>(e));
  std::map<int, std::vector<int>> points_of;
  for (std::size_t i = 0; i < s.position.size(); ++i) points_of[s.polygon[i]].push_back(static_cast<int>(i));
  std::vector<int> found(s.position.size(), -1);
  for (const auto& [poly, pts] : points_of) {
    auto it = by_polygon.find(poly);
    if (it == by_polygon.end()) continue;
    const std::vector<int>& els = it->second;
    const Vec3 n = h.elements[static_cast<std::size_t>(els.front())].normal;
    const Vec3 axis = std::fabs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 u = normalized(cross(n, axis)), v = cross(n, u);
    auto to2 = [&](const Vec3& p) { return std::pair<double, double>{dot(p, u), dot(p, v)}; };
    double lo_u = 1e300, lo_v = 1e300, hi_u = -1e300, hi_v = -1e300;
    for (int e : els)
      for (int vi : h.elements[static_cast<std::size_t>(e)].vertices) {
        auto [pu, pv] = to2(h.vertices[static_cast<std::size_t>(vi)]);
        lo_u = std::min(lo_u, pu), hi_u = std::max(hi_u, pu), lo_v = std::min(lo_v, pv), hi_v = std::max(hi_v, pv);
      }
    const int g = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(els.size()))));
    const double du = std::max(hi_u - lo_u, 1e-300) / g, dv = std::max(hi_v - lo_v, 1e-300) / g;
    auto cell = [&](double x, double lo, double d) { return std::clamp(static_cast<int>((x - lo) / d), 0, g - 1); };
    std::vector<std::vector<int>> grid(static_cast<std::size_t>(g) * static_cast<std::size_t>(g));
    for (int e : els) {
      double a0 = 1e300, b0 = 1e300, a1 = -1e300, b1 = -1e300;
      for (int vi : h.elements[static_cast<std::size_t>(e)].vertices) {
        auto [pu, pv] = to2(h.vertices[static_cast<std::size_t>(vi)]);
        a0 = std::min(a0, pu), a1 = std::max(a1, pu), b0 = std::min(b0, pv), b1 = std::max(b1, pv);
      }
      for (int i = cell(a0, lo_u, du); i <= cell(a1, lo_u, du); ++i)
        for (int j = cell(b0, lo_v, dv); j <= cell(b1, lo_v, dv); ++j)
          grid[static_cast<std::size_t>(i * g + j)].push_back(e);
    }
    const double eps = 1e-9 * std::max(hi_u - lo_u, hi_v - lo_v);
    for (int pi : pts) {
      auto [pu, pv] = to2(s.position[static_cast<std::size_t>(pi)]);
      const auto& cand = grid[static_cast<std::size_t>(cell(pu, lo_u, du) * g + cell(pv, lo_v, dv))];
      for (int e : cand) {
        const auto& vs = h.elements[static_cast<std::size_t>(e)].vertices;
        bool inside = true;
        for (std::size_t k = 0; k < vs.size() && inside; ++k) {
          auto [au, av] = to2(h.vertices[static_cast<std::size_t>(vs[k])]);
          auto [bu, bv] = to2(h.vertices[static_cast<std::size_t>(vs[(k + 1) % vs.size()])]);
          const double edge = std::hypot(bu - au, bv - av);
          // CCW about the normal, and (u, v, n) is right-handed: inside is to the left.
          if ((bu - au) * (pv - av) - (bv - av) * (pu - au) < -eps * edge) inside = false;
        }
        if (inside) {
          found[static_cast<std::size_t>(pi)] = e;
          break;
        }
      }
      // In a hidden part of its polygon (no elements there: meshing dropped it), the
      // point's value is 0, as the reference's is: unless it is only rounding outside an
      // element (within 1e-6 of the polygon's size), it is left unlocated.
      const int surface = h.elements[static_cast<std::size_t>(els.front())].surface;
      const bool has_hidden = static_cast<std::size_t>(surface) < h.hidden_area.size() &&
                              h.hidden_area[static_cast<std::size_t>(surface)] > 0;
      if (found[static_cast<std::size_t>(pi)] < 0 && has_hidden) {
        const double loose = 1e-6 * std::max(hi_u - lo_u, hi_v - lo_v);
        double nearest = 1e300;
        for (int e : cand) {
          const auto& vs = h.elements[static_cast<std::size_t>(e)].vertices;
          double outside = 0;  // how far outside its worst edge
          for (std::size_t k = 0; k < vs.size(); ++k) {
            auto [au, av] = to2(h.vertices[static_cast<std::size_t>(vs[k])]);
            auto [bu, bv] = to2(h.vertices[static_cast<std::size_t>(vs[(k + 1) % vs.size()])]);
            const double edge = std::hypot(bu - au, bv - av);
            if (edge > 0) outside = std::max(outside, -((bu - au) * (pv - av) - (bv - av) * (pu - au)) / edge);
          }
          nearest = std::min(nearest, outside);
        }
        if (nearest > loose) continue;  // hidden: stays -1, value 0
      }
      if (found[static_cast<std::size_t>(pi)] < 0) {
        double best = 1e300;
        for (int e : els) {
          const double d = length(h.elements[static_cast<std::size_t>(e)].centroid - s.position[static_cast<std::size_t>(pi)]);
          if (d < best) best = d, found[static_cast<std::size_t>(pi)] = e;
        }
      }
    }
  }
  return found;
}

// Reflected radiosity B - E: the part the solver computes. Emission is input, exact in
// every bake, and would only dilute the errors (the Cornell box's lamp is bright).
Rgb reflected(const Scene& scene, const Hierarchy& h, const solver::Solution& sol, std::size_t e) {
  return sol.radiosity[e] - scene.materials[static_cast<std::size_t>(h.elements[e].material)].emission;
}

struct Measures {
  std::vector<Rgb> surface_mean;   // per Scene::surfaces, area-weighted mean of B - E
  std::vector<double> surface_area;
  std::vector<Rgb> point_value;    // per sample point, B - E interpolated from the vertices
};

Measures measure(const Scene& scene, const Hierarchy& h, const solver::Solution& sol, const SamplePoints& pts) {
  Measures m;
  m.surface_mean.assign(scene.surfaces.size(), Rgb{});
  m.surface_area.assign(scene.surfaces.size(), 0.0);
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const auto s = static_cast<std::size_t>(h.elements[e].surface);
    m.surface_mean[s] += reflected(scene, h, sol, e) * h.elements[e].area;
    m.surface_area[s] += h.elements[e].area;
  }
  // Hidden parts (no elements) count with 0, as the reference sees them.
  for (std::size_t s = 0; s < m.surface_mean.size() && s < h.hidden_area.size(); ++s) m.surface_area[s] += h.hidden_area[s];
  for (std::size_t s = 0; s < m.surface_mean.size(); ++s)
    if (m.surface_area[s] > 0) m.surface_mean[s] = m.surface_mean[s] / m.surface_area[s];
  // Values as the .vtp and the renderer show them (io::make_baked_solution: the
  // conforming display mesh, one value per vertex and shading class), interpolated over
  // the triangles the renderer draws -- second-order accurate where the piecewise-constant
  // element value is only first-order.
  solver::Solution shown = sol;
  for (std::size_t e = 0; e < h.elements.size(); ++e) shown.radiosity[e] = reflected(scene, h, sol, e);
  const io::BakedSolution baked = io::make_baked_solution(scene, h, shown, {});
  const std::vector<int> where = locate_samples(h, pts);
  m.point_value.assign(pts.position.size(), Rgb{});
  for (std::size_t i = 0; i < where.size(); ++i)
    if (where[i] >= 0) m.point_value[i] = io::displayed_radiosity(baked, static_cast<std::size_t>(where[i]), pts.position[i]);
  return m;
}

// Weighted relative L2 over the three channels: sqrt(sum w |a - ref|^2) / sqrt(sum w |ref|^2).
double relative_l2(const std::vector<Rgb>& a, const std::vector<Rgb>& ref, const std::vector<double>& w) {
  if (a.size() != ref.size() || ref.size() != w.size()) return std::nan("");
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = a[i][c] - ref[i][c];
      num += w[i] * d * d;
      den += w[i] * ref[i][c] * ref[i][c];
    }
  }
  return den > 0 ? std::sqrt(num / den) : (num > 0 ? std::nan("") : 0.0);
}

// ---------------------------------------------------------------- child runs ----
// What a child sends back through its pipe: plain bytes, no pointers.
struct RunResult {
  int ok = 0;       // 1: ran; 0: skipped or failed (message says why)
  int skipped = 0;  // 1: configuration not available (e.g. method not implemented yet)
  char message[400] = {};
  int elements = 0, patches = 0, iterations = 0, converged = 0;
  std::uint64_t rays = 0;
  double seconds = 0, form_factor_seconds = 0, solve_seconds = 0;
  double cpu_seconds = 0;  // user + system CPU time of the bake, all threads: robust to load
  double peak_mib = 0;
  double surface_error = std::nan(""), point_error = std::nan("");
  double worst_surface_error = std::nan("");  // the largest relative error of one surface's mean
  double contact_error = std::nan("");        // at the points beside contacts
  int worst_surface = -1;
  char solver_used[32] = {};
};

long rss_kib_now() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

void set_message(RunResult& r, const std::string& text) {
  std::snprintf(r.message, sizeof r.message, "%s", text.c_str());
}

// Runs `body` in a forked child and returns what it produced. The peak memory of the child
// above its resident size at fork is filled in here, so every caller gets it.
RunResult run_in_child(const std::function<void(RunResult&)>& body) {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("bench: pipe() failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("bench: fork() failed");
  if (pid == 0) {
    ::close(fds[0]);
    RunResult r;
    const long rss0 = rss_kib_now();
    try {
      body(r);
    } catch (const std::invalid_argument& e) {
      // The solver's word for "this configuration is not available" (a method not
      // implemented yet, too many patches for the direct solver).
      r.ok = 0;
      r.skipped = 1;
      set_message(r, e.what());
    } catch (const std::exception& e) {
      r.ok = 0;
      set_message(r, e.what());
    }
    struct rusage ru {};
    ::getrusage(RUSAGE_SELF, &ru);
    r.peak_mib = static_cast<double>(ru.ru_maxrss - rss0) / 1024.0;
    const char* p = reinterpret_cast<const char*>(&r);
    std::size_t left = sizeof r;
    while (left > 0) {
      const ssize_t n = ::write(fds[1], p, left);
      if (n <= 0) break;
      p += n, left -= static_cast<std::size_t>(n);
    }
    std::fflush(nullptr);
    ::_exit(0);  // no atexit handlers, no destructors of the parent's state
  }
  ::close(fds[1]);
  RunResult r;
  char* p = reinterpret_cast<char*>(&r);
  std::size_t got = 0;
  while (got < sizeof r) {
    const ssize_t n = ::read(fds[0], p + got, sizeof r - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (got != sizeof r) {
    RunResult failed;
    set_message(failed, WIFSIGNALED(status) ? "bake crashed (signal " + std::to_string(WTERMSIG(status)) + ")"
                                            : std::string("bake exited without a result"));
    return failed;
  }
  return r;
}

// The bake's defaults: the visibility method `auto` picks for the scene.
solver::SolverSettings make_settings(const Config& c, int threads, const meshing::Scene& scene,
                                     const meshing::Hierarchy& hierarchy) {
  solver::SolverSettings s;
  s.form_factors.visibility = solver::automatic_visibility(scene, hierarchy);
  s.solver = c.solver.kind;
  s.tolerance = c.solver.tolerance;
  s.threads = threads;
  s.form_factors.method = c.method.method;
  s.form_factors.seed = c.seed;
  if (c.method.method == solver::FormFactorMethod::raycast) {
    s.form_factors.visibility_rays = c.method.parameter;
  } else {
    s.form_factors.hemicube_resolution = c.method.parameter;
  }
  // The residual costs extra rows and is not part of what a user waits for.
  s.compute_residual = false;
  return s;
}

struct Baked {
  Scene scene;
  Hierarchy hierarchy;
  solver::Solution solution;
  solver::SolverSettings settings;  // what the stages ran with (for the .vtp's metadata)
  std::string scene_path;
  double seconds = 0;
  double cpu_seconds = 0;
};

double cpu_seconds_now() {
  struct rusage ru {};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// One timed bake as a user runs it: load, mesh, solve (writing is not timed).
Baked bake(const std::string& scene_path, const std::string& unit, const Config& c, int threads) {
  Baked b;
  const double cpu0 = cpu_seconds_now();
  const auto t0 = Clock::now();
  b.scene = meshing::load_scene(scene_path, unit);
  meshing::validate_scene(b.scene);
  meshing::MeshingOptions mo;
  mo.patch_size = c.patch_size;
  mo.element_size = c.element_size;
  b.hierarchy = meshing::build_hierarchy(b.scene, mo);
  b.settings = make_settings(c, threads, b.scene, b.hierarchy);
  b.scene_path = scene_path;
  b.solution = solver::solve(b.scene, b.hierarchy, b.settings);
  b.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  b.cpu_seconds = cpu_seconds_now() - cpu0;
  return b;
}

void fill_stats(RunResult& r, const Baked& b) {
  const auto& rep = b.solution.report;
  r.ok = 1;
  r.elements = rep.elements;
  r.patches = rep.patches;
  r.iterations = rep.iterations;
  r.converged = rep.converged ? 1 : 0;
  r.rays = rep.rays_cast;
  r.seconds = b.seconds;
  r.cpu_seconds = b.cpu_seconds;
  r.form_factor_seconds = rep.form_factor_seconds;
  r.solve_seconds = rep.solve_seconds;
  std::snprintf(r.solver_used, sizeof r.solver_used, "%s", solver::to_string(rep.solver).c_str());
}

void write_vtp(const Baked& b, const Config& c, const fs::path& path) {
  // The same metadata as `bake` writes (io::bake_settings_metadata), plus the bench's labels.
  std::map<std::string, std::string> meta = io::bake_settings_metadata(b.scene_path, b.scene, b.hierarchy, b.settings);
  meta["bench.form_factors"] = c.method.label();
  meta["bench.solver"] = c.solver.label();
  io::write_solution(io::make_baked_solution(b.scene, b.hierarchy, b.solution, meta), path);
}

// ------------------------------------------------------------------ reference ----
struct Reference {
  Measures measures;
  std::vector<double> point_weight;
  std::vector<double> contact_weight;  // 1 at the contact points (point_weight 0 there), else 0
  std::string summary;          // for results.md
  double check_surface = std::nan(""), check_point = std::nan("");
  double check_element_size = 0;
  // The path-traced reference only: standard errors, the picture, and the noise floors
  // they put under every error figure (the error a perfect bake would still show).
  bool path = false;
  std::vector<Rgb> surface_se, point_se;
  io::Image image;          // width 0: none
  std::vector<float> image_se;
  std::vector<float> image_mask;  // 1: compared; 0: the pixel sees an emitter (its E is input, exact in any bake)
  double surface_noise = std::nan(""), point_noise = std::nan(""), image_noise = std::nan("");
  double contact_noise = std::nan("");
  std::size_t area_points() const {
    std::size_t n = 0;
    for (double w : point_weight) n += w > 0;
    return n;
  }
  std::size_t contact_points() const { return point_weight.size() - area_points(); }
};

// Relative L2 of the standard errors against the values: the noise floor of relative_l2.
double relative_noise(const std::vector<Rgb>& se, const std::vector<Rgb>& ref, const std::vector<double>& w) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size() && i < se.size() && i < w.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      num += w[i] * se[i][c] * se[i][c];
      den += w[i] * ref[i][c] * ref[i][c];
    }
  return den > 0 ? std::sqrt(num / den) : std::nan("");
}

// The surface whose mean is furthest from the reference, relative to the reference
// (L2 over the channels); surfaces with no area or a zero reference are not judged.
std::pair<int, double> worst_surface(const std::vector<Rgb>& a, const std::vector<Rgb>& ref,
                                     const std::vector<double>& area) {
  int worst = -1;
  double err = std::nan("");
  for (std::size_t s = 0; s < ref.size() && s < a.size(); ++s) {
    double num = 0, den = 0;
    for (int c = 0; c < 3; ++c) {
      num += (a[s][c] - ref[s][c]) * (a[s][c] - ref[s][c]);
      den += ref[s][c] * ref[s][c];
    }
    if (!(den > 0) || !(area[s] > 0)) continue;
    const double e = std::sqrt(num / den);
    if (worst < 0 || e > err) worst = static_cast<int>(s), err = e;
  }
  return {worst, err};
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Identifies the scene's content (geometry, materials, lights), so an edited scene file
// never reuses a stale reference.
std::string scene_hash(const Scene& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& p : s.polygons) {
    for (const Vec3& v : p.vertices) h = fnv(h, &v, sizeof v);
    h = fnv(h, &p.material, sizeof p.material);
    h = fnv(h, &p.surface, sizeof p.surface);
  }
  for (const auto& m : s.materials) {
    h = fnv(h, &m.rho, sizeof m.rho);
    h = fnv(h, &m.emission, sizeof m.emission);
  }
  for (const auto& l : s.lights) {
    h = fnv(h, &l.position, sizeof l.position);
    h = fnv(h, &l.power_W, sizeof l.power_W);
    h = fnv(h, &l.color, sizeof l.color);
    if (l.spot_outer_rad < 3.141592653589793) {  // a spot (isotropic lights hash as before)
      h = fnv(h, &l.spot_direction, sizeof l.spot_direction);
      h = fnv(h, &l.spot_inner_rad, sizeof l.spot_inner_rad);
      h = fnv(h, &l.spot_outer_rad, sizeof l.spot_outer_rad);
    }
    if (l.distribution) {  // a luminaire: its table, multiplier and frame
      const meshing::IntensityDistribution& d = *l.distribution;
      h = fnv(h, d.c_deg.data(), d.c_deg.size() * sizeof(double));
      h = fnv(h, d.gamma_deg.data(), d.gamma_deg.size() * sizeof(double));
      for (const auto& row : d.candela) h = fnv(h, row.data(), row.size() * sizeof(double));
      h = fnv(h, &l.distribution_multiplier, sizeof l.distribution_multiplier);
      h = fnv(h, &l.nadir, sizeof l.nadir);
      h = fnv(h, &l.c0, sizeof l.c0);
    }
  }
  h = fnv(h, &s.meters_per_unit, sizeof s.meters_per_unit);
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& path, const std::string& text) {
  meshing::write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

std::string measures_csv(const Measures& m, const std::vector<double>& point_weight,
                         const std::vector<double>& contact_weight) {
  std::ostringstream out;
  out << "kind,index,weight,r,g,b\n";
  for (std::size_t s = 0; s < m.surface_mean.size(); ++s)
    out << "surface," << s << ',' << g17(m.surface_area[s]) << ',' << g17(m.surface_mean[s].r) << ','
        << g17(m.surface_mean[s].g) << ',' << g17(m.surface_mean[s].b) << '\n';
  for (std::size_t i = 0; i < m.point_value.size(); ++i)
    out << (contact_weight[i] > 0 ? "contact," : "point,") << i << ','
        << g17(contact_weight[i] > 0 ? contact_weight[i] : point_weight[i]) << ',' << g17(m.point_value[i].r) << ','
        << g17(m.point_value[i].g) << ',' << g17(m.point_value[i].b) << '\n';
  return out.str();
}

bool read_measures(const fs::path& path, Measures& m, std::vector<double>& point_weight,
                   std::vector<double>& contact_weight) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    if (f.size() != 6) return false;
    const Rgb v{std::stod(f[3]), std::stod(f[4]), std::stod(f[5])};
    if (f[0] == "surface") {
      m.surface_area.push_back(std::stod(f[2]));
      m.surface_mean.push_back(v);
    } else {
      const bool contact = f[0] == "contact";
      point_weight.push_back(contact ? 0.0 : std::stod(f[2]));
      contact_weight.push_back(contact ? std::stod(f[2]) : 0.0);
      m.point_value.push_back(v);
    }
  }
  return true;
}

std::map<std::string, std::string> read_key_values(const fs::path& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return kv;
}

Reference get_reference(const BenchArgs& a, const Scene& scene, const Config& ref_config, const Config& check_config,
                        const fs::path& dir) {
  // The cache key: everything that changes the reference's numbers.
  std::ostringstream key;
  key << "version=" << kBenchVersion << "\n"
      << "scene=" << fs::absolute(a.scene).lexically_normal().string() << "\n"
      << "scene_hash=" << scene_hash(scene) << "\n"
      << "unit=" << scene.unit << "\n"
      << "patch_size=" << g17(ref_config.patch_size) << "\n"
      << "element_size=" << g17(ref_config.element_size) << "\n"
      << "check_element_size=" << g17(check_config.element_size) << "\n"
      << "form_factors=raycast\n"
      << "visibility_rays=" << ref_config.method.parameter << "\n"
      << "solver=" << solver::to_string(ref_config.solver.kind) << " (progressive if the matrix does not fit)\n"
      << "tolerance=" << g17(ref_config.solver.tolerance) << "\n"
      << "seed=1\n"
      << "sample_points=" << kSelfPoints.total << " (at least " << kSelfPoints.min_per_polygon << " per polygon)\n";
  const fs::path settings = dir / "settings.txt", vtp = dir / "reference.vtp", samples = dir / "samples.csv",
                 report = dir / "reference.txt";
  Reference ref;
  const bool cached = fs::exists(settings) && slurp(settings) == key.str() && fs::exists(vtp) &&
                      fs::exists(samples) && fs::exists(report);
  if (cached) {
    std::cerr << "bench: reusing the reference in " << dir.string() << " (same settings)\n";
  } else {
    fs::create_directories(dir);
    fs::remove(settings);  // a half-made cache must never look valid
    std::cerr << "bench: computing the reference (element size " << trim_zeros(ref_config.element_size) << " "
              << scene.unit << ", tolerance " << ref_config.solver.tolerance << ", " << ref_config.method.parameter
              << " rays) and its check at element size " << trim_zeros(check_config.element_size) << " ...\n";
    RunResult rr = run_in_child([&](RunResult& r) {
      Config c = ref_config;
      Baked b;
      try {
        b = bake(a.scene, a.unit, c, a.threads);
      } catch (const std::runtime_error& e) {
        // Gauss-Seidel refuses when the whole matrix does not fit: progressive streams rows.
        std::cerr << "bench: reference with " << solver::to_string(c.solver.kind) << " failed (" << e.what()
                  << "); using progressive\n";
        c.solver.kind = solver::SolverKind::progressive;
        b = bake(a.scene, a.unit, c, a.threads);
      }
      fill_stats(r, b);
      const SamplePoints pts = fixed_points(b.scene, b.hierarchy, kSelfPoints);
      const Measures m = measure(b.scene, b.hierarchy, b.solution, pts);
      write_vtp(b, c, vtp);
      write_text(samples, measures_csv(m, pts.weight, pts.contact_weight));
      // The convergence check: the same bake at twice the element size, measured like a run.
      Baked chk = bake(a.scene, a.unit, check_config, a.threads);
      const Measures mc = measure(chk.scene, chk.hierarchy, chk.solution, pts);
      std::ostringstream rep;
      rep << "elements=" << r.elements << "\npatches=" << r.patches << "\nsolver_used=" << r.solver_used
          << "\nconverged=" << (r.converged ? "true" : "false") << "\nstop_reason=" << b.solution.report.stop_reason
          << "\nseconds=" << g17(r.seconds) << "\nrays=" << r.rays << "\ncheck_elements=" << chk.solution.report.elements
          << "\ncheck_seconds=" << g17(chk.seconds)
          << "\ncheck_surface_error=" << g17(relative_l2(mc.surface_mean, m.surface_mean, m.surface_area))
          << "\ncheck_point_error=" << g17(relative_l2(mc.point_value, m.point_value, pts.weight)) << "\n";
      write_text(report, rep.str());
    });
    if (!rr.ok) throw std::runtime_error(std::string("bench: the reference bake failed: ") + rr.message);
    write_text(settings, key.str());  // last: marks the cache complete
  }
  if (!read_measures(samples, ref.measures, ref.point_weight, ref.contact_weight))
    throw std::runtime_error(samples.string() + ": cannot read the reference samples");
  auto kv = read_key_values(report);
  ref.check_surface = std::stod(kv["check_surface_error"]);
  ref.check_point = std::stod(kv["check_point_error"]);
  ref.check_element_size = check_config.element_size;
  std::ostringstream sum;
  sum << "Reference: element size " << trim_zeros(ref_config.element_size) << " " << scene.unit << " (patch "
      << trim_zeros(ref_config.patch_size) << "), " << kv["elements"] << " elements, " << kv["solver_used"]
      << " to tolerance " << ref_config.solver.tolerance << " (converged: " << kv["converged"] << ", "
      << kv["stop_reason"] << "), raycast " << ref_config.method.parameter << " rays, " << g3(std::stod(kv["seconds"]))
      << " s. Convergence check: the same bake at element size " << trim_zeros(check_config.element_size) << " ("
      << kv["check_elements"] << " elements) differs from it by " << g3(ref.check_surface) << " (surface means) and "
      << g3(ref.check_point) << " (points).";
  ref.summary = sum.str();
  std::cerr << "bench: " << ref.summary << "\n";
  return ref;
}

// ------------------------------------------------------- path-traced reference ----
struct PathSettings {
  double surface_rel_error = 0.002;   // per surface, relative standard error of r+g+b
  PointSpec points = kPathPoints;
  std::uint64_t point_samples = 1024;  // paths per fixed point
  std::uint64_t image_samples = 256;   // paths per pixel, through the pixel centre as render samples
  int image_size = 0;                  // 0: no image
  meshing::Camera camera;
};

std::string camera_key(const meshing::Camera& c) {
  std::ostringstream o;
  o << c.name << " eye " << g17(c.eye.x) << "," << g17(c.eye.y) << "," << g17(c.eye.z) << " look_at "
    << g17(c.look_at.x) << "," << g17(c.look_at.y) << "," << g17(c.look_at.z) << " up " << g17(c.up.x) << ","
    << g17(c.up.y) << "," << g17(c.up.z) << " fov " << g17(c.fov_deg);
  return o.str();
}

// The cached picture: "W H" on a line, then each array's floats as they are in memory.
void write_floats(const fs::path& path, int w, int h, const std::vector<std::vector<float>>& arrays) {
  meshing::write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << w << " " << h << "\n";
    for (const auto& a : arrays)
      out.write(reinterpret_cast<const char*>(a.data()), static_cast<std::streamsize>(a.size() * sizeof(float)));
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

bool read_floats(const fs::path& path, int& w, int& h, std::vector<float>& rgb, std::vector<float>& se,
                 std::vector<float>& mask) {
  std::ifstream in(path, std::ios::binary);
  if (!(in >> w >> h) || w < 1 || h < 1 || w > 16384 || h > 16384) return false;
  in.get();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  for (auto* a : {&rgb, &se, &mask}) {
    a->resize(a == &mask ? n : 3 * n);
    in.read(reinterpret_cast<char*>(a->data()), static_cast<std::streamsize>(a->size() * sizeof(float)));
  }
  return static_cast<bool>(in);
}

// The path-traced reference, in two cached parts, each keyed by what changes its numbers:
// the surface means and fixed points (settings.txt), and the picture (image_settings.txt),
// so that a run without the render metric and one with it share the first.
Reference get_path_reference(const BenchArgs& a, const Scene& scene, const PathSettings& ps, const fs::path& dir) {
  std::ostringstream common;
  common << "version=" << kBenchVersion << "\n"
         << "reference=path-traced (radiosity reference)\n"
         << "scene=" << fs::absolute(a.scene).lexically_normal().string() << "\n"
         << "scene_hash=" << scene_hash(scene) << "\n"
         << "unit=" << scene.unit << "\n"
         << "seed=1\n";
  std::ostringstream key, image_key;
  key << common.str() << "surface_rel_error=" << g17(ps.surface_rel_error) << " (of B - E)\n"
      << "sample_points=" << ps.points.total << " (at least " << ps.points.min_per_polygon << " per polygon)\n"
      << "point_samples=" << ps.point_samples << "\n";
  image_key << common.str() << "image=" << ps.image_size << " px, " << ps.image_samples
            << " paths per pixel through the pixel centres, camera " << camera_key(ps.camera) << "\n";
  const fs::path settings = dir / "settings.txt", samples = dir / "samples.csv", report = dir / "reference.txt",
                 image_settings = dir / "image_settings.txt", image = dir / "image.f32",
                 image_report = dir / "image.txt";
  const bool have_values = fs::exists(settings) && slurp(settings) == key.str() && fs::exists(samples) &&
                           fs::exists(report);
  const bool want_image = ps.image_size > 0;
  const bool have_image = !want_image || (fs::exists(image_settings) && slurp(image_settings) == image_key.str() &&
                                          fs::exists(image) && fs::exists(image_report));
  if (have_values && have_image) {
    std::cerr << "bench: reusing the reference in " << dir.string() << " (same settings)\n";
  } else {
    fs::create_directories(dir);
    // A half-made cache must never look valid: the keys are written last.
    if (!have_values) fs::remove(settings);
    if (!have_image) fs::remove(image_settings);
    std::cerr << "bench: path-tracing the reference (";
    if (!have_values)
      std::cerr << "surfaces to a relative standard error of " << g3(ps.surface_rel_error) << ", "
                << ps.point_samples << " paths at each fixed point" << (have_image ? "" : ", ");
    else
      std::cerr << "reusing the surfaces and points; ";
    if (!have_image) std::cerr << ps.image_samples << " paths per pixel";
    std::cerr << ") ...\n";
    RunResult rr = run_in_child([&](RunResult& r) {
      // The scene as the parent read and checked it (the child inherits it).
      const Hierarchy tri = meshing::build_input_triangulation(scene);
      const solver::ReferenceTracer tracer(scene, tri);
      solver::ReferenceSettings st;
      st.seed = 1;
      st.threads = a.threads;
      double last = -1e9;
      auto progress = [&](const solver::ReferenceProgress& p) {
        if (p.elapsed_seconds - last < 5) return;
        last = p.elapsed_seconds;
        std::cerr << "bench: reference " << p.stage << ": " << p.samples << " paths, " << p.items_done << "/"
                  << p.items << " done, " << g3(p.elapsed_seconds) << " s"
                  << (p.eta_seconds >= 0 ? ", ~" + g3(p.eta_seconds) + " s left" : std::string()) << "\n";
      };
      if (!have_values) {
        solver::ReferenceStop ss;
        ss.rel_error = ps.surface_rel_error;
        ss.reflected = true;  // the metrics are on B - E
        solver::ReferenceRun run_s, run_p;
        last = -1e9;
        const auto surf = tracer.surfaces(ss, st, progress, &run_s);
        const SamplePoints pts = fixed_points(scene, tri, ps.points);
        std::vector<solver::ProbePoint> probes;
        for (std::size_t i = 0; i < pts.position.size(); ++i) probes.push_back({pts.position[i], pts.normal[i]});
        solver::ReferenceStop sp;
        sp.samples = ps.point_samples;
        last = -1e9;
        const auto vals = tracer.points(probes, sp, st, progress, &run_p);
        std::ostringstream csv;
        csv << "kind,index,weight,r,g,b,se_r,se_g,se_b\n";
        for (std::size_t s = 0; s < surf.size(); ++s) {
          const auto& e = surf[s].reflected;
          csv << "surface," << s << ',' << g17(surf[s].area_m2) << ',' << g17(e.mean.r) << ',' << g17(e.mean.g)
              << ',' << g17(e.mean.b) << ',' << g17(e.se.r) << ',' << g17(e.se.g) << ',' << g17(e.se.b) << '\n';
        }
        // At a point: B - E = rho H, with the reflectance of the point's own polygon.
        for (std::size_t i = 0; i < vals.size(); ++i) {
          const auto poly = static_cast<std::size_t>(pts.polygon[i]);
          const Rgb rho = scene.materials[static_cast<std::size_t>(scene.polygons[poly].material)].rho;
          const Rgb v = rho * vals[i].irradiance.mean, e = rho * vals[i].irradiance.se;
          const bool contact = pts.contact_weight[i] > 0;
          csv << (contact ? "contact," : "point,") << i << ',' << g17(contact ? pts.contact_weight[i] : pts.weight[i])
              << ',' << g17(v.r) << ',' << g17(v.g) << ',' << g17(v.b)
              << ',' << g17(e.r) << ',' << g17(e.g) << ',' << g17(e.b) << '\n';
        }
        write_text(samples, csv.str());
        std::ostringstream rep;
        rep << "seconds=" << g17(run_s.seconds + run_p.seconds) << "\nsurface_paths=" << run_s.paths
            << "\nsurface_seconds=" << g17(run_s.seconds) << "\nsurface_worst_rel_error=" << g17(run_s.worst_rel_error)
            << "\npoint_paths=" << run_p.paths << "\npoint_seconds=" << g17(run_p.seconds)
            << "\nrays=" << (run_s.rays + run_p.rays) << "\n";
        write_text(report, rep.str());
      }
      if (!have_image) {
        solver::ImageOptions io;
        io.camera = ps.camera;
        io.width = io.height = ps.image_size;
        io.antialias = false;  // every path through the pixel centre, as the renders sample
        solver::ReferenceStop si;
        si.samples = ps.image_samples;
        solver::ReferenceRun run_i;
        last = -1e9;
        const solver::ImageReference img = tracer.image(io, si, st, progress, &run_i);
        std::vector<float> mask(img.emitter.size());
        for (std::size_t k = 0; k < mask.size(); ++k) mask[k] = img.emitter[k] ? 0.0f : 1.0f;
        write_floats(image, img.width, img.height, {img.rgb, img.se, mask});
        io::Image vi;
        vi.width = img.width;
        vi.height = img.height;
        vi.rgb = img.rgb;
        vi.coverage = img.coverage;
        io::write_image(vi, dir / "reference.exr", 1.0, 0.0);
        write_text(image_report, "seconds=" + g17(run_i.seconds) + "\npaths=" + std::to_string(run_i.paths) + "\n");
      }
      r.ok = 1;
    });
    if (!rr.ok) throw std::runtime_error(std::string("bench: the path-traced reference failed: ") + rr.message);
    if (!have_values) write_text(settings, key.str());
    if (!have_image) write_text(image_settings, image_key.str());
  }
  Reference ref;
  ref.path = true;
  {
    std::ifstream in(samples);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto f = split(line, ',');
      if (f.size() != 9) throw std::runtime_error(samples.string() + ": cannot read the reference samples");
      const Rgb v{std::stod(f[3]), std::stod(f[4]), std::stod(f[5])}, e{std::stod(f[6]), std::stod(f[7]), std::stod(f[8])};
      if (f[0] == "surface") {
        ref.measures.surface_area.push_back(std::stod(f[2]));
        ref.measures.surface_mean.push_back(v);
        ref.surface_se.push_back(e);
      } else {
        const bool contact = f[0] == "contact";
        ref.point_weight.push_back(contact ? 0.0 : std::stod(f[2]));
        ref.contact_weight.push_back(contact ? std::stod(f[2]) : 0.0);
        ref.measures.point_value.push_back(v);
        ref.point_se.push_back(e);
      }
    }
  }
  ref.surface_noise = relative_noise(ref.surface_se, ref.measures.surface_mean, ref.measures.surface_area);
  ref.point_noise = relative_noise(ref.point_se, ref.measures.point_value, ref.point_weight);
  ref.contact_noise = relative_noise(ref.point_se, ref.measures.point_value, ref.contact_weight);
  double image_seconds = 0;
  if (want_image) {
    int w = 0, h = 0;
    if (!read_floats(image, w, h, ref.image.rgb, ref.image_se, ref.image_mask))
      throw std::runtime_error(image.string() + ": cannot read the reference image");
    ref.image.width = w;
    ref.image.height = h;
    double num = 0, den = 0;
    for (std::size_t i = 0; i < ref.image.rgb.size(); ++i) {
      const double m = ref.image_mask[i / 3];
      num += m * ref.image_se[i] * ref.image_se[i];
      den += m * ref.image.rgb[i] * ref.image.rgb[i];
    }
    ref.image_noise = den > 0 ? std::sqrt(num / den) : std::nan("");
    image_seconds = std::stod(read_key_values(image_report)["seconds"]);
  }
  auto kv = read_key_values(report);
  std::ostringstream sum;
  sum << "Reference: path-traced (`radiosity reference`, independent of the mesh and the form factors), seed 1: "
      << "surfaces to a relative standard error of " << g3(ps.surface_rel_error) << " each (" << kv["surface_paths"]
      << " paths, " << g3(std::stod(kv["surface_seconds"])) << " s), " << ref.area_points() << " fixed points and "
      << ref.contact_points() << " beside contacts at " << ps.point_samples << " paths each ("
      << g3(std::stod(kv["point_seconds"])) << " s)";
  if (want_image)
    sum << ", a " << ps.image_size << "x" << ps.image_size << " image from camera '" << ps.camera.name << "' at "
        << ps.image_samples << " paths per pixel (" << g3(image_seconds) << " s)";
  sum << ". Its noise floors (the error a perfect bake would show): surface means " << g3(ref.surface_noise)
      << ", points " << g3(ref.point_noise) << ", contacts " << g3(ref.contact_noise) << ", image "
      << g3(ref.image_noise) << ".";
  ref.summary = sum.str();
  std::cerr << "bench: " << ref.summary << "\n";
  return ref;
}

// --------------------------------------------------------------------- output ----
struct Row {
  Config config;
  RunResult result;              // of the median run
  std::vector<double> seconds;   // every repeat
  double median = std::nan("");
  double render_error = std::nan("");
  std::string status;            // "ok", "skipped: ...", "failed: ..."
  fs::path vtp;
};

double median_of(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}


// Relative L2 of the picture over the pixels the mask keeps (all without one): the
// path-traced reference leaves out the pixels that see an emitter, whose radiance E/pi is
// input (exact in every bake) and, for a small bright lamp, would outweigh the rest.
// The bakes' pictures for the render metric: one ray through each pixel centre, as the
// path-traced reference samples (render/trace.h, headless).
io::Image pixel_centre_render(const io::BakedSolution& s, const io::RenderOptions& ro) {
  render::TraceOptions t;
  t.samples_per_axis = 1;
  return render::trace_render(s, ro, t);
}

double image_error(const io::Image& a, const io::Image& ref, const std::vector<float>& mask) {
  if (a.rgb.size() != ref.rgb.size()) return std::nan("");
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.rgb.size(); ++i) {
    const double m = mask.empty() ? 1.0 : mask[i / 3];
    const double d = double(a.rgb[i]) - double(ref.rgb[i]);
    num += m * d * d;
    den += m * double(ref.rgb[i]) * double(ref.rgb[i]);
  }
  return den > 0 ? std::sqrt(num / den) : std::nan("");
}

std::string machine_line(int threads) {
  std::ostringstream m;
  m << "nproc " << ::sysconf(_SC_NPROCESSORS_ONLN) << ", solver threads " << (threads > 0 ? std::to_string(threads) : "all");
  double load[3] = {0, 0, 0};
  if (::getloadavg(load, 3) == 3) m << ", load average " << g3(load[0]) << " " << g3(load[1]) << " " << g3(load[2]);
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      m << ", " << line.substr(line.find(':') + 2);
      break;
    }
  return m.str();
}

}  // namespace

int run_bench(const BenchArgs& a) {
  const int repeats = a.repeats > 0 ? a.repeats : (a.quick ? 1 : 3);
  const fs::path out(a.out);

  // The parent only reads the scene (no TBB here, see the top of the file).
  Scene scene = meshing::load_scene(a.scene, a.unit);
  meshing::validate_scene(scene);
  const meshing::MeshingOptions base = meshing::resolve_options(scene, {});
  // Form-factor cost goes as patches x elements: --quick takes patches four times the scene's
  // size so the whole sweep, reference included, takes seconds (a smoke test, not figures).
  const double patch_size =
      a.patch_size > 0 ? a.patch_size : base.patch_size * (a.quick && a.element_sizes.empty() ? 4 : 1);

  // The sweep (defaults: what docs/performance.md's figures used; hemicube at 256 px and
  // Jacobi were dropped for time, add them with --methods / --solvers). Element sizes: multiples of the scene's own, coarse to fine; the patch size
  // stays the scene's so the shooters are the same in every run (sizes above it are clamped).
  std::vector<double> sizes;
  if (!a.element_sizes.empty()) {
    for (const auto& s : split(a.element_sizes, ',')) sizes.push_back(parse_positive("--element-sizes", s));
  } else if (a.quick) {
    sizes = {patch_size, patch_size / 2};
  } else {
    sizes = {base.element_size * 4, base.element_size * 2, base.element_size};
  }
  for (double& s : sizes) s = std::min(s, patch_size);
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  const std::vector<MethodConfig> methods = parse_methods(
      !a.methods.empty() ? a.methods : a.quick ? "raycast:16" : "raycast:4,raycast:16,hemicube:64");
  const std::vector<SolverConfig> solvers = parse_solvers(
      !a.solvers.empty() ? a.solvers
      : a.quick          ? "gauss-seidel:1e-3"
                         : "progressive:1e-3,gauss-seidel:1e-2,gauss-seidel:1e-3,direct");
  if (sizes.empty() || methods.empty() || solvers.empty())
    throw meshing::InputError("bench", 0, "empty sweep (check --element-sizes, --methods, --solvers)");
  if (!(a.reference_factor >= 1)) throw meshing::InputError("--reference-factor", 0, "must be >= 1");
  if (a.reference != "path" && a.reference != "self")
    throw meshing::InputError("--reference", 0, "'" + a.reference + "': use path or self");
  const bool path_ref = a.reference == "path";
  if (!(a.reference_rel_error >= 0 && a.reference_rel_error < 1))
    throw meshing::InputError("--reference-rel-error", 0, "must be in (0, 1)");
  // The second sweep: patch sizes at the scene's element size, default method and solver,
  // so that the table shows which of the two sizes limits accuracy.
  std::vector<double> patch_sizes;
  if (!a.patch_sizes.empty()) {
    for (const auto& s : split(a.patch_sizes, ',')) patch_sizes.push_back(parse_positive("--patch-sizes", s));
  } else if (!a.quick) {
    patch_sizes = {patch_size * 2, patch_size / 2, patch_size / 4};
  }
  std::sort(patch_sizes.begin(), patch_sizes.end(), std::greater<>());
  patch_sizes.erase(std::unique(patch_sizes.begin(), patch_sizes.end()), patch_sizes.end());

  fs::create_directories(out);  // only once the scene and the flags are known to be good

  // The camera of the image metric: the scene's first, else one that frames it.
  meshing::Camera camera;
  if (!scene.cameras.empty()) {
    camera = scene.cameras.front();
  } else {
    io::BakedSolution frame;
    for (const auto& poly : scene.polygons) frame.points.insert(frame.points.end(), poly.vertices.begin(), poly.vertices.end());
    camera = io::default_camera(frame, 1.0);
  }
  const PointSpec point_spec = path_ref ? (a.quick ? kPathPointsQuick : kPathPoints) : kSelfPoints;
  Reference ref;
  if (path_ref) {
    PathSettings ps;
    ps.surface_rel_error = a.reference_rel_error > 0 ? a.reference_rel_error : (a.quick ? 0.01 : 0.002);
    ps.points = point_spec;
    ps.point_samples = a.reference_point_samples > 0 ? a.reference_point_samples : (a.quick ? 64 : 1024);
    ps.image_samples = a.reference_image_samples > 0 ? a.reference_image_samples : (a.quick ? 16 : 1024);
    // The picture only where the render metric will use it (it needs X to render the bakes).
    ps.image_size = a.render ? a.render_size : 0;
    ps.camera = camera;
    ref = get_path_reference(a, scene, ps, out / "reference_path");
  } else {
    Config ref_config;
    ref_config.patch_size = patch_size;
    ref_config.element_size = sizes.back() / a.reference_factor;
    ref_config.method = {solver::FormFactorMethod::raycast, kReferenceRays};
    ref_config.solver = {solver::SolverKind::gauss_seidel, kReferenceTolerance};
    Config check_config = ref_config;
    check_config.element_size = ref_config.element_size * 2;
    ref = get_reference(a, scene, ref_config, check_config, out / "reference");
  }

  std::vector<Row> rows;
  for (double size : sizes)
    for (const auto& m : methods)
      for (const auto& s : solvers) rows.push_back({Config{size, patch_size, m, s, a.seed}, {}, {}, std::nan(""), std::nan(""), "", {}});
  {
    // The bake's own defaults (raycast, the scene's visibility rays or 16; Gauss-Seidel 1e-3)
    // unless --methods / --solvers name others: then their first.
    const MethodConfig m =
        !a.methods.empty() ? methods.front()
                           : MethodConfig{solver::FormFactorMethod::raycast, scene.settings.visibility_rays.value_or(16)};
    const SolverConfig sv = parse_solvers(!a.solvers.empty() ? a.solvers : "gauss-seidel:1e-3").front();
    for (double p : patch_sizes) {
      const double e = std::min(base.element_size, p);
      bool seen = false;
      for (const Row& r : rows)
        seen |= r.config.patch_size == p && r.config.element_size == e && r.config.method.label() == m.label() &&
                r.config.solver.label() == sv.label();
      if (!seen) rows.push_back({Config{e, p, m, sv, a.seed}, {}, {}, std::nan(""), std::nan(""), "", {}});
    }
  }

  const fs::path runs_dir = out / "runs";
  fs::create_directories(runs_dir);
  std::set<std::string> unavailable;  // "method" or "solver" labels that said invalid_argument
  const bool want_render = a.render;  // headless (render/trace.h): no display needed
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Row& row = rows[i];
    const Config& c = row.config;
    std::ostringstream what;
    what << "[" << (i + 1) << "/" << rows.size() << "] patch " << trim_zeros(c.patch_size) << ", element "
         << trim_zeros(c.element_size) << " " << scene.unit << ", " << c.method.label() << ", " << c.solver.label();
    const std::string method_key = "method " + solver::to_string(c.method.method);
    if (unavailable.count(method_key)) {
      row.status = "skipped: " + solver::to_string(c.method.method) + " not available";
      std::cerr << what.str() << ": " << row.status << "\n";
      continue;
    }
    std::vector<RunResult> results;
    for (int rep = 0; rep < repeats; ++rep) {
      const bool keep = rep == repeats - 1 && want_render;
      row.vtp = runs_dir / ("run_" + std::to_string(i) + ".vtp");
      RunResult r = run_in_child([&](RunResult& rr) {
        Baked b = bake(a.scene, a.unit, c, a.threads);
        fill_stats(rr, b);
        const SamplePoints pts = fixed_points(b.scene, b.hierarchy, point_spec);
        const Measures m = measure(b.scene, b.hierarchy, b.solution, pts);
        rr.surface_error = relative_l2(m.surface_mean, ref.measures.surface_mean, ref.measures.surface_area);
        const auto [ws, we] = worst_surface(m.surface_mean, ref.measures.surface_mean, ref.measures.surface_area);
        rr.worst_surface = ws;
        rr.worst_surface_error = we;
        rr.point_error = relative_l2(m.point_value, ref.measures.point_value, ref.point_weight);
        rr.contact_error = relative_l2(m.point_value, ref.measures.point_value, ref.contact_weight);
        if (keep) write_vtp(b, c, row.vtp);
      });
      if (!r.ok) {
        row.result = r;
        row.status = std::string(r.skipped ? "skipped: " : "failed: ") + r.message;
        // A method the engine refuses is refused at every size: don't fork for it again.
        const std::string msg = r.message;
        if (r.skipped && msg.find(solver::to_string(c.method.method)) != std::string::npos &&
            c.method.method != solver::FormFactorMethod::raycast)
          unavailable.insert(method_key);
        break;
      }
      results.push_back(r);
      row.seconds.push_back(r.seconds);
    }
    if (results.size() == static_cast<std::size_t>(repeats)) {
      row.median = median_of(row.seconds);
      // Report the counters of the run whose time is the median (they barely differ).
      std::size_t best = 0;
      for (std::size_t k = 0; k < results.size(); ++k)
        if (std::fabs(results[k].seconds - row.median) < std::fabs(results[best].seconds - row.median)) best = k;
      row.result = results[best];
      row.result.peak_mib = 0;
      for (const auto& r : results) row.result.peak_mib = std::max(row.result.peak_mib, r.peak_mib);
      row.status = "ok";
      std::cerr << what.str() << ": " << g3(row.median) << " s (median of " << repeats << "), "
                << row.result.elements << " elements, " << row.result.rays << " rays, peak " << g3(row.result.peak_mib)
                << " MiB, error surfaces " << g3(row.result.surface_error) << ", worst surface "
                << g3(row.result.worst_surface_error)
                << (row.result.worst_surface >= 0
                        ? " (" + scene.surfaces[static_cast<std::size_t>(row.result.worst_surface)].name + ")"
                        : std::string())
                << ", points " << g3(row.result.point_error) << ", contacts " << g3(row.result.contact_error)
                << (row.result.converged ? "" : " (NOT converged)") << "\n";
    } else {
      std::cerr << what.str() << ": " << row.status << "\n";
    }
  }

  // Renders last: the parent opens its X connection (and VTK its threads) only after the
  // last fork.
  std::string render_note;
  if (!a.render) {
    render_note = "render metric off (--no-render)";
  } else if (!want_render) {
    render_note = "render metric skipped: no X display (DISPLAY unset and xvfb-run not available)";
  } else {
    try {
      io::RenderOptions ro;
      ro.width = ro.height = a.render_size;
      ro.camera = camera;
      // The path-traced picture (every path through the pixel centre, as VTK samples), or
      // a render of the fine bake.
      const io::Image ref_image =
          ref.path ? ref.image : pixel_centre_render(io::read_solution(out / "reference" / "reference.vtp"), ro);
      for (Row& row : rows) {
        if (row.status != "ok" || !fs::exists(row.vtp)) continue;
        row.render_error = image_error(pixel_centre_render(io::read_solution(row.vtp), ro), ref_image, ref.image_mask);
      }
      render_note = "render metric: camera '" + ro.camera.name + "', " + std::to_string(a.render_size) + "x" +
                    std::to_string(a.render_size);
    } catch (const std::exception& e) {
      render_note = std::string("render metric skipped: ") + e.what();
    }
  }
  std::cerr << "bench: " << render_note << "\n";
  fs::remove_all(runs_dir);

  // The noise of the reference at one surface, relative (L2 over the channels).
  auto worst_noise = [&](int s) {
    if (!ref.path || s < 0 || static_cast<std::size_t>(s) >= ref.surface_se.size()) return std::nan("");
    const auto k = static_cast<std::size_t>(s);
    return relative_noise({ref.surface_se[k]}, {ref.measures.surface_mean[k]}, {1.0});
  };

  // results.csv
  std::ostringstream csv;
  csv << "scene,element_size,patch_size,method,method_parameter,solver,tolerance,status,elements,patches,rays,"
         "seconds_median,seconds_min,seconds_max,repeats,cpu_seconds,form_factor_seconds,solve_seconds,iterations,converged,"
         "peak_MiB,surface_error,worst_surface,worst_surface_error,point_error,contact_error,render_error,reference,"
         "surface_noise,worst_surface_noise,point_noise,contact_noise,render_noise\n";
  for (const Row& r : rows) {
    const auto& c = r.config;
    const bool ok = r.status == "ok";
    auto num = [&](double v) { return ok && std::isfinite(v) ? g17(v) : std::string(); };
    csv << csv_field(a.scene) << ',' << g17(c.element_size) << ',' << g17(c.patch_size) << ','
        << solver::to_string(c.method.method) << ',' << c.method.parameter << ',' << solver::to_string(c.solver.kind)
        << ',' << (c.solver.kind == solver::SolverKind::direct ? "" : g17(c.solver.tolerance)) << ','
        << csv_field(r.status) << ',' << (ok ? std::to_string(r.result.elements) : "") << ','
        << (ok ? std::to_string(r.result.patches) : "") << ',' << (ok ? std::to_string(r.result.rays) : "") << ','
        << num(r.median) << ',' << num(r.seconds.empty() ? NAN : *std::min_element(r.seconds.begin(), r.seconds.end()))
        << ',' << num(r.seconds.empty() ? NAN : *std::max_element(r.seconds.begin(), r.seconds.end())) << ','
        << r.seconds.size() << ',' << num(r.result.cpu_seconds) << ',' << num(r.result.form_factor_seconds) << ',' << num(r.result.solve_seconds) << ','
        << (ok ? std::to_string(r.result.iterations) : "") << ',' << (ok ? (r.result.converged ? "true" : "false") : "")
        << ',' << num(r.result.peak_mib) << ',' << num(r.result.surface_error) << ','
        << (ok && r.result.worst_surface >= 0
                ? csv_field(scene.surfaces[static_cast<std::size_t>(r.result.worst_surface)].name)
                : std::string())
        << ',' << num(r.result.worst_surface_error) << ',' << num(r.result.point_error) << ','
        << num(r.result.contact_error) << ',' << num(r.render_error) << ',' << (ref.path ? "path" : "self") << ','
        << num(ref.surface_noise) << ',' << num(worst_noise(r.result.worst_surface)) << ',' << num(ref.point_noise)
        << ',' << num(ref.contact_noise) << ',' << num(std::isfinite(r.render_error) ? ref.image_noise : NAN) << '\n';
  }
  write_text(out / "results.csv", csv.str());

  // results.md
  std::ostringstream md;
  md << "# Speed against error: " << a.scene << "\n\n"
     << "Machine: " << machine_line(a.threads) << (a.seed != 1 ? ". Bakes with --seed " + std::to_string(a.seed) : std::string())
     << ". Times: load + mesh + solve, median of " << repeats
     << " (wall); CPU: user + system seconds of that run, all threads; peak MiB: the run's own process (forked), above what it inherited.\n\n"
     << ref.summary << "\n\n"
     << "Errors (docs/performance.md, \"Speed against error\"): relative L2 of B - E: area-weighted over the "
        "per-surface means (surface), the one surface furthest off (worst), at "
     << ref.area_points() << " fixed points by area (points) and at " << ref.contact_points()
     << " beside contact lines (contacts: on both sides of an edge resting on another polygon, the hidden side "
        "included); render: relative L2 of the picture"
     << (ref.path ? " (pixels that see an emitter left out). " : ". ")
     << render_note << "."
     << (ref.path ? " Each error is followed by the reference's noise floor under it (+- ...): an error near its floor "
                    "is not resolved."
                  : "")
     << "\n\n"
     << "| patch (" << scene.unit << ") | element (" << scene.unit << ") | form factors | solver | elements | rays | "
        "time (s) | CPU (s) | peak MiB | surface err | worst surface | point err | contact err | render err | status |\n"
     << "|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n";
  auto with_noise = [&](double e, double noise) {
    std::string t = g3(e);
    if (ref.path && std::isfinite(noise) && std::isfinite(e)) t += " (+-" + g3(noise) + ")";
    return t;
  };
  for (const Row& r : rows) {
    const bool ok = r.status == "ok";
    std::string worst;
    if (ok && r.result.worst_surface >= 0)
      worst = with_noise(r.result.worst_surface_error, worst_noise(r.result.worst_surface)) + " " +
              scene.surfaces[static_cast<std::size_t>(r.result.worst_surface)].name;
    md << "| " << trim_zeros(r.config.patch_size) << " | " << trim_zeros(r.config.element_size) << " | "
       << r.config.method.label() << " | " << r.config.solver.label() << " | "
       << (ok ? std::to_string(r.result.elements) : "") << " | " << (ok ? std::to_string(r.result.rays) : "")
       << " | " << (ok ? g3(r.median) : "") << " | " << (ok ? g3(r.result.cpu_seconds) : "") << " | "
       << (ok ? g3(r.result.peak_mib) : "") << " | " << (ok ? with_noise(r.result.surface_error, ref.surface_noise) : "")
       << " | " << worst << " | " << (ok ? with_noise(r.result.point_error, ref.point_noise) : "") << " | "
       << (ok ? with_noise(r.result.contact_error, ref.contact_noise) : "") << " | "
       << (ok ? with_noise(r.render_error, ref.image_noise) : "") << " | "
       << (ok ? (r.result.converged ? "ok" : "not converged") : r.status) << " |\n";
  }

  // speed_vs_error.svg: per form-factor method, the Pareto front (the lowest point error
  // reached in at most that time) over all its runs -- what the method can do at its best.
  bool plotted = false;
  if (want_render) {
    std::map<std::string, std::vector<std::pair<double, double>>> by_method;
    double t_lo = 1e300, t_hi = 0;
    for (const Row& r : rows)
      if (r.status == "ok") {
        const std::string m = solver::to_string(r.config.method.method);
        if (std::isfinite(r.result.point_error) && r.result.point_error > 0)
          by_method[m + ", points"].push_back({r.median, r.result.point_error});
        if (std::isfinite(r.result.surface_error) && r.result.surface_error > 0)
          by_method[m + ", surface means"].push_back({r.median, r.result.surface_error});
        if (std::isfinite(r.result.worst_surface_error) && r.result.worst_surface_error > 0)
          by_method[m + ", worst surface"].push_back({r.median, r.result.worst_surface_error});
        t_lo = std::min(t_lo, r.median);
        t_hi = std::max(t_hi, r.median);
      }
    std::vector<io::PlotSeries> series;
    // The reference's own noise: flat lines across the times swept.
    if (ref.path && t_hi > 0)
      for (const auto& [name, v] : {std::pair<std::string, double>{"reference noise, points", ref.point_noise},
                                    {"reference noise, surface means", ref.surface_noise}})
        if (std::isfinite(v) && v > 0) series.push_back({name, {t_lo, t_hi}, {v, v}});
    for (auto& [name, pts] : by_method) {
      std::sort(pts.begin(), pts.end());
      io::PlotSeries ps;
      ps.name = name;
      double best = 1e300;
      for (const auto& [t, e] : pts)
        if (e < best) {
          best = e;
          ps.x.push_back(t);
          ps.y.push_back(e);
        }
      series.push_back(ps);
    }
    io::PlotOptions po;
    po.title = "Speed against error: " + fs::path(a.scene).filename().string() + " (Pareto front per method)";
    po.x_label = "time (s)";
    po.y_label = "relative L2 error of B - E";
    po.log_x = po.log_y = true;
    try {
      io::write_line_plot_svg(series, po, out / "speed_vs_error.svg");
      plotted = true;
    } catch (const std::exception& e) {
      std::cerr << "bench: plot not written: " << e.what() << "\n";
    }
  } else {
    std::cerr << "bench: speed_vs_error.svg not written (--no-render)\n";
  }
  if (plotted) md << "\n![speed against error](speed_vs_error.svg)\n";
  write_text(out / "results.md", md.str());
  std::cout << "bench: " << rows.size() << " configurations, wrote " << (out / "results.csv").string() << ", "
            << (out / "results.md").string() << (plotted ? ", " + (out / "speed_vs_error.svg").string() : "")
            << "\n";
  return 0;
}

Command add_bench_command(CLI::App& app) {
  auto bench_args = std::make_shared<BenchArgs>();
  BenchArgs& bench = *bench_args;
  auto* bench_cmd = app.add_subcommand("bench", "Sweep bake settings and report speed against error to a reference");
  bench_cmd->add_option("scene", bench.scene, "Scene file (.toml or .obj)")->required();
  bench_cmd->add_option("--out", bench.out, "Folder for results.csv, results.md, speed_vs_error.svg, reference/")
      ->capture_default_str();
  bench_cmd->add_flag("--quick", bench.quick, "A tiny sweep (CI smoke test)");
  bench_cmd->add_option("--repeats", bench.repeats, "Timed repeats per configuration, median (default 3, --quick 1)")
      ->check(CLI::Range(1, 100));
  bench_cmd->add_option("--threads", bench.threads, "Solver threads (0: all cores)")->check(rad::app::non_negative_number());
  bench_cmd->add_option("--seed", bench.seed, "Seed of the bakes' sample patterns (the reference keeps its own)")
      ->capture_default_str();
  bench_cmd->add_option("--unit", bench.unit, "Length unit of a bare .obj")->capture_default_str();
  bench_cmd->add_option("--patch-size", bench.patch_size, "Patch size, scene units (default: the scene's)")
      ->check(rad::app::positive_number());
  bench_cmd->add_option("--element-sizes", bench.element_sizes, "Element sizes to sweep, scene units, e.g. 80,40,20");
  bench_cmd->add_option("--methods", bench.methods, "Form-factor methods, e.g. raycast:16,hemicube:256");
  bench_cmd->add_option("--solvers", bench.solvers, "Solvers and tolerances, e.g. gauss-seidel:1e-3,direct");
  bench_cmd->add_option("--patch-sizes", bench.patch_sizes,
                        "Patch sizes to sweep at the scene's element size, e.g. 160,40,20 (default: 2x, 1/2, 1/4 of the scene's)");
  bench_cmd->add_option("--reference", bench.reference,
                        "path: path-traced reference (radiosity reference); self: a fine bake of the same method")
      ->check(CLI::IsMember({"path", "self"}))
      ->capture_default_str();
  bench_cmd->add_option("--reference-rel-error", bench.reference_rel_error,
                        "Path reference: relative standard error of each surface mean (default 0.002, --quick 0.01)")
      ->check(CLI::Range(1e-6, 0.5));
  bench_cmd->add_option("--reference-point-samples", bench.reference_point_samples,
                        "Path reference: paths per fixed point (default 1024, --quick 64)")
      ->check(CLI::Range(1, 1 << 24));
  bench_cmd->add_option("--reference-image-samples", bench.reference_image_samples,
                        "Path reference: paths per pixel of the image metric (default 1024, --quick 16)")
      ->check(CLI::Range(1, 1 << 20));
  bench_cmd->add_option("--reference-factor", bench.reference_factor,
                        "Self reference: element size = finest swept / this")->check(CLI::Range(1.0, 64.0))
      ->capture_default_str();
  bench_cmd->add_option("--render-size", bench.render_size, "Side of the renders compared, pixels")
      ->check(CLI::Range(16, 4096))->capture_default_str();
  bench_cmd->add_flag("!--no-render", bench.render, "Skip the render metric and the plot");

  auto quiet = std::make_shared<bool>(false);
  bench_cmd->add_flag("-q,--quiet", *quiet, "No progress or notes on stderr (errors still are)");
  return {bench_cmd, [bench_args, quiet] {
            // -q: stderr's progress and notes go nowhere while the sweep runs; an error
            // is printed by main after this returns, with stderr restored.
            struct NullBuffer : std::streambuf {
              int overflow(int c) override { return c; }
            } null;
            std::streambuf* saved = *quiet ? std::cerr.rdbuf(&null) : nullptr;
            struct Restore {
              std::streambuf* saved;
              ~Restore() {
                if (saved) std::cerr.rdbuf(saved);
              }
            } restore{saved};
            return run_bench(*bench_args);
          }};
}

}  // namespace rad::app
