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

double point_to_polygon(const Vec3& p, const Vec3& n, const Vec3* poly, int count) {
  if (count < 3) return 0.0;
  // Scale of the problem seen from p: the clip offset and the degeneracy thresholds are
  // relative to it so that the kernel is unit-free (a scene in mm or km gives the same F).
  double scale = 0;
  for (int k = 0; k < count; ++k) scale = std::max(scale, length(poly[k] - p));
  if (!(scale > 0) || !std::isfinite(scale)) return 0.0;

  // Keep the part strictly in front of the receiver's tangent plane. The offset (a
  // nanoradian seen from p) keeps every clipped vertex off the plane, so no direction
  // below is zero and no edge passes through p; the neglected sliver has cos ~ 1e-9.
  const double offset = 1e-9 * scale;
  Vec3 stack_buffer[2 * kMaxCorners];
  std::vector<Vec3> heap_buffer;
  Vec3* clipped = stack_buffer;
  if (count > kMaxCorners) {
    heap_buffer.resize(2 * static_cast<size_t>(count));
    clipped = heap_buffer.data();
  }
  const int m = clip_to_half_space(poly, count, p, n, offset, clipped);
  if (m < 3) return 0.0;

  // Sum over edges of angle(v_k, v_k+1) * n . unit(v_k x v_k+1) on unit directions, so
  // that the angle (atan2: accurate for tiny and near-pi angles) and the cross product
  // share one scale.
  double sum = 0;
  Vec3 a = normalized(clipped[m - 1] - p);
  for (int k = 0; k < m; ++k) {
    const Vec3 b = normalized(clipped[k] - p);
    const Vec3 c = cross(a, b);
    const double s = length(c);
    if (s > 1e-300) {
      const double angle = std::atan2(s, dot(a, b));
      sum += dot(n, c) * (angle / s);
    }
    // s == 0 with a == b is a repeated vertex (no contribution); a == -b cannot occur
    // because both lie strictly in front of the plane.
    a = b;
  }
  // A planar polygon wholly in front of p projects to one simple region of the
  // hemisphere, so the sum has one sign, set by the winding seen from p. Taking its
  // magnitude accepts either winding; rounding can only push it out of [0,1] by ulps.
  const double f = std::abs(sum) / (2.0 * M_PI);
  if (!std::isfinite(f)) return 0.0;
  return std::min(f, 1.0);
}

}  // namespace detail

double point_to_polygon(const Vec3& p, const Vec3& n, const std::vector<Vec3>& poly) {
  return detail::point_to_polygon(p, n, poly.data(), static_cast<int>(poly.size()));
}

}  // namespace rad::solver
