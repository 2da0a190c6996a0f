#pragma once
// One interface for every way of computing form factors: the solvers ask an engine for
// the row F(patch -> element j) of a patch and never know how it was made.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/form_factor.h"

namespace rad::solver {

enum class FormFactorMethod {
  raycast,   ///< analytic point-to-polygon x shadow-ray visibility (patch_row)
  hemicube,  ///< hemicube at each patch, its pixels traced with Embree
};

/// "raycast" / "hemicube" <-> FormFactorMethod. parse throws std::invalid_argument.
FormFactorMethod parse_form_factor_method(const std::string& name);
std::string to_string(FormFactorMethod method);

struct FormFactorSettings {
  FormFactorMethod method = FormFactorMethod::raycast;
  int visibility_rays = 16;      ///< raycast: shadow rays per pair, at most; <= 0: unoccluded
  int hemicube_resolution = 256; ///< hemicube: pixels along the top face's edge
  bool hemicube_jitter = false;  ///< hemicube: jitter each pixel's ray within the pixel
  uint64_t seed = 1;             ///< sample patterns (results are reproducible)
  /// raycast: relative error budget of the receiver quadrature per (patch, element) pair.
  /// 1e-5 makes the kernel exact next to any mesh error (what `viewfactors` uses); a bake
  /// needs far less, since the element size bounds its accuracy (docs/performance.md).
  double quadrature_tolerance = 1e-5;
};

/// Computes patch rows. row() is thread-safe: solvers may ask for several rows at once.
class FormFactorEngine {
 public:
  virtual ~FormFactorEngine() = default;
  /// F(patch -> element j) for the elements the patch can see, sorted by element, no zeros.
  virtual std::vector<FormFactorEntry> row(int patch) const = 0;
  /// Rays traced so far (shadow rays, hemicube pixels), all threads together.
  virtual uint64_t rays_cast() const = 0;
  /// Segment visibility over the scene, for point lights and diagnostics.
  virtual const Visibility& visibility() const = 0;
  virtual FormFactorMethod method() const = 0;
};

/// The engine for `settings.method` over `hierarchy` (which must outlive it). Builds the
/// Embree BVH over the input polygons.
std::unique_ptr<FormFactorEngine> make_form_factor_engine(const meshing::Hierarchy& hierarchy,
                                                          const FormFactorSettings& settings);

}  // namespace rad::solver
