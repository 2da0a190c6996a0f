// The bake pipeline in one call (rad/io/bake.h).
#include "rad/io/bake.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "rad/core/atomic_file.h"
#include "rad/core/csv.h"
#include "rad/core/format.h"
#include "rad/core/photometry.h"
#include "rad/io/grid_output.h"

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

  // A safety net under validate_scene's bounds: a non-finite radiosity is never written
  // or reported as converged.
  for (std::size_t j = 0; j < result.solution.radiosity.size(); ++j) {
    const core::Rgb& b = result.solution.radiosity[j];
    if (!std::isfinite(b.r) || !std::isfinite(b.g) || !std::isfinite(b.b))
      throw std::runtime_error("the solve overflowed: element " + std::to_string(j) +
                               " has a non-finite radiosity (emission or light power too large?)");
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

void write_surfaces_csv(const std::filesystem::path& path, const std::vector<solver::SurfaceSummary>& rows) {
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    // The first eleven columns are the original ones (tests and the bench read them by
    // name); irradiance and the photometric values follow (docs/conventions.md, "Photometry").
    out << "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,H_r,H_g,H_b,illuminance_lx,"
           "luminous_exitance_lm_m2,luminance_cd_m2\n";
    for (const auto& r : rows) {
      out << core::csv_field(r.name) << ',' << core::format_g(r.area_m2, 10);
      for (const auto* c : {&r.rho, &r.emission, &r.radiosity, &r.irradiance})
        out << ',' << core::format_g(c->r, 10) << ',' << core::format_g(c->g, 10) << ',' << core::format_g(c->b, 10);
      out << ',' << core::format_g(r.illuminance_lx, 10) << ',' << core::format_g(r.luminous_exitance_lm_m2, 10)
          << ',' << core::format_g(r.luminance_cd_m2, 10) << '\n';
    }
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

BakeMeasures measure_bake(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                          const solver::Solution& solution, int threads) {
  using Clock = std::chrono::steady_clock;
  BakeMeasures m;
  const solver::Visibility vis(hierarchy);
  const solver::ChannelFlux flux = solver::channel_flux(scene, hierarchy, solution, vis);
  m.flux.emitted_lm = core::photometric(flux.emitted);
  m.flux.absorbed_lm = core::photometric(flux.absorbed);
  for (const meshing::PointLight& l : scene.lights) m.flux.lamps_lm += core::photometric(solver::light_flux(l));
  solver::GridSettings gopt;
  gopt.threads = threads;
  for (const meshing::CalculationGrid& g : scene.grids) {
    const auto t = Clock::now();
    GridOutput out;
    out.name = g.name;
    out.result = solver::evaluate_grid(scene, hierarchy, solution, g, vis, gopt);
    out.seconds = std::chrono::duration<double>(Clock::now() - t).count();
    m.grids.push_back(std::move(out));
  }
  return m;
}

void write_grid_outputs(const meshing::Scene& scene, const std::filesystem::path& output, BakeMeasures& measures) {
  for (size_t i = 0; i < measures.grids.size() && i < scene.grids.size(); ++i) {
    const meshing::CalculationGrid& g = scene.grids[i];
    GridOutput& o = measures.grids[i];
    o.csv = grid_output_path(output, g.name, ".csv").string();
    write_grid_csv(o.csv, g, o.result, scene.unit);
    if (g.columns > 0 && g.rows > 0) {
      o.png = grid_output_path(output, g.name, ".png").string();
      write_grid_png(o.png, g, o.result);
    }
  }
}

}  // namespace rad::io
