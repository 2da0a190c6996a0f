// Calculation grids on a solution: direct irradiance from point lights (one shadow ray
// each) plus the inter-reflected part gathered from every element, B_j F(point -> j) with
// the exact occluded point-to-polygon factor (kernels.h), statistics of the illuminance.
#include "rad/solver/grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "kernels.h"
#include "rad/core/photometry.h"

namespace rad::solver {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The light's intensity factor towards `to_point` (unit, from the light). The one place the
// grid asks a light for its distribution: the solver's direct term (system.cpp) uses the
// same function, so the two agree light for light.

void check_solution(const meshing::Hierarchy& h, const Solution& s, const char* who) {
  if (s.radiosity.size() != h.elements.size())
    throw std::invalid_argument(std::string(who) + ": solution has " + std::to_string(s.radiosity.size()) +
                                " radiosities for " + std::to_string(h.elements.size()) + " elements");
}

// Stratified points on a convex element (a fan of triangles from vertex 0, each sampled
// on a k x k grid of its collapsed-quad map) -> the visible fraction seen from p,
// weighted by the point kernel cos_p cos_q / r^2 times the sample's area.
double visible_fraction(const Visibility& vis, const Vec3& p, const Vec3& n, const Vec3* poly, int np,
                        const Vec3& en, const Vec3& ec, int rays) {
  const int tris = np - 2;
  const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(std::max(1, rays / tris)))));
  std::vector<Vec3> to, from;
  std::vector<double> w;
  for (int t = 0; t < tris; ++t) {
    const Vec3 a = poly[0], b = poly[t + 1], c = poly[t + 2];
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) {
        const double s = (i + 0.5) / k, r = (j + 0.5) / k;
        // (s, r) in the unit square -> the triangle: a + s (b - a) + s r (c - b); area
        // density proportional to s.
        const Vec3 q = a + (b - a) * s + (c - b) * (s * r);
        const Vec3 d = q - p;
        const double d2 = dot(d, d);
        const double cp = dot(n, d), cq = -dot(en, d);
        if (!(cp > 0) || !(cq > 0) || !(d2 > 0)) continue;
        to.push_back(q);
        from.push_back(p);
        w.push_back(s * length(cross(b - a, c - a)) * cp * cq / (d2 * d2));
      }
  }
  if (to.empty()) return 0;
  std::vector<uint8_t> ok(to.size());
  const SurfacePlane from_plane{p, n}, to_plane{ec, en};
  vis.count_visible_between(from.data(), to.data(), static_cast<int>(to.size()), &from_plane, &to_plane, ok.data());
  double seen = 0, all = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    all += w[i];
    if (ok[i]) seen += w[i];
  }
  return all > 0 ? seen / all : 0;
}

struct Scratch {
  detail::ShadowScratch shadow;
  std::vector<int> candidates;
  std::vector<Vec3> patch_occluders;  ///< 3 vertices per triangle, the patch's candidates
  std::vector<Vec3> lo, hi;           ///< their boxes
  std::vector<Vec3> occluders;        ///< an element's candidates
  std::vector<Vec3> poly;
  std::size_t ray_gathered = 0;
};

Vec3 min3(const Vec3& a, const Vec3& b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
Vec3 max3(const Vec3& a, const Vec3& b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
bool boxes_meet(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi, double eps) {
  return alo.x <= bhi.x + eps && blo.x <= ahi.x + eps && alo.y <= bhi.y + eps && blo.y <= ahi.y + eps &&
         alo.z <= bhi.z + eps && blo.z <= ahi.z + eps;
}

// The inter-reflected irradiance at (p, n): sum_j B_j F(p -> element j) V, patch by patch:
// a patch's elements share its plane, so the occluder candidates are found once per patch
// (the box of the point and the patch, the triangles reaching in front of both planes:
// nothing else can meet a segment between them) and narrowed per element by boxes.
Rgb gather(const meshing::Hierarchy& h, const Solution& sol, const Visibility& vis, const Vec3& p, const Vec3& n,
           const GridSettings& settings, Scratch& s) {
  const double eps = vis.plane_tolerance();
  Rgb sum{};
  for (const meshing::Patch& patch : h.patches) {
    // Shines from its front only: the point must lie strictly in front of its plane.
    if (!(dot(patch.normal, p - patch.centroid) > eps)) continue;
    Vec3 plo = p, phi = p;
    bool in_front = false;
    for (const Vec3& c : patch.corners) {
      plo = min3(plo, c);
      phi = max3(phi, c);
      in_front = in_front || dot(n, c - p) > 0;
    }
    if (!in_front) continue;
    bool lit = false;
    for (int j = patch.first_element; j < patch.first_element + patch.element_count && !lit; ++j) {
      const Rgb& b = sol.radiosity[static_cast<size_t>(j)];
      lit = b.r > 0 || b.g > 0 || b.b > 0;
    }
    if (!lit) continue;
    s.candidates.clear();
    vis.triangles_in_box(plo, phi, s.candidates);
    s.patch_occluders.clear();
    s.lo.clear();
    s.hi.clear();
    for (int t : s.candidates) {
      Vec3 tv[3];
      vis.triangle(t, tv);
      bool before_patch = false, before_point = false;
      for (const Vec3& v : tv) {
        before_patch = before_patch || dot(patch.normal, v - patch.centroid) > eps;
        before_point = before_point || dot(n, v - p) > eps;
      }
      if (!(before_patch && before_point)) continue;
      s.patch_occluders.insert(s.patch_occluders.end(), tv, tv + 3);
      s.lo.push_back(min3(tv[0], min3(tv[1], tv[2])));
      s.hi.push_back(max3(tv[0], max3(tv[1], tv[2])));
    }
    for (int j = patch.first_element; j < patch.first_element + patch.element_count; ++j) {
      const Rgb& b = sol.radiosity[static_cast<size_t>(j)];
      if (!(b.r > 0 || b.g > 0 || b.b > 0)) continue;
      const meshing::Element& e = h.elements[static_cast<size_t>(j)];
      if (!(dot(e.normal, p - e.centroid) > eps)) continue;
      s.poly.clear();
      Vec3 lo = p, hi = p;
      for (int vi : e.vertices) {
        const Vec3& v = h.vertices[static_cast<size_t>(vi)];
        s.poly.push_back(v);
        lo = min3(lo, v);
        hi = max3(hi, v);
      }
      const double f0 = point_to_polygon(p, n, s.poly);
      if (!(f0 > 0)) continue;
      s.occluders.clear();
      for (size_t t = 0; t < s.lo.size(); ++t)
        if (boxes_meet(s.lo[t], s.hi[t], lo, hi, eps))
          s.occluders.insert(s.occluders.end(), s.patch_occluders.begin() + 3 * t,
                             s.patch_occluders.begin() + 3 * t + 3);
      double f = f0;
      const int nt = static_cast<int>(s.occluders.size() / 3);
      const int np = static_cast<int>(s.poly.size());
      bool rays = nt > settings.max_exact_occluders;
      if (nt > 0 && !rays) {
        s.shadow.overflow = false;
        f = detail::occluded_point_to_polygon(p, n, s.poly.data(), np, e.normal, s.occluders.data(), nt, s.shadow);
        rays = s.shadow.overflow;
      }
      if (rays) {
        ++s.ray_gathered;
        // Rays by the pair's weight: fallback_rays at F >= 0.01, fewer (down to 4) as
        // sqrt(F) for the many small far pairs, whose noise the sum averages away.
        const int want = static_cast<int>(std::ceil(settings.fallback_rays * std::sqrt(f0 / 0.01)));
        const int nrays = std::clamp(want, std::min(4, settings.fallback_rays), settings.fallback_rays);
        f = f0 * visible_fraction(vis, p, n, s.poly.data(), np, e.normal, e.centroid, nrays);
      }
      sum += b * f;
    }
  }
  return sum;
}

}  // namespace

GridStatistics grid_statistics(const std::vector<double>& lux) {
  GridStatistics st;
  st.points = lux.size();
  if (lux.empty()) return st;
  st.min_lx = std::numeric_limits<double>::infinity();
  st.max_lx = -std::numeric_limits<double>::infinity();
  double sum = 0;
  for (double e : lux) {
    st.min_lx = std::min(st.min_lx, e);
    st.max_lx = std::max(st.max_lx, e);
    sum += e;
  }
  st.avg_lx = sum / static_cast<double>(lux.size());
  st.u0 = st.avg_lx > 0 ? st.min_lx / st.avg_lx : 0;
  st.min_over_max = st.max_lx > 0 ? st.min_lx / st.max_lx : 0;
  return st;
}

Rgb grid_direct_irradiance(const meshing::Scene& scene, const Visibility& vis, const Vec3& p, const Vec3& n) {
  Rgb e{};
  const double mpu = scene.meters_per_unit;
  for (const meshing::PointLight& light : scene.lights) {
    if (!(light.power_W > 0)) continue;
    const Vec3 d = light.position - p;
    const double dist = length(d);
    if (!(dist > 0)) continue;
    const double cos_theta = dot(n, d) / dist;
    if (!(cos_theta > 0)) continue;
    const Rgb I = meshing::light_intensity(light, d / -dist);  // W/sr per channel
    if (!(I.sum() > 0)) continue;
    // From the point's plane, as the solver's direct term starts on the element's plane.
    const SurfacePlane plane{p, n};
    if (vis.count_visible_between(&p, &light.position, 1, &plane, nullptr) == 0) continue;
    const double r_m = dist * mpu;
    e += I * (cos_theta / (r_m * r_m));
  }
  return e;
}

GridResult evaluate_grid(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const meshing::CalculationGrid& grid, const Visibility& vis, const GridSettings& settings) {
  check_solution(hierarchy, solution, "evaluate_grid");
  if (grid.normals.size() != grid.positions.size())
    throw std::invalid_argument("evaluate_grid: grid '" + grid.name + "' has " + std::to_string(grid.normals.size()) +
                                " normals for " + std::to_string(grid.positions.size()) + " points");
  GridResult out;
  out.values.resize(grid.positions.size());
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.positions.size(), 4), [&](const tbb::blocked_range<size_t>& r) {
      Scratch& s = scratch.local();
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const Vec3& p = grid.positions[i];
        const Vec3 n = normalized(grid.normals[i]);
        GridPointValue& v = out.values[i];
        v.direct = grid_direct_irradiance(scene, vis, p, n);
        v.indirect = gather(hierarchy, solution, vis, p, n, settings, s);
        v.total = v.direct + v.indirect;
        v.illuminance_lx = core::photometric(v.total);
      }
    });
  });
  for (const Scratch& s : scratch) out.ray_gathered += s.ray_gathered;
  std::vector<double> lux;
  lux.reserve(out.values.size());
  for (const GridPointValue& v : out.values) lux.push_back(v.illuminance_lx);
  out.statistics = grid_statistics(lux);
  return out;
}

GridResult evaluate_grid(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const meshing::CalculationGrid& grid, const GridSettings& settings) {
  const Visibility vis(hierarchy);
  return evaluate_grid(scene, hierarchy, solution, grid, vis, settings);
}

Rgb light_flux(const meshing::PointLight& light) {
  if (!(light.power_W > 0)) return {};
  // An orthonormal frame about the axis (a luminaire's nadir, a spot's direction; any
  // unit vector for an isotropic light), bands of equal solid angle along it.
  const Vec3 axis = light.distribution ? light.nadir : light.spot_direction;
  const Vec3 w = length(axis) > 0 ? normalized(axis) : Vec3{0, 0, 1};
  const Vec3 a = std::abs(w.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u = normalized(cross(w, a)), v = cross(w, u);
  constexpr int kBands = 4096, kAzimuths = 64;
  Rgb sum{};  // sum of intensity x solid angle
  const double d_omega = (2.0 / kBands) * (2 * kPi / kAzimuths);
  for (int i = 0; i < kBands; ++i) {
    const double c = -1 + (i + 0.5) * 2.0 / kBands, s = std::sqrt(std::max(0.0, 1 - c * c));
    for (int k = 0; k < kAzimuths; ++k) {
      const double phi = (k + 0.5) * 2 * kPi / kAzimuths;
      sum += meshing::light_intensity(light, w * c + u * (s * std::cos(phi)) + v * (s * std::sin(phi))) * d_omega;
    }
  }
  return sum;
}

ChannelFlux channel_flux(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const Visibility& vis) {
  check_solution(hierarchy, solution, "channel_flux");
  if (solution.irradiance.size() != hierarchy.elements.size())
    throw std::invalid_argument("channel_flux: solution has " + std::to_string(solution.irradiance.size()) +
                                " irradiances for " + std::to_string(hierarchy.elements.size()) + " elements");
  const double m2 = scene.meters_per_unit * scene.meters_per_unit;
  ChannelFlux f;
  for (size_t j = 0; j < hierarchy.elements.size(); ++j) {
    const meshing::Element& e = hierarchy.elements[j];
    const meshing::Material& m = scene.materials.at(static_cast<size_t>(e.material));
    const Rgb direct = grid_direct_irradiance(scene, vis, e.centroid, e.normal);
    f.emitted += (m.emission + direct) * (e.area * m2);
    const Rgb& h = solution.irradiance[j];
    f.absorbed += Rgb{(1 - m.rho.r) * h.r, (1 - m.rho.g) * h.g, (1 - m.rho.b) * h.b} * (e.area * m2);
  }
  return f;
}

}  // namespace rad::solver
