#include "polygon_geometry.h"

#include <algorithm>
#include <cmath>

namespace rad::meshing::detail {

Vec3 newell_vector(const std::vector<Vec3>& vertices) {
  // Relative to the first vertex: the sum is the same, but far from the origin the
  // products of large coordinates would cancel catastrophically.
  Vec3 sum;
  const size_t n = vertices.size();
  if (n < 3) return sum;
  const Vec3 o = vertices[0];
  for (size_t i = 1; i + 1 < n; ++i) sum += cross(vertices[i] - o, vertices[i + 1] - o);
  return sum;
}

double polygon_area(const std::vector<Vec3>& vertices) {
  return 0.5 * length(newell_vector(vertices));
}

double bbox_diagonal(const std::vector<Vec3>& vertices) {
  if (vertices.empty()) return 0;
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const Vec3& p : vertices) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  return length(hi - lo);
}

bool is_degenerate(const std::vector<Vec3>& vertices) {
  if (vertices.size() < 3) return true;
  const double d = bbox_diagonal(vertices);
  // <=, not <: a face whose vertices all coincide has d == 0 and area == 0.
  return polygon_area(vertices) <= kDegenerateAreaFactor * d * d;
}

double max_plane_deviation(const std::vector<Vec3>& vertices, const Vec3& unit_normal) {
  if (vertices.empty()) return 0;
  Vec3 mean;
  for (const Vec3& p : vertices) mean += p;
  mean = mean / static_cast<double>(vertices.size());
  double worst = 0;
  for (const Vec3& p : vertices) worst = std::max(worst, std::abs(dot(p - mean, unit_normal)));
  return worst;
}

bool is_planar(const std::vector<Vec3>& vertices, const Vec3& unit_normal) {
  if (vertices.size() <= 3) return true;
  return max_plane_deviation(vertices, unit_normal) <=
         kPlanarityTolerance * bbox_diagonal(vertices);
}

PlaneFrame plane_frame(const std::vector<Vec3>& vertices, const Vec3& unit_normal) {
  PlaneFrame f;
  f.n = unit_normal;
  // Any vector not parallel to n seeds u; the axis least aligned with n is the safest.
  const Vec3 a = std::abs(unit_normal.x) < 0.6 ? Vec3{1, 0, 0}
                 : std::abs(unit_normal.y) < 0.6 ? Vec3{0, 1, 0}
                                                 : Vec3{0, 0, 1};
  f.u = normalized(cross(a, unit_normal));
  f.v = cross(unit_normal, f.u);
  for (const Vec3& p : vertices) f.origin += p;
  if (!vertices.empty()) f.origin = f.origin / static_cast<double>(vertices.size());
  return f;
}

bool is_strictly_convex(const std::vector<Vec3>& vertices, const Vec3& unit_normal) {
  const size_t n = vertices.size();
  if (n < 3) return false;
  const PlaneFrame f = plane_frame(vertices, unit_normal);
  std::vector<double> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = f.x(vertices[i]);
    y[i] = f.y(vertices[i]);
  }
  // Every corner must turn left by more than a tiny angle, and the turns must add up to
  // one full turn: the second condition rejects star polygons, whose corners all turn left.
  constexpr double kMinSine = 1e-9;
  double turning = 0;
  for (size_t i = 0; i < n; ++i) {
    const size_t a = (i + n - 1) % n, c = (i + 1) % n;
    const double e1x = x[i] - x[a], e1y = y[i] - y[a];
    const double e2x = x[c] - x[i], e2y = y[c] - y[i];
    const double cr = e1x * e2y - e1y * e2x;
    const double dt = e1x * e2x + e1y * e2y;
    const double l1 = std::hypot(e1x, e1y), l2 = std::hypot(e2x, e2y);
    if (!(cr > kMinSine * l1 * l2)) return false;
    turning += std::atan2(cr, dt);
  }
  constexpr double kTwoPi = 6.283185307179586;
  return std::abs(turning - kTwoPi) < 1e-6;
}

void remove_repeated_vertices(std::vector<Vec3>& vertices) {
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  while (vertices.size() > 1 && vertices.front() == vertices.back()) vertices.pop_back();
}

}  // namespace rad::meshing::detail
