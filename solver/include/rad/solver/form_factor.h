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

/// Ray-traced visibility over the scene's input polygons (an Embree BVH).
class Visibility {
 public:
  explicit Visibility(const meshing::Hierarchy& hierarchy);
  ~Visibility();
  Visibility(const Visibility&) = delete;
  Visibility& operator=(const Visibility&) = delete;

  /// True when the open segment a -> b (its ends trimmed by a relative epsilon) hits nothing.
  bool visible(const Vec3& a, const Vec3& b) const;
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
/// F_pj = (A_j / A_p) * F(dA_j -> patch) * visibility(j, patch), with F(dA_j -> patch)
/// evaluated analytically at the element centroid and the visibility fraction from up
/// to `rays` stratified shadow rays. Parallel over elements.
std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed);

}  // namespace rad::solver
