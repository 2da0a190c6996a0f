#pragma once
// Form-factor kernels and the ray-cast patch -> element rows. Plain types only; Embree
// stays inside solver/src.
#include <cstdint>
#include <memory>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"

namespace rad::solver {

using meshing::Vec3;

/// Form factor from a differential area at `p` with unit normal `n` to the planar
/// polygon `poly` (any winding), unoccluded: Lambert's contour integral
///   F = 1/(2 pi) sum_k  angle_k * (n . unit(v_k x v_{k+1})),  v_k = poly_k - p,
/// after clipping the polygon to the half-space in front of (p, n). In [0, 1].
double point_to_polygon(const Vec3& p, const Vec3& n, const std::vector<Vec3>& poly);

/// The plane of a surface a shadow ray starts or ends on: a point on it and its normal.
struct SurfacePlane {
  Vec3 point;
  Vec3 normal;
};

/// Ray-traced visibility over the scene's input polygons (an Embree BVH).
class Visibility {
 public:
  /// Over a triangle soup: 3 vertices per triangle (what blocks light: the input
  /// polygons' triangles, never the mesh -- cutting a surface changes what receives and
  /// shoots, not what blocks). Throws std::invalid_argument when the count is not a
  /// multiple of 3.
  explicit Visibility(const std::vector<Vec3>& triangle_vertices);
  /// Over hierarchy.triangle_vertices.
  explicit Visibility(const meshing::Hierarchy& hierarchy);
  ~Visibility();
  Visibility(const Visibility&) = delete;
  Visibility& operator=(const Visibility&) = delete;

  /// True when the open segment a -> b (its ends trimmed by a relative epsilon) hits nothing.
  /// The trim is 1e-4 * |b - a| at each end: both ends usually lie on surfaces, and a
  /// relative trim steps over them in any scene unit. A zero-length segment is visible.
  /// Thread-safe.
  bool visible(const Vec3& a, const Vec3& b) const;

  /// visible() for `count` segments from[i] -> to[i] at once, traced as Embree packets
  /// (4, 8 or 16 wide): faster than a loop over visible() when the segments are coherent,
  /// e.g. the shadow rays of one element/patch pair. Writes out[i] = 1 (unoccluded) or 0
  /// when `out` is not null; returns the number of unoccluded segments. Thread-safe.
  int count_visible(const Vec3* from, const Vec3* to, int count, uint8_t* out = nullptr) const;

  /// count_visible() for segments that start on the plane `from_plane` and end on the
  /// plane `to_plane` (either may be null): hits on triangles lying in those planes are
  /// ignored, since a segment meets a plane it starts or ends on only at that end. This is
  /// what keeps rays robust where the relative trim is not: a ray that starts next to a
  /// shared edge grazes the neighbouring surface it ends on, closer than float rounding
  /// over the whole trimmed length. ("In the plane": the triangle's normal parallel to the
  /// plane's to 1e-6 in the cosine, and the hit point within 1e-6 of the scene's extent of
  /// the plane -- plus 4 float ulps of the largest coordinate. A wall standing on the floor
  /// still blocks a ray that ends on the floor at its foot.)
  int count_visible_between(const Vec3* from, const Vec3* to, int count,
                            const SurfacePlane* from_plane, const SurfacePlane* to_plane,
                            uint8_t* out = nullptr) const;

  /// count_visible_between() for a batch whose segments start on planes of their own:
  /// segment i on *from_planes[i] (null: none), all ending on `to_plane` (may be null).
  /// What lets one packet carry the rays of several element/patch pairs. Thread-safe.
  int count_visible_batch(const Vec3* from, const Vec3* to, int count,
                          const SurfacePlane* const* from_planes, const SurfacePlane* to_plane,
                          uint8_t* out = nullptr) const;

  /// Segments tested so far by all the queries above, all threads together.
  uint64_t rays_cast() const;

  /// Appends to `out` the index (into Hierarchy::triangle_vertices / 3) of every input
  /// triangle whose bounding box meets the box [lo, hi] (closed, widened by the plane
  /// tolerance): the candidates that may block a segment inside that box. Thread-safe.
  void triangles_in_box(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const;

  /// Triangle `index`'s corners as the BVH holds them (float precision).
  void triangle(int index, Vec3 out[3]) const;

  /// How far from a plane a hit still counts as on it (count_visible_between): 1e-6 of
  /// the scene's extent plus 4 float ulps of its largest coordinate.
  double plane_tolerance() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One nonzero entry of a patch's row: F(patch -> element).
struct FormFactorEntry {
  int element;
  float value;
};

/// How patch_row finds the visibility of a pair that some input triangle may block.
enum class VisibilityMethod {
  exact,  ///< the occluded point-to-polygon factor (shadows clipped away), integrated
  rays,   ///< stratified shadow rays, the kernel-weighted visible fraction
};

/// What patch_row did about visibility, summed over the pairs of a row (or of many).
struct RowVisibilityStats {
  uint64_t clear = 0;  ///< pairs no triangle can block: V = 1 exactly, no rays
  uint64_t exact = 0;  ///< pairs integrated exactly past their candidate occluders
  uint64_t rays = 0;   ///< pairs by shadow rays (method rays, or too many occluders)
  /// the rays those pairs took: each between 4 and the ray count, by its share of the row
  /// (detail::kFullRayShare)
  uint64_t ray_count = 0;
  /// pairs proven hidden: one convex piece of an input polygon covers every segment
  /// between them (its plane separates them, every vertex pair's crossing inside it):
  /// V = 0 exactly, no rays, no quadrature
  uint64_t hidden = 0;
  /// Bounds on the error the visibility adds to the row sum: the exact pairs' quadrature
  /// budget (tolerance x F, summed: a worst case), and the ray pairs' variance
  /// (sum F^2 var(V), var(V) = (V (1 - V) + 1/N) / N: independent rays with a floor).
  double exact_bound = 0;
  double ray_variance = 0;
  /// Over many rows (FormFactorEngine::visibility_stats): the largest row bound
  /// exact_bound + 3 sqrt(ray_variance), and the rows counted.
  double max_row_bound = 0;
  uint64_t rows = 0;
  /// Adds another's pair counts and bounds (not max_row_bound or rows).
  void add(const RowVisibilityStats& o) {
    clear += o.clear;
    exact += o.exact;
    rays += o.rays;
    ray_count += o.ray_count;
    hidden += o.hidden;
    exact_bound += o.exact_bound;
    ray_variance += o.ray_variance;
  }
};

/// The row F(patch -> element j) for every element j that can see `patch`:
/// F_pj = (A_j / A_p) * F(A_j -> patch) with visibility. F(A_j -> patch) is the mean
/// over the element of Lambert's point-to-polygon factor, by adaptive quadrature
/// (one point for a far pair, 2x2 / 3x3 Gauss points as the pair gets closer relative to
/// the element's size, then error-controlled splitting, forced across the footprint of a
/// shooter edge that hovers just above the element, and an exact cut where the element
/// straddles the patch's plane): ~1e-6 relative per element against the closed forms,
/// shared edges and gaps down to 1e-3 of the size included. Parallel over elements
/// (tbb::parallel_for, in the caller's task arena).
///
/// Skipped (no entry): elements of the patch's own input polygon (coplanar, F = 0),
/// elements with no vertex in front of the patch's plane, elements whose plane has every
/// patch corner behind it.
///
/// Visibility: the input triangles that may block a segment between the pair's facing
/// parts are found first (a box query on the BVH, then plane tests; detail::may_block).
/// None (most pairs): V = 1 exactly, no rays. Some, with `method` exact and at most 24
/// of them: the point kernel becomes the factor to the part of the patch each point sees
/// past them (occluded_point_to_polygon), integrated by the error-controlled rules --
/// exact to the quadrature tolerance. Otherwise `rays` stratified shadow rays between
/// the facing parts (randomised Sobol' points, deterministic in (`seed`, patch, element)
/// whatever the thread count), V their kernel-weighted mean. `rays` <= 0: no visibility
/// at all (unoccluded form factors). A pair that one convex piece of an input polygon
/// covers whole (its plane separates the pair, every segment crosses it inside) is hidden:
/// V = 0, no rays, no quadrature. The row is not rescaled (only a sum above
/// 1 + 1e-3 + 6 sigma of its ray noise + 10 x its exact pairs' budget, which only a failed
/// quadrature could give, is scaled back to 1). Entries are sorted
/// by element and never zero. `stats` (may be null) receives the pair counts and bounds.
/// (The default method is rays, as in FormFactorSettings.)
std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed,
                                       double quadrature_tolerance = 1e-5,
                                       VisibilityMethod method = VisibilityMethod::rays,
                                       RowVisibilityStats* stats = nullptr);

}  // namespace rad::solver
