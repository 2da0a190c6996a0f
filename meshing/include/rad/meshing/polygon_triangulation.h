#pragma once
// Triangulation of one polygon outline, the one the meshing uses for input polygons
// (constrained Delaunay, CGAL behind it), for code outside meshing that needs the same
// triangles, e.g. exports onto the user's own mesh.
#include <array>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::meshing {

/// Triangles (indices into `outline`, CCW about the outline's Newell normal) covering the
/// simple polygon `outline`, convex or not; no new vertices. Where the outline touches
/// itself the even-odd rule decides inside. A zero-area outline gives no triangles.
/// Throws std::runtime_error when two edges properly cross.
std::vector<std::array<int, 3>> triangulate_outline(const std::vector<Vec3>& outline);

}  // namespace rad::meshing
