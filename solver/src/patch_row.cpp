// One row of the ray-cast form-factor matrix: patch -> every element that can see it.
//
// F(A_j -> patch) is Lambert's exact point kernel integrated over the receiving element
// by adaptive quadrature (kernels.h element_to_polygon); visibility is a fraction of
// stratified shadow rays between the two surfaces.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels.h"
#include "rad/solver/form_factor.h"
#include "sampling.h"

namespace rad::solver {
namespace {

using detail::ConvexSampler;
using detail::kMaxCorners;

// Elements per parallel task: large enough that the per-block output vector and task
// overhead vanish next to the work (>= hundreds of plane tests), small enough to balance
// rows where only a few regions of the scene see the patch.
constexpr int kBlock = 512;

// Relative tolerance of the "in front of a plane" tests, times the square root of the
// area of the surface whose plane it is: coplanar pieces of different input polygons
// (a floor split in two) have centroid distances at rounding level and must not couple.
constexpr double kPlaneEps = 1e-7;

// Largest distance from an element's centroid to its vertices.
double elem_radius(const meshing::Hierarchy& h, const meshing::Element& e) {
  double r = 0;
  for (int v : e.vertices) r = std::max(r, length(h.vertices[static_cast<size_t>(v)] - e.centroid));
  return r;
}

struct Scratch {
  std::vector<Vec3> from, to;
  std::vector<uint8_t> hit;
};

// Visibility of the pair as it enters F: the kernel-weighted mean of the ray visibilities,
//   V = sum_i K_i v_i / sum_i K_i,  K_i = cos_e cos_p / r^4 of ray i,
// not the plain fraction of rays. F = F_unoccluded * V is exact only with the weighted
// mean (V is the fraction of the pair's *energy* that gets through); the plain fraction
// weights the ray ends uniformly, which biases partly hidden pairs whose kernel varies
// across them. 4 rays first (one per quadrant of both surfaces); when they agree and the
// pair is not close, V is 0 or 1, otherwise the same stratified sequence continues to
// `rays` in total.
double visibility_fraction(const Visibility& vis, const ConvexSampler& elem,
                           const SurfacePlane& elem_plane, const ConvexSampler& patch,
                           const SurfacePlane& patch_plane, int rays, uint64_t pair_hash,
                           bool close, Scratch& s) {
  const detail::Scramble2 se = detail::make_scramble(pair_hash);
  const detail::Scramble2 sp = detail::make_scramble(detail::mix64(pair_hash ^ 0x5bd1e995u));
  const int m = detail::net_digits(rays);
  auto fill = [&](int first, int last) {
    for (int i = first; i < last; ++i) {
      double u, v;
      detail::sample_2d(static_cast<uint32_t>(i), se, m, false, u, v);
      s.from[i] = elem.sample(u, v);
      detail::sample_2d(static_cast<uint32_t>(i), sp, m, true, u, v);
      s.to[i] = patch.sample(u, v);
    }
  };
  auto weighted = [&](int count, int seen) {
    double wsum = 0, vsum = 0;
    for (int i = 0; i < count; ++i) {
      const Vec3 d = s.to[i] - s.from[i];
      const double r2 = dot(d, d);
      const double ce = dot(elem_plane.normal, d), cp = -dot(patch_plane.normal, d);
      const double w = (r2 > 0 && ce > 0 && cp > 0) ? ce * cp / (r2 * r2) : 0.0;
      wsum += w;
      if (s.hit[i]) vsum += w;
    }
    // All weights 0 (ray ends at rounding level of the planes): the plain fraction.
    if (!(wsum > 0) || !std::isfinite(wsum)) return static_cast<double>(seen) / count;
    return std::min(1.0, vsum / wsum);
  };
  const int first = std::min(rays, 4);
  fill(0, first);
  const int seen = vis.count_visible_between(s.from.data(), s.to.data(), first, &elem_plane,
                                             &patch_plane, s.hit.data());
  if (seen == 0 && !close) return 0.0;
  if (seen == first && !close) return 1.0;
  if (rays <= 4) return weighted(first, seen);
  fill(first, rays);
  const int more =
      vis.count_visible_between(s.from.data() + first, s.to.data() + first, rays - first,
                                &elem_plane, &patch_plane, s.hit.data() + first);
  return weighted(rays, seen + more);
}

}  // namespace

std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed,
                                       double quadrature_tolerance) {
  if (!(quadrature_tolerance > 0 && quadrature_tolerance < 1))
    throw std::invalid_argument("patch_row: quadrature tolerance must be in (0, 1)");
  if (patch < 0 || patch >= static_cast<int>(hierarchy.patches.size()))
    throw std::out_of_range("patch_row: patch " + std::to_string(patch) + " out of range");
  const meshing::Patch& P = hierarchy.patches[patch];
  const int nc = static_cast<int>(P.corners.size());
  if (nc < 3 || nc > kMaxCorners)
    throw std::invalid_argument("patch_row: patch " + std::to_string(patch) + " has " +
                                std::to_string(nc) + " corners (3.." +
                                std::to_string(kMaxCorners) + " supported)");
  if (!(P.area > 0)) return {};
  const Vec3* corners = P.corners.data();
  const double inv_area = 1.0 / P.area;
  const double eps_p = kPlaneEps * std::sqrt(P.area);

  const SurfacePlane patch_plane{P.centroid, P.normal};
  double patch_radius = 0;
  for (int k = 0; k < nc; ++k) patch_radius = std::max(patch_radius, length(corners[k] - P.centroid));
  ConvexSampler full_patch;
  const bool patch_ok = full_patch.init(corners, nc);
  if (!patch_ok) return {};

  const int n = static_cast<int>(hierarchy.elements.size());
  const int blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<FormFactorEntry>> parts(static_cast<size_t>(blocks));

  tbb::parallel_for(tbb::blocked_range<int>(0, blocks), [&](const tbb::blocked_range<int>& r) {
    // Reused across rows by each worker thread: no allocation per pair.
    thread_local Scratch scratch;
    if (rays > 0 && static_cast<int>(scratch.from.size()) < rays) {
      scratch.from.resize(static_cast<size_t>(rays));
      scratch.to.resize(static_cast<size_t>(rays));
      scratch.hit.resize(static_cast<size_t>(rays));
    }
    Vec3 elem_pts[kMaxCorners];
    Vec3 clipped[2 * kMaxCorners];
    ConvexSampler elem_sampler, clipped_patch;

    for (int b = r.begin(); b != r.end(); ++b) {
      auto& out = parts[static_cast<size_t>(b)];
      const int end = std::min(n, (b + 1) * kBlock);
      for (int j = b * kBlock; j < end; ++j) {
        const meshing::Element& e = hierarchy.elements[static_cast<size_t>(j)];
        // Same input polygon: coplanar, F = 0 (for a non-convex polygon, split into
        // patches, this is what keeps its pieces from "seeing" each other).
        if (e.polygon == P.polygon) continue;
        const int ne = static_cast<int>(e.vertices.size());
        if (ne < 3 || ne > kMaxCorners)
          throw std::invalid_argument("patch_row: element " + std::to_string(j) + " has " +
                                      std::to_string(ne) + " vertices");
        // Cheap reject first (most pairs of a big scene): the element's bounding sphere
        // wholly behind the patch's plane.
        const double side_c = dot(P.normal, e.centroid - P.centroid);
        if (side_c <= eps_p && side_c + elem_radius(hierarchy, e) <= eps_p) continue;
        bool elem_front = true, elem_any_front = false;
        for (int k = 0; k < ne; ++k) {
          elem_pts[k] = hierarchy.vertices[static_cast<size_t>(e.vertices[k])];
          if (dot(P.normal, elem_pts[k] - P.centroid) <= eps_p)
            elem_front = false;
          else
            elem_any_front = true;
        }
        // Every point of the element on or behind the patch's plane: F = 0. An element
        // straddling the plane keeps the part in front (the quadrature zeroes the rest).
        if (!elem_any_front) continue;
        const double eps_e = kPlaneEps * std::sqrt(e.area);
        bool any_front = false, all_front = true;
        for (int k = 0; k < nc; ++k) {
          if (dot(e.normal, corners[k] - e.centroid) > eps_e)
            any_front = true;
          else
            all_front = false;
        }
        if (!any_front) continue;

        // F(A_j -> patch) averaged over the element (adaptive quadrature of Lambert's
        // point kernel): the centroid alone is off by O((h/d)^2) for close pairs.
        const double f = detail::element_to_polygon(elem_pts, ne, e.normal, corners, nc,
                                                    P.normal, eps_p, nullptr, quadrature_tolerance);
        if (!(f > 0)) continue;

        double v = 1.0;
        if (rays > 0) {
          // Ray ends only on the parts of each surface that face the other: a ray from
          // behind the patch's plane (or to behind the element's) carries no energy, and
          // counting it would bias V (it may pass through the surface it starts on).
          bool ok;
          if (elem_front) {
            ok = elem_sampler.init(elem_pts, ne);
          } else {
            const int m = detail::clip_to_half_space(elem_pts, ne, P.centroid, P.normal, eps_p,
                                                     clipped);
            ok = m >= 3 && elem_sampler.init(clipped, m);
          }
          const ConvexSampler* patch_sampler = &full_patch;
          if (ok && !all_front) {
            const int m = detail::clip_to_half_space(corners, nc, e.centroid, e.normal, eps_e,
                                                     clipped);
            ok = m >= 3 && clipped_patch.init(clipped, m);
            patch_sampler = &clipped_patch;
          }
          // A pair that is close next to its size (either surface's diameter above the
          // distance between them) subtends a wide cone: 4 agreeing rays can miss an
          // occluder that hides part of it, so it always takes the full count.
          const double d = detail::distance_to_convex_polygon(e.centroid, corners, nc, P.normal);
          const bool close = 2 * std::max(patch_radius, elem_radius(hierarchy, e)) > d;
          // Degenerate overlap (a sliver at rounding level): its F is negligible; keep the
          // unoccluded value rather than inventing a visibility.
          if (ok) {
            const uint64_t h = detail::hash3(seed, static_cast<uint64_t>(patch),
                                             static_cast<uint64_t>(j));
            v = visibility_fraction(vis, elem_sampler, {e.centroid, e.normal}, *patch_sampler,
                                    patch_plane, rays, h, close, scratch);
          }
        }
        if (!(v > 0)) continue;
        const float value = static_cast<float>(e.area * inv_area * f * v);
        if (value > 0) out.push_back({j, value});
      }
    }
  });

  size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<FormFactorEntry> row;
  row.reserve(total);
  double sum = 0;
  for (const auto& p : parts) {
    row.insert(row.end(), p.begin(), p.end());
    for (const FormFactorEntry& f : p) sum += f.value;
  }
  // Energy conservation: no patch can send more than it emits. A sum above 1 can only
  // come from quadrature error on near-singular pairs (contact, a tiny patch next to a
  // huge element) plus float storage; scale it back so the solver never creates energy.
  if (sum > 1.0) {
    const double s = 1.0 / sum;
    for (FormFactorEntry& f : row) f.value = static_cast<float>(f.value * s);
  }
  return row;
}

}  // namespace rad::solver
