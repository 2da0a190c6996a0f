// One row of the ray-cast form-factor matrix: patch -> every element that can see it.
//
// F(dA_j -> patch) is exact for the element's centroid (Lambert's formula), so the only
// quadrature error is the midpoint rule over the receiving element; visibility is a
// fraction of stratified shadow rays between the two surfaces.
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

struct Scratch {
  std::vector<Vec3> from, to;
};

// Fraction of shadow rays between `elem` and `patch` that are unoccluded: 4 first (one
// per quadrant of both surfaces); when they disagree, the same stratified sequence
// continues to `rays` in total.
double visibility_fraction(const Visibility& vis, const ConvexSampler& elem,
                           const SurfacePlane& elem_plane, const ConvexSampler& patch,
                           const SurfacePlane& patch_plane, int rays, uint64_t pair_hash,
                           Scratch& s) {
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
  const int first = std::min(rays, 4);
  fill(0, first);
  const int seen =
      vis.count_visible_between(s.from.data(), s.to.data(), first, &elem_plane, &patch_plane);
  if (rays <= 4) return static_cast<double>(seen) / first;
  if (seen == 0) return 0.0;
  if (seen == first) return 1.0;
  fill(first, rays);
  const int more = vis.count_visible_between(s.from.data() + first, s.to.data() + first,
                                             rays - first, &elem_plane, &patch_plane);
  return static_cast<double>(seen + more) / rays;
}

}  // namespace

std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed) {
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
        if (dot(P.normal, e.centroid - P.centroid) <= eps_p) continue;
        const double eps_e = kPlaneEps * std::sqrt(e.area);
        bool any_front = false, all_front = true;
        for (int k = 0; k < nc; ++k) {
          if (dot(e.normal, corners[k] - e.centroid) > eps_e)
            any_front = true;
          else
            all_front = false;
        }
        if (!any_front) continue;

        const double f = detail::point_to_polygon(e.centroid, e.normal, corners, nc);
        if (!(f > 0)) continue;

        double v = 1.0;
        if (rays > 0) {
          const int ne = static_cast<int>(e.vertices.size());
          if (ne < 3 || ne > kMaxCorners)
            throw std::invalid_argument("patch_row: element " + std::to_string(j) + " has " +
                                        std::to_string(ne) + " vertices");
          bool elem_front = true;
          for (int k = 0; k < ne; ++k) {
            elem_pts[k] = hierarchy.vertices[static_cast<size_t>(e.vertices[k])];
            if (dot(P.normal, elem_pts[k] - P.centroid) <= eps_p) elem_front = false;
          }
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
          // Degenerate overlap (a sliver at rounding level): its F is negligible; keep the
          // unoccluded value rather than inventing a visibility.
          if (ok) {
            const uint64_t h = detail::hash3(seed, static_cast<uint64_t>(patch),
                                             static_cast<uint64_t>(j));
            v = visibility_fraction(vis, elem_sampler, {e.centroid, e.normal}, *patch_sampler,
                                    patch_plane, rays, h, scratch);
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
  for (const auto& p : parts) row.insert(row.end(), p.begin(), p.end());
  return row;
}

}  // namespace rad::solver
