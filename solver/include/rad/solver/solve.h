#pragma once
// Hierarchy in -> per-element radiosity out.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"

namespace rad::solver {

using meshing::Rgb;

struct SolverSettings {
  double tolerance = 1e-3;      ///< stop when unshot power / injected power < tolerance
  int max_iterations = 100000;  ///< cap on patch shots
  int visibility_rays = 16;     ///< shadow rays per (patch, element) pair, at most
  int threads = 0;              ///< 0: all cores
  uint64_t seed = 1;            ///< sample pattern seed (results are reproducible)
};

/// What a bake cost and how close it got. All powers in W, times in seconds.
struct SolveReport {
  int input_polygons = 0;
  int patches = 0;
  int elements = 0;
  uint64_t rays_cast = 0;
  uint64_t form_factors_stored = 0;  ///< nonzero (patch, element) pairs
  double form_factor_seconds = 0;
  double solve_seconds = 0;
  int iterations = 0;                ///< patch shots
  double unshot_fraction = 0;        ///< unshot power / injected power at the end
  double residual = 0;               ///< ||B - E - rho F B|| / ||B||, area-weighted L2
  bool converged = false;
  double emitted_power = 0;          ///< sum over channels of E*A plus point-light power reaching surfaces
  double absorbed_power = 0;         ///< sum over channels of (1-rho) H A
  double tolerance = 0;
};

struct Solution {
  std::vector<Rgb> radiosity;   ///< B per element, W/m^2
  std::vector<Rgb> irradiance;  ///< H per element (incident), W/m^2
  SolveReport report;
};

/// Progress of a long solve, called from the solving thread now and then.
struct Progress {
  int iteration = 0;
  double unshot_fraction = 1;
  uint64_t rays_cast = 0;
  double elapsed_seconds = 0;
};
using ProgressCallback = std::function<void(const Progress&)>;

/// Progressive refinement (Southwell, with substructuring: patches shoot to elements).
/// Point lights are shot first. Form factors are ray-cast with Embree: the analytic
/// point-to-polygon factor from each element to the shooting patch, times a
/// visibility fraction from shadow rays. Rows are cached sparse for reshooting.
Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const ProgressCallback& progress = {});

/// Per-surface summary of a solution, one entry per Scene::surfaces.
struct SurfaceSummary {
  std::string name;
  double area_m2 = 0;
  Rgb rho;       ///< area-weighted mean reflectance
  Rgb emission;  ///< area-weighted mean E, W/m^2
  Rgb radiosity; ///< area-weighted mean B, W/m^2
};
std::vector<SurfaceSummary> summarize_surfaces(const meshing::Scene& scene,
                                               const meshing::Hierarchy& hierarchy,
                                               const Solution& solution);

/// The "ambient" term of progressive refinement for intermediate display:
/// B_display = B + rho * ambient (ambient from the unshot power). Exposed for viewers.
Rgb ambient_term(const meshing::Hierarchy& hierarchy, const meshing::Scene& scene,
                 const std::vector<Rgb>& unshot);

}  // namespace rad::solver
