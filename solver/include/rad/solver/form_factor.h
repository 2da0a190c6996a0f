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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One nonzero entry of a patch's row: F(patch -> element).
struct FormFactorEntry {
  int element;
  float value;
};

/// The row F(patch -> element j) for every element j that can see `patch`:
/// F_pj = (A_j / A_p) * F(A_j -> patch) * visibility(j, patch). F(A_j -> patch) is the mean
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
/// patch corner behind it. Visibility: 4 rays first, one per quadrant of both the element
/// and the patch (randomised Sobol' points); if they agree the fraction is 0 or 1 --
/// unless the pair is close (either surface's diameter above their distance), where 4
/// rays can miss a partial occluder and the full count is always cast -- otherwise the
/// same stratified pattern continues up to `rays` in total and the fraction is taken.
/// Ray ends are sampled on the parts of the element and the patch in front of each
/// other's planes. `rays` <= 0: no shadow rays, visibility 1 (unoccluded form factors).
/// A row whose sum exceeds 1 (possible only by float storage) is scaled back to 1.
/// Entries are sorted by element and never zero. Deterministic in (`seed`, patch,
/// element), whatever the thread count.
std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed,
                                       double quadrature_tolerance = 1e-5);

}  // namespace rad::solver
