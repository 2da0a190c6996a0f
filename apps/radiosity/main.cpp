// radiosity: the command-line front end. Thin on purpose: it parses flags, calls the
// meshing, solver and viewer libraries, and turns their errors into messages and exit codes.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rad/core/format.h"
#include "rad/meshing/atomic_file.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/solver/view_factors.h"
#include "rad/viewer/baked_solution.h"
#include "rad/viewer/render.h"
#include "bench_command.h"
#include "cli_common.h"
#include "reference_command.h"
#include "viewfactors_command.h"

namespace fs = std::filesystem;
using rad::meshing::Camera;
using rad::meshing::Vec3;

namespace {

constexpr int kExitInput = 2;    // bad input: the user can fix the file or the flags
constexpr int kExitRuntime = 3;  // something failed while working (I/O, rendering)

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

std::string fmt_g17(double v) { return rad::app::format_g(v, 17); }

// Report values: 10 significant digits, far finer than any error the bake reports.
std::string fmt_g10(double v) { return rad::app::format_g(v, 10); }


bool stderr_is_tty() { return ::isatty(fileno(stderr)) != 0; }

std::string format_seconds(double s) {
  if (s < 1) return fmt_double(s * 1000, 3) + " ms";
  if (s < 120) return fmt_double(s, 3) + " s";
  return fmt_double(s / 60, 3) + " min";
}

// ---------------------------------------------------------------------------------------
struct BakeArgs {
  std::string scene;
  std::string output;
  std::string surfaces_csv;
  std::string unit = "m";
  double patch_size = 0;
  double element_size = 0;
  double tolerance = 0;
  int max_iterations = 0;
  int visibility_rays = 0;
  double ff_tolerance = 0;  // 0: automatic
  std::string visibility = "auto";
  std::string form_factors = "raycast";
  int hemicube_res = 0;
  bool hemicube_jitter = false;
  int threads = 0;
  uint64_t seed = 1;
  bool quiet = false;
  std::string solver;        // empty: rad::solver::kDefaultSolver
  std::string history_csv;   // --history: per-iteration convergence as CSV
  double max_seconds = 0;    // --max-seconds: time budget of the solve
  bool overshoot = false;    // --overshoot (progressive)
  double max_matrix_MiB = 0; // --max-matrix-MiB: 0 keeps the solver's default
};

// Ctrl-C during a bake (rad::app::cancel_flag): the first stops the solve, which returns
// its current iterate (written, marked not converged); a second one kills the process.

void write_surfaces_csv(const fs::path& path, const std::vector<rad::solver::SurfaceSummary>& rows) {
  rad::meshing::write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out << "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b\n";
    for (const auto& r : rows) {
      // Names with commas or quotes would break the columns: quote them as RFC 4180 says.
      out << rad::app::csv_field(r.name) << ',' << fmt_g10(r.area_m2);
      for (const auto* c : {&r.rho, &r.emission, &r.radiosity}) {
        out << ',' << fmt_g10(c->r) << ',' << fmt_g10(c->g) << ',' << fmt_g10(c->b);
      }
      out << '\n';
    }
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

int run_bake(const BakeArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  rad::meshing::Scene scene = rad::meshing::load_scene(a.scene, a.unit);
  rad::meshing::validate_scene(scene);
  for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  const double load_seconds = std::chrono::duration<double>(Clock::now() - t0).count();

  // Flags override the scene file, which overrides the built-in defaults.
  rad::meshing::MeshingOptions mopt;
  mopt.patch_size = a.patch_size;
  mopt.element_size = a.element_size;
  mopt = rad::meshing::resolve_options(scene, mopt);

  rad::solver::SolverSettings sopt;
  sopt.tolerance = a.tolerance > 0 ? a.tolerance : scene.settings.tolerance.value_or(sopt.tolerance);
  sopt.max_iterations =
      a.max_iterations > 0 ? a.max_iterations : scene.settings.max_iterations.value_or(sopt.max_iterations);
  sopt.form_factors.method = rad::solver::parse_form_factor_method(a.form_factors);
  if (a.hemicube_res > 0) sopt.form_factors.hemicube_resolution = a.hemicube_res;
  sopt.form_factors.hemicube_jitter = a.hemicube_jitter;
  sopt.form_factors.quadrature_tolerance = a.ff_tolerance;
  sopt.form_factors.visibility_rays = a.visibility_rays > 0
                                          ? a.visibility_rays
                                          : scene.settings.visibility_rays.value_or(sopt.form_factors.visibility_rays);
  sopt.threads = a.threads;
  sopt.form_factors.seed = a.seed;
  if (!a.solver.empty()) sopt.solver = rad::solver::parse_solver_kind(a.solver);
  // The hierarchy's links are estimates by ray casting (pair_estimator.h): the hemicube
  // computes patch rows, which only the two-level solvers use.
  if (sopt.form_factors.method == rad::solver::FormFactorMethod::hemicube &&
      sopt.solver == rad::solver::SolverKind::hierarchical) {
    if (!a.solver.empty())
      throw CLI::ValidationError("--form-factors hemicube",
                                 "the hierarchical solver casts rays for its links; the hemicube needs a two-level "
                                 "solver (--solver gauss-seidel, progressive, jacobi or direct)");
    sopt.solver = rad::solver::SolverKind::gauss_seidel;
  }
  sopt.max_seconds = a.max_seconds;
  sopt.overshoot = a.overshoot;
  if (a.max_matrix_MiB > 0) sopt.max_matrix_MiB = a.max_matrix_MiB;
  sopt.cancel = &rad::app::cancel_flag();

  const auto t1 = Clock::now();
  rad::meshing::Hierarchy hierarchy = rad::meshing::build_hierarchy(scene, mopt);
  sopt.form_factors.visibility = a.visibility == "auto"
                                     ? rad::solver::automatic_visibility(scene, hierarchy)
                                     : rad::solver::parse_visibility_method(a.visibility);
  const double mesh_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  if (!a.quiet) {
    std::cerr << "meshed " << scene.polygons.size() << " polygons into " << hierarchy.patches.size()
              << " patches and " << hierarchy.elements.size() << " elements (patch "
              << fmt_double(hierarchy.options.patch_size) << " " << scene.unit << ", element "
              << fmt_double(hierarchy.options.element_size) << " " << scene.unit << ")\n";
  }

  const bool tty = stderr_is_tty();
  double last_print = -1e9;
  double iteration_start = -1;
  auto progress = [&](const rad::solver::Progress& p) {
    if (a.quiet) return;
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
  rad::solver::Solution solution;
  std::optional<rad::app::CancelScope> cancel_scope;
  cancel_scope.emplace();
  try {
    solution = rad::solver::solve(scene, hierarchy, sopt, progress);
  } catch (const rad::solver::MatrixBudgetExceeded& e) {
    // A two-level solver picked by default (the hemicube's) needs the whole matrix; a
    // scene too big for it is still bakeable by progressive refinement, which recomputes
    // the rows it cannot keep. An explicit --solver is the user's choice: respect it and
    // report.
    if (!a.solver.empty()) throw;
    if (tty && !a.quiet) std::cerr << "\n";
    std::cerr << "warning: " << e.what() << "\nwarning: falling back to --solver progressive\n";
    sopt.solver = rad::solver::SolverKind::progressive;
    solution = rad::solver::solve(scene, hierarchy, sopt, progress);
  }
  cancel_scope.reset();
  if (tty && !a.quiet) std::cerr << "\n";
  const auto& r = solution.report;

  std::map<std::string, std::string> settings = {
      {"scene", fs::absolute(a.scene).lexically_normal().string()},
      {"unit", scene.unit},
      {"settings.patch_size", fmt_g17(hierarchy.options.patch_size)},
      {"settings.element_size", fmt_g17(hierarchy.options.element_size)},
      {"settings.tolerance", fmt_g17(sopt.tolerance)},
      {"settings.max_iterations", std::to_string(sopt.max_iterations)},
      {"settings.visibility_rays", std::to_string(sopt.form_factors.visibility_rays)},
      {"settings.visibility", rad::solver::to_string(sopt.form_factors.visibility)},
      {"settings.ff_tolerance", fmt_g17(r.quadrature_tolerance)},
      {"settings.seed", std::to_string(sopt.form_factors.seed)},
      {"settings.form_factors", rad::solver::to_string(sopt.form_factors.method)},
      {"settings.hemicube_resolution", std::to_string(sopt.form_factors.hemicube_resolution)},
      {"report.ff_max_row_sum", fmt_g17(r.form_factor_diagnostics.max_row_sum)},
      {"report.ff_max_row_sum_deviation", fmt_g17(r.form_factor_diagnostics.max_row_sum_deviation)},
      {"report.ff_mean_row_sum_deviation", fmt_g17(r.form_factor_diagnostics.mean_row_sum_deviation)},
      {"report.ff_max_reciprocity_error", fmt_g17(r.form_factor_diagnostics.max_reciprocity_error)},
      {"report.ff_weighted_reciprocity_error", fmt_g17(r.form_factor_diagnostics.weighted_reciprocity_error)},
      {"report.ff_rays_per_second", fmt_g17(r.form_factor_diagnostics.rays_per_second)},
      {"settings.solver", rad::solver::to_string(sopt.solver)},
      {"settings.overshoot", sopt.overshoot ? "true" : "false"},
      {"settings.max_seconds", fmt_g17(sopt.max_seconds)},
      {"report.stop_reason", r.stop_reason},
      {"report.error_estimate", fmt_g17(r.error_estimate)},
      {"history", rad::solver::history_csv(r.history)},
  };
  const auto t2 = Clock::now();
  rad::viewer::BakedSolution baked = rad::viewer::make_baked_solution(scene, hierarchy, solution, settings);
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  rad::viewer::write_solution(baked, out);
  if (!a.surfaces_csv.empty()) {
    fs::path csv(a.surfaces_csv);
    if (!csv.parent_path().empty()) fs::create_directories(csv.parent_path());
    write_surfaces_csv(csv, rad::solver::summarize_surfaces(scene, hierarchy, solution));
  }
  if (!a.history_csv.empty()) {
    fs::path hist(a.history_csv);
    if (!hist.parent_path().empty()) fs::create_directories(hist.parent_path());
    rad::meshing::write_atomically(hist, [&](const fs::path& tmp) {
      std::ofstream h(tmp);
      h << rad::solver::history_csv(r.history);
      h.close();
      if (!h) throw std::runtime_error(hist.string() + ": write failed");
    });
  }
  const double write_seconds = std::chrono::duration<double>(Clock::now() - t2).count();
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();

  const double unshot_power = r.unshot_fraction * r.injected_power;
  const double balance = r.emitted_power > 0
                             ? (r.emitted_power - r.absorbed_power - r.escaped_power - unshot_power) / r.emitted_power
                             : 0.0;
  std::cout << "bake summary: " << a.scene << "\n"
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
                          (a.visibility == "auto" ? ", auto" : "") + ")"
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
            << fmt_double(unshot_power, 6) << " W (imbalance " << fmt_double(balance, 3) << ")\n"
            << "  wrote             " << out.string();
  if (!a.surfaces_csv.empty()) std::cout << ", " << a.surfaces_csv;
  std::cout << "\n";
  if (!r.converged) {
    // The solution is still valid (and marked as not converged in its field data).
    std::cerr << "warning: stopped before the tolerance was met (" << r.stop_reason
              << "); raise --max-iterations or --max-seconds to go on\n";
  }
  return 0;
}

// ---------------------------------------------------------------------------------------
struct RenderArgs {
  std::string solution;
  std::string output;
  std::string camera;
  std::string eye, look_at, up = "0,1,0";
  double fov = 0;
  int width = 512;
  int height = 512;
  double exposure = 0;
};

// VTK's X11 build needs a display. Without one, re-run ourselves under xvfb-run rather
// than crash inside VTK: that is what the user would do by hand anyway.
void ensure_display(int argc, char** argv) {
  const char* display = std::getenv("DISPLAY");
  if (display && *display) return;
  if (std::getenv("RAD_NO_XVFB")) {
    throw std::runtime_error(
        "no X display (DISPLAY is unset): run under `xvfb-run -a -s \"-screen 0 1280x1024x24\"`");
  }
  ::setenv("RAD_NO_XVFB", "1", 1);  // never loop
  std::vector<char*> args;
  args.push_back(const_cast<char*>("xvfb-run"));
  args.push_back(const_cast<char*>("-a"));
  // xvfb-run's default screen is 8 bits deep, which has no GLX visual VTK accepts.
  args.push_back(const_cast<char*>("-s"));
  args.push_back(const_cast<char*>("-screen 0 1280x1024x24"));
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execvp("xvfb-run", args.data());
  throw std::runtime_error(
      "no X display (DISPLAY is unset) and xvfb-run is not installed: install xvfb or set DISPLAY");
}

Camera pick_camera(const RenderArgs& a, const rad::viewer::BakedSolution& s) {
  if (!a.eye.empty() || !a.look_at.empty()) {
    if (a.eye.empty() || a.look_at.empty()) {
      throw CLI::ValidationError("--eye/--look-at", "give both --eye and --look-at");
    }
    Camera c;
    c.name = "command line";
    c.eye = rad::app::parse_vec3("--eye", a.eye);
    c.look_at = rad::app::parse_vec3("--look-at", a.look_at);
    c.up = rad::app::parse_vec3("--up", a.up);
    c.fov_deg = a.fov > 0 ? a.fov : 45.0;
    return c;
  }
  Camera c;
  if (!a.camera.empty()) {
    c = rad::viewer::find_camera(s, a.camera);
  } else if (!s.cameras.empty()) {
    c = s.cameras.front();
  } else {
    c = rad::viewer::default_camera(s, double(a.width) / a.height);
  }
  if (a.fov > 0) c.fov_deg = a.fov;
  return c;
}

int run_render(const RenderArgs& a, int argc, char** argv) {
  const std::string ext = fs::path(a.output).extension().string();
  if (ext != ".png" && ext != ".exr") {
    throw CLI::ValidationError("-o", "'" + a.output + "': unsupported image format (use .png or .exr)");
  }
  rad::viewer::BakedSolution s = rad::viewer::read_solution(a.solution);
  Camera cam = pick_camera(a, s);
  ensure_display(argc, argv);
  rad::viewer::RenderOptions ro;
  ro.camera = cam;
  ro.width = a.width;
  ro.height = a.height;
  rad::viewer::Image img = rad::viewer::render(s, ro);
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  rad::viewer::write_image(img, out, rad::viewer::solution_exposure_scale(s), a.exposure);
  std::cout << "rendered " << a.solution << " from camera '" << cam.name << "' (" << a.width << "x"
            << a.height << ") to " << a.output << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "radiosity: view-independent diffuse global illumination.\n"
      "Bake a scene once, then render, export or walk through the solution."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "radiosity 0.1.0");

  BakeArgs bake;
  auto* bake_cmd = app.add_subcommand("bake", "Mesh a scene, compute form factors and solve for radiosity");
  bake_cmd->add_option("scene", bake.scene, "Scene file: .toml (see docs/scene-format.md) or .obj with .mtl")
      ->required();
  bake_cmd->add_option("-o,--output", bake.output, "Solution file to write (.vtp)")->required();
  bake_cmd->add_option("--surfaces", bake.surfaces_csv, "Also write a per-surface CSV report");
  bake_cmd->add_option("--unit", bake.unit, "Length unit of a bare .obj (m, cm, mm, km, in, ft)")
      ->capture_default_str();
  bake_cmd->add_option("--patch-size", bake.patch_size, "Largest patch edge, scene units (default: scene file, else diagonal/10)")
      ->check(CLI::PositiveNumber);
  bake_cmd->add_option("--element-size", bake.element_size,
                       "Largest element edge, scene units (default: scene file, else patch size / 4)")
      ->check(CLI::PositiveNumber);
  bake_cmd->add_option("--tolerance", bake.tolerance, "Stop when the estimated relative error of B falls below this (default 1e-3)")
      ->check(CLI::Range(1e-12, 1.0));
  bake_cmd->add_option("--max-iterations", bake.max_iterations, "Cap on patch shots (default 100000)")
      ->check(CLI::PositiveNumber);
  bake_cmd->add_option("--form-factors", bake.form_factors, "Form-factor method: raycast or hemicube")
      ->check(CLI::IsMember({"raycast", "hemicube"}))
      ->capture_default_str();
  bake_cmd->add_option("--hemicube-res", bake.hemicube_res, "Hemicube: pixels along the top face (default 256)")
      ->check(CLI::Range(8, 4096));
  bake_cmd->add_flag("--hemicube-jitter", bake.hemicube_jitter, "Hemicube: jitter each pixel's ray");
  bake_cmd->add_option("--ff-tolerance", bake.ff_tolerance,
                       "Ray cast: relative error budget of each form factor's quadrature (default 1e-5; "
                       "hierarchical: 2 x tolerance x (1 - mean reflectance), in [1e-5, 1e-3])")
      ->check(CLI::Range(1e-9, 0.5));
  bake_cmd->add_option("--visibility", bake.visibility,
                       "Ray cast: exact (occluded pairs integrated past their occluders), rays, or auto "
                       "(exact when the mean reflectance is >= 0.9)")
      ->check(CLI::IsMember({"auto", "exact", "rays"}))
      ->capture_default_str();
  bake_cmd->add_option("--visibility-rays", bake.visibility_rays,
                       "Ray cast: shadow rays per pair by rays (default 16)")
      ->check(CLI::Range(1, 4096));
  bake_cmd->add_option("--threads", bake.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  bake_cmd->add_option("--seed", bake.seed, "Seed of the sample patterns")->capture_default_str();
  bake_cmd->add_flag("-q,--quiet", bake.quiet, "No progress output");
  bake_cmd->add_option("--solver", bake.solver,
                       "progressive, gauss-seidel, jacobi, direct or hierarchical (default " +
                           rad::solver::to_string(rad::solver::kDefaultSolver) + ")")
      ->check(CLI::IsMember({"progressive", "gauss-seidel", "jacobi", "direct", "hierarchical"}));
  bake_cmd->add_option("--history", bake.history_csv, "Write the convergence history (CSV)");
  bake_cmd->add_option("--max-seconds", bake.max_seconds, "Stop the solve after this many seconds (not converged)")
      ->check(CLI::NonNegativeNumber);
  bake_cmd->add_flag("--overshoot", bake.overshoot, "Progressive: overshoot by the ambient estimate");
  bake_cmd->add_option("--max-matrix-MiB", bake.max_matrix_MiB,
                       "Memory for stored form-factor rows (progressive recomputes rows beyond it)")
      ->check(CLI::NonNegativeNumber);

  RenderArgs render;
  auto* render_cmd = app.add_subcommand("render", "Render a baked solution offscreen to .png or .exr");
  render_cmd->add_option("solution", render.solution, "Solution file (.vtp)")->required();
  render_cmd->add_option("-o,--output", render.output, "Image to write: .exr (linear radiance) or .png (sRGB)")
      ->required();
  auto* camera_opt = render_cmd->add_option("--camera", render.camera, "A camera stored in the solution, by name");
  auto* eye_opt = render_cmd->add_option("--eye", render.eye, "Camera position X,Y,Z (scene units)");
  auto* look_opt = render_cmd->add_option("--look-at", render.look_at, "Point looked at X,Y,Z");
  camera_opt->excludes(eye_opt)->excludes(look_opt);
  render_cmd->add_option("--up", render.up, "Up vector X,Y,Z")->capture_default_str();
  render_cmd->add_option("--fov", render.fov, "Vertical field of view, degrees")->check(CLI::Range(0.01, 179.0));
  render_cmd->add_option("--width", render.width, "Image width in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  render_cmd->add_option("--height", render.height, "Image height in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  render_cmd->add_option("--exposure", render.exposure, "PNG exposure in EV stops on top of the automatic one")
      ->capture_default_str();

  std::string export_in, export_out;
  double export_exposure = 0;
  auto* export_cmd = app.add_subcommand("export", "Export a baked solution as a vertex-coloured mesh (.ply)");
  export_cmd->add_option("solution", export_in, "Solution file (.vtp)")->required();
  export_cmd->add_option("-o,--output", export_out, "Mesh to write (.ply)")->required();
  export_cmd->add_option("--exposure", export_exposure, "Exposure of the 8-bit colours, EV stops")->capture_default_str();

  rad::app::BenchArgs bench;
  auto* bench_cmd = app.add_subcommand("bench", "Sweep bake settings and report speed against error to a reference");
  bench_cmd->add_option("scene", bench.scene, "Scene file (.toml or .obj)")->required();
  bench_cmd->add_option("--out", bench.out, "Folder for results.csv, results.md, speed_vs_error.png, reference/")
      ->capture_default_str();
  bench_cmd->add_flag("--quick", bench.quick, "A tiny sweep (CI smoke test)");
  bench_cmd->add_option("--repeats", bench.repeats, "Timed repeats per configuration, median (default 3, --quick 1)")
      ->check(CLI::Range(1, 100));
  bench_cmd->add_option("--threads", bench.threads, "Solver threads (0: all cores)")->check(CLI::NonNegativeNumber);
  bench_cmd->add_option("--seed", bench.seed, "Seed of the bakes' sample patterns (the reference keeps its own)")
      ->capture_default_str();
  bench_cmd->add_option("--unit", bench.unit, "Length unit of a bare .obj")->capture_default_str();
  bench_cmd->add_option("--patch-size", bench.patch_size, "Patch size, scene units (default: the scene's)")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--element-sizes", bench.element_sizes, "Element sizes to sweep, scene units, e.g. 80,40,20");
  bench_cmd->add_option("--methods", bench.methods, "Form-factor methods, e.g. raycast:16,hemicube:256");
  bench_cmd->add_option("--solvers", bench.solvers, "Solvers and tolerances, e.g. gauss-seidel:1e-3,direct");
  bench_cmd->add_option("--patch-sizes", bench.patch_sizes,
                        "Patch sizes to sweep at the scene's element size, e.g. 160,40,20 (default: 2x, 1/2, 1/4 of the scene's)");
  bench_cmd->add_option("--reference", bench.reference,
                        "path: path-traced reference (radiosity reference); self: a fine bake of the same method")
      ->check(CLI::IsMember({"path", "self"}))
      ->capture_default_str();
  bench_cmd->add_option("--reference-rel-error", bench.reference_rel_error,
                        "Path reference: relative standard error of each surface mean (default 0.002, --quick 0.01)")
      ->check(CLI::Range(1e-6, 0.5));
  bench_cmd->add_option("--reference-point-samples", bench.reference_point_samples,
                        "Path reference: paths per fixed point (default 1024, --quick 64)")
      ->check(CLI::Range(1, 1 << 24));
  bench_cmd->add_option("--reference-image-samples", bench.reference_image_samples,
                        "Path reference: paths per pixel of the image metric (default 1024, --quick 16)")
      ->check(CLI::Range(1, 1 << 20));
  bench_cmd->add_option("--reference-factor", bench.reference_factor,
                        "Self reference: element size = finest swept / this")->check(CLI::Range(1.0, 64.0))
      ->capture_default_str();
  bench_cmd->add_option("--render-size", bench.render_size, "Side of the renders compared, pixels")
      ->check(CLI::Range(16, 4096))->capture_default_str();
  bench_cmd->add_flag("!--no-render", bench.render, "Skip the render metric and the plot (no X needed)");

  std::string view_in, view_camera;
  auto* view_cmd = app.add_subcommand("view", "Walk through a baked solution in a window");
  view_cmd->add_option("solution", view_in, "Solution file (.vtp)")->required();
  view_cmd->add_option("--camera", view_camera, "Start from this stored camera");

  const rad::app::ViewFactorsCommand viewfactors = rad::app::add_viewfactors_command(app);
  const rad::app::ReferenceCommand reference = rad::app::add_reference_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A malformed or missing flag is bad input like any other: exit 2 (not CLI11's own
    // codes), with CLI11's message naming the flag.
    app.exit(e);
    return kExitInput;
  }

  try {
    if (*bake_cmd) return run_bake(bake);
    if (*render_cmd) return run_render(render, argc, argv);
    if (*bench_cmd) {
      // The render metric and the plot need X: re-run under xvfb-run when there is no
      // display; without xvfb-run the bench still runs and skips them with a note.
      if (bench.render) {
        try {
          ensure_display(argc, argv);
        } catch (const std::runtime_error& e) {
          std::cerr << "note: " << e.what() << "\n";
        }
      }
      return rad::app::run_bench(bench);
    }
    if (*viewfactors.command) return viewfactors.run();
    if (*reference.command) return reference.run();
    if (*export_cmd) {
      if (fs::path(export_out).extension() != ".ply") {
        throw CLI::ValidationError("-o", "'" + export_out + "': export writes .ply");
      }
      rad::viewer::BakedSolution s = rad::viewer::read_solution(export_in);
      fs::path out(export_out);
      if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
      rad::viewer::export_ply(s, out, export_exposure);
      std::cout << "exported " << s.cells.size() << " elements, " << s.points.size() << " vertices to "
                << export_out << "\n";
      return 0;
    }
    if (*view_cmd) {
      rad::viewer::BakedSolution s = rad::viewer::read_solution(view_in);
      std::optional<Camera> cam;
      if (!view_camera.empty()) cam = rad::viewer::find_camera(s, view_camera);
      else if (!s.cameras.empty()) cam = s.cameras.front();
      ensure_display(argc, argv);
      rad::viewer::view(s, cam);
      return 0;
    }
  } catch (const rad::meshing::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const CLI::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRuntime;
  }
  return 0;
}
