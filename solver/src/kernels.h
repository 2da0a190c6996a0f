#pragma once
// Internal geometric kernels shared by the solver's translation units. Not installed:
// the public entry points live in rad/solver/form_factor.h.
#include "rad/meshing/vec3.h"

namespace rad::solver::detail {

using meshing::Vec3;

/// Largest vertex count the allocation-free paths accept (patch corners, element
/// vertices). A convex polygon clipped by one plane gains at most one vertex.
constexpr int kMaxCorners = 32;

/// point_to_polygon() on a raw array; any vertex count, no allocation (clipping is
/// streamed into the contour sum).
double point_to_polygon(const Vec3& p, const Vec3& n, const Vec3* poly, int count);

/// Sutherland-Hodgman clip of the polygon `in` (count vertices) to the half-space
/// dot(n, x - p) >= offset. Writes at most 2*count vertices to `out` and returns their
/// number (0 when nothing is in front). Works for non-convex input: the extra edges it
/// may create run along the clip plane and cancel in contour integrals.
int clip_to_half_space(const Vec3* in, int count, const Vec3& p, const Vec3& n, double offset,
                       Vec3* out);

}  // namespace rad::solver::detail
