// `radiosity viewfactors SCENE -o F.csv`: flags in, compute_view_factors
// (rad/solver/view_factors.h) run in a bounded task arena with progress, the CSV written
// atomically, a summary of cost and of the checks that need no reference (row sums, 1
// in a closed scene; reciprocity A_i F_ij = A_j F_ji).
#include "viewfactors_command.h"

#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "rad/core/format.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/view_factors.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

struct Args {
  std::string scene, output, unit = "m", method = "raycast", visibility = "rays";
  double patch_size = 0, element_size = 0, ff_tolerance = 1e-5;
  int visibility_rays = 0, hemicube_res = 0, threads = 0;
  bool jitter = false, quiet = false, enclosure = false;
  uint64_t seed = 1;
};
Args g_args;

std::string g(double v, int digits = 3) { return format_g(v, digits); }

}  // namespace

int ViewFactorsCommand::run() const {
  const Args& a = g_args;
  meshing::Scene scene = meshing::load_scene(a.scene, a.unit);
  meshing::validate_scene(scene);
  for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  meshing::MeshingOptions mopt;
  mopt.patch_size = a.patch_size;
  mopt.element_size = a.element_size;
  mopt = meshing::resolve_options(scene, mopt);
  // View factors are geometry: a patch that straddles a contact gets its F right anyway
  // (the visibility sees the partition), unlike a radiosity patch, which would shoot one
  // averaged value from both sides. So no cutting at contacts -- it would only cost (the
  // office: 1.4x the patches) -- and each surface's F and area are the whole surface's,
  // the thermal definition (docs/conventions.md).
  mopt.split_at_contacts = false;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, mopt);
  solver::FormFactorSettings ff;
  ff.method = solver::parse_form_factor_method(a.method);
  ff.visibility = solver::parse_visibility_method(a.visibility);
  ff.visibility_rays = a.visibility_rays > 0 ? a.visibility_rays
                                             : scene.settings.visibility_rays.value_or(ff.visibility_rays);
  ff.quadrature_tolerance = a.ff_tolerance;
  if (a.hemicube_res > 0) ff.hemicube_resolution = a.hemicube_res;
  ff.hemicube_jitter = a.jitter;
  ff.seed = a.seed;

  const bool tty = isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  bool printed = false;
  auto progress = [&](int done, int total) {
    if (a.quiet) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && std::chrono::duration<double>(now - last).count() < (tty ? 0.25 : 5.0)) return;
    last = now;
    const double el = std::chrono::duration<double>(now - t0).count();
    const double left = done > 0 ? el * (total - done) / done : -1;
    std::cerr << (tty ? "\r" : "") << "  view factors  row " << done << "/" << total << "  "
              << g(el) << " s" << (done < total && left >= 0 ? ", ~" + g(left) + " s left" : "")
              << (tty ? "   " : "\n") << std::flush;
    printed = true;
  };
  if (!a.quiet)
    std::cerr << "meshed " << scene.polygons.size() << " polygons into " << h.patches.size()
              << " patches and " << h.elements.size() << " elements\n";
  solver::ViewFactorMatrix m;
  tbb::task_arena arena(a.threads > 0 ? a.threads : static_cast<int>(tbb::task_arena::automatic));
  arena.execute([&] { m = solver::compute_view_factors(scene, h, ff, progress); });
  if (printed && tty) std::cerr << "\n";

  const solver::ViewFactorChecks c = solver::view_factor_checks(m);
  int sweeps = 0;
  const solver::ViewFactorMatrix written = a.enclosure ? solver::enclosure_corrected(m, 1e-12, &sweeps) : m;
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  solver::write_view_factors_csv(written, out);
  const auto& v = m.visibility;
  std::cout << "view factors: " << m.surfaces.size() << " surfaces, " << h.patches.size() << " patches, "
            << h.elements.size() << " elements, " << solver::to_string(ff.method);
  if (ff.method == solver::FormFactorMethod::raycast)
    std::cout << " (visibility " << solver::to_string(ff.visibility) << ", quadrature tolerance "
              << g(ff.quadrature_tolerance) << ")";
  std::cout << ", " << m.rays_cast << " rays in " << g(m.seconds, 4) << " s\n";
  if (const std::string counts = visibility_counts(v); !counts.empty())
    std::cout << "  visibility    " << counts << "\n";
  std::cout << "  row sums      max " << g(c.max_row_sum, 7) << ", min " << g(c.min_row_sum, 7)
            << " (1 for a surface that sees only the scene: a closed one)\n"
            << "  reciprocity   max |A_i F_ij - A_j F_ji| / max(A_i F_ij, A_j F_ji) = "
            << g(c.max_reciprocity_error) << " (" << c.worst_pair[0] << ", " << c.worst_pair[1]
            << "), weighted " << g(c.weighted_reciprocity_error) << "\n";
  if (a.enclosure) {
    double change = 0;
    for (size_t i = 0; i < m.F.size(); ++i)
      for (size_t j = 0; j < m.F.size(); ++j) change = std::max(change, std::abs(written.F[i][j] - m.F[i][j]));
    const solver::ViewFactorChecks cc = solver::view_factor_checks(written);
    std::cout << "  enclosure correction (written; the lines above are the raw matrix): " << sweeps
              << " sweeps, largest change of an F " << g(change) << "; row sums " << g(cc.min_row_sum, 10)
              << " .. " << g(cc.max_row_sum, 10) << ", reciprocity " << g(cc.max_reciprocity_error) << "\n";
  }
  std::cout << "wrote " << a.output << "\n";
  return 0;
}

ViewFactorsCommand add_viewfactors_command(CLI::App& app) {
  Args& a = g_args;
  auto* c = app.add_subcommand(
      "viewfactors", "Surface-to-surface view factors F(i -> j) of a scene's named surfaces as CSV");
  c->add_option("scene", a.scene, "Scene file: .toml or .obj with .mtl")->required();
  c->add_option("-o,--output", a.output, "CSV to write: surface, area, then F(i -> j) per surface")
      ->required();
  c->add_option("--unit", a.unit, "Length unit of a bare .obj")->capture_default_str();
  c->add_option("--form-factors", a.method, "raycast or hemicube")
      ->check(CLI::IsMember({"raycast", "hemicube"}))
      ->capture_default_str();
  c->add_option("--visibility", a.visibility,
                "Raycast: rays (16 a partly hidden pair) or exact (integrated past the occluders: "
                "1e-4 on occluded pairs, slow in cluttered scenes)")
      ->check(CLI::IsMember({"exact", "rays"}))
      ->capture_default_str();
  c->add_option("--visibility-rays", a.visibility_rays,
                "Raycast: shadow rays per pair by rays (default 16)")
      ->check(CLI::Range(1, 4096));
  c->add_option("--ff-tolerance", a.ff_tolerance, "Raycast: relative error budget of each form factor's quadrature")
      ->check(CLI::Range(1e-9, 0.5))
      ->capture_default_str();
  c->add_option("--hemicube-res", a.hemicube_res, "Hemicube: pixels along the top face (default 256)")
      ->check(CLI::Range(2, 8192));
  c->add_flag("--hemicube-jitter", a.jitter, "Hemicube: jitter each pixel's ray");
  c->add_option("--patch-size", a.patch_size, "Largest patch edge, scene units")->check(rad::app::positive_number());
  c->add_option("--element-size", a.element_size, "Largest element edge, scene units")
      ->check(rad::app::positive_number());
  c->add_option("--seed", a.seed, "Seed of the sample patterns")->capture_default_str();
  c->add_flag("--enclosure-correction", a.enclosure,
              "Closed scenes: write the matrix adjusted so that rows sum to 1 and A_i F_ij = A_j F_ji "
              "(symmetric rescaling; the summary reports the raw matrix too)");
  c->add_option("--threads", a.threads, "Worker threads (0: all cores)")->check(rad::app::non_negative_number());
  c->add_flag("-q,--quiet", a.quiet, "No progress output");
  return {c};
}

}  // namespace rad::app
