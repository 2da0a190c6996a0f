// The bake pipeline in one call (rad/io/bake.h).
#include "rad/io/bake.h"

#include <chrono>
#include <filesystem>

namespace rad::io {

BakeResult bake(const meshing::Scene& scene, const solver::BakeRequest& request, const BakeOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  meshing::validate_scene(scene);

  BakeResult result;
  // Flags override the scene file, which overrides the built-in defaults (bake_settings.h).
  const meshing::MeshingOptions mopt = solver::resolve_meshing(scene, request);
  result.hierarchy = meshing::build_hierarchy(scene, mopt);
  result.settings = solver::resolve_solver(scene, result.hierarchy, request);
  result.settings.cancel = options.cancel;
  result.mesh_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (options.meshed) options.meshed(result.hierarchy, result.settings);

  try {
    result.solution = solver::solve(scene, result.hierarchy, result.settings, options.progress);
  } catch (const solver::MatrixBudgetExceeded& e) {
    // A two-level solver picked by default needs the whole matrix; a scene too big for it
    // is still bakeable by progressive refinement, which recomputes the rows it cannot
    // keep. An explicit solver is the user's choice: respect it.
    if (!request.solver.empty()) throw;
    result.warnings.push_back(e.what());
    result.warnings.push_back("falling back to --solver progressive");
    if (options.warning) {
      for (const auto& w : result.warnings) options.warning(w);
    }
    result.fell_back_to_progressive = true;
    result.settings.solver = solver::SolverKind::progressive;
    result.solution = solver::solve(scene, result.hierarchy, result.settings, options.progress);
  }

  std::string path = options.scene_path;
  if (path.empty() && !scene.source.empty()) {
    path = std::filesystem::absolute(scene.source).lexically_normal().string();
  }
  result.metadata = bake_settings_metadata(path, scene, result.hierarchy, result.settings);
  result.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

BakedSolution baked_solution(const meshing::Scene& scene, const BakeResult& result) {
  return make_baked_solution(scene, result.hierarchy, result.solution, result.metadata);
}

}  // namespace rad::io
