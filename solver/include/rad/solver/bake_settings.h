#pragma once
// What a user asked a bake for (flags, or a script's arguments) -> the settings the stages
// run with: flags override the scene file, which overrides the stages' defaults. One place,
// so the CLI, the bench and a script resolve a request the same way.
#include <cstdint>
#include <string>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"

namespace rad::solver {

/// A bake request. Zero / empty means "not given": the scene file's value, else the default.
struct BakeRequest {
  double patch_size = 0;       ///< scene units
  double element_size = 0;     ///< scene units
  double tolerance = 0;
  int max_iterations = 0;
  int visibility_rays = 0;
  double ff_tolerance = 0;     ///< 0: automatic
  std::string visibility = "auto";        ///< auto | exact | rays
  std::string form_factors = "raycast";   ///< raycast | hemicube
  std::string solver;                     ///< empty: kDefaultSolver (the hemicube's: gauss-seidel)
  int hemicube_resolution = 0;
  bool hemicube_jitter = false;
  int threads = 0;
  std::uint64_t seed = 1;
  double max_seconds = 0;
  bool overshoot = false;
  double max_matrix_MiB = 0;   ///< 0: the solver's default
};

/// Throws core::InputError naming the flag ("--tolerance: must be between 1e-12 and 1, got
/// nan") for a value given (non-zero) that is not finite or outside its range: NaN and
/// infinities never fall back to a default. resolve_meshing and resolve_solver call it.
void check_request(const BakeRequest& request);

/// The meshing sizes for `request` on `scene` (meshing::resolve_options applied).
meshing::MeshingOptions resolve_meshing(const meshing::Scene& scene, const BakeRequest& request);

/// The solver settings for `request` on `scene` meshed as `hierarchy` (visibility `auto`
/// decided by automatic_visibility). Throws core::InputError naming the flag for a
/// request that cannot be met (--solver hierarchical with --form-factors hemicube), and
/// std::invalid_argument (from the parse_* functions) for an unknown name.
SolverSettings resolve_solver(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                              const BakeRequest& request);

}  // namespace rad::solver
