#pragma once
// Geometry of a single input polygon, shared by the loaders and the hierarchy so that
// both take the same decisions (degenerate? planar? convex?) with the same tolerances.
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::meshing::detail {

/// A face is degenerate when its area is below this fraction of its bounding-box
/// diagonal squared: relative, so that the test means the same in mm and in km.
constexpr double kDegenerateAreaFactor = 1e-12;

/// A polygon is planar when no vertex is further than this fraction of its bounding-box
/// diagonal from its best-fit plane. Loose enough for coordinates written with 6-7
/// significant digits (what most exporters write), tight enough that the solver's
/// single-normal assumption holds to well below any visible error.
constexpr double kPlanarityTolerance = 1e-5;

/// Newell's vector: normal direction with length twice the (projected) area. Robust for
/// non-convex polygons and for collinear consecutive vertices, unlike a single cross product.
Vec3 newell_vector(const std::vector<Vec3>& vertices);

/// Area of a planar polygon (half the length of its Newell vector).
double polygon_area(const std::vector<Vec3>& vertices);

double bbox_diagonal(const std::vector<Vec3>& vertices);

bool is_degenerate(const std::vector<Vec3>& vertices);

/// Largest distance of a vertex to the plane through the vertex mean with normal `unit_normal`.
double max_plane_deviation(const std::vector<Vec3>& vertices, const Vec3& unit_normal);

bool is_planar(const std::vector<Vec3>& vertices, const Vec3& unit_normal);

/// An orthonormal frame (u, v, n) with u x v = n: projecting onto (u, v) keeps the
/// counter-clockwise order about n counter-clockwise in 2D.
struct PlaneFrame {
  Vec3 origin, u, v, n;
  double x(const Vec3& p) const { return dot(p - origin, u); }
  double y(const Vec3& p) const { return dot(p - origin, v); }
};
PlaneFrame plane_frame(const std::vector<Vec3>& vertices, const Vec3& unit_normal);

/// True when the polygon, projected along `unit_normal`, is simple, strictly convex
/// (no reflex and no straight corners) and counter-clockwise.
bool is_strictly_convex(const std::vector<Vec3>& vertices, const Vec3& unit_normal);

/// Removes consecutive repeated positions (also the last against the first).
void remove_repeated_vertices(std::vector<Vec3>& vertices);

}  // namespace rad::meshing::detail
