// The four solvers (progressive, Gauss-Seidel, Jacobi, direct) on hard cases with
// closed-form answers. Where the answer needs exact form factors the solver runs on a
// test engine (a FormFactorEngine with the factors written down), which isolates the
// solver from meshing and quadrature.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "hand_scene.h"
#include "test_engines.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/form_factors.h"
#include "rad/solver/solve.h"

namespace {

using rad::meshing::Rgb;
using rad::solver::FormFactorEngine;
using rad::solver::FormFactorEntry;
using rad::solver::SolverKind;
using rad::solver::SolverSettings;
using rad::solver::Solution;
using rad::test::CachedEngine;
using rad::test::HandScene;
using rad::test::TableEngine;
using rad::test::Rect;

const SolverKind kAll[] = {SolverKind::progressive, SolverKind::gauss_seidel, SolverKind::jacobi,
                           SolverKind::direct};

std::string name_of(SolverKind k) { return rad::solver::to_string(k); }

SolverSettings with(SolverKind kind, double tolerance = 1e-3) {
  SolverSettings s;
  s.solver = kind;
  s.tolerance = tolerance;
  return s;
}

// emitted = absorbed + unshot + escaped, exact up to summation rounding, for every
// solver (the matrix solvers report the residual power as their unshot).
void expect_balanced(const rad::solver::SolveReport& r) {
  const double unshot = r.unshot_fraction * r.injected_power;
  EXPECT_NEAR(r.emitted_power, r.absorbed_power + unshot + r.escaped_power, 1e-9 * r.emitted_power);
}

double max_rel_error(const Solution& s, const std::vector<Rgb>& exact) {
  double worst = 0;
  for (size_t j = 0; j < exact.size(); ++j)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(s.radiosity[j][c] - exact[j][c]) / exact[j][c]);
  return worst;
}

// ---------------------------------------------------------------------------------------
// Closed furnace, every face emitting E with reflectance rho: B = E / (1 - rho). The
// ray-cast engine on a 2 x 2-element cube: its gather sums are 1 up to float rounding
// (SolverFormFactor.GatherSumsOfAClosedBoxAreOne), an error of ~1e-7 that 1/(1-rho)
// amplifies to ~1e-4 at rho = 0.999, well inside the 1e-3 asserted at the default
// tolerance. "Does not stall": it converges within the default iteration cap.
class SolverStabilityFurnace : public ::testing::TestWithParam<double> {};

TEST_P(SolverStabilityFurnace, EveryKindMeetsOneInAThousandAtDefaultTolerance) {
  const double rho = GetParam(), E = 2;
  HandScene hs = rad::test::make_box(1.0, 2, 1, {rho, rho, rho}, {E, E, E});
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  const std::vector<Rgb> exact(hs.hierarchy.elements.size(), Rgb{1, 1, 1} * (E / (1 - rho)));
  for (SolverKind kind : kAll) {
    const Solution s = rad::solver::solve(hs.scene, hs.hierarchy, with(kind), engine);
    const double err = max_rel_error(s, exact);
    std::printf("furnace rho=%.3f %-12s: %6d iterations, max rel err %.2e, estimate %.2e, %s\n",
                rho, name_of(kind).c_str(), s.report.iterations, err, s.report.error_estimate,
                s.report.stop_reason.c_str());
    EXPECT_TRUE(s.report.converged) << name_of(kind);
    EXPECT_LE(err, 1e-3) << name_of(kind);
    expect_balanced(s.report);
  }
}

INSTANTIATE_TEST_SUITE_P(Solver, SolverStabilityFurnace, ::testing::Values(0.99, 0.999));

// Overshooting (an option of progressive) gets there in fewer shots, to the same answer.
TEST(SolverStability, OvershootingShootsLessAtHighReflectance) {
  const double rho = 0.999, E = 1;
  HandScene hs = rad::test::make_box(1.0, 2, 1, {rho, rho, rho}, {E, E, E});
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  SolverSettings plain = with(SolverKind::progressive), over = plain;
  over.overshoot = true;
  const Solution a = rad::solver::solve(hs.scene, hs.hierarchy, plain, engine);
  const Solution b = rad::solver::solve(hs.scene, hs.hierarchy, over, engine);
  std::printf("progressive rho=0.999: %d shots plain, %d with overshooting\n", a.report.iterations,
              b.report.iterations);
  ASSERT_TRUE(a.report.converged);
  ASSERT_TRUE(b.report.converged);
  EXPECT_LT(b.report.iterations, a.report.iterations / 2);
  const std::vector<Rgb> exact(hs.hierarchy.elements.size(), Rgb{1, 1, 1} * (E / (1 - rho)));
  EXPECT_LE(max_rel_error(b, exact), 1e-3);
  expect_balanced(b.report);
}

// ---------------------------------------------------------------------------------------
// The inside of a sphere: F(i -> j) = A_j / A for every pair (the sphere sees itself, so
// a patch also reaches its own elements). Then H_j = sum_p (A_p / A) Bbar_p = the area
// mean of B, which gives Bbar = Ebar / (1 - rhobar) and B_i = E_i + rho_i Ebar/(1-rhobar)
// (area-weighted means). Patches from 1e-6 to 0.5 of the total area; the largest split
// into 4 elements so that the two-level system is exercised.
TEST(SolverStability, SphereWithVeryUnequalPatches) {
  const double fractions[] = {0.5, 0.2, 0.1, 0.1, 0.05, 0.03, 0.015, 0.004, 0.000999, 1e-6};
  const double rhos[] = {0.9, 0.3, 0.95, 0.6, 0.1, 0.8, 0.5, 0.99, 0.7, 0.4};
  const double emit[] = {0, 0, 1, 0, 0, 0, 3, 0, 0, 5e4};  // the tiny patch is bright
  HandScene hs;
  for (int k = 0; k < 10; ++k) {
    Rect r;
    r.origin = {double(k), 0, 0};
    r.edge_u = {0.5, 0, 0};
    r.edge_v = {0, 0.5, 0};
    r.elements_u = r.elements_v = (k == 0 ? 2 : 1);
    r.rho = Rgb{1, 1, 1} * rhos[k];
    r.emission = Rgb{1, 1, 1} * emit[k];
    hs.add(r);
  }
  auto& H = hs.hierarchy;
  double total = 0;
  for (int k = 0; k < 10; ++k) {
    auto& P = H.patches[size_t(k)];
    P.area = fractions[k];
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      H.elements[size_t(j)].area = fractions[k] / P.element_count;
    total += fractions[k];
  }
  TableEngine engine(H, [&](int, int j) { return H.elements[size_t(j)].area / total; });
  double Ebar = 0, rhobar = 0;
  for (const auto& e : H.elements) {
    Ebar += hs.scene.materials[size_t(e.material)].emission.r * e.area / total;
    rhobar += hs.scene.materials[size_t(e.material)].rho.r * e.area / total;
  }
  std::vector<Rgb> exact;
  for (const auto& e : H.elements) {
    const auto& m = hs.scene.materials[size_t(e.material)];
    exact.push_back(Rgb{1, 1, 1} * (m.emission.r + m.rho.r * Ebar / (1 - rhobar)));
  }
  for (SolverKind kind : kAll) {
    const Solution s = rad::solver::solve(hs.scene, H, with(kind), engine);
    const double err = max_rel_error(s, exact);
    std::printf("sphere %-12s: %5d iterations, max rel err %.2e\n", name_of(kind).c_str(),
                s.report.iterations, err);
    EXPECT_TRUE(s.report.converged) << name_of(kind);
    // Default tolerance 1e-3; direct is exact up to the float rounding of F (1e-7
    // relative, amplified by 1/(1 - rhobar) ~ 3).
    EXPECT_LE(err, kind == SolverKind::direct ? 1e-6 : 1e-3) << name_of(kind);
    expect_balanced(s.report);
  }
}

// ---------------------------------------------------------------------------------------
// A closed cube, one patch per face, the ceiling emitting E = 1, every face rho. Exact
// face-to-face factors: adjacent 0.2000437, opposite 0.1998248. By symmetry three
// unknowns, top T, bottom D and side S:
//   T = 1 + rho (o D + 4 a S),  D = rho (o T + 4 a S),  S = rho (a T + a D + (2a + o) S),
// solved in exact rational arithmetic and rounded to 12 digits:
struct CubeCase {
  double rho, top, bottom, side;
};
const CubeCase kCube[] = {
    {0.5, 1.09090899232, 0.181745680773, 0.181836131726},
    {0.9, 2.37287541794, 1.52530453237, 1.52544601245},
    {0.99, 17.3616105447, 16.5267651338, 16.5269161196},
};

TEST(SolverStability, CubeOnePatchPerFaceMatchesTheExactSolution) {
  const double adjacent = 0.2000437, opposite = 0.1998248;
  for (const CubeCase& cc : kCube) {
    HandScene hs = rad::test::make_box(1.0, 1, 1, [&](int face, Rect& r) {
      r.rho = Rgb{1, 1, 1} * cc.rho;
      r.emission = face == 5 ? Rgb{1, 1, 1} : Rgb{};
    });
    // make_box order: -x, +x, -y, +y, floor, ceiling: faces 2k and 2k+1 are opposite.
    TableEngine engine(hs.hierarchy, [&](int p, int j) {
      if (p == j) return 0.0;
      return (p / 2 == j / 2) ? opposite : adjacent;
    });
    std::vector<Rgb> exact(6, Rgb{1, 1, 1} * cc.side);
    exact[4] = Rgb{1, 1, 1} * cc.bottom;
    exact[5] = Rgb{1, 1, 1} * cc.top;
    for (SolverKind kind : kAll) {
      const Solution s = rad::solver::solve(hs.scene, hs.hierarchy, with(kind, 1e-8), engine);
      const double err = max_rel_error(s, exact);
      std::printf("cube rho=%.2f %-12s: top %.10f bottom %.10f side %.10f, max rel err %.1e\n",
                  cc.rho, name_of(kind).c_str(), s.radiosity[5].r, s.radiosity[4].r,
                  s.radiosity[0].r, err);
      EXPECT_TRUE(s.report.converged) << name_of(kind);
      // 8 digits asked; what limits it is the float storage of F (6e-8 relative), which
      // the closed cube amplifies by up to 1/(1 - rho) = 100: 1e-5 at rho = 0.99, 1e-7
      // at rho = 0.5.
      EXPECT_LE(err, 1e-7 / (1 - cc.rho)) << name_of(kind) << " rho " << cc.rho;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Two unit squares 1e-3 apart, facing, rho = 0.99, the lower one emitting: one patch each,
// F = F_12 = F_21 from the closed form for directly opposed rectangles (Howell, C-11):
// 0.998005632 here. B_1 = E / (1 - rho^2 F^2), B_2 = rho F B_1: nearly singular
// (1 - rho^2 F^2 = 0.024), and the Jacobi iteration matrix has the eigenvalue -rho F
// that no ambient correction removes.
double opposed_squares(double gap) {
  const double X = 1 / gap, Y = 1 / gap;
  return 2 / (M_PI * X * Y) *
         (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
          X * std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y)) +
          Y * std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) - X * std::atan(X) -
          Y * std::atan(Y));
}

TEST(SolverStability, NearlyTouchingParallelPlates) {
  EXPECT_NEAR(opposed_squares(1.0), 0.1998249, 1e-7);  // the textbook value
  const double gap = 1e-3, rho = 0.99, E = 1, F = opposed_squares(gap);
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {rho, rho, rho}, {E, E, E}, "bottom"});
  hs.add({{0, 0, gap}, {0, 1, 0}, {1, 0, 0}, 1, 1, 1, 1, {rho, rho, rho}, {}, "top"});
  TableEngine engine(hs.hierarchy, [&](int p, int j) { return p == j ? 0.0 : F; });
  const double b1 = E / (1 - rho * rho * F * F), b2 = rho * F * b1;
  const std::vector<Rgb> exact = {Rgb{1, 1, 1} * b1, Rgb{1, 1, 1} * b2};
  for (SolverKind kind : kAll) {
    const Solution s = rad::solver::solve(hs.scene, hs.hierarchy, with(kind), engine);
    const double err = max_rel_error(s, exact);
    std::printf("plates %-12s: %5d iterations, max rel err %.2e, escaped %.3f of %.3f W\n",
                name_of(kind).c_str(), s.report.iterations, err, s.report.escaped_power,
                s.report.emitted_power);
    EXPECT_TRUE(s.report.converged) << name_of(kind);
    EXPECT_LE(err, 1e-3) << name_of(kind);
    expect_balanced(s.report);
    // Open at the rim: what escapes is what is not absorbed, to within the tolerance.
    EXPECT_NEAR(s.report.escaped_power, s.report.emitted_power - s.report.absorbed_power,
                2e-3 * s.report.emitted_power);
  }
}

// ---------------------------------------------------------------------------------------
// An open scene with the real engine: two parallel squares a unit apart. Converged, the
// escaped power is what is missing from the balance, and it is recomputed here from the
// rows: sum_p A_p Bbar_p (1 - sum_j F_pj) (the matrix solvers' definition; progressive's
// is the same sum over what was shot, Bbar - Ubar, which at convergence differs by
// less than the tolerance).
TEST(SolverEnergy, OpenSceneEscapedIsWhatTheBalanceMisses) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 4, 4, 2, 2, {0.3, 0.4, 0.5}, {5, 4, 3}, "bottom"});
  hs.add({{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 4, 4, 2, 2, {0.6, 0.5, 0.4}, {}, "top"});
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  const auto& H = hs.hierarchy;
  for (SolverKind kind : kAll) {
    const Solution s = rad::solver::solve(hs.scene, H, with(kind, 1e-6), engine);
    const auto& r = s.report;
    ASSERT_TRUE(r.converged) << name_of(kind);
    expect_balanced(r);
    double escaped = 0;
    for (int p = 0; p < static_cast<int>(H.patches.size()); ++p) {
      const auto& P = H.patches[size_t(p)];
      Rgb mean{};
      for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
        mean += s.radiosity[size_t(j)] * H.elements[size_t(j)].area;
      double row_sum = 0;
      for (const auto& f : engine.row(p)) row_sum += f.value;
      escaped += mean.sum() * (1 - row_sum);
    }
    EXPECT_NEAR(r.escaped_power, escaped, 1e-5 * escaped) << name_of(kind);
    EXPECT_NEAR(r.emitted_power - r.absorbed_power, escaped, 1e-5 * r.emitted_power) << name_of(kind);
    EXPECT_GT(escaped / r.emitted_power, 0.85);  // F = 0.2 between the squares
  }
}

// ---------------------------------------------------------------------------------------
// A small closed scene with colour, an occluder and point-free emission: every solver
// agrees with direct, to 1e-5 at a tight tolerance and to the tolerance at the default.
HandScene small_room() {
  HandScene hs = rad::test::make_box(1.0, 3, 1, [](int face, Rect& r) {
    r.rho = face == 0 ? Rgb{0.63, 0.06, 0.04} : face == 1 ? Rgb{0.15, 0.45, 0.09} : Rgb{0.73, 0.73, 0.73};
  });
  hs.add({{0.35, 0.35, 0.99}, {0, 0.3, 0}, {0.3, 0, 0}, 1, 1, 1, 1, {0.78, 0.78, 0.78}, {40, 30, 20}, "lamp"});
  hs.add({{0.2, 0.2, 0.4}, {0.4, 0, 0}, {0, 0.4, 0}, 2, 2, 1, 1, {0.7, 0.7, 0.7}, {}, "block_top"});
  return hs;
}

double power_diff(const HandScene& hs, const Solution& a, const Solution& b) {
  double num = 0, den = 0;
  for (size_t j = 0; j < a.radiosity.size(); ++j) {
    const double A = hs.hierarchy.elements[j].area;
    for (int c = 0; c < 3; ++c) {
      num += A * std::abs(a.radiosity[j][c] - b.radiosity[j][c]);
      den += A * b.radiosity[j][c];
    }
  }
  return num / den;
}

TEST(SolverAgreement, AllKindsAgreeWithDirect) {
  HandScene hs = small_room();
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  const Solution ref = rad::solver::solve(hs.scene, hs.hierarchy, with(SolverKind::direct), engine);
  ASSERT_TRUE(ref.report.converged);
  EXPECT_LT(ref.report.residual, 1e-6);  // exact up to float F and double rounding
  for (SolverKind kind : kAll) {
    for (double tol : {1e-3, 1e-6}) {
      const Solution s = rad::solver::solve(hs.scene, hs.hierarchy, with(kind, tol), engine);
      const double d = power_diff(hs, s, ref);
      std::printf("room %-12s tol %.0e: %5d iterations, diff to direct %.2e, estimate %.2e, "
                  "residual %.2e, %zu history rows\n",
                  name_of(kind).c_str(), tol, s.report.iterations, d, s.report.error_estimate,
                  s.report.residual, s.report.history.size());
      EXPECT_TRUE(s.report.converged);
      // The estimate is what the stopping rule holds below tol / 2; the true error
      // must be within the tolerance (and at 1e-6, within float rounding of F too).
      EXPECT_LT(d, std::max(tol, 1e-6)) << name_of(kind) << " " << tol;
      expect_balanced(s.report);
      ASSERT_FALSE(s.report.history.empty());
      EXPECT_EQ(s.report.history.back().iteration, s.report.iterations);
      EXPECT_NEAR(s.report.history.back().residual, s.report.residual, 1e-12);
      for (size_t k = 1; k < s.report.history.size(); ++k) {
        EXPECT_GT(s.report.history[k].iteration, s.report.history[k - 1].iteration);
        EXPECT_GE(s.report.history[k].elapsed_seconds, s.report.history[k - 1].elapsed_seconds);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Early stops: each leaves a valid (finite, non-negative, balanced) solution marked as
// not converged, with the reason.
void expect_valid_unconverged(const Solution& s, const std::string& reason, SolverKind kind) {
  EXPECT_FALSE(s.report.converged) << name_of(kind);
  EXPECT_EQ(s.report.stop_reason, reason) << name_of(kind);
  ASSERT_FALSE(s.report.history.empty());
  for (const Rgb& b : s.radiosity)
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(b[c]));
      ASSERT_GE(b[c], 0.0);
    }
  expect_balanced(s.report);
}

TEST(SolverStop, IterationCapTimeBudgetAndCancel) {
  HandScene hs = small_room();
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  for (SolverKind kind : {SolverKind::progressive, SolverKind::gauss_seidel, SolverKind::jacobi}) {
    SolverSettings cap = with(kind, 1e-9);
    cap.max_iterations = 3;
    const Solution a = rad::solver::solve(hs.scene, hs.hierarchy, cap, engine);
    EXPECT_EQ(a.report.iterations, 3);
    expect_valid_unconverged(a, "max_iterations", kind);

    SolverSettings budget = with(kind, 1e-9);
    budget.max_seconds = 1e-9;  // over before the first check
    expect_valid_unconverged(rad::solver::solve(hs.scene, hs.hierarchy, budget, engine),
                             "max_seconds", kind);
  }
  for (SolverKind kind : kAll) {
    std::atomic<bool> cancel{true};  // as if Ctrl-C came at once
    SolverSettings st = with(kind, 1e-9);
    st.cancel = &cancel;
    expect_valid_unconverged(rad::solver::solve(hs.scene, hs.hierarchy, st, engine), "cancelled", kind);
  }
}

// The progressive row cache: with no room for rows every row is recomputed at each use,
// and the result is the same bit for bit (rows are deterministic). GS and Jacobi need the
// whole matrix and refuse with a clear error.
TEST(SolverMemory, ProgressiveRecomputesRowsBeyondTheBudget) {
  HandScene hs = small_room();
  CachedEngine engine(hs.hierarchy, SolverSettings{}.form_factors);
  SolverSettings roomy = with(SolverKind::progressive, 1e-4), tight = roomy;
  tight.max_matrix_MiB = 0;
  const Solution a = rad::solver::solve(hs.scene, hs.hierarchy, roomy, engine);
  const Solution b = rad::solver::solve(hs.scene, hs.hierarchy, tight, engine);
  EXPECT_GT(a.report.matrix_bytes, 0u);
  EXPECT_EQ(b.report.matrix_bytes, 0u);
  ASSERT_EQ(a.report.iterations, b.report.iterations);
  for (size_t j = 0; j < a.radiosity.size(); ++j)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.radiosity[j][c], b.radiosity[j][c]);
  for (SolverKind kind : {SolverKind::gauss_seidel, SolverKind::jacobi}) {
    SolverSettings st = with(kind);
    st.max_matrix_MiB = 1e-4;
    EXPECT_THROW(rad::solver::solve(hs.scene, hs.hierarchy, st, engine), std::runtime_error);
  }
}

// ---------------------------------------------------------------------------------------
TEST(SolverInput, RejectsBadMaterialsAndOversizedDirect) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, {0.5, 0.5, 0.5}, {1, 1, 1});
  HandScene neg = hs;
  neg.scene.materials[2].emission = {1, -1, 1};
  HandScene one = hs;
  one.scene.materials[0].rho = {0.5, 1.0, 0.5};
  for (SolverKind kind : kAll) {
    EXPECT_THROW(rad::solver::solve(neg.scene, neg.hierarchy, with(kind)), std::invalid_argument);
    EXPECT_THROW(rad::solver::solve(one.scene, one.hierarchy, with(kind)), std::invalid_argument);
  }
  // One patch over the direct solver's limit: refused before any work.
  HandScene big;
  const int n = rad::solver::kDirectMaxPatches + 1;
  big.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, n, 1, n, {0.5, 0.5, 0.5}, {1, 1, 1}, "strip"});
  try {
    rad::solver::solve(big.scene, big.hierarchy, with(SolverKind::direct));
    ADD_FAILURE() << "direct accepted " << n << " patches";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("direct"), std::string::npos) << e.what();
  }
}

TEST(SolverKindNames, ParseAndPrintRoundTrip) {
  for (SolverKind k : kAll) EXPECT_EQ(rad::solver::parse_solver_kind(name_of(k)), k);
  EXPECT_EQ(rad::solver::parse_solver_kind("gauss_seidel"), SolverKind::gauss_seidel);
  EXPECT_THROW(rad::solver::parse_solver_kind("conjugate-gradient"), std::invalid_argument);
  std::vector<rad::solver::HistoryRow> h = {{0, 1, 0.5, std::nan(""), 0}, {3, 0.25, 0.125, 0.0625, 1.5}};
  EXPECT_EQ(rad::solver::history_csv(h),
            "iteration,unshot_fraction,residual,error_estimate,elapsed_seconds\n"
            "0,1,0.5,nan,0\n"
            "3,0.25,0.125,0.0625,1.5\n");
}

}  // namespace
