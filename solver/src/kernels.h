#pragma once
// Internal geometric kernels shared by the solver's translation units. Not installed:
// the public entry points live in rad/solver/form_factor.h.
#include <cmath>
#include <vector>

#include "rad/meshing/vec3.h"
#include "rad/solver/form_factor.h"

namespace rad::solver::detail {

using meshing::Vec3;

/// On a function definition: build it twice, for x86-64-v3 (AVX2, FMA) and the baseline,
/// the CPU's version picked at load time (GCC function multiversioning; elsewhere a plain
/// build). For the hot kernels whose vector or multiply-add form pays.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define RAD_CPU_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define RAD_CPU_CLONES
#endif

/// Largest vertex count the allocation-free paths accept (patch corners, element
/// vertices). A convex polygon clipped by one plane gains at most one vertex.
constexpr int kMaxCorners = 32;

/// point_to_polygon() on a raw array; any vertex count, no allocation (clipping is
/// streamed into the contour sum).
double point_to_polygon(const Vec3& p, const Vec3& n, const Vec3* poly, int count);

/// point_to_polygon() at `count` points sharing the unit normal `n` (the Gauss points of
/// a receiver cell): 4 at a time in vector registers where the polygon lies in front of a
/// point (to the scalar kernel's clip offset: corners in the point's plane too) and every
/// edge subtends at most 90 degrees, the scalar kernel elsewhere. Equal to
/// point_to_polygon to rounding (tested).
void point_to_polygon_batch(const Vec3* pts, int count, const Vec3& n, const Vec3* poly, int np,
                            double* out);

/// The same with a unit normal per point (normals[i] at pts[i]): the centroids of many
/// receiving elements at once.
void point_to_polygon_batch(const Vec3* pts, const Vec3* normals, int count, const Vec3* poly,
                            int np, double* out);

namespace atan_detail {

// atan on |u| <= tan(pi/8): u + u^3 P(u^2), P of degree 9, a Chebyshev interpolant of
// (atan(sqrt z)/sqrt z - 1)/z on [0, tan^2(pi/8)] (fitted for this file; relative error
// 3.5e-16 on a 60,000-point grid spanning 1e-8..tan(pi/8), i.e. a few ulp).
// atan(u) / u as a function of z = u^2, for z <= tan^2(pi/8): 1 + z P(z).
inline double atan_over_u(double z) {
  // Estrin's scheme: the same polynomial as Horner's rule in a quarter of the dependent
  // multiply-adds (the edges' terms are latency-bound, not throughput-bound).
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double p01 = -0.333333333333333 + 0.19999999999984147 * z;
  const double p23 = -0.14285714279877373 + 0.11111110328939416 * z;
  const double p45 = -0.09090869407245138 + 0.07691284968985518 * z;
  const double p67 = -0.06651462329342546 + 0.05745042036427552 * z;
  const double p89 = -0.04505566549994189 + 0.022987950621608962 * z;
  const double p = (p01 + p23 * z2) + (p45 + p67 * z2) * z4 + p89 * z8;
  return 1.0 + z * p;
}

inline double atan_reduced(double u) { return u * atan_over_u(u * u); }

}  // namespace atan_detail

/// atan2(y, x) for y >= 0 (any x), in [0, pi]: an octant reduction and a degree-9
/// polynomial, relative error ~1e-15 (tested against std::atan2), 2-3x cheaper than libm's.
inline double atan2_nonneg(double y, double x) {
  constexpr double kPi = 3.14159265358979323846, kTanPi8 = 0.41421356237309504880;
  const double ax = std::abs(x);
  if (!(y > 0)) return x < 0 ? kPi : 0.0;  // y == 0 (or NaN: 0, callers guard)
  // Octant reduction: t = min/max in [0, 1], then [tan(pi/8), 1] onto |u| <= tan(pi/8)
  // by atan t = pi/4 + atan((t - 1)/(t + 1)).
  const bool swap = y > ax;
  const double t = swap ? ax / y : y / ax;
  double a = t > kTanPi8 ? 0.25 * kPi + atan_detail::atan_reduced((t - 1) / (t + 1))
                         : atan_detail::atan_reduced(t);
  if (swap) a = 0.5 * kPi - a;
  return x < 0 ? kPi - a : a;
}

/// Sutherland-Hodgman clip of the polygon `in` (count vertices) to the half-space
/// dot(n, x - p) >= offset. Writes at most 2*count vertices to `out` and returns their
/// number (0 when nothing is in front). Works for non-convex input: the extra edges it
/// may create run along the clip plane and cancel in contour integrals.
int clip_to_half_space(const Vec3* in, int count, const Vec3& p, const Vec3& n, double offset,
                       Vec3* out);

/// Distance from `p` to the planar convex polygon `poly` (count vertices, any winding,
/// normal `n`): to the plane when p projects inside it, else to the nearest edge.
double distance_to_convex_polygon(const Vec3& p, const Vec3* poly, int count, const Vec3& n);

/// Whether the convex hulls of the point sets a and b meet (GJK), closer than `eps`
/// counting as meeting. Conservative: undecided cases say true.
bool hulls_intersect(const Vec3* a, int na, const Vec3* b, int nb, double eps);

/// Whether the triangle t[0..2] can block a segment from a point of the convex polygon
/// `a` (na vertices, unit normal a_normal, the side it faces) to a point of `b`, both in
/// front of each other: false when it lies on or behind either plane, or when both
/// polygons lie on one side of its plane (to `eps`, a length), or when it misses the
/// convex hull of both (the shaft; hulls_intersect). Conservative: true may still block
/// nothing; false never blocks anything.
/// `shaft` false: the plane tests only (cheaper, still conservative).
bool may_block(const Vec3* t, const Vec3* a, int na, const Vec3& a_normal, const Vec3* b, int nb,
               const Vec3& b_normal, double eps, bool shaft = true);

/// Most convex pieces the visible part of a polygon may split into before
/// occluded_point_to_polygon gives up (ShadowScratch::overflow).
constexpr int kMaxShadowPieces = 256;

/// Reused buffers of occluded_point_to_polygon (one per thread).
struct ShadowScratch {
  std::vector<Vec3> verts, next_verts, rem, buf, buf2, buf3;
  std::vector<int> start, next_start;
  bool overflow = false;  ///< set when the pieces passed kMaxShadowPieces (result invalid)
  int shadowed = 0;       ///< calls whose polygon some shadow overlapped (the caller resets it)
};

/// The form factor from the differential area at x (unit normal n) to the part of the
/// convex polygon `poly` (np vertices, unit normal poly_normal, facing x) that x sees past
/// the triangles `tris` (3 * ntris vertices): the polygon minus the central projections
/// from x of each triangle's part between x and the polygon's plane, cut into convex
/// pieces, each integrated by Lambert's formula (point_to_polygon). Exact to rounding.
/// Sets s.overflow (and returns 0) when the pieces exceed kMaxShadowPieces.
double occluded_point_to_polygon(const Vec3& x, const Vec3& n, const Vec3* poly, int np,
                                 const Vec3& poly_normal, const Vec3* tris, int ntris,
                                 ShadowScratch& s);

/// What element_to_polygon did, for tests and the cost tables.
struct QuadratureStats {
  int kernel_evaluations = 0;
  int cells = 0;
};

/// The h/d below which element_to_polygon integrates a cell by its centroid alone
/// (h: the cell's diameter, d: its centroid's distance to the shooter) at `tolerance`.
double one_point_ratio(double tolerance);

/// Area-weighted mean over the planar convex receiving element `recv` (3..kMaxCorners
/// vertices, unit normal `recv_normal`) of the unoccluded point-to-polygon factor to the
/// convex shooter `poly` (np vertices) with unit normal `poly_normal`; points of the
/// element not strictly in front of the shooter's plane (offset `plane_eps`) count 0.
///   mean = (1/A_e) int_e F(dA(x) -> poly) dA(x) = F(A_e -> poly).
/// Adaptive: a cell whose size h is small next to its distance d to the shooter takes one
/// point (its centroid), then 2x2 / 3x3 Gauss points of its bilinear map as h/d grows;
/// larger cells, and cells straddling the shooter's plane, are split (to a fixed depth).
/// Triangles, and the fan of an element with more than 4 vertices, are quads with a
/// collapsed edge. `tolerance`: the relative error budget per element that picks the
/// rules and the splitting (FormFactorSettings::quadrature_tolerance).
/// With `occluders` (3 * occluder_count triangle vertices), the mean of
/// occluded_point_to_polygon instead -- the exact occluded factor -- by the
/// error-controlled rules (the occluded integrand has kinks where a shadow's corner
/// crosses the shooter's edge, so the fixed rules' r^(2n) law does not hold), except a
/// cell whose h over the smaller of its distances to the shooter and to the nearest
/// occluder is below the square of the one-point threshold (the centroid rule's error is
/// first order across a kink). `scratch` must then be given; its overflow flag reports a
/// visible region too fragmented to follow (the result is then invalid).
double element_to_polygon(const Vec3* recv, int nr, const Vec3& recv_normal, const Vec3* poly,
                          int np, const Vec3& poly_normal, double plane_eps,
                          QuadratureStats* stats = nullptr, double tolerance = 1e-5,
                          const Vec3* occluders = nullptr, int occluder_count = 0,
                          ShadowScratch* scratch = nullptr);

/// Rays per pair follow the energy it carries: a far pair (kFarPairRatio) whose share of
/// the row F_pj (its unoccluded value) is below this takes rays * F_pj / share rounded up
/// to a power of two, at least kMinPairRays (a stratified prefix of the same sequence);
/// every other pair takes all `rays`. A row's ray noise is then at most that of a row
/// whose pairs all carry this share with every ray. The counts are fixed before any ray
/// is traced: no pair's estimate depends on what its own rays found (deciding on the
/// first rays is what biased the rows before; docs/conventions.md).
constexpr double kFullRayShare = 3e-4;
constexpr int kMinPairRays = 4;
/// Far: the patch's and the element's radii together below this fraction of their
/// centroids' distance. The kernel varies little across a far pair, and with it the
/// kernel-weighted ratio's O(1/N) bias, which at 4 rays on near pairs is measurable (the
/// doorway rooms' rows +3e-4 with every pair at 4 rays).
constexpr double kFarPairRatio = 0.25;

/// solver::patch_row, with the hidden-pair proof (a pair that one convex piece of an
/// input polygon covers whole gets V = 0 without rays or quadrature) switched on or off
/// (off is the plain reference the fast path is tested against), and the share above
/// which a pair takes every ray (kFullRayShare; 0: every pair takes every ray, the plain
/// reference of the allocation). With `receivers` (one flag per patch), only the elements
/// of the flagged receiving patches: what the hierarchical solver needs of a row.
std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed, double quadrature_tolerance,
                                       VisibilityMethod method, RowVisibilityStats* stats,
                                       bool prove_hidden, double full_ray_share = kFullRayShare,
                                       const std::vector<char>* receivers = nullptr);

}  // namespace rad::solver::detail
