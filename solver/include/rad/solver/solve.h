#pragma once
// Hierarchy in -> per-element radiosity out.
#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/diagnostics.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

using meshing::Rgb;

/// How the system B_j = E_j + rho_j (E_direct_j + sum_p F_jp Bbar_p) is solved
/// (docs/performance.md, "Solvers: time to accuracy on the Cornell box", says how each
/// works and what it costs). All four read their rows from FormFactorEngine::row.
enum class SolverKind {
  progressive,   ///< Southwell shooting, rows computed lazily and cached within a budget
  gauss_seidel,  ///< on the stored sparse gather matrix, ambient (coarse) correction
  jacobi,        ///< same matrix, same correction, one simultaneous update per iteration
  direct,        ///< LU of the patch-level system: the reference for small scenes
  /// Links between patches (coarse: every element of the receiving patch gathers alike)
  /// refined to elements where the oracle asks, Gauss-Seidel over them, refine with the
  /// solved B, solve again (issue 13, first step; docs/conventions.md).
  hierarchical,
};

/// "progressive" / "gauss-seidel" / "jacobi" / "direct" / "hierarchical" <-> SolverKind (underscores are
/// accepted too). parse throws std::invalid_argument naming the choices.
SolverKind parse_solver_kind(const std::string& name);
std::string to_string(SolverKind kind);

/// The default solver: the hierarchy (issue 13), against the path-traced reference the
/// Cornell box's per-surface error 0.31% (worst 1.5-2.1% over seeds) in 0.93x the time of
/// Gauss-Seidel, the default before it (0.52%, worst 10.4%; docs/performance.md,
/// "Hierarchical radiosity"). Of the two-level solvers Gauss-Seidel is the fastest to
/// 1e-3 ("Solvers: time to accuracy on the Cornell box"); Jacobi is within 1-5% of it
/// where patch = element, and needs ~100x the sweeps on nearly bipartite scenes.
constexpr SolverKind kDefaultSolver = SolverKind::hierarchical;

/// Largest patch count the direct solver accepts (dense LU up to kDirectDenseMaxPatches,
/// sparse LU above, and then only while the patch system has at most 3e7 entries):
/// beyond it the factorisation's time and fill are not worth a reference.
constexpr int kDirectDenseMaxPatches = 3000;
constexpr int kDirectMaxPatches = 20000;

struct SolverSettings {
  SolverKind solver = kDefaultSolver;
  /// Stopping rule, the same meaning for every iterative solver: stop when the estimated
  /// relative error of B (power norm, sum_j A_j sum_c |B*_jc - B_jc| / sum_j A_j sum_c B_jc)
  /// is below tolerance / 2 (the element-wise error can exceed the mean; system.h,
  /// kStopSafety); progressive also needs unshot_fraction < tolerance. The
  /// estimate is the size of the last correction times q / (1 - q), q the observed
  /// contraction per iteration (solver/src/system.h), so the error of B, not the unshot
  /// fraction, meets the tolerance even at rho -> 1. Direct ignores it.
  double tolerance = 1e-3;
  int max_iterations = 100000;  ///< cap on patch shots (progressive) or sweeps (GS, Jacobi)
  double max_seconds = 0;       ///< wall-time budget of the whole solve; <= 0: none
  /// Set from another thread (a SIGINT handler) to stop early: the solve returns the
  /// current, valid iterate marked converged = false. Polled about every row / shot.
  const std::atomic<bool>* cancel = nullptr;
  /// Progressive only: shoot more than the unshot radiosity, by rho_p times the ambient
  /// estimate of what the patch will still receive (Feda and Purgathofer 1992). The patch
  /// is left with negative unshot radiosity (a debt), paid mostly by the light it then
  /// receives; debts are shot only when the light left is below 1/10 of the largest.
  bool overshoot = false;
  /// Memory for stored form-factor rows, MiB (8 bytes per entry: element index + float).
  /// Progressive caches rows in the order they are first shot while the total fits and
  /// recomputes the others at every use; GS and Jacobi need the whole matrix and refuse
  /// (std::runtime_error) when it does not fit.
  double max_matrix_MiB = 2048;
  /// The residual ||B - E - rho (E_direct + F B)|| in the history costs about one sweep
  /// (one shot per patch for progressive); it is computed every `residual_every` history
  /// rows (Jacobi gets it free every iteration) and always for the last row.
  int residual_every = 4;
  int threads = 0;              ///< 0: all cores
  FormFactorSettings form_factors;  ///< method, rays, resolution, seed
  /// Compute SolveReport::residual at the end. It needs the row of every patch with
  /// nonzero radiosity, including rows never shot (their cost is counted in
  /// form_factor_seconds); turn off for large bakes where that matters.
  bool compute_residual = true;
};

/// Thrown by the matrix solvers (Gauss-Seidel, Jacobi, direct) when the stored matrix
/// would exceed SolverSettings::max_matrix_MiB: the progressive solver, which recomputes
/// rows beyond its budget, can still do the bake.
class MatrixBudgetExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row of the convergence history, the same columns for every solver.
struct HistoryRow {
  int iteration = 0;  ///< shots (progressive), sweeps (GS, Jacobi), 1 for direct
  /// Progressive: sum |U| A / injected power. GS and Jacobi: the power of the last
  /// change, sum_j A_j sum_c |B_k - B_{k-1}| / injected power (row 0: the residual
  /// power). Direct: the residual power. (SolveReport::unshot_fraction of GS, Jacobi and
  /// direct is the signed residual power sum_j A_j sum_c (E + rho H - B)_jc / injected,
  /// which keeps the energy balance exact.)
  double unshot_fraction = 0;
  /// ||B - E - rho (E_direct + F B)|| / ||B|| (area-weighted L2); NaN where not computed.
  double residual = 0;
  double error_estimate = 0;  ///< estimated relative error of B (the stopping rule); NaN: none yet
  double elapsed_seconds = 0; ///< since the solve started (form factors included)
};

/// "iteration,unshot_fraction,residual,error_estimate,elapsed_seconds" and one line per
/// row (%.17g, NaN written as "nan").
std::string history_csv(const std::vector<HistoryRow>& history);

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
  /// mean of its elements. 0 when not computed (SolverSettings::compute_residual); NaN
  /// for a progressive solve stopped by `cancel` (Ctrl-C stops at once: the residual
  /// would need the row of every lit patch).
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
  SolverKind solver = kDefaultSolver;  ///< which solver produced this
  /// Why it stopped: "tolerance", "max_iterations", "max_seconds", "cancelled", "exact"
  /// (direct), "dark" (nothing to distribute).
  std::string stop_reason;
  double error_estimate = 0;        ///< estimated relative error of B at the end (see tolerance)
  uint64_t matrix_bytes = 0;        ///< bytes of stored rows / matrix at the end
  /// Raycast: the quadrature budget the form factors were computed to (the automatic one
  /// when FormFactorSettings::quadrature_tolerance is 0); 0 for the hemicube.
  double quadrature_tolerance = 0;
  std::vector<HistoryRow> history;  ///< convergence, same columns for every solver
  /// Hierarchical: links at the end, patch to patch (coarse), between nodes below a patch
  /// on at least one side (fine) and element to element, how many links were split
  /// (either side), the nodes of the patches' trees (leaves = elements), and whether
  /// refinement stopped at max_matrix_MiB. 0 / false for the other solvers.
  uint64_t links_coarse = 0;
  uint64_t links_fine = 0;
  uint64_t links_element = 0;
  uint64_t links_refined = 0;
  uint64_t nodes = 0;
  bool links_capped = false;
  /// Row sums and reciprocity of the rows the solve stored (progressive: the cached ones;
  /// matrix solvers: all), rays cast and rays per form-factor second.
  FormFactorDiagnostics form_factor_diagnostics;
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
  /// Matrix solvers, while their form-factor rows are computed (the long part of such a
  /// bake): rows done out of rows_total. rows_total = 0 once iterating.
  int rows_done = 0;
  int rows_total = 0;
};
using ProgressCallback = std::function<void(const Progress&)>;

/// Solves with settings.solver (kDefaultSolver unless set). Point lights are shot first (one shadow ray per element centroid
/// and light). Rows come from make_form_factor_engine(settings.form_factors).
/// Progressive: Southwell with substructuring (patches shoot to elements), rows cached
/// within settings.max_matrix_MiB. Gauss-Seidel / Jacobi: every row first, stored as an
/// element x patch gather matrix, then sweeps. Direct: LU of the patch-level system.
/// Stopped early (max_iterations, max_seconds, cancel) it returns the current iterate,
/// converged = false. The direct solver throws std::invalid_argument above
/// kDirectMaxPatches patches; GS and Jacobi throw std::runtime_error when the matrix is
/// over max_matrix_MiB.
/// Runs in a tbb::task_arena of settings.threads threads (0: TBB's default, all cores).
/// `progress` is called about every 0.25 s and once at the end; an exception it throws
/// aborts the solve and propagates.
/// Throws std::invalid_argument for an inconsistent scene/hierarchy pair.
Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const ProgressCallback& progress = {});

/// solve() with the rows from `engine` instead of make_form_factor_engine(settings): for
/// tests with exact form factors, or to share one engine between solves. settings.
/// form_factors is then only reported. Point lights use engine.visibility().
/// The hierarchical solver makes its own links from the geometry, settings.form_factors
/// and engine.visibility(): it reads no rows from `engine` (a table of exact rows is not
/// what it solves).
Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const FormFactorEngine& engine,
               const ProgressCallback& progress = {});

/// Per-surface summary of a solution, one entry per Scene::surfaces (a surface without
/// elements gets area 0 and zero means).
struct SurfaceSummary {
  std::string name;
  double area_m2 = 0;
  Rgb rho;       ///< area-weighted mean reflectance
  Rgb emission;  ///< area-weighted mean E, W/m^2
  Rgb radiosity; ///< area-weighted mean B, W/m^2
  Rgb irradiance; ///< area-weighted mean H, W/m^2 (hidden parts count 0, as for B)
  /// Photometric values of the means (core::photometric, docs/conventions.md "Photometry"):
  double illuminance_lx = 0;            ///< of `irradiance`, lx
  double luminous_exitance_lm_m2 = 0;   ///< of `radiosity`, lm/m^2
  double luminance_cd_m2 = 0;           ///< of radiosity / pi (Lambertian), cd/m^2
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
