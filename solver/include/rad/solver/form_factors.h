#pragma once
// One interface for every way of computing form factors: the solvers ask an engine for
// the row F(patch -> element j) of a patch and never know how it was made.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factor.h"

namespace rad::solver {

enum class FormFactorMethod {
  raycast,   ///< analytic point-to-polygon x shadow-ray visibility (patch_row)
  hemicube,  ///< hemicube at each patch, its pixels traced with Embree
};

/// "exact" / "rays" <-> VisibilityMethod. parse throws std::invalid_argument.
VisibilityMethod parse_visibility_method(const std::string& name);
std::string to_string(VisibilityMethod method);

/// The visibility method `auto` picks: exact when the area-weighted mean reflectance
/// (largest channel) of the scene's elements is at least kExactVisibilityReflectance,
/// rays otherwise. The solution amplifies a row-sum error by about 1 / (1 - rho): rays
/// leave rows ~1e-4 off where pairs are partly hidden, harmless below rho = 0.9 (the mesh
/// dominates there: the Cornell box is 0.99% off the reference with exact and 1.01% with
/// rays, for many times the form-factor time), the largest error above
/// (docs/performance.md).
constexpr double kExactVisibilityReflectance = 0.9;
VisibilityMethod automatic_visibility(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy);

/// "raycast" / "hemicube" <-> FormFactorMethod. parse throws std::invalid_argument.
FormFactorMethod parse_form_factor_method(const std::string& name);
std::string to_string(FormFactorMethod method);

struct FormFactorSettings {
  FormFactorMethod method = FormFactorMethod::raycast;
  int visibility_rays = 16;      ///< raycast: shadow rays per ray pair; <= 0: unoccluded
  /// raycast: how pairs that something may block get their visibility (patch_row). The
  /// library's default is the fast one; `bake` picks by automatic_visibility(),
  /// `viewfactors` uses rays unless asked.
  VisibilityMethod visibility = VisibilityMethod::rays;
  int hemicube_resolution = 256; ///< hemicube: pixels along the top face's edge
  bool hemicube_jitter = false;  ///< hemicube: jitter each pixel's ray within the pixel
  uint64_t seed = 1;             ///< sample patterns (results are reproducible)
  /// raycast: relative error budget of the receiver quadrature per (patch, element) pair
  /// or link; 0: automatic. The rows' automatic budget is kDefaultQuadratureTolerance,
  /// which makes the kernel exact next to any mesh error (what `viewfactors` uses); the
  /// hierarchy's follows the tolerance (link_quadrature_tolerance, docs/conventions.md).
  double quadrature_tolerance = 0;
};

/// The rows' quadrature budget when FormFactorSettings::quadrature_tolerance is 0.
constexpr double kDefaultQuadratureTolerance = 1e-5;
/// The rows' budget: the one asked for, else kDefaultQuadratureTolerance.
inline double row_quadrature_tolerance(const FormFactorSettings& s) {
  return s.quadrature_tolerance > 0 ? s.quadrature_tolerance : kDefaultQuadratureTolerance;
}
/// The hierarchy's automatic budget: this share of tolerance x (1 - mean reflectance),
/// at most kMaxLinkQuadratureTolerance (docs/conventions.md, "Hierarchical solver").
constexpr double kLinkQuadratureShare = 0.1;
constexpr double kMaxLinkQuadratureTolerance = 1e-3;

/// Computes patch rows. row() is thread-safe: solvers may ask for several rows at once.
class FormFactorEngine {
 public:
  virtual ~FormFactorEngine() = default;
  /// F(patch -> element j) for the elements the patch can see, sorted by element, no zeros.
  virtual std::vector<FormFactorEntry> row(int patch) const = 0;
  /// Rays traced so far (shadow rays, hemicube pixels), all threads together.
  virtual uint64_t rays_cast() const = 0;
  /// What the rows computed so far did about visibility (raycast; zeros otherwise):
  /// pairs by kind, summed, and in max_row_bound the largest bound over rows of
  /// exact_bound + 3 sqrt(ray_variance).
  virtual RowVisibilityStats visibility_stats() const { return {}; }
  /// Segment visibility over the scene, for point lights and diagnostics.
  virtual const Visibility& visibility() const = 0;
  virtual FormFactorMethod method() const = 0;
};

/// The engine for `settings.method` over `hierarchy` (which must outlive it). Builds the
/// Embree BVH over the input polygons.
std::unique_ptr<FormFactorEngine> make_form_factor_engine(const meshing::Hierarchy& hierarchy,
                                                          const FormFactorSettings& settings);

}  // namespace rad::solver
