#pragma once
// Triangulation of one input polygon (private to meshing: CGAL stays behind this header).
#include <array>
#include <stdexcept>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::meshing::detail {

/// The polygon cannot be triangulated as given: its edges cross each other.
class TriangulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Triangulates a simple polygon (convex or not, collinear and repeated vertices allowed)
/// by a constrained Delaunay triangulation of its projection onto the plane with normal
/// `unit_normal` (for a non-planar polygon: Newell's normal, the best-fit direction).
/// Returns triangles as indices into `vertices`, each counter-clockwise about
/// `unit_normal`; no new vertices are ever created, so the 3D triangles use the exact
/// input positions. Where the outline touches itself, the even-odd rule decides inside.
/// Throws TriangulationError when two edges properly cross.
std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Vec3>& vertices,
                                                    const Vec3& unit_normal);

}  // namespace rad::meshing::detail
