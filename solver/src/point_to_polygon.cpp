// Lambert's contour integral for the unoccluded form factor from a differential area to
// a polygon. It is the inner kernel of every ray-cast row, so it avoids allocation and
// is written to be safe for every input (no NaN, result in [0,1]).
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.h"
#include "rad/solver/form_factor.h"

namespace rad::solver {
namespace detail {

int clip_to_half_space(const Vec3* in, int count, const Vec3& p, const Vec3& n, double offset,
                       Vec3* out) {
  int m = 0;
  if (count <= 0) return 0;
  Vec3 prev = in[count - 1];
  double d_prev = dot(n, prev - p) - offset;
  for (int k = 0; k < count; ++k) {
    const Vec3& cur = in[k];
    const double d_cur = dot(n, cur - p) - offset;
    // An edge that crosses the plane contributes its crossing point. Strict signs on
    // both sides keep the division away from zero.
    if ((d_prev >= 0) != (d_cur >= 0)) {
      const double t = d_prev / (d_prev - d_cur);
      out[m++] = prev + (cur - prev) * t;
    }
    if (d_cur >= 0) out[m++] = cur;
    prev = cur;
    d_prev = d_cur;
  }
  return m;
}

namespace {

// Lambert's sum over the edges of a closed contour, fed one vertex at a time (already
// clipped), so that clipping and integration share one pass and no vertex buffer.
class ContourSum {
 public:
  ContourSum(const Vec3& p, const Vec3& n) : p_(p), n_(n) {}

  void add(const Vec3& v) {
    // Unit directions: the angle (atan2: accurate for tiny and near-pi angles) and the
    // cross product then share one scale.
    const Vec3 b = normalized(v - p_);
    if (count_ == 0)
      first_ = b;
    else
      edge(prev_, b);
    prev_ = b;
    ++count_;
  }

  double finish() {
    if (count_ < 3) return 0.0;
    edge(prev_, first_);
    return sum_;
  }

 private:
  void edge(const Vec3& a, const Vec3& b) {
    const Vec3 c = cross(a, b);
    const double s = length(c);
    // s == 0 with a == b is a repeated vertex (no contribution); a == -b cannot occur
    // because both lie strictly in front of the clip plane.
    if (s > 1e-300) sum_ += dot(n_, c) * (std::atan2(s, dot(a, b)) / s);
  }

  Vec3 p_, n_, first_, prev_;
  double sum_ = 0;
  int count_ = 0;
};

}  // namespace

double point_to_polygon(const Vec3& p, const Vec3& n_in, const Vec3* poly, int count) {
  if (count < 3) return 0.0;
  // Callers pass unit normals; renormalising costs one sqrt and makes F independent of
  // the length of n (and a zero normal yields 0 rather than garbage).
  const Vec3 n = normalized(n_in);
  if (!(dot(n, n) > 0.5)) return 0.0;
  // Scale of the problem seen from p: the clip offset is relative to it so that the
  // kernel is unit-free (a scene in mm or km gives the same F).
  double scale = 0;
  for (int k = 0; k < count; ++k) scale = std::max(scale, length(poly[k] - p));
  if (!(scale > 0) || !std::isfinite(scale)) return 0.0;

  // Keep the part strictly in front of the receiver's tangent plane. The offset keeps
  // every clipped vertex off the plane, so no direction below is zero and no edge passes
  // through p (which would make the winding ambiguous when p lies in the polygon's
  // plane). 1e-9 of the larger of the polygon's distance and p's coordinates, i.e. well
  // above the rounding of v_k = poly_k - p: the directions next to p are then accurate
  // to ~1e-7, and the sliver cut off changes F by ~0.3 (offset / d)^2 for a point at
  // distance d from an edge of the polygon.
  const double offset =
      1e-9 * std::max(scale, std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));

  // Sutherland-Hodgman against one plane, streamed into the contour sum.
  ContourSum contour(p, n);
  Vec3 prev = poly[count - 1];
  double d_prev = dot(n, prev - p) - offset;
  for (int k = 0; k < count; ++k) {
    const Vec3& cur = poly[k];
    const double d_cur = dot(n, cur - p) - offset;
    if ((d_prev >= 0) != (d_cur >= 0))
      contour.add(prev + (cur - prev) * (d_prev / (d_prev - d_cur)));
    if (d_cur >= 0) contour.add(cur);
    prev = cur;
    d_prev = d_cur;
  }
  // A planar polygon wholly in front of p projects to one simple region of the
  // hemisphere, so the sum has one sign, set by the winding seen from p. Taking its
  // magnitude accepts either winding; rounding can only push it out of [0,1] by ulps.
  const double f = std::abs(contour.finish()) / (2.0 * M_PI);
  if (!std::isfinite(f)) return 0.0;
  return std::min(f, 1.0);
}

}  // namespace detail

double point_to_polygon(const Vec3& p, const Vec3& n, const std::vector<Vec3>& poly) {
  return detail::point_to_polygon(p, n, poly.data(), static_cast<int>(poly.size()));
}

}  // namespace rad::solver
