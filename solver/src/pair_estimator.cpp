#include "rad/solver/pair_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "kernels.h"
#include "sampling.h"

namespace rad::solver {
namespace {

// "In front of a plane" tolerance, times the square root of the node's area (as in
// patch_row: coplanar pieces of different polygons must not couple).
constexpr double kPlaneEps = 1e-7;

bool in_front(const NodeShape& n, const Vec3& p, double eps) { return dot(n.normal, p - n.centroid) > eps; }

// Whether any corner of `a` lies strictly in front of `b`'s plane.
bool any_in_front(const NodeShape& a, const NodeShape& b, double eps) {
  for (const Vec3& c : a.corners)
    if (in_front(b, c, eps)) return true;
  return false;
}

// (max - min) / mean of the point factor at the profile_points of `from`, in one batch
// of the vectorised kernel; points behind `to`'s plane count 0. `profile` (when given):
// the factor at each point (0 past their count).
double variation(const NodeShape& from, const NodeShape& to, double eps, double* profile = nullptr) {
  Vec3 x[kProfileCorners + 1];
  const int n = profile_points(from, x);
  Vec3 front[kProfileCorners + 1];
  int idx[kProfileCorners + 1], nf = 0;
  for (int i = 0; i < n; ++i)
    if (in_front(to, x[i], eps)) {
      idx[nf] = i;
      front[nf++] = x[i];
    }
  double f[kProfileCorners + 1] = {}, g[kProfileCorners + 1];
  if (nf > 0) detail::point_to_polygon_batch(front, nf, from.normal, to.corners.data(), static_cast<int>(to.corners.size()), g);
  for (int i = 0; i < nf; ++i) f[idx[i]] = g[i];
  double lo = 1e300, hi = -1e300, sum = 0;
  for (int i = 0; i < n; ++i) {
    lo = std::min(lo, f[i]);
    hi = std::max(hi, f[i]);
    sum += f[i];
  }
  const double mean = sum / n;
  if (profile)
    for (int i = 0; i <= kProfileCorners; ++i) profile[i] = i < n ? f[i] : 0.0;
  return mean > 0 ? (hi - lo) / mean : 0.0;
}

}  // namespace

int profile_points(const NodeShape& node, Vec3 out[kProfileCorners + 1]) {
  int n = 0;
  out[n++] = node.centroid;
  const size_t m = node.corners.size();
  const size_t step = m > static_cast<size_t>(kProfileCorners) ? m / kProfileCorners : 1;
  for (size_t k = 0; k < m && n <= kProfileCorners; k += step)
    out[n++] = node.centroid + (node.corners[k] - node.centroid) * 0.875;
  return n;
}

NodeShape make_node_shape(std::vector<Vec3> corners) {
  const int n = static_cast<int>(corners.size());
  if (n < 3 || n > detail::kMaxCorners)
    throw std::invalid_argument("make_node_shape: " + std::to_string(n) + " corners (3.." +
                                std::to_string(detail::kMaxCorners) + " supported)");
  NodeShape s;
  Vec3 nw{0, 0, 0};
  for (int k = 0; k < n; ++k) nw += cross(corners[static_cast<size_t>(k)], corners[static_cast<size_t>((k + 1) % n)]);
  const double twice = length(nw);
  if (!(twice > 0)) throw std::invalid_argument("make_node_shape: zero area");
  s.normal = nw / twice;
  s.area = 0.5 * twice;
  Vec3 c{0, 0, 0};
  double total = 0;
  for (int k = 1; k + 1 < n; ++k) {
    const Vec3 &a = corners[0], &b = corners[static_cast<size_t>(k)], &d = corners[static_cast<size_t>(k + 1)];
    const double w = dot(cross(b - a, d - a), s.normal);
    c += (a + b + d) * (w / 3);
    total += w;
  }
  s.centroid = total > 0 ? c / total : corners[0];
  for (const Vec3& p : corners) s.radius = std::max(s.radius, length(p - s.centroid));
  s.corners = std::move(corners);
  return s;
}

PairEstimate estimate(const NodeShape& r, const NodeShape& s, const Visibility& vis, const EstimateSettings& settings) {
  if (!(settings.rays >= 1 && settings.rays <= 4096))
    throw std::invalid_argument("estimate: rays must be in 1..4096");
  PairEstimate out;
  const double eps_r = kPlaneEps * std::sqrt(r.area), eps_s = kPlaneEps * std::sqrt(s.area);
  // Facing: some of each in front of the other.
  if (!any_in_front(r, s, eps_s) || !any_in_front(s, r, eps_r)) {
    out.kind = PairVisibility::facing;
    out.visibility = 0;
    return out;
  }
  // The unoccluded F and the variations: first, unless the caller drops hidden pairs
  // (skip_hidden), when the rays come first and a pair every ray finds blocked costs no
  // quadrature (a third of the office's patch pairs).
  double quadrature_error = 0;
  bool integrated = false;
  auto integrate = [&] {
    integrated = true;
    out.f_unoccluded = settings.f_unoccluded >= 0
                           ? settings.f_unoccluded
                           : detail::element_to_polygon(r.corners.data(), static_cast<int>(r.corners.size()),
                                                        r.normal, s.corners.data(),
                                                        static_cast<int>(s.corners.size()), s.normal, eps_s, nullptr,
                                                        settings.quadrature_tolerance);
    if (settings.variations) {
      double rf[kProfileCorners + 1] = {}, sf[kProfileCorners + 1] = {};
      if (settings.receiver_side) out.receiver_variation = variation(r, s, eps_s, rf);
      if (settings.shooter_side) out.shooter_variation = variation(s, r, eps_r, sf);
      // Relative to the pair's F: the receiver's points against its area mean (what a
      // uniform push gets wrong there), the shooter's against its own points' mean.
      double smean = 0;
      const int sn = 1 + std::min(static_cast<int>(s.corners.size()), kProfileCorners),
                rn = 1 + std::min(static_cast<int>(r.corners.size()), kProfileCorners);
      for (int i = 0; i < sn; ++i) smean += sf[i];
      smean /= sn;
      for (int i = 0; i < kProfileCorners; ++i) {
        out.receiver_profile[i] =
            settings.receiver_side && out.f_unoccluded > 0 && i + 1 < rn ? rf[i + 1] / out.f_unoccluded - 1 : 0.0;
        out.shooter_profile[i] = settings.shooter_side && smean > 0 && i + 1 < sn ? sf[i + 1] / smean - 1 : 0.0;
      }
    }
    // The quadrature accepts a cell when its two rules agree to 10x the tolerance (kernels.h
    // Thresholds): that, not the tolerance itself, bounds its error (measured: 1.5x the
    // tolerance at a shared edge).
    quadrature_error = 10 * settings.quadrature_tolerance * out.f_unoccluded;
  };
  const bool rays_first = settings.skip_hidden && !settings.exact && settings.f_unoccluded < 0;
  if (!rays_first) integrate();

  // Candidate occluders: input triangles in the box of both nodes, partly in front of both.
  Vec3 lo = r.corners[0], hi = r.corners[0];
  for (const auto* n : {&r, &s})
    for (const Vec3& p : n->corners) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
  // A blocked segment between the centroids proves the pair blockable without the
  // candidate scan (what the scan would conclude: the triangle hit meets the pair's
  // shaft); the exact mode needs every occluder, so it scans.
  bool centre_blocked = settings.known_blockable && !settings.exact && !settings.known_clear;
  if (!settings.known_clear && !settings.exact && !centre_blocked) {
    const SurfacePlane rp{r.centroid, r.normal}, spl{s.centroid, s.normal};
    uint8_t seen = 1;
    vis.count_visible_between(&r.centroid, &s.centroid, 1, &rp, &spl, &seen);
    centre_blocked = seen == 0;
  }
  std::vector<int> candidates;
  if (!settings.known_clear && !centre_blocked) vis.triangles_in_box(lo, hi, candidates);
  // patch_row's test (kernels.h detail::may_block: the planes, then the shaft), at the
  // BVH's on-plane tolerance: triangles in either node's own plane never block (the
  // plane-aware rays ignore them).
  const double on_plane = vis.plane_tolerance();
  bool blockable = centre_blocked;
  std::vector<Vec3> occluders;  // the exact mode's: every candidate that may block
  for (int t : candidates) {
    Vec3 tri[3];
    vis.triangle(t, tri);
    if (detail::may_block(tri, r.corners.data(), static_cast<int>(r.corners.size()), r.normal, s.corners.data(),
                          static_cast<int>(s.corners.size()), s.normal, std::max({eps_r, eps_s, on_plane}))) {
      blockable = true;
      if (!settings.exact) break;
      occluders.insert(occluders.end(), tri, tri + 3);
    }
  }
  constexpr int kMaxExactOccluders = 24;  // as patch_row
  if (blockable && settings.exact && out.f_unoccluded > 0 &&
      occluders.size() / 3 <= static_cast<size_t>(kMaxExactOccluders)) {
    thread_local detail::ShadowScratch scratch;
    scratch.overflow = false;
    const double f = detail::element_to_polygon(r.corners.data(), static_cast<int>(r.corners.size()), r.normal,
                                                s.corners.data(), static_cast<int>(s.corners.size()), s.normal, eps_s,
                                                nullptr, settings.quadrature_tolerance, occluders.data(),
                                                static_cast<int>(occluders.size() / 3), &scratch);
    if (!scratch.overflow) {
      out.kind = PairVisibility::exact;
      out.f = std::min(f, out.f_unoccluded);
      out.visibility = out.f / out.f_unoccluded;
      out.error = quadrature_error;
      return out;
    }
  }
  if (!blockable && !integrated) integrate();
  if (!blockable || (integrated && !(out.f_unoccluded > 0))) {
    out.kind = PairVisibility::clear;
    out.f = out.f_unoccluded;
    out.error = quadrature_error;
    return out;
  }

  // Shadow rays between stratified points of the two (a randomised Sobol' net, the
  // receiver's stream plain, the shooter's shuffled), kernel-weighted: V = sum K_i v_i /
  // sum K_i with K_i = cos_r cos_s / d^2 of ray i -- the fraction of the pair's energy
  // that gets through, not of its rays.
  out.kind = PairVisibility::rays;
  const int n = settings.rays;
  detail::ConvexSampler rs, ss;
  rs.init(r.corners.data(), static_cast<int>(r.corners.size()));
  ss.init(s.corners.data(), static_cast<int>(s.corners.size()));
  const uint64_t h = detail::hash3(settings.seed, settings.pair_id, 0x9a1e5u);
  const detail::Scramble2 sr = detail::make_scramble(h), sp = detail::make_scramble(detail::mix64(h ^ 0x5bd1e995u));
  const int m = detail::net_digits(n);
  std::vector<Vec3> from(static_cast<size_t>(n)), to(static_cast<size_t>(n));
  std::vector<double> w(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    double u, v;
    detail::sample_2d(static_cast<uint32_t>(i), sr, m, false, u, v);
    from[static_cast<size_t>(i)] = rs.sample(u, v);
    detail::sample_2d(static_cast<uint32_t>(i), sp, m, true, u, v);
    to[static_cast<size_t>(i)] = ss.sample(u, v);
    const Vec3 d = to[static_cast<size_t>(i)] - from[static_cast<size_t>(i)];
    const double d2 = dot(d, d);
    const double cr = dot(r.normal, d), cs = -dot(s.normal, d);
    w[static_cast<size_t>(i)] = cr > 0 && cs > 0 && d2 > 0 ? cr * cs / (d2 * d2) : 0.0;
  }
  std::vector<uint8_t> seen(static_cast<size_t>(n), 0);
  const SurfacePlane rp{r.centroid, r.normal}, spl{s.centroid, s.normal};
  vis.count_visible_between(from.data(), to.data(), n, &rp, &spl, seen.data());
  out.rays = n;
  double sw = 0, swv = 0, sw2 = 0;
  int through = 0;
  for (int i = 0; i < n; ++i) {
    const double wi = w[static_cast<size_t>(i)];
    sw += wi;
    sw2 += wi * wi;
    swv += wi * seen[static_cast<size_t>(i)];
    through += seen[static_cast<size_t>(i)];
  }
  if (!integrated) {
    if (through == 0) {  // hidden to every ray: dropped by the caller, F = 0
      out.visibility = 0;
      return out;
    }
    integrate();
    if (!(out.f_unoccluded > 0)) {
      out.kind = PairVisibility::clear;
      out.error = quadrature_error;
      return out;
    }
  }
  if (!(sw > 0)) {
    // No ray with a positive kernel (grazing): the plain fraction.
    out.visibility = static_cast<double>(through) / n;
    out.f = out.f_unoccluded * out.visibility;
    out.error = quadrature_error + out.f_unoccluded;
    return out;
  }
  const double V = swv / sw;
  // The weighted mean's standard error: sqrt(sum w_i^2 (v_i - V)^2) / sum w_i.
  double var = 0;
  for (int i = 0; i < n; ++i) {
    const double d = seen[static_cast<size_t>(i)] - V;
    var += w[static_cast<size_t>(i)] * w[static_cast<size_t>(i)] * d * d;
  }
  double sigma = std::sqrt(var) / sw;
  // Every ray agreeing says nothing about what they missed: the rule of three over the
  // effective number of rays (sum w)^2 / sum w^2.
  if (through == 0 || through == n) sigma = std::max(sigma, 1.0 / (sw * sw / sw2));
  out.visibility = V;
  out.f = out.f_unoccluded * V;
  out.error = quadrature_error + 3 * sigma * out.f_unoccluded;
  return out;
}

}  // namespace rad::solver
