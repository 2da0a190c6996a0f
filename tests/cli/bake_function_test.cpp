// io::bake (rad/io/bake.h), the bake as a library call, against `radiosity bake`: the same
// scene and flags give the same per-surface numbers, digit for digit, as the CLI's
// surfaces CSV, and the same settings metadata.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "rad/core/format.h"
#include "rad/core/input_error.h"
#include "rad/io/bake.h"
#include "rad/io/baked_solution.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"

namespace {

using rad::test::TempDirTest;
namespace fs = std::filesystem;

const std::string kCornell = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";

// The CSV's rows as the CLI prints them (bake_command.cpp: %.10g, RFC 4180 names).
std::string csv_rows(const std::vector<rad::solver::SurfaceSummary>& rows) {
  std::ostringstream out;
  out << "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,H_r,H_g,H_b,illuminance_lx,"
         "luminous_exitance_lm_m2,luminance_cd_m2\n";
  for (const auto& r : rows) {
    out << r.name << ',' << rad::core::format_g(r.area_m2, 10);
    for (const auto* c : {&r.rho, &r.emission, &r.radiosity, &r.irradiance}) {
      out << ',' << rad::core::format_g(c->r, 10) << ',' << rad::core::format_g(c->g, 10) << ','
          << rad::core::format_g(c->b, 10);
    }
    for (double v : {r.illuminance_lx, r.luminous_exitance_lm_m2, r.luminance_cd_m2})
      out << ',' << rad::core::format_g(v, 10);
    out << '\n';
  }
  return out.str();
}

class BakeFunction : public TempDirTest {};

// Coarse sizes keep it to about a second; both solvers the CLI picks between.
TEST_F(BakeFunction, GivesTheCliSurfaceCsvDigitForDigit) {
  for (const std::string solver : {"hierarchical", "gauss-seidel"}) {
    SCOPED_TRACE(solver);
    const fs::path csv = dir_ / ("surfaces_" + solver + ".csv");
    const auto r = run("bake '" + kCornell + "' -o '" + (dir_ / "out.vtp").string() + "' --surfaces '" +
                       csv.string() + "' --patch-size 140 --element-size 70 --threads 2 --seed 3 -q --solver " +
                       solver);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string cli = rad::test::slurp(csv);

    const rad::meshing::Scene scene = rad::meshing::load_scene(kCornell);
    rad::solver::BakeRequest q;
    q.patch_size = 140;
    q.element_size = 70;
    q.threads = 2;
    q.seed = 3;
    q.solver = solver;
    const rad::io::BakeResult b = rad::io::bake(scene, q);
    const auto rows = rad::solver::summarize_surfaces(scene, b.hierarchy, b.solution);
    ASSERT_GE(rows.size(), 8u);  // the box's walls, blocks and light
    EXPECT_EQ(csv_rows(rows), cli);
    // io::write_surfaces_csv (what the CLI writes) too.
    rad::io::write_surfaces_csv(dir_ / "function.csv", rows);
    EXPECT_EQ(rad::test::slurp(dir_ / "function.csv"), cli);
    EXPECT_TRUE(b.solution.report.converged);
    EXPECT_FALSE(b.fell_back_to_progressive);
    EXPECT_EQ(b.hierarchy.options.patch_size, 140);
    EXPECT_EQ(b.hierarchy.options.element_size, 70);

    // The metadata the CLI wrote into the .vtp is the function's, key for key.
    const rad::io::BakedSolution written = rad::io::read_solution(dir_ / "out.vtp");
    for (const auto& [key, value] : b.metadata) {
      ASSERT_TRUE(written.metadata.count(key)) << key;
      EXPECT_EQ(written.metadata.at(key), value) << key;
    }
    EXPECT_EQ(b.metadata.at("scene"), fs::absolute(kCornell).lexically_normal().string());
  }
}

// A default matrix solver over its memory budget falls back to progressive, with a
// warning, as the CLI does; an explicit one is respected and the error propagates.
TEST_F(BakeFunction, FallsBackToProgressiveOnlyWhenNoSolverWasNamed) {
  const rad::meshing::Scene scene = rad::meshing::load_scene(kCornell);
  rad::solver::BakeRequest q;
  q.patch_size = 280;
  q.element_size = 140;
  q.form_factors = "hemicube";   // its default solver is gauss-seidel, a matrix solver
  q.hemicube_resolution = 16;
  q.max_matrix_MiB = 1e-6;       // no row fits
  std::vector<std::string> seen;
  rad::io::BakeOptions o;
  o.warning = [&](const std::string& w) { seen.push_back(w); };
  const rad::io::BakeResult b = rad::io::bake(scene, q, o);
  EXPECT_TRUE(b.fell_back_to_progressive);
  EXPECT_EQ(b.solution.report.solver, rad::solver::SolverKind::progressive);
  EXPECT_EQ(b.metadata.at("settings.solver"), "progressive");
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen, b.warnings);

  q.solver = "gauss-seidel";
  EXPECT_THROW(rad::io::bake(scene, q), rad::solver::MatrixBudgetExceeded);
}

// Invalid scenes are refused before any work, naming the file: rho = 1 is not physical.
TEST_F(BakeFunction, ValidatesTheScene) {
  rad::meshing::Scene scene = rad::meshing::load_scene(kCornell);
  scene.materials.at(0).rho = {1.0, 0.5, 0.5};
  bool meshed = false;
  rad::io::BakeOptions o;
  o.meshed = [&](const rad::meshing::Hierarchy&, const rad::solver::SolverSettings&) { meshed = true; };
  try {
    rad::io::bake(scene, rad::solver::BakeRequest{}, o);
    FAIL() << "no error";
  } catch (const rad::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cornell_box"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(meshed);
}

}  // namespace
