#pragma once
// Hierarchy in -> per-element radiosity out.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

using meshing::Rgb;

struct SolverSettings {
  double tolerance = 1e-3;      ///< stop when unshot power / injected power < tolerance
  int max_iterations = 100000;  ///< cap on patch shots
  int threads = 0;              ///< 0: all cores
  FormFactorSettings form_factors;  ///< method, rays, resolution, seed
  /// Compute SolveReport::residual at the end. It needs the row of every patch with
  /// nonzero radiosity, including rows never shot (their cost is counted in
  /// form_factor_seconds); turn off for large bakes where that matters.
  bool compute_residual = true;
};

/// What a bake cost and how close it got. All powers in W (areas converted with
/// Scene::meters_per_unit), times in seconds. Energy balance, exact up to rounding at any
/// point of the iteration (docs/conventions.md):
///   emitted_power = absorbed_power + unshot_fraction * injected_power + escaped_power.
struct SolveReport {
  int input_polygons = 0;
  int patches = 0;
  int elements = 0;
  uint64_t rays_cast = 0;
  uint64_t form_factors_stored = 0;  ///< nonzero (patch, element) pairs
  double form_factor_seconds = 0;    ///< time inside patch_row (rows shot and residual rows)
  double solve_seconds = 0;          ///< everything else: BVH build, point lights, shooting, report
  int iterations = 0;                ///< patch shots
  double unshot_fraction = 0;        ///< unshot power / injected power at the end
  /// ||B - E - rho (E_direct + F B)|| / ||B||, area-weighted L2 over elements and the 3
  /// channels, F_jp = A_p F_pj / A_j from the cached rows, B of a patch = area-weighted
  /// mean of its elements. 0 when not computed (SolverSettings::compute_residual).
  double residual = 0;
  bool converged = false;
  /// Sum over channels of E A plus the point-light power reaching surfaces (E_direct A).
  double emitted_power = 0;
  double absorbed_power = 0;         ///< sum over channels of (1-rho) H A
  double tolerance = 0;
  /// Power that enters the surface-to-surface exchange, the denominator of
  /// unshot_fraction: sum over channels of (E + rho E_direct) A.
  double injected_power = 0;
  /// Power shot that no element received: sum over shots of dB_p A_p (1 - sum_j F_pj).
  /// Light leaving an open scene; in a closed one, the quadrature error of the row sums
  /// (either sign, O(h^2) in the element size, typically below 1% of emitted_power).
  double escaped_power = 0;
  /// Wall time of the residual alone (its rows count in form_factor_seconds, the rest in
  /// solve_seconds): what a bake with compute_residual = false would save.
  double residual_seconds = 0;
};

struct Solution {
  std::vector<Rgb> radiosity;   ///< B per element, W/m^2
  std::vector<Rgb> irradiance;  ///< H per element (incident), W/m^2
  /// Unshot radiosity per element, W/m^2, what the iteration left undistributed: the
  /// input of ambient_term() for displaying an unconverged solution.
  std::vector<Rgb> unshot;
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
/// Point lights are shot first (one shadow ray per element centroid and light). Form
/// factors are ray-cast with Embree: the analytic point-to-polygon factor from each
/// element to the shooting patch, times a visibility fraction from shadow rays. Rows are
/// cached sparse for reshooting.
/// Runs in a tbb::task_arena of settings.threads threads (0: TBB's default, all cores).
/// `progress` is called about every 0.25 s and once at the end; an exception it throws
/// aborts the solve and propagates.
/// Throws std::invalid_argument for an inconsistent scene/hierarchy pair.
Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const ProgressCallback& progress = {});

/// Per-surface summary of a solution, one entry per Scene::surfaces (a surface without
/// elements gets area 0 and zero means).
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

/// The "ambient" term of progressive refinement for intermediate display (Cohen, Chen,
/// Wallace, Greenberg 1988): B_display = B + rho * ambient, with per channel
///   ambient = (sum_i U_i A_i / sum_i A_i) / (1 - rho_avg),  rho_avg = sum_i rho_i A_i / sum_i A_i,
/// U_i the unshot radiosity of element i (Solution::unshot, one per element). W/m^2.
Rgb ambient_term(const meshing::Hierarchy& hierarchy, const meshing::Scene& scene,
                 const std::vector<Rgb>& unshot);

}  // namespace rad::solver
