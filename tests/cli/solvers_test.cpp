// End-to-end: `radiosity bake --solver ... --history ... --max-iterations ...` on the
// Cornell box at a coarse mesh (patch 140 mm, element 70 mm, quick under the sanitizer).
#include <gtest/gtest.h>

#include "cli_support.h"
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rad/solver/solve.h"
#include "rad/viewer/baked_solution.h"

namespace fs = std::filesystem;

namespace {

using Output = rad::test::CliResult;
using rad::test::slurp;

class SolverCli : public rad::test::TempDirTest {
 protected:
  Output bake(const std::string& name, const std::string& flags) {
    const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";
    return run("bake '" + scene + "' -o '" + (dir_ / (name + ".vtp")).string() + "' --surfaces '" +
               (dir_ / (name + ".csv")).string() + "' --patch-size 140 --element-size 70 -q " + flags);
  }

  // sum over surfaces and channels of area x |B_a - B_b|, over the sum of area x B_a: the
  // stopping rule's power norm (both maps from surfaces()).
  static double power_difference(const std::map<std::string, std::vector<double>>& a,
                                 const std::map<std::string, std::vector<double>>& b) {
    double num = 0, den = 0;
    for (const auto& [name, va] : a) {
      const auto& vb = b.at(name);
      for (int c = 1; c <= 3; ++c) {
        num += va[0] * std::abs(va[c] - vb[c]);
        den += va[0] * va[c];
      }
    }
    return den > 0 ? num / den : 0.0;
  }

  // surface -> (area, B_r, B_g, B_b) from a --surfaces CSV.
  std::map<std::string, std::vector<double>> surfaces(const std::string& name) {
    std::ifstream in(dir_ / (name + ".csv"));
    std::string line;
    std::getline(in, line);  // header: surface,area,rho_*,E_*,B_r,B_g,B_b
    std::map<std::string, std::vector<double>> out;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string cell, surface;
      std::getline(ss, surface, ',');
      std::vector<double> v;
      while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
      out[surface] = {v.at(0), v.at(7), v.at(8), v.at(9)};
    }
    return out;
  }
};

// The default solver and the direct reference on the same mesh agree within the
// tolerance (1e-3) in the power norm of the stopping rule: sum over surfaces of area x
// |B difference| over the sum of area x B. The surface means are what the CSV has.
// Gauss-Seidel solves the same two-level system; the default, when it is the hierarchy,
// a finer one (its links reach element to element), so it is held to 1e-2 (measured
// 0.42%: the block faces move most).
TEST_F(SolverCli, DirectAndDefaultAgreeOnTheCornellBox) {
  Output d = bake("direct", "--solver direct");
  ASSERT_EQ(d.exit_code, 0) << d.err << d.out;
  Output gs = bake("gs", "--solver gauss-seidel");
  ASSERT_EQ(gs.exit_code, 0) << gs.err << gs.out;
  Output g = bake("default", "");
  ASSERT_EQ(g.exit_code, 0) << g.err << g.out;
  EXPECT_NE(d.out.find("solver            direct"), std::string::npos) << d.out;
  const auto a = surfaces("direct"), b = surfaces("default"), c = surfaces("gs");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  ASSERT_FALSE(a.empty());
  EXPECT_LT(power_difference(a, c), 1e-3);
  EXPECT_LT(power_difference(a, b), rad::solver::kDefaultSolver == rad::solver::SolverKind::hierarchical ? 1e-2 : 1e-3);
  const auto meta_d = rad::viewer::read_solution(dir_ / "direct.vtp").metadata;
  const auto meta_g = rad::viewer::read_solution(dir_ / "default.vtp").metadata;
  EXPECT_EQ(meta_d.at("settings.solver"), "direct");
  EXPECT_EQ(meta_g.at("settings.solver"), rad::solver::to_string(rad::solver::kDefaultSolver));
  EXPECT_EQ(meta_g.at("report.converged"), "true");
}

// --history writes the CSV, the same text is in the solution's metadata, and its last row
// is the final iteration.
TEST_F(SolverCli, HistoryIsWrittenAsCsvAndStoredInTheSolution) {
  const fs::path hist = dir_ / "h.csv";
  Output r = bake("h", "--solver progressive --history '" + hist.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const std::string text = slurp(hist);
  std::stringstream ss(text);
  std::string line, last;
  std::getline(ss, line);
  EXPECT_EQ(line, "iteration,unshot_fraction,residual,error_estimate,elapsed_seconds");
  int rows = 0;
  while (std::getline(ss, line)) {
    ++rows;
    last = line;
  }
  EXPECT_GE(rows, 2);
  const auto meta = rad::viewer::read_solution(dir_ / "h.vtp").metadata;
  EXPECT_EQ(meta.at("history"), text);
  EXPECT_EQ(meta.at("settings.solver"), "progressive");
  EXPECT_EQ(last.substr(0, last.find(',')), meta.at("report.iterations"));
}

// An iteration cap: a valid solution is still written, marked as not converged, and the
// exit code says so (1: stopped early or not converged; README, "Exit codes").
TEST_F(SolverCli, IterationCapWritesAnUnconvergedSolution) {
  for (const std::string solver : {"progressive", "gauss-seidel"}) {
    Output r = bake(solver, "--solver " + solver + " --max-iterations 3");
    ASSERT_EQ(r.exit_code, 1) << r.err << r.out;
    EXPECT_NE(r.out.find("NOT converged"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("max_iterations"), std::string::npos) << r.err;
    const rad::viewer::BakedSolution s = rad::viewer::read_solution(dir_ / (solver + ".vtp"));
    EXPECT_EQ(s.metadata.at("report.converged"), "false");
    EXPECT_EQ(s.metadata.at("report.iterations"), "3");
    EXPECT_EQ(s.metadata.at("report.stop_reason"), "max_iterations");
    for (const auto& [name, v] : surfaces(solver))
      for (int c = 1; c <= 3; ++c) EXPECT_TRUE(std::isfinite(v[c]) && v[c] >= 0) << name;
  }
}

}  // namespace

// A matrix over the memory budget: the default solver still bakes -- the two-level one
// by falling back to progressive (which recomputes what it cannot keep), the hierarchy by
// stopping its refinement at the budget (and saying so) -- and so does Gauss-Seidel's
// fallback when no solver was named (the hemicube's default); an explicit matrix solver
// is an error and writes nothing.
TEST_F(SolverCli, MatrixOverBudgetFallsBackToProgressiveUnlessASolverWasNamed) {
  Output r = bake("fallback", "--max-matrix-MiB 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "fallback.vtp"));
  if (rad::solver::kDefaultSolver == rad::solver::SolverKind::hierarchical) {
    EXPECT_NE(r.out.find("refinement stopped at --max-matrix-MiB"), std::string::npos) << r.out;
    EXPECT_EQ(rad::viewer::read_solution(dir_ / "fallback.vtp").metadata.at("report.links_capped"), "true");
  } else {
    EXPECT_NE(r.err.find("falling back to --solver progressive"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("solver            progressive"), std::string::npos) << r.out;
  }

  r = bake("named", "--max-matrix-MiB 0.1 --solver gauss-seidel");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("needs more than 0.1 MiB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "named.vtp"));
  EXPECT_FALSE(fs::exists(dir_ / "named.csv"));
}

// The hierarchical solver end to end: a converged solution with its links in the file,
// and surface means near the default's on the same mesh in the power norm (its shooting
// side makes it more accurate, not equal: the block faces move most). An unknown solver name is refused
// with the choices, exit 2, and nothing written.
// The hemicube computes patch rows, which the hierarchy does not use: asked for together,
// a clear error (exit 2, nothing written); the hemicube with no solver named bakes with
// the two-level system.
TEST_F(SolverCli, HemicubeNeedsATwoLevelSolver) {
  Output r = bake("hc", "--solver hierarchical --form-factors hemicube");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("hemicube needs a two-level solver"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "hc.vtp"));
  Output d = bake("hd", "--form-factors hemicube --hemicube-res 32");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.out.find("solver            gauss-seidel"), std::string::npos) << d.out;
}

TEST_F(SolverCli, HierarchicalBakesAndUnknownSolversAreRefused) {
  Output h = bake("hier", "--solver hierarchical --tolerance 1e-2");
  ASSERT_EQ(h.exit_code, 0) << h.err << h.out;
  Output g = bake("default", "");
  ASSERT_EQ(g.exit_code, 0) << g.err << g.out;
  const rad::viewer::BakedSolution s = rad::viewer::read_solution(dir_ / "hier.vtp");
  EXPECT_EQ(s.metadata.at("report.converged"), "true");
  EXPECT_EQ(s.metadata.at("settings.solver"), "hierarchical");
  EXPECT_GT(std::stoull(s.metadata.at("report.links_coarse")), 0u);
  const auto a = surfaces("hier"), b = surfaces("default");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_LT(power_difference(a, b), 0.02);  // measured 0.26%

  Output bad = bake("bad", "--solver multigrid");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("hierarchical"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtp"));
  EXPECT_FALSE(fs::exists(dir_ / "bad.csv"));
}
