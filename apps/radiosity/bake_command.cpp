// `radiosity bake`: scene -> meshing -> form factors -> solve -> .vtp (and the surface CSV,
// the history), with progress on stderr and a summary of cost and accuracy on stdout (or
// a JSON document with --json).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/core/path.h"
#include "rad/core/photometry.h"
#include "rad/core/input_error.h"
#include "rad/io/bake.h"
#include "rad/io/baked_solution.h"
#include "rad/io/grid_output.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/bake_settings.h"
#include "rad/solver/grid.h"
#include "rad/solver/solve.h"

namespace fs = std::filesystem;

namespace {

std::string fmt_double(double v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// The summary's visibility line: how the pairs got their visibility, and the bound.
std::string visibility_line(const rad::solver::RowVisibilityStats& v) {
  const std::string counts = rad::app::visibility_counts(v);
  return counts.empty() ? "" : "  visibility        " + counts + "\n";
}




bool stderr_is_tty() { return ::isatty(fileno(stderr)) != 0; }

std::string format_seconds(double s) {
  if (s < 1) return fmt_double(s * 1000, 3) + " ms";
  if (s < 120) return fmt_double(s, 3) + " s";
  return fmt_double(s / 60, 3) + " min";
}

struct BakeArgs {
  std::string scene;
  std::string output;
  std::string surfaces_csv;
  std::string unit;  // --unit: empty = not given ("m" for a bare mesh)
  rad::solver::BakeRequest request;
  bool quiet = false;
  bool json = false;         // --json: a JSON summary on stdout instead of the text
  std::string history_csv;   // --history: per-iteration convergence as CSV
};

nlohmann::json rgb_json(const rad::meshing::Rgb& c) { return {c.r, c.g, c.b}; }

// "Emin 123.4 lx, Eavg ..., Emax ..., U0 0.61, Emin/Emax 0.42 over N points"
std::string grid_stats_text(const rad::solver::GridStatistics& s) {
  return "Emin " + fmt_double(s.min_lx, 5) + " lx, Eavg " + fmt_double(s.avg_lx, 5) + " lx, Emax " +
         fmt_double(s.max_lx, 5) + " lx, U0 " + fmt_double(s.u0, 3) + ", Emin/Emax " + fmt_double(s.min_over_max, 3) +
         " over " + std::to_string(s.points) + " points";
}

// The --json summary: the same numbers as the text one, keys named as in the .vtp's
// report (docs/conventions.md, "Bake summary").
std::string bake_json(const BakeArgs& a, const rad::meshing::Scene& scene, const rad::meshing::Hierarchy& hierarchy,
                      const rad::solver::Solution& solution, const fs::path& out, double load_mesh_seconds,
                      double write_seconds, double total_seconds, int exit_code,
                      const std::vector<rad::io::GridOutput>& grids, const rad::io::LuminousFlux& photometry) {
  const auto& r = solution.report;
  const double unshot_power = r.unshot_fraction * r.injected_power;
  nlohmann::json j;
  j["command"] = "bake";
  j["scene"] = a.scene;
  j["output"] = out.string();
  if (!a.surfaces_csv.empty()) j["surfaces_csv"] = a.surfaces_csv;
  j["exit_code"] = exit_code;
  j["converged"] = r.converged;
  j["stop_reason"] = r.stop_reason;
  j["solver"] = rad::solver::to_string(r.solver);
  j["unit"] = scene.unit;
  j["quantities"] = rad::core::to_string(scene.quantities);
  j["patch_size"] = hierarchy.options.patch_size;
  j["element_size"] = hierarchy.options.element_size;
  j["input_polygons"] = r.input_polygons;
  j["patches"] = r.patches;
  j["elements"] = r.elements;
  j["links"] = {{"coarse", r.links_coarse}, {"fine", r.links_fine}, {"element", r.links_element},
                {"refined", r.links_refined}, {"nodes", r.nodes}, {"capped", r.links_capped}};
  j["form_factors_stored"] = r.form_factors_stored;
  j["matrix_bytes"] = r.matrix_bytes;
  j["rays_cast"] = r.rays_cast;
  j["iterations"] = r.iterations;
  j["tolerance"] = r.tolerance;
  j["error_estimate"] = r.error_estimate;
  j["unshot_fraction"] = r.unshot_fraction;
  j["residual"] = r.residual;
  j["seconds"] = {{"load_mesh", load_mesh_seconds}, {"form_factors", r.form_factor_seconds},
                  {"solve", r.solve_seconds}, {"write", write_seconds}, {"total", total_seconds}};
  j["energy_W_summed_over_channels"] = {{"emitted", r.emitted_power}, {"absorbed", r.absorbed_power},
                                        {"escaped", r.escaped_power}, {"unshot", unshot_power}};
  j["luminous_flux_lm"] = {{"lamps", photometry.lamps_lm}, {"emitted", photometry.emitted_lm},
                           {"absorbed", photometry.absorbed_lm}};
  nlohmann::json surfaces = nlohmann::json::array();
  for (const auto& s : rad::solver::summarize_surfaces(scene, hierarchy, solution))
    surfaces.push_back({{"name", s.name}, {"area_m2", s.area_m2}, {"reflectance", rgb_json(s.rho)},
                        {"emission_W_m2", rgb_json(s.emission)}, {"radiosity_W_m2", rgb_json(s.radiosity)},
                        {"irradiance_W_m2", rgb_json(s.irradiance)}, {"illuminance_lx", s.illuminance_lx},
                        {"luminous_exitance_lm_m2", s.luminous_exitance_lm_m2},
                        {"luminance_cd_m2", s.luminance_cd_m2}});
  j["surfaces"] = surfaces;
  nlohmann::json gj = nlohmann::json::array();
  for (const rad::io::GridOutput& g : grids) {
    nlohmann::json e = {{"name", g.name}, {"csv", g.csv}, {"points", g.result.statistics.points},
                        {"Emin_lx", g.result.statistics.min_lx}, {"Eavg_lx", g.result.statistics.avg_lx}, {"Emax_lx", g.result.statistics.max_lx},
                        {"U0", g.result.statistics.u0}, {"Emin_over_Emax", g.result.statistics.min_over_max},
                        {"elements_by_rays", g.result.ray_gathered}, {"seconds", g.seconds}};
    if (!g.png.empty()) e["png"] = g.png;
    gj.push_back(e);
  }
  j["grids"] = gj;
  j["warnings"] = scene.warnings;
  return j.dump(2);
}

// Ctrl-C during a bake (rad::app::cancel_flag): the first stops the solve, which returns
// its current iterate (written, marked not converged, exit 130); a second one kills the
// process.

int run_bake(const BakeArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  // An output path that cannot be written (a FIFO, a device, a folder) is refused before
  // the work, not after it.
  for (const std::string& p : {a.output, a.surfaces_csv, a.history_csv})
    if (!p.empty()) rad::core::atomic_target(p);
  // A .toml gives its own unit: a --unit beside it would be ignored, so it is refused.
  if (!a.unit.empty() && rad::core::lower_extension(a.scene) == ".toml")
    throw rad::core::InputError("--unit", 0,
                                "applies to a bare .obj/.gltf/.glb scene; '" + a.scene +
                                    "' is a .toml, which gives its own 'unit'");
  rad::meshing::Scene scene = rad::meshing::load_scene(a.scene, a.unit.empty() ? "m" : a.unit);
  rad::meshing::validate_scene(scene);
  for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  const double load_seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  // The pipeline is io::bake's (flags over the scene file over the defaults); the CLI
  // adds the progress lines, Ctrl-C and the files.
  rad::solver::SolverSettings sopt;  // as resolved, for the progress lines
  rad::io::BakeOptions bopt;
  bopt.scene_path = fs::absolute(a.scene).lexically_normal().string();
  bopt.cancel = &rad::app::cancel_flag();
  const bool tty = stderr_is_tty();
  double last_print = -1e9;
  double iteration_start = -1;
  auto progress = [&](const rad::solver::Progress& p) {
    if (a.quiet || a.json) return;
    // On a terminal one line is rewritten in place; in a log, a line every 2 s at most.
    if (!tty && p.elapsed_seconds - last_print < 2.0) return;
    last_print = p.elapsed_seconds;
    // Unshot energy falls roughly geometrically from the start of the iteration (after a
    // matrix solver's rows); extrapolate the time to the tolerance from there.
    if (p.rows_total == 0 && iteration_start < 0) iteration_start = p.elapsed_seconds;
    const double iterating = p.elapsed_seconds - std::max(0.0, iteration_start);
    std::string eta;
    if (p.rows_total == 0 && p.unshot_fraction > sopt.tolerance && p.unshot_fraction < 1 && iterating > 0.5) {
      const double rate = -std::log(p.unshot_fraction) / iterating;
      if (rate > 0) eta = ", ~" + format_seconds(std::log(p.unshot_fraction / sopt.tolerance) / rate) + " left";
    }
    std::ostringstream line;
    if (p.rows_total > 0) {
      // Computing the matrix: the rows take about equally long, so the rest is linear.
      line << "  form factors  row " << p.rows_done << "/" << p.rows_total << "  rays " << p.rays_cast << "  "
           << format_seconds(p.elapsed_seconds);
      if (p.rows_done > 0) {
        line << ", ~" << format_seconds(p.elapsed_seconds * (p.rows_total - p.rows_done) / p.rows_done)
             << " left";
      }
      if (tty) {
        std::cerr << "\r" << line.str() << "\033[K" << std::flush;
      } else {
        std::cerr << line.str() << "\n";
      }
      return;
    }
    line << (sopt.solver == rad::solver::SolverKind::progressive ? "  shot " : "  sweep ") << p.iteration
         << "  unshot " << fmt_double(p.unshot_fraction, 3) << "  rays "
         << p.rays_cast << "  " << format_seconds(p.elapsed_seconds) << eta;
    if (tty) {
      std::cerr << "\r" << line.str() << "\033[K" << std::flush;
    } else {
      std::cerr << line.str() << "\n";
    }
  };
  bopt.progress = progress;
  bopt.meshed = [&](const rad::meshing::Hierarchy& h, const rad::solver::SolverSettings& settings) {
    sopt = settings;
    if (a.quiet) return;
    std::cerr << "meshed " << scene.polygons.size() << " polygons into " << h.patches.size() << " patches and "
              << h.elements.size() << " elements (patch " << fmt_double(h.options.patch_size) << " " << scene.unit
              << ", element " << fmt_double(h.options.element_size) << " " << scene.unit << ")\n";
  };
  bopt.warning = [&](const std::string& w) {
    if (tty && !a.quiet) std::cerr << "\n";
    std::cerr << "warning: " << w << "\n";
  };
  std::optional<rad::app::CancelScope> cancel_scope;
  cancel_scope.emplace();
  const rad::io::BakeResult baked_run = rad::io::bake(scene, a.request, bopt);
  cancel_scope.reset();
  if (tty && !a.quiet) std::cerr << "\n";
  sopt = baked_run.settings;
  const rad::meshing::Hierarchy& hierarchy = baked_run.hierarchy;
  const rad::solver::Solution& solution = baked_run.solution;
  const double mesh_seconds = baked_run.mesh_seconds;
  const auto& r = solution.report;

  const auto t2 = Clock::now();
  const rad::io::BakedSolution baked = rad::io::baked_solution(scene, baked_run);
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  rad::io::write_solution(baked, out);
  if (!a.surfaces_csv.empty()) {
    fs::path csv(a.surfaces_csv);
    if (!csv.parent_path().empty()) fs::create_directories(csv.parent_path());
    rad::io::write_surfaces_csv(csv, rad::solver::summarize_surfaces(scene, hierarchy, solution));
  }
  if (!a.history_csv.empty()) {
    fs::path hist(a.history_csv);
    if (!hist.parent_path().empty()) fs::create_directories(hist.parent_path());
    rad::core::write_atomically(hist, [&](const fs::path& tmp) {
      std::ofstream h(tmp);
      h << rad::solver::history_csv(r.history);
      h.close();
      if (!h) throw std::runtime_error(hist.string() + ": write failed");
    });
  }
  // Calculation grids and the luminous flux, then the grids' files.
  rad::io::BakeMeasures measures = rad::io::measure_bake(scene, hierarchy, solution, a.request.threads);
  rad::io::write_grid_outputs(scene, out, measures);
  const rad::io::LuminousFlux& photometry = measures.flux;
  const std::vector<rad::io::GridOutput>& grid_reports = measures.grids;
  const double write_seconds = std::chrono::duration<double>(Clock::now() - t2).count();
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();

  const double unshot_power = r.unshot_fraction * r.injected_power;
  const double balance = r.emitted_power > 0
                             ? (r.emitted_power - r.absorbed_power - r.escaped_power - unshot_power) / r.emitted_power
                             : 0.0;
  // The photometric lines: first in a photometric scene, after the energy line otherwise.
  const bool photometric = scene.quantities == rad::core::QuantitySystem::photometric;
  std::ostringstream photo;
  photo << "  quantities        " << rad::core::to_string(scene.quantities)
        << " (lm = 683 x CIE Y of the three channels' W)\n"
        << "  luminous flux     lamps " << fmt_double(photometry.lamps_lm, 6) << " lm; on the surfaces: emitted "
        << fmt_double(photometry.emitted_lm, 6) << " lm, absorbed " << fmt_double(photometry.absorbed_lm, 6)
        << " lm\n";
  for (const rad::io::GridOutput& g : grid_reports)
    photo << "  grid " << g.name << std::string(g.name.size() < 13 ? 13 - g.name.size() : 1, ' ')
          << grid_stats_text(g.result.statistics) << " (" << format_seconds(g.seconds) << ")\n";
  std::ostringstream summary;
  summary << "bake summary: " << a.scene << "\n" << (photometric ? photo.str() : std::string())
            << "  input polygons    " << r.input_polygons << "\n"
            << "  patches           " << r.patches << "\n"
            << "  elements          " << r.elements << "\n"
            << rad::app::hidden_line(scene, hierarchy)
            << (r.solver == rad::solver::SolverKind::hierarchical
                    ? "  links             " + std::to_string(r.links_coarse) + " patch -> patch, " +
                          std::to_string(r.links_fine) + " below a patch on one side or both, " +
                          std::to_string(r.links_element) + " element -> element (" +
                          std::to_string(r.links_refined) + " split; " + std::to_string(r.nodes) + " nodes" +
                          (r.links_capped ? "; refinement stopped at --max-matrix-MiB" : "") + "), " +
                          std::to_string(r.matrix_bytes) + " bytes\n"
                    : std::string())
            << "  form factors      " << r.form_factors_stored << " stored ("
            << (r.solver == rad::solver::SolverKind::hierarchical ? "links" : "patch -> element") << ", "
            << r.form_factor_diagnostics.bytes_per_form_factor << " bytes each), "
            << rad::solver::to_string(sopt.form_factors.method)
            << (sopt.form_factors.method == rad::solver::FormFactorMethod::raycast
                    ? " (visibility " + rad::solver::to_string(sopt.form_factors.visibility) +
                          (a.request.visibility == "auto" ? ", auto" : "") + ")"
                    : std::string())
            << "\n"
            << "  rays cast         " << r.rays_cast << " ("
            << fmt_double(r.form_factor_diagnostics.rays_per_second / 1e6, 3) << " M rays/s)\n"
            << visibility_line(r.form_factor_diagnostics.visibility)
            << "  row sums          max " << fmt_double(r.form_factor_diagnostics.max_row_sum, 6)
            << ", deviation from 1: max " << fmt_double(r.form_factor_diagnostics.max_row_sum_deviation, 3)
            << " mean " << fmt_double(r.form_factor_diagnostics.mean_row_sum_deviation, 3)
            << " (1 in a closed scene)\n"
            << (r.form_factor_diagnostics.reciprocity_pairs > 0 || r.solver != rad::solver::SolverKind::hierarchical
                    ? "  reciprocity       max |A_i F_ij - A_j F_ji| / max = " +
                          fmt_double(r.form_factor_diagnostics.max_reciprocity_error, 3) + " over " +
                          std::to_string(r.form_factor_diagnostics.reciprocity_pairs) +
                          " patch pairs, weighted by coupling " +
                          fmt_double(r.form_factor_diagnostics.weighted_reciprocity_error, 3) + "\n"
                    : "  reciprocity       exact (each pair is one link)\n")
            << "  load + mesh time  " << format_seconds(load_seconds + mesh_seconds) << "\n"
            << "  form-factor time  " << format_seconds(r.form_factor_seconds) << "\n"
            << "  solve time        " << format_seconds(r.solve_seconds) << "\n"
            << "  write time        " << format_seconds(write_seconds) << "\n"
            << "  total time        " << format_seconds(total) << "\n"
            << "  solver            " << rad::solver::to_string(r.solver) << " (stopped: " << r.stop_reason
            << ", estimated error " << fmt_double(r.error_estimate, 3) << ")\n"
            << "  iterations        " << r.iterations
            << (r.solver == rad::solver::SolverKind::progressive ? " shots\n" : " sweeps\n")
            << "  unshot fraction   " << fmt_double(r.unshot_fraction, 4) << " (tolerance "
            << fmt_double(r.tolerance, 3) << (r.converged ? ", converged)" : ", NOT converged)") << "\n"
            << "  residual          " << fmt_double(r.residual, 4) << " (||B - E - rho F B|| / ||B||)\n"
            << "  energy            emitted " << fmt_double(r.emitted_power, 6) << " W = absorbed "
            << fmt_double(r.absorbed_power, 6) << " + escaped " << fmt_double(r.escaped_power, 6) << " + unshot "
            << fmt_double(unshot_power, 6) << " W summed over 3 channels (imbalance " << fmt_double(balance, 3)
            << ")\n"
            << (photometric ? std::string() : photo.str())
            << "  wrote             " << out.string();
  if (!a.surfaces_csv.empty()) summary << ", " << a.surfaces_csv;
  for (const rad::io::GridOutput& g : grid_reports) summary << ", " << g.csv << (g.png.empty() ? "" : ", " + g.png);
  summary << "\n";
  const int exit_code = r.stop_reason == "cancelled" ? rad::app::kExitInterrupted
                        : r.converged                ? rad::app::kExitOk
                                                     : rad::app::kExitNotConverged;
  if (a.json) {
    std::cout << bake_json(a, scene, hierarchy, solution, out, load_seconds + mesh_seconds, write_seconds, total,
                           exit_code, grid_reports, photometry)
              << "\n";
  } else {
    std::cout << summary.str();
  }
  if (!r.converged) {
    // The solution is still valid (and marked as not converged in its field data).
    std::cerr << "warning: stopped before the tolerance was met (" << r.stop_reason
              << "); raise --max-iterations or --max-seconds to go on\n";
  }
  return exit_code;
}


}  // namespace

namespace rad::app {

Command add_bake_command(CLI::App& app) {
  auto a = std::make_shared<BakeArgs>();
  rad::solver::BakeRequest& q = a->request;
  auto* c = app.add_subcommand("bake", "Mesh a scene, compute form factors and solve for radiosity");
  c->add_option("scene", a->scene, "Scene file: .toml (see docs/scene-format.md), .obj with .mtl, .gltf or .glb")
      ->required();
  c->add_option("-o,--output", a->output, "Solution file to write (.vtp)")->required();
  c->add_option("--surfaces", a->surfaces_csv, "Also write a per-surface CSV report");
  c->add_option("--unit", a->unit, "Length unit of a bare .obj (m, cm, mm, km, in, ft; default m); a .toml gives its own");
  c->add_option("--patch-size", q.patch_size, "Largest patch edge, scene units (default: scene file, else diagonal/10)")
      ->check(rad::app::positive_number());
  c->add_option("--element-size", q.element_size,
                "Largest element edge, scene units (default: scene file, else patch size / 4)")
      ->check(rad::app::positive_number());
  c->add_option("--tolerance", q.tolerance, "Stop when the estimated relative error of B falls below this (default 1e-3)")
      ->check(CLI::Range(1e-12, 1.0));
  c->add_option("--max-iterations", q.max_iterations, "Cap on patch shots (default 100000)")->check(rad::app::positive_number());
  c->add_option("--form-factors", q.form_factors, "Form-factor method: raycast or hemicube")
      ->check(CLI::IsMember({"raycast", "hemicube"}))
      ->capture_default_str();
  c->add_option("--hemicube-res", q.hemicube_resolution, "Hemicube: pixels along the top face (default 256)")
      ->check(CLI::Range(8, 4096));
  c->add_flag("--hemicube-jitter", q.hemicube_jitter, "Hemicube: jitter each pixel's ray");
  c->add_option("--ff-tolerance", q.ff_tolerance,
                "Ray cast: relative error budget of each form factor's quadrature (default 1e-5; "
                "hierarchical: 2 x tolerance x (1 - mean reflectance), in [1e-5, 1e-3])")
      ->check(CLI::Range(1e-9, 0.5));
  c->add_option("--visibility", q.visibility,
                "Ray cast: exact (occluded pairs integrated past their occluders), rays, or auto "
                "(exact when the mean reflectance is >= 0.9)")
      ->check(CLI::IsMember({"auto", "exact", "rays"}))
      ->capture_default_str();
  c->add_option("--visibility-rays", q.visibility_rays, "Ray cast: shadow rays per pair by rays (default 16)")
      ->check(CLI::Range(1, 4096));
  c->add_option("--threads", q.threads, "Worker threads (0: all cores)")->check(rad::app::non_negative_number());
  c->add_option("--seed", q.seed, "Seed of the sample patterns")->capture_default_str()->check(rad::app::non_negative_number());
  c->add_flag("-q,--quiet", a->quiet, "No progress output (warnings and the summary stay)");
  c->add_flag("--json", a->json, "Print the summary as JSON on stdout (instead of the text summary)");
  c->add_option("--solver", q.solver,
                "progressive, gauss-seidel, jacobi, direct or hierarchical (default " +
                    rad::solver::to_string(rad::solver::kDefaultSolver) + ")")
      ->check(CLI::IsMember({"progressive", "gauss-seidel", "jacobi", "direct", "hierarchical"}));
  c->add_option("--history", a->history_csv, "Write the convergence history (CSV)");
  c->add_option("--max-seconds", q.max_seconds, "Stop the solve after this many seconds (not converged)")
      ->check(rad::app::non_negative_number());
  c->add_flag("--overshoot", q.overshoot, "Progressive: overshoot by the ambient estimate");
  c->add_option("--max-matrix-MiB", q.max_matrix_MiB,
                "Memory for stored form-factor rows (progressive recomputes rows beyond it)")
      ->check(rad::app::non_negative_number());
  return {c, [a] { return run_bake(*a); }};
}

}  // namespace rad::app
