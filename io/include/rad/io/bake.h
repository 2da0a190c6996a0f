#pragma once
// The whole bake as one call: validate -> resolve the request -> build the hierarchy ->
// solve (a default matrix solver over its budget falls back to progressive) -> the
// settings metadata. What `radiosity bake` does between loading the scene and writing
// the outputs, for the CLI, the Python module and tests alike.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "rad/io/baked_solution.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/bake_settings.h"
#include "rad/solver/grid.h"
#include "rad/solver/solve.h"

namespace rad::io {

/// What a bake needs beside the scene and the request. All optional.
struct BakeOptions {
  /// Recorded as the metadata's "scene" (bake_settings_metadata). Empty: scene.source made
  /// absolute and normal (what the CLI records for the path it was given).
  std::string scene_path;
  /// Set from another thread to stop the solve early (SolverSettings::cancel): the bake
  /// returns the current iterate, report.stop_reason "cancelled".
  const std::atomic<bool>* cancel = nullptr;
  /// The solver's progress (solver::solve), called from the solving thread.
  solver::ProgressCallback progress;
  /// Called once the hierarchy is built and the settings resolved, before the solve
  /// (the CLI's "meshed N polygons into ..." line).
  std::function<void(const meshing::Hierarchy&, const solver::SolverSettings&)> meshed;
  /// Called for each warning as it happens (the fallback to progressive); they are also
  /// kept in BakeResult::warnings.
  std::function<void(const std::string&)> warning;
};

struct BakeResult {
  meshing::Hierarchy hierarchy;
  /// The settings the solve ran with (solver = progressive after a fallback; cancel as given).
  solver::SolverSettings settings;
  solver::Solution solution;
  /// bake_settings_metadata of the run: the input of make_baked_solution.
  std::map<std::string, std::string> metadata;
  /// Warnings of the bake itself (not the scene's, which stay in Scene::warnings).
  std::vector<std::string> warnings;
  bool fell_back_to_progressive = false;
  double mesh_seconds = 0;   ///< resolve + build_hierarchy + resolve_solver
  double total_seconds = 0;  ///< the whole call
};

/// Bakes `scene` as `radiosity bake` does with the same flags: validate_scene (InputError
/// naming the file and line), resolve_meshing, build_hierarchy, resolve_solver, solve;
/// when the request names no solver and a matrix solver throws MatrixBudgetExceeded, the
/// solve is run again with progressive refinement (a warning says so). Exceptions of the
/// stages propagate unchanged: core::InputError for bad input, std::invalid_argument for
/// a bad request value, std::runtime_error for failures while working.
BakeResult bake(const meshing::Scene& scene, const solver::BakeRequest& request,
                const BakeOptions& options = {});

/// make_baked_solution of a bake: the display mesh, values and metadata a .vtp holds.
BakedSolution baked_solution(const meshing::Scene& scene, const BakeResult& result);

/// The per-surface CSV of `radiosity bake --surfaces`, byte for byte: the header
/// "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,H_r,H_g,H_b,illuminance_lx,
/// luminous_exitance_lm_m2,luminance_cd_m2", then one row per summary, the name as an RFC
/// 4180 field, numbers %.10g (area m^2, the rest W/m^2, 1, lx, lm/m^2, cd/m^2). Written
/// atomically; throws std::runtime_error when the file cannot be written.
void write_surfaces_csv(const std::filesystem::path& path, const std::vector<solver::SurfaceSummary>& rows);


/// One calculation grid of a bake: its values and statistics, and the files written.
struct GridOutput {
  std::string name;
  solver::GridResult result;
  double seconds = 0;    ///< its evaluation
  std::string csv, png;  ///< set by write_grid_outputs; png empty for a point-file grid
};

/// The photometric side of a bake: the per-channel fluxes as luminous flux (lm).
struct LuminousFlux {
  double lamps_lm = 0;     ///< what the point lights emit (cones and luminaire tables included)
  double emitted_lm = 0;   ///< emitted by or arriving directly at the surfaces (E A + direct)
  double absorbed_lm = 0;  ///< absorbed by the surfaces
};

/// What a bake measures after the solve: the luminous flux and every `[[grid]]` of the
/// scene (solver::evaluate_grid over one visibility structure), `threads` workers (0: all).
struct BakeMeasures {
  LuminousFlux flux;
  std::vector<GridOutput> grids;
};
BakeMeasures measure_bake(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                          const solver::Solution& solution, int threads = 0);

/// Writes each grid's CSV and (rectangles) PNG beside `output` (grid_output_path), atomically,
/// and records the paths in `measures`.
void write_grid_outputs(const meshing::Scene& scene, const std::filesystem::path& output, BakeMeasures& measures);

}  // namespace rad::io
