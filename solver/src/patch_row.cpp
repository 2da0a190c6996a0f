// One row of the ray-cast form-factor matrix: patch -> every element that can see it.
//
// F(A_j -> patch) is Lambert's exact point kernel integrated over the receiving element
// by adaptive quadrature (kernels.h element_to_polygon); visibility is a fraction of
// stratified shadow rays between the two surfaces. Elements are taken in blocks: the
// culling and quadrature of a whole block first, then its shadow rays traced together
// (full 16-wide packets of neighbouring pairs), then the pairs whose first rays disagree
// continue, again together.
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
  double r2 = 0;
  for (int v : e.vertices) {
    const Vec3 d = h.vertices[static_cast<size_t>(v)] - e.centroid;
    r2 = std::max(r2, dot(d, d));
  }
  return std::sqrt(r2);
}

// A pair that passed the culling and has an unoccluded F > 0, waiting for its shadow rays.
struct Pair {
  int element;
  double f;        // (A_j / A_p) F(A_j -> patch), unoccluded; < 0: not computed yet
  bool elem_front; // every element vertex in front of the patch's plane
  double d_cc, e_radius;  // centroid distance to the patch's centroid, element radius
  uint64_t hash;   // of (seed, patch, element): the pair's sample scrambles
  bool close;      // takes the full ray count whatever the first rays say
  bool sampled;    // has rays (false: a sliver overlap, V = 1)
  int elem_first, elem_count;    // its sampling polygon on the element, in Scratch::poly
  int patch_first, patch_count;  // on the patch (patch_count 0: the whole patch)
  SurfacePlane elem_plane;
  int ray_first, ray_count;      // first-round rays in Scratch::from/to/hit
  int more_first;                // second-round rays in Scratch::from2/to2/hit2 (-1: none)
  int seen;                      // first-round rays unoccluded
  double v;                      // visibility once decided
};

// Per worker thread, reused across blocks and rows: no allocation per pair.
struct Scratch {
  std::vector<Pair> pairs;
  std::vector<Vec3> poly;
  std::vector<Vec3> from, to, from2, to2;
  std::vector<uint8_t> hit, hit2;
  std::vector<const SurfacePlane*> planes, planes2;
  std::vector<int> far;  // pairs whose F is the centroid rule, batched
  std::vector<Vec3> far_pts, far_normals;
  std::vector<double> far_f;
};

// Kernel-weighted visibility sums over n rays: w = cos_e cos_p / r^4 of each ray.
void add_weights(const Vec3* from, const Vec3* to, const uint8_t* hit, int n,
                 const Vec3& elem_normal, const Vec3& patch_normal, double& wsum, double& vsum) {
  for (int i = 0; i < n; ++i) {
    const Vec3 d = to[i] - from[i];
    const double r2 = dot(d, d);
    const double ce = dot(elem_normal, d), cp = -dot(patch_normal, d);
    const double w = (r2 > 0 && ce > 0 && cp > 0) ? ce * cp / (r2 * r2) : 0.0;
    wsum += w;
    if (hit[i]) vsum += w;
  }
}

// Ray ends i in [first, last) of a pair's stratified sequence, appended to from/to.
void sample_rays(const ConvexSampler& elem, const ConvexSampler& patch, uint64_t pair_hash, int m,
                 int first, int last, std::vector<Vec3>& from, std::vector<Vec3>& to) {
  const detail::Scramble2 se = detail::make_scramble(pair_hash);
  const detail::Scramble2 sp = detail::make_scramble(detail::mix64(pair_hash ^ 0x5bd1e995u));
  const size_t base = from.size();
  from.resize(base + static_cast<size_t>(last - first));
  to.resize(from.size());
  Vec3* f = &from[base];
  Vec3* t = &to[base];
  if (m <= 8) {
    // The common case (<= 256 rays per pair): the points in batches of 8.
    alignas(64) double eu[8], ev[8], pu[8], pv[8];
    for (int i = first; i < last; i += 8) {
      const int c = std::min(8, last - i);
      detail::sample_2d_pairs8(static_cast<uint32_t>(i), se, sp, m, eu, ev, pu, pv);
      for (int l = 0; l < c; ++l) {
        *f++ = elem.sample(eu[l], ev[l]);
        *t++ = patch.sample(pu[l], pv[l]);
      }
    }
    return;
  }
  for (int i = first; i < last; ++i) {
    double u, v;
    detail::sample_2d(static_cast<uint32_t>(i), se, m, false, u, v);
    *f++ = elem.sample(u, v);
    detail::sample_2d(static_cast<uint32_t>(i), sp, m, true, u, v);
    *t++ = patch.sample(u, v);
  }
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

  const int first_rays = std::min(rays, 4);
  const double one_point = detail::one_point_ratio(quadrature_tolerance);
  const int m = rays > 0 ? detail::net_digits(rays) : 2;

  // (A_j / A_p) F(A_j -> patch) of every pair of the block still without it (f < 0) and
  // not found hidden (v != 0): Lambert's point kernel averaged over the element by
  // adaptive quadrature (the centroid alone is off by O((h/d)^2) for close pairs). A far
  // element wholly in front -- its diameter over a lower bound of its distance to the
  // patch below the quadrature's one-point threshold -- is what the quadrature would
  // integrate by the centroid rule anyway: those are done without its set-up, their
  // centroids 4 at a time in the vectorised kernel.
  auto unoccluded = [&](Scratch& S, Vec3* elem_pts) {
    S.far.clear();
    for (size_t i = 0; i < S.pairs.size(); ++i) {
      Pair& pr = S.pairs[i];
      if (!(pr.f < 0) || pr.v == 0.0) continue;
      if (pr.elem_front && pr.d_cc - patch_radius > 0 &&
          2 * pr.e_radius < one_point * (pr.d_cc - patch_radius)) {
        S.far.push_back(static_cast<int>(i));
        continue;
      }
      const meshing::Element& e = hierarchy.elements[static_cast<size_t>(pr.element)];
      const int ne = static_cast<int>(e.vertices.size());
      // The element's vertices: kept in round 1 as its sampling polygon when it lies
      // wholly in front, else gathered again (the polygon kept is the clipped one).
      const Vec3* pts = elem_pts;
      if (pr.elem_front && pr.elem_count == ne) {
        pts = &S.poly[static_cast<size_t>(pr.elem_first)];
      } else {
        for (int k = 0; k < ne; ++k)
          elem_pts[k] = hierarchy.vertices[static_cast<size_t>(e.vertices[static_cast<size_t>(k)])];
      }
      pr.f = e.area * inv_area *
             detail::element_to_polygon(pts, ne, e.normal, corners, nc, P.normal, eps_p, nullptr,
                                        quadrature_tolerance);
    }
    const size_t nf = S.far.size();
    if (nf == 0) return;
    S.far_pts.resize(nf);
    S.far_normals.resize(nf);
    S.far_f.resize(nf);
    for (size_t i = 0; i < nf; ++i) {
      const meshing::Element& e =
          hierarchy.elements[static_cast<size_t>(S.pairs[static_cast<size_t>(S.far[i])].element)];
      S.far_pts[i] = e.centroid;
      S.far_normals[i] = e.normal;
    }
    detail::point_to_polygon_batch(S.far_pts.data(), S.far_normals.data(), static_cast<int>(nf),
                                   corners, nc, S.far_f.data());
    for (size_t i = 0; i < nf; ++i) {
      Pair& pr = S.pairs[static_cast<size_t>(S.far[i])];
      pr.f = hierarchy.elements[static_cast<size_t>(pr.element)].area * inv_area * S.far_f[i];
    }
  };

  tbb::parallel_for(tbb::blocked_range<int>(0, blocks), [&](const tbb::blocked_range<int>& r) {
    thread_local Scratch scratch;
    Scratch& S = scratch;
    Vec3 elem_pts[kMaxCorners];
    Vec3 clipped[2 * kMaxCorners];
    ConvexSampler elem_sampler, clipped_patch;

    for (int b = r.begin(); b != r.end(); ++b) {
      S.pairs.clear();
      S.poly.clear();
      S.from.clear();
      S.to.clear();
      S.planes.clear();
      const int end = std::min(n, (b + 1) * kBlock);

      // Round 1, per element of the block: culling, the unoccluded F by quadrature, and
      // the first rays (4, one per quadrant of both surfaces; the full count for a close
      // pair). The rays of the whole block are traced together afterwards, in full
      // 16-wide packets of neighbouring elements' rays: one pair's 4 rays alone would
      // leave three quarters of a packet empty.
      int verdict_patch = -1;
      for (int j = b * kBlock; j < end; ++j) {
        const meshing::Element& e = hierarchy.elements[static_cast<size_t>(j)];
        // Same input polygon: coplanar, F = 0 (for a non-convex polygon, split into
        // patches, this is what keeps its pieces from "seeing" each other).
        if (e.polygon == P.polygon) continue;
        // Whole receiving patches first (elements come patch by patch, each inside its
        // patch's convex outline, in its plane): one that lies wholly behind the shooter's
        // plane, or with the shooter wholly behind its own, is skipped with all its
        // elements -- the tests below would reject each of them.
        if (e.patch != verdict_patch && e.patch >= 0 &&
            e.patch < static_cast<int>(hierarchy.patches.size())) {
          verdict_patch = e.patch;
          const meshing::Patch& Q = hierarchy.patches[static_cast<size_t>(e.patch)];
          const int last = std::min(end, Q.first_element + Q.element_count);
          if (Q.first_element <= j && last > j + 1) {
            bool q_in_front = false, p_in_front = false;
            for (const Vec3& c : Q.corners) q_in_front |= dot(P.normal, c - P.centroid) > eps_p;
            // The shooter against the receiving patch's plane, with a margin far above
            // rounding and below every element's own eps_e test.
            const double eps_q = -kPlaneEps * std::sqrt(Q.area);
            for (int k = 0; k < nc; ++k) p_in_front |= dot(Q.normal, corners[k] - Q.centroid) > eps_q;
            if (!q_in_front || !p_in_front) {
              j = last - 1;
              continue;
            }
          }
        }
        const int ne = static_cast<int>(e.vertices.size());
        if (ne < 3 || ne > kMaxCorners)
          throw std::invalid_argument("patch_row: element " + std::to_string(j) + " has " +
                                      std::to_string(ne) + " vertices");
        // Cheap reject first (most pairs of a big scene): the element's bounding sphere
        // wholly behind the patch's plane.
        const double side_c = dot(P.normal, e.centroid - P.centroid);
        const double e_radius = elem_radius(hierarchy, e);
        if (side_c <= eps_p && side_c + e_radius <= eps_p) continue;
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

        const double d_cc = length(e.centroid - P.centroid);
        Pair pr{};
        pr.element = j;
        pr.elem_front = elem_front;
        pr.d_cc = d_cc;
        pr.e_radius = e_radius;
        // With shadow rays the unoccluded F waits for the first rays: a pair they find
        // wholly hidden needs no quadrature.
        pr.f = -1.0;
        pr.v = 1.0;
        pr.elem_count = 0;
        pr.more_first = -1;
        if (rays > 0) {
          // Ray ends only on the parts of each surface that face the other: a ray from
          // behind the patch's plane (or to behind the element's) carries no energy, and
          // counting it would bias V (it may pass through the surface it starts on).
          bool ok;
          pr.elem_first = static_cast<int>(S.poly.size());
          if (elem_front) {
            ok = elem_sampler.init(elem_pts, ne);
            S.poly.insert(S.poly.end(), elem_pts, elem_pts + ne);
          } else {
            const int mc = detail::clip_to_half_space(elem_pts, ne, P.centroid, P.normal, eps_p,
                                                      clipped);
            ok = mc >= 3 && elem_sampler.init(clipped, mc);
            if (ok) S.poly.insert(S.poly.end(), clipped, clipped + mc);
          }
          pr.elem_count = static_cast<int>(S.poly.size()) - pr.elem_first;
          const ConvexSampler* patch_sampler = &full_patch;
          pr.patch_first = static_cast<int>(S.poly.size());
          pr.patch_count = 0;
          if (ok && !all_front) {
            const int mc = detail::clip_to_half_space(corners, nc, e.centroid, e.normal, eps_e,
                                                      clipped);
            ok = mc >= 3 && clipped_patch.init(clipped, mc);
            if (ok) {
              S.poly.insert(S.poly.end(), clipped, clipped + mc);
              pr.patch_count = mc;
            }
            patch_sampler = &clipped_patch;
          }
          // Degenerate overlap (a sliver at rounding level): its F is negligible; keep the
          // unoccluded value rather than inventing a visibility.
          pr.sampled = ok;
          if (ok) {
            // A pair that is close next to its size (either surface's diameter above the
            // distance between them) subtends a wide cone: 4 agreeing rays can miss an
            // occluder that hides part of it, so it always takes the full count.
            // (The distance to the patch is at least |c_e - c_p| - patch_radius: most pairs
            // are decided by that bound alone.)
            const double reach = 2 * std::max(patch_radius, e_radius);
            pr.close = d_cc - patch_radius <= reach &&
                       reach > detail::distance_to_convex_polygon(e.centroid, corners, nc, P.normal);
            pr.hash = detail::hash3(seed, static_cast<uint64_t>(patch), static_cast<uint64_t>(j));
            pr.elem_plane = {e.centroid, e.normal};
            pr.ray_first = static_cast<int>(S.from.size());
            pr.ray_count = pr.close ? rays : first_rays;
            sample_rays(elem_sampler, *patch_sampler, pr.hash, m, 0, pr.ray_count, S.from, S.to);
          }
        }
        S.pairs.push_back(pr);
      }
      if (S.pairs.empty()) continue;
      auto& out = parts[static_cast<size_t>(b)];
      if (rays <= 0) {
        unoccluded(S, elem_pts);
        for (const Pair& pr : S.pairs) {
          const float value = static_cast<float>(pr.f);
          if (value > 0) out.push_back({pr.element, value});
        }
        continue;
      }

      // The start plane of each ray, for the coplanarity filter (pointers into S.pairs,
      // which no longer grows).
      for (const Pair& pr : S.pairs)
        if (pr.sampled) S.planes.insert(S.planes.end(), static_cast<size_t>(pr.ray_count), &pr.elem_plane);
      S.hit.resize(S.from.size());
      vis.count_visible_batch(S.from.data(), S.to.data(), static_cast<int>(S.from.size()),
                              S.planes.data(), &patch_plane, S.hit.data());

      // Round 2: pairs whose first rays disagree (or that are close) continue the same
      // stratified sequence to `rays`, again traced together.
      S.from2.clear();
      S.to2.clear();
      S.planes2.clear();
      for (Pair& pr : S.pairs) {
        if (!pr.sampled) continue;
        int seen = 0;
        for (int i = 0; i < pr.ray_count; ++i) seen += S.hit[static_cast<size_t>(pr.ray_first + i)];
        pr.seen = seen;
        if (!pr.close && seen == 0) pr.v = 0.0;  // hidden: no quadrature either
      }
      unoccluded(S, elem_pts);
      ConvexSampler es, ps;
      for (Pair& pr : S.pairs) {
        if (pr.v == 0.0) continue;
        if (!(pr.f > 0)) {
          pr.v = 0.0;
          continue;
        }
        if (!pr.sampled) continue;
        if (!pr.close && pr.seen == pr.ray_count) continue;  // v = 1
        if (pr.ray_count >= rays) continue;               // weighted below
        // Re-create the pair's samplers from the polygons kept in round 1.
        es.init(&S.poly[static_cast<size_t>(pr.elem_first)], pr.elem_count);
        const ConvexSampler* psp = &full_patch;
        if (pr.patch_count > 0) {
          ps.init(&S.poly[static_cast<size_t>(pr.patch_first)], pr.patch_count);
          psp = &ps;
        }
        pr.more_first = static_cast<int>(S.from2.size());
        sample_rays(es, *psp, pr.hash, m, pr.ray_count, rays, S.from2, S.to2);
        S.planes2.insert(S.planes2.end(), static_cast<size_t>(rays - pr.ray_count), &pr.elem_plane);
      }
      if (!S.from2.empty()) {
        S.hit2.resize(S.from2.size());
        vis.count_visible_batch(S.from2.data(), S.to2.data(), static_cast<int>(S.from2.size()),
                                S.planes2.data(), &patch_plane, S.hit2.data());
      }

      // Visibility of an undecided pair as it enters F: the kernel-weighted mean of its
      // ray visibilities, V = sum_i K_i v_i / sum_i K_i, K_i = cos_e cos_p / r^4 of ray i,
      // not the plain fraction of rays. F = F_unoccluded * V is exact only with the
      // weighted mean (V is the fraction of the pair's *energy* that gets through); the
      // plain fraction weights the ray ends uniformly, which biases partly hidden pairs
      // whose kernel varies across them.
      for (Pair& pr : S.pairs) {
        if (!pr.sampled || pr.v == 0.0) continue;
        int seen = pr.seen;
        if (!pr.close && seen == pr.ray_count && pr.more_first < 0) continue;  // v = 1
        const Vec3& en = pr.elem_plane.normal;
        double wsum = 0, vsum = 0;
        const size_t f1 = static_cast<size_t>(pr.ray_first);
        add_weights(&S.from[f1], &S.to[f1], &S.hit[f1], pr.ray_count, en, P.normal, wsum, vsum);
        int total = pr.ray_count;
        if (pr.more_first >= 0) {
          const size_t f2 = static_cast<size_t>(pr.more_first);
          const int more = rays - pr.ray_count;
          add_weights(&S.from2[f2], &S.to2[f2], &S.hit2[f2], more, en, P.normal, wsum, vsum);
          for (int i = 0; i < more; ++i) seen += S.hit2[f2 + static_cast<size_t>(i)];
          total += more;
        }
        // All weights 0 (ray ends at rounding level of the planes): the plain fraction.
        pr.v = (!(wsum > 0) || !std::isfinite(wsum)) ? static_cast<double>(seen) / total
                                                     : std::min(1.0, vsum / wsum);
      }
      for (const Pair& pr : S.pairs) {
        if (!(pr.v > 0)) continue;
        const float value = static_cast<float>(pr.f * pr.v);
        if (value > 0) out.push_back({pr.element, value});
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
