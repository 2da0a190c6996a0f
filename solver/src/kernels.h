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

/// Distance from `p` to the planar convex polygon `poly` (count vertices, any winding,
/// normal `n`): to the plane when p projects inside it, else to the nearest edge.
double distance_to_convex_polygon(const Vec3& p, const Vec3* poly, int count, const Vec3& n);

/// What element_to_polygon did, for tests and the cost tables.
struct QuadratureStats {
  int kernel_evaluations = 0;
  int cells = 0;
};

/// Area-weighted mean over the planar convex receiving element `recv` (3..kMaxCorners
/// vertices, unit normal `recv_normal`) of the unoccluded point-to-polygon factor to the
/// convex shooter `poly` (np vertices) with unit normal `poly_normal`; points of the
/// element not strictly in front of the shooter's plane (offset `plane_eps`) count 0.
///   mean = (1/A_e) int_e F(dA(x) -> poly) dA(x) = F(A_e -> poly).
/// Adaptive: a cell whose size h is small next to its distance d to the shooter takes one
/// point, then 2x2 / 3x3 Gauss points (quads) or the degree-2 / degree-4 rules
/// (triangles) as h/d grows; larger cells, and cells straddling the shooter's plane, are
/// split in four (to a fixed depth). Elements with more than 4 vertices are fanned into
/// triangles first. `tolerance`: the relative error budget per element that picks the
/// rules and the splitting (FormFactorSettings::quadrature_tolerance).
double element_to_polygon(const Vec3* recv, int nr, const Vec3& recv_normal, const Vec3* poly,
                          int np, const Vec3& poly_normal, double plane_eps,
                          QuadratureStats* stats = nullptr, double tolerance = 1e-5);

}  // namespace rad::solver::detail
