#include "rad/solver/bake_settings.h"

#include "rad/core/input_error.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

meshing::MeshingOptions resolve_meshing(const meshing::Scene& scene, const BakeRequest& request) {
  meshing::MeshingOptions options;
  options.patch_size = request.patch_size;
  options.element_size = request.element_size;
  return meshing::resolve_options(scene, options);
}

SolverSettings resolve_solver(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                              const BakeRequest& a) {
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
