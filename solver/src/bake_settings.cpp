#include "rad/solver/bake_settings.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "rad/core/input_error.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

namespace {

std::string text(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// A value given (non-zero) must be finite and in its range: NaN used to fall back to the
// default silently (0 means "not given", and NaN > 0 is false).
void check_range(double v, double lo, double hi, const char* flag) {
  if (v == 0) return;
  if (!(v >= lo && v <= hi))
    throw core::InputError(flag, 0, "must be between " + text(lo) + " and " + text(hi) + ", got " + text(v));
}

void check_positive(double v, const char* flag) {
  if (v == 0) return;
  if (!(v > 0) || !std::isfinite(v)) throw core::InputError(flag, 0, "must be a positive finite number, got " + text(v));
}

void check_non_negative(double v, const char* flag) {
  if (!(v >= 0) || !std::isfinite(v)) throw core::InputError(flag, 0, "must be a finite number >= 0, got " + text(v));
}

}  // namespace

void check_request(const BakeRequest& a) {
  check_positive(a.patch_size, "--patch-size");
  check_positive(a.element_size, "--element-size");
  check_range(a.tolerance, meshing::kMinTolerance, meshing::kMaxTolerance, "--tolerance");
  check_range(a.ff_tolerance, 1e-9, 0.5, "--ff-tolerance");
  check_non_negative(a.max_seconds, "--max-seconds");
  check_non_negative(a.max_matrix_MiB, "--max-matrix-MiB");
  check_range(a.visibility_rays, 1, meshing::kMaxVisibilityRays, "--visibility-rays");
  check_range(a.max_iterations, 1, 2147483647.0, "--max-iterations");
  check_range(a.hemicube_resolution, 8, 4096, "--hemicube-res");
  if (a.threads < 0) throw core::InputError("--threads", 0, "must be >= 0, got " + std::to_string(a.threads));
}

meshing::MeshingOptions resolve_meshing(const meshing::Scene& scene, const BakeRequest& request) {
  check_request(request);
  meshing::MeshingOptions options;
  options.patch_size = request.patch_size;
  options.element_size = request.element_size;
  return meshing::resolve_options(scene, options);
}

SolverSettings resolve_solver(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                              const BakeRequest& a) {
  check_request(a);
  SolverSettings s;
  s.tolerance = a.tolerance > 0 ? a.tolerance : scene.settings.tolerance.value_or(s.tolerance);
  s.max_iterations = a.max_iterations > 0 ? a.max_iterations : scene.settings.max_iterations.value_or(s.max_iterations);
  s.form_factors.method = parse_form_factor_method(a.form_factors);
  if (a.hemicube_resolution > 0) s.form_factors.hemicube_resolution = a.hemicube_resolution;
  s.form_factors.hemicube_jitter = a.hemicube_jitter;
  s.form_factors.quadrature_tolerance = a.ff_tolerance;
  s.form_factors.visibility_rays =
      a.visibility_rays > 0 ? a.visibility_rays : scene.settings.visibility_rays.value_or(s.form_factors.visibility_rays);
  s.threads = a.threads;
  s.form_factors.seed = a.seed;
  if (!a.solver.empty()) s.solver = parse_solver_kind(a.solver);
  // The hierarchy's links are estimates by ray casting (pair_estimator.h): the hemicube
  // computes patch rows, which only the two-level solvers use.
  if (s.form_factors.method == FormFactorMethod::hemicube && s.solver == SolverKind::hierarchical) {
    if (!a.solver.empty())
      throw core::InputError("--form-factors hemicube", 0,
                             "the hierarchical solver casts rays for its links; the hemicube needs a two-level "
                             "solver (--solver gauss-seidel, progressive, jacobi or direct)");
    s.solver = SolverKind::gauss_seidel;
  }
  s.max_seconds = a.max_seconds;
  s.overshoot = a.overshoot;
  if (a.max_matrix_MiB > 0) s.max_matrix_MiB = a.max_matrix_MiB;
  s.form_factors.visibility = a.visibility == "auto" ? automatic_visibility(scene, hierarchy)
                                                     : parse_visibility_method(a.visibility);
  return s;
}

}  // namespace rad::solver
