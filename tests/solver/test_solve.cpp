// solve(): furnaces, energy balance, point lights, the residual and the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "hand_scene.h"
#include "test_engines.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/solve.h"

namespace {

using rad::meshing::Rgb;
using rad::meshing::Vec3;
using rad::solver::Solution;
using rad::solver::SolverSettings;
using rad::solver::solve;
using rad::test::HandScene;
using rad::test::Rect;

// These tests pin down progressive refinement (shots, unshot power, the bookkeeping
// invariant); the other solvers are in test_solvers.cpp.
SolverSettings settings_with(double tolerance, int rays = 16) {
  SolverSettings s;
  s.solver = rad::solver::SolverKind::progressive;
  s.tolerance = tolerance;
  s.form_factors.visibility_rays = rays;
  return s;
}

// Power bookkeeping of the report: emitted = absorbed + unshot + escaped, exactly (only
// summation rounding) at any point of the iteration.
void expect_balanced(const rad::solver::SolveReport& r) {
  const double unshot = r.unshot_fraction * r.injected_power;
  EXPECT_NEAR(r.emitted_power, r.absorbed_power + unshot + r.escaped_power,
              1e-9 * r.emitted_power);
}

// ---------------------------------------------------------------------------------------
// Furnace: a closed box, every face emitting E and reflecting rho. The exact solution of
// B = E + rho F B is B* = E / (1 - rho) because every gather sum sum_p F_jp is 1 (see
// SolverFormFactor.GatherSumsOfAClosedBoxAreOne).
//
// Error bound. The bookkeeping invariant gives B - E - rho F B = -rho F Ubar (Ubar: the
// unshot radiosity left per patch), so e = B* - B = (I - rho F)^-1 rho F Ubar >= 0, and
// with unit row sums ||e||_inf <= rho / (1 - rho) max_j U_j: a rigorous bound from the
// solution itself. Since the iteration stops only once sum U A < tol * sum E A (and its
// error estimate is below tol / 2 as well, which at rho = 0.9 is the tighter), and Southwell
// keeps the unshot spread out (it always shoots the largest), max U is a small multiple
// c of the mean u E, giving e / B* <= c rho tol. Measured c < 1.5; asserted 3. The
// ambient term of Cohen et al. adds back rho * mean(U) / (1 - rho_avg), which for a
// uniform furnace is the mean of e: the corrected B is within a fraction of that.
class SolverFurnace : public ::testing::TestWithParam<double> {};

TEST_P(SolverFurnace, UniformBoxReachesEOverOneMinusRho) {
  const double rho = GetParam();
  const double E = 2.0;
  HandScene hs = rad::test::make_box(1.0, 4, 2, {rho, rho, rho}, {E, E, E});
  for (double tol : {1e-2, 1e-3, 1e-5}) {
    const Solution s = solve(hs.scene, hs.hierarchy, settings_with(tol));
    const auto& r = s.report;
    ASSERT_TRUE(r.converged);
    EXPECT_LT(r.unshot_fraction, tol);
    const double exact = E / (1 - rho);
    double max_u = 0, worst = 0;
    for (const Rgb& u : s.unshot) max_u = std::max(max_u, u.max());
    const Rgb ambient = rad::solver::ambient_term(hs.hierarchy, hs.scene, s.unshot);
    double worst_ambient = 0;
    for (size_t j = 0; j < s.radiosity.size(); ++j)
      for (int c = 0; c < 3; ++c) {
        const double b = s.radiosity[j][c];
        // B approaches from below (e >= 0), up to float rounding of the rows.
        EXPECT_LE(b, exact * (1 + 1e-6));
        EXPECT_LE(exact - b, rho / (1 - rho) * max_u + 1e-6 * exact);
        worst = std::max(worst, std::abs(b - exact) / exact);
        worst_ambient =
            std::max(worst_ambient, std::abs(b + rho * ambient[c] - exact) / exact);
      }
    std::printf("furnace rho=%.1f tol=%.0e: iterations %d, unshot %.2e, max rel err %.2e "
                "(%.2f rho tol), with ambient %.2e, residual %.2e\n",
                rho, tol, r.iterations, r.unshot_fraction, worst, worst / (rho * tol),
                worst_ambient, r.residual);
    EXPECT_LT(worst, 3 * rho * tol + 1e-6);
    EXPECT_LT(worst_ambient, worst + 1e-6);
    EXPECT_LT(r.residual, 10 * tol);
    expect_balanced(r);
  }
}

INSTANTIATE_TEST_SUITE_P(Solver, SolverFurnace, ::testing::Values(0.5, 0.9));

// ---------------------------------------------------------------------------------------
// A closed shoebox 2 x 1 x 0.7 whose faces have unrelated element grids (scaled by k) and
// an emitting ceiling. All power is eventually absorbed, so emitted = absorbed + unshot up
// to escaped_power, which in a closed scene is the quadrature error of the shooting row
// sums sum_j F_pj = sum_j A_j F(c_j -> p) / A_p (the midpoint rule over the receiving
// elements; the gather sums are exact). It shrinks as O(h^2). Measured |escaped| /
// emitted: 8.3e-3 (k = 1), 2.4e-3 (k = 2), 6.7e-4 (k = 4), negative (the row sums exceed
// 1: centroids next to a patch overestimate, as in C-11). Asserted: < 1.5e-2 / k^2 and a
// drop of at least 2.5x per halving of h. (A cube whose grids align with its patches is
// a poor test of this: its midpoint errors cancel by symmetry, to ~1e-8.)
HandScene shoebox(int k) {
  HandScene hs;
  const Vec3 ex{2, 0, 0}, ey{0, 1, 0}, ez{0, 0, 0.7}, o{0, 0, 0};
  const Rgb grey{0.6, 0.6, 0.6};
  hs.add({o, ey, ez, 3 * k, 2 * k, 1, 1, {0.7, 0.2, 0.2}, {}, "x0"});
  hs.add({o + ex, ez, ey, 5 * k, 3 * k, 1, 1, {0.2, 0.7, 0.2}, {}, "x1"});
  hs.add({o, ez, ex, 2 * k, 7 * k, 1, 1, grey, {}, "y0"});
  hs.add({o + ey, ex, ez, 4 * k, 3 * k, 2, 1, grey, {}, "y1"});
  hs.add({o, ex, ey, 6 * k, 4 * k, 2, 2, grey, {}, "floor"});
  hs.add({o + ez, ey, ex, 3 * k, 5 * k, 1, 1, {0.5, 0.5, 0.5}, {10, 9, 8}, "ceiling"});
  return hs;
}

TEST(SolverEnergy, ClosedBoxAbsorbsWhatItEmits) {
  double prev = 1;
  for (int k : {1, 2, 4}) {
    HandScene hs = shoebox(k);
    const Solution s = solve(hs.scene, hs.hierarchy, settings_with(1e-4));
    const auto& r = s.report;
    ASSERT_TRUE(r.converged);
    expect_balanced(r);
    const double unshot = r.unshot_fraction * r.injected_power;
    const double gap = std::abs(r.emitted_power - r.absorbed_power - unshot) / r.emitted_power;
    std::printf("shoebox k=%d: emitted %.6f W absorbed %.6f unshot %.2e escaped %.2e "
                "(%.2e relative)\n",
                k, r.emitted_power, r.absorbed_power, unshot, r.escaped_power, gap);
    EXPECT_NEAR(gap, std::abs(r.escaped_power) / r.emitted_power, 1e-9);
    EXPECT_LT(gap, 1.5e-2 / (k * k));
    // O(h^2) until float rounding of the rows (~1e-7 relative per entry) takes over:
    // area-averaged rows (adaptive quadrature over the receiver) sit at that floor already.
    EXPECT_LT(gap, std::max(prev / 2.5, 1e-6));
    prev = gap;
    // emitted_power: sum over channels of E A = (10 + 9 + 8) * 2 m^2.
    EXPECT_NEAR(r.emitted_power, 27 * 2.0, 1e-9);
  }
}

// Two parallel unit squares facing each other, one emitting: most light escapes. The
// escaped power is recomputed here independently of the solver's bookkeeping: patch p
// has sent Bbar_p - Ubar_p in total (every increment of B is also added to U, and a shot
// removes the patch's U), of which the fraction 1 - sum_j F_pj reached no element; the
// rows are recomputed with the same seed, so they are the very rows the solver used.
TEST(SolverEnergy, OpenSceneEmittedIsAbsorbedPlusEscaped) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 8, 8, 2, 2, {0.3, 0.4, 0.5}, {5, 4, 3}, "bottom"});
  hs.add({{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 8, 8, 2, 2, {0.6, 0.5, 0.4}, {}, "top"});
  SolverSettings st = settings_with(1e-6);
  const Solution s = solve(hs.scene, hs.hierarchy, st);
  const auto& r = s.report;
  ASSERT_TRUE(r.converged);
  expect_balanced(r);

  const auto& H = hs.hierarchy;
  rad::solver::Visibility vis(H);
  double escaped = 0;
  for (int p = 0; p < static_cast<int>(H.patches.size()); ++p) {
    const auto& P = H.patches[size_t(p)];
    Rgb sent{};
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      sent += (s.radiosity[size_t(j)] - s.unshot[size_t(j)]) * H.elements[size_t(j)].area;
    double row_sum = 0;
    for (const auto& f : rad::solver::patch_row(H, vis, p, st.form_factors.visibility_rays, st.form_factors.seed))
      row_sum += f.value;
    escaped += sent.sum() * (1 - row_sum);
  }
  EXPECT_NEAR(r.escaped_power, escaped, 1e-9 * escaped);
  const double unshot = r.unshot_fraction * r.injected_power;
  EXPECT_NEAR(r.emitted_power, r.absorbed_power + escaped + unshot, 1e-9 * r.emitted_power);
  // Physically: F = 0.2 between the squares, so ~80% of the first emission escapes at
  // once, and most of what the top reflects escapes too.
  EXPECT_GT(escaped / r.emitted_power, 0.85);
  EXPECT_LT(escaped / r.emitted_power, 0.95);
}

// ---------------------------------------------------------------------------------------
// Point light over a floor in millimetres: B = rho Phi cos(theta) / (4 pi r^2), r in
// metres, at each element centroid; nothing else in the scene, so no interreflection.
TEST(SolverPointLight, FloorUnderALightInMillimetres) {
  HandScene hs;
  hs.scene.unit = "mm";
  hs.scene.meters_per_unit = 0.001;
  hs.add({{0, 0, 0}, {2000, 0, 0}, {0, 2000, 0}, 4, 4, 1, 1, {0.6, 0.5, 0.4}, {}, "floor"});
  rad::meshing::PointLight light;
  light.position = {700, 900, 1500};
  light.power_W = 100;
  light.color = {1, 0.5, 0.25};
  hs.scene.lights.push_back(light);
  const Solution s = solve(hs.scene, hs.hierarchy, settings_with(1e-6));
  ASSERT_TRUE(s.report.converged);
  double power = 0;
  for (size_t j = 0; j < hs.hierarchy.elements.size(); ++j) {
    const auto& e = hs.hierarchy.elements[j];
    const Vec3 d = light.position - e.centroid;
    const double r_m = length(d) * 0.001;
    const double cos_theta = d.z / length(d);
    const double E = light.power_W * cos_theta / (4 * M_PI * r_m * r_m);
    const Rgb expected_H = light.color * E;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(s.irradiance[j][c], expected_H[c], 1e-12 * E);
      EXPECT_NEAR(s.radiosity[j][c], hs.scene.materials[0].rho[c] * expected_H[c], 1e-12 * E);
    }
    power += expected_H.sum() * e.area * 1e-6;
  }
  // The light reaching the floor, in W (element areas are mm^2).
  EXPECT_NEAR(s.report.emitted_power, power, 1e-12 * power);
  expect_balanced(s.report);
}

TEST(SolverPointLight, ShadowRayBlocksTheLight) {
  HandScene hs;
  hs.add({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 4, 4, 1, 1, {0.5, 0.5, 0.5}, {}, "floor"});
  // A plate at z = 1 over x < 1, the light at x = 0.5, z = 2: the segment from a floor
  // centroid at x_c crosses z = 1 at (x_c + 0.5) / 2, so centroids with x_c < 1.5 are in
  // the shadow (the centroids are at x = 0.25, 0.75, 1.25, 1.75: 3 of 4 columns).
  hs.add({{-5, -5, 1}, {6, 0, 0}, {0, 10, 0}, 1, 1, 1, 1, {0.0, 0.0, 0.0}, {}, "plate"});
  rad::meshing::PointLight light;
  light.position = {0.5, 1, 2};
  light.power_W = 50;
  hs.scene.lights.push_back(light);
  const Solution s = solve(hs.scene, hs.hierarchy, settings_with(1e-6));
  for (size_t j = 0; j < 16; ++j) {
    const auto& e = hs.hierarchy.elements[j];
    const double x_at_plate = 0.5 * (e.centroid.x + light.position.x);
    if (x_at_plate < 1)
      EXPECT_EQ(s.irradiance[j].sum(), 0.0) << e.centroid.x;
    else
      EXPECT_GT(s.irradiance[j].sum(), 0.0) << e.centroid.x;
  }
}

// ---------------------------------------------------------------------------------------
// A box with a coloured wall, an emitting ceiling patch and a floating occluder: the
// report is filled, the residual is small at convergence and falls with the tolerance.
HandScene cornellish(int n) {
  HandScene hs = rad::test::make_box(1.0, n, 2, [](int face, Rect& r) {
    r.rho = face == 0 ? Rgb{0.63, 0.06, 0.04} : face == 1 ? Rgb{0.15, 0.45, 0.09}
                                                         : Rgb{0.73, 0.73, 0.73};
  });
  // A lamp just below the ceiling, facing down, and a block top floating mid-air.
  hs.add({{0.35, 0.35, 0.99}, {0, 0.3, 0}, {0.3, 0, 0}, 2, 2, 1, 1, {0.78, 0.78, 0.78},
          {40, 30, 20}, "lamp"});
  hs.add({{0.2, 0.2, 0.4}, {0.4, 0, 0}, {0, 0.4, 0}, 4, 4, 2, 2, {0.7, 0.7, 0.7}, {}, "block_top"});
  hs.add({{0.2, 0.2, 0.4}, {0, 0.4, 0}, {0.4, 0, 0}, 4, 4, 2, 2, {0.7, 0.7, 0.7}, {},
          "block_bottom"});
  return hs;
}

TEST(SolverReport, ResidualIsSmallAtConvergenceAndFieldsAreFilled) {
  HandScene hs = cornellish(8);
  // The rows once for the three tolerances (they are deterministic: same result).
  rad::test::CachedEngine engine(hs.hierarchy, settings_with(1e-2).form_factors);
  double prev_residual = 1;
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    int calls = 0, last_iteration = -1;
    const Solution s = solve(hs.scene, hs.hierarchy, settings_with(tol), engine,
                             [&](const rad::solver::Progress& p) {
                               ++calls;
                               last_iteration = p.iteration;
                             });
    const auto& r = s.report;
    std::printf("cornellish tol=%.0e: %d shots, residual %.2e, unshot %.2e, %llu rays, "
                "%llu entries, ff %.3f s, solve %.3f s, escaped %.2e W of %.3f W\n",
                tol, r.iterations, r.residual, r.unshot_fraction,
                static_cast<unsigned long long>(r.rays_cast),
                static_cast<unsigned long long>(r.form_factors_stored), r.form_factor_seconds,
                r.solve_seconds, r.escaped_power, r.emitted_power);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.unshot_fraction, tol);
    EXPECT_LT(r.residual, 10 * tol);
    EXPECT_GT(r.residual, 0.0);
    EXPECT_LT(r.residual, prev_residual);
    prev_residual = r.residual;
    EXPECT_EQ(r.input_polygons, 9);
    EXPECT_EQ(r.patches, 6 * 4 + 1 + 4 + 4);
    EXPECT_EQ(r.elements, 6 * 64 + 4 + 16 + 16);
    // Rays (the library's default) for the blocks' partly hidden pairs only.
    EXPECT_GT(r.rays_cast, 0u);
    EXPECT_GT(r.form_factor_diagnostics.visibility.rays, 0u);
    EXPECT_EQ(r.rays_cast, 16 * r.form_factor_diagnostics.visibility.rays);
    EXPECT_GT(r.form_factors_stored, 0u);
    EXPECT_GT(r.form_factor_seconds, 0.0);
    EXPECT_GE(r.solve_seconds, 0.0);
    EXPECT_GT(r.iterations, 0);
    EXPECT_EQ(r.tolerance, tol);
    EXPECT_NEAR(r.emitted_power, 90 * 0.09, 1e-9);
    EXPECT_NEAR(r.injected_power, r.emitted_power, 1e-12);  // no point lights
    EXPECT_GT(r.absorbed_power, 0.9 * r.emitted_power);
    expect_balanced(r);
    EXPECT_GE(calls, 1);  // at least the final call
    EXPECT_EQ(last_iteration, r.iterations);
    ASSERT_EQ(s.radiosity.size(), hs.hierarchy.elements.size());
    ASSERT_EQ(s.irradiance.size(), hs.hierarchy.elements.size());
    ASSERT_EQ(s.unshot.size(), hs.hierarchy.elements.size());
    for (size_t j = 0; j < s.radiosity.size(); ++j)
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(s.radiosity[j][c]));
        ASSERT_GE(s.radiosity[j][c], 0.0);
        ASSERT_GE(s.irradiance[j][c], 0.0);
      }
  }
}

TEST(SolverReport, IterationCapStopsUnconverged) {
  HandScene hs = cornellish(4);
  SolverSettings st = settings_with(1e-6);
  st.max_iterations = 3;
  const Solution s = solve(hs.scene, hs.hierarchy, st);
  EXPECT_EQ(s.report.iterations, 3);
  EXPECT_FALSE(s.report.converged);
  EXPECT_GT(s.report.unshot_fraction, 1e-6);
  expect_balanced(s.report);
  const Rgb ambient = rad::solver::ambient_term(hs.hierarchy, hs.scene, s.unshot);
  EXPECT_GT(std::min({ambient.r, ambient.g, ambient.b}), 0.0);
}

TEST(SolverReport, ResultDoesNotDependOnThreadCount) {
  HandScene hs = cornellish(4);
  SolverSettings one = settings_with(1e-4), two = one;
  one.threads = 1;
  two.threads = 2;
  const Solution a = solve(hs.scene, hs.hierarchy, one);
  const Solution b = solve(hs.scene, hs.hierarchy, two);
  ASSERT_EQ(a.report.iterations, b.report.iterations);
  EXPECT_EQ(a.report.rays_cast, b.report.rays_cast);
  for (size_t j = 0; j < a.radiosity.size(); ++j)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.radiosity[j][c], b.radiosity[j][c]);
}

// Form factors and the radiosity equation are scale-free: the same box in metres and in
// millimetres gives the same B (W/m^2) and the same powers (W). Only float rounding of
// the BVH and of the rows differs, and the adaptive quadrature's split decisions it can
// flip (each within the 1e-5 tolerance of a pair).
TEST(SolverReport, SceneUnitDoesNotChangeTheSolution) {
  HandScene m = cornellish(4);
  HandScene mm = m;
  mm.scene.unit = "mm";
  mm.scene.meters_per_unit = 0.001;
  for (auto& v : mm.hierarchy.vertices) v *= 1000;
  for (auto& v : mm.hierarchy.triangle_vertices) v *= 1000;
  for (auto& e : mm.hierarchy.elements) {
    e.centroid *= 1000;
    e.area *= 1e6;
  }
  for (auto& p : mm.hierarchy.patches) {
    for (auto& c : p.corners) c *= 1000;
    p.centroid *= 1000;
    p.area *= 1e6;
  }
  const Solution a = solve(m.scene, m.hierarchy, settings_with(1e-4));
  const Solution b = solve(mm.scene, mm.hierarchy, settings_with(1e-4));
  EXPECT_NEAR(a.report.emitted_power, b.report.emitted_power, 1e-9 * a.report.emitted_power);
  EXPECT_NEAR(a.report.absorbed_power, b.report.absorbed_power, 1e-5 * a.report.absorbed_power);
  for (size_t j = 0; j < a.radiosity.size(); ++j)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(a.radiosity[j][c], b.radiosity[j][c], 3e-5 * (1 + a.radiosity[j][c]));
}

TEST(SolverReport, DarkSceneIsTriviallyConverged) {
  HandScene hs = rad::test::make_box(1.0, 2, 1, {0.5, 0.5, 0.5}, {});
  const Solution s = solve(hs.scene, hs.hierarchy, settings_with(1e-3));
  EXPECT_TRUE(s.report.converged);
  EXPECT_EQ(s.report.iterations, 0);
  EXPECT_EQ(s.report.unshot_fraction, 0.0);
  EXPECT_EQ(s.report.residual, 0.0);
  for (const Rgb& b : s.radiosity) EXPECT_EQ(b.sum(), 0.0);
}

TEST(SolverReport, InconsistentInputThrows) {
  HandScene hs = rad::test::make_box(1.0, 2, 1, {0.5, 0.5, 0.5}, {1, 1, 1});
  HandScene bad_material = hs;
  bad_material.hierarchy.elements[3].material = 99;
  EXPECT_THROW(solve(bad_material.scene, bad_material.hierarchy, {}), std::invalid_argument);
  HandScene bad_rho = hs;
  bad_rho.scene.materials[0].rho = {1.0, 0.5, 0.5};
  EXPECT_THROW(solve(bad_rho.scene, bad_rho.hierarchy, {}), std::invalid_argument);
  HandScene bad_patch = hs;
  bad_patch.hierarchy.patches[0].element_count = 1000;
  EXPECT_THROW(solve(bad_patch.scene, bad_patch.hierarchy, {}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
TEST(SolverSummary, AreaWeightedMeansPerSurfaceInSquareMetres) {
  HandScene hs;
  hs.scene.meters_per_unit = 0.01;  // cm
  hs.add({{0, 0, 0}, {100, 0, 0}, {0, 50, 0}, 2, 2, 1, 1, {0.2, 0.4, 0.6}, {3, 0, 0}, "a"});
  hs.add({{0, 0, 10}, {0, 50, 0}, {100, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "b"});
  hs.scene.surfaces.push_back({"empty"});  // a surface without elements
  Solution s;
  s.radiosity.assign(hs.hierarchy.elements.size(), Rgb{});
  for (int j = 0; j < 4; ++j) s.radiosity[size_t(j)] = {double(j), 1, 2};
  s.radiosity[4] = {7, 8, 9};
  const auto sum = rad::solver::summarize_surfaces(hs.scene, hs.hierarchy, s);
  ASSERT_EQ(sum.size(), 3u);
  EXPECT_EQ(sum[0].name, "a");
  EXPECT_NEAR(sum[0].area_m2, 0.5, 1e-12);
  EXPECT_NEAR(sum[0].radiosity.r, 1.5, 1e-12);
  EXPECT_NEAR(sum[0].rho.b, 0.6, 1e-12);
  EXPECT_NEAR(sum[0].emission.r, 3, 1e-12);
  EXPECT_NEAR(sum[1].radiosity.b, 9, 1e-12);
  EXPECT_EQ(sum[2].name, "empty");
  EXPECT_EQ(sum[2].area_m2, 0.0);
  EXPECT_EQ(sum[2].radiosity.sum(), 0.0);
  EXPECT_EQ(sum[2].rho.sum(), 0.0);
}

TEST(SolverSummary, AmbientTermFollowsCohen1988) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.2, 0.2, 0.2}, {}, "small"});
  hs.add({{0, 0, 1}, {0, 3, 0}, {1, 0, 0}, 1, 1, 1, 1, {0.6, 0.6, 0.6}, {}, "large"});
  std::vector<Rgb> unshot = {{4, 0, 0}, {0, 0, 2}};
  const Rgb a = rad::solver::ambient_term(hs.hierarchy, hs.scene, unshot);
  const double rho_avg = (0.2 * 1 + 0.6 * 3) / 4;
  EXPECT_NEAR(a.r, (4.0 * 1 / 4) / (1 - rho_avg), 1e-12);
  EXPECT_NEAR(a.g, 0.0, 1e-12);
  EXPECT_NEAR(a.b, (2.0 * 3 / 4) / (1 - rho_avg), 1e-12);
  EXPECT_THROW(rad::solver::ambient_term(hs.hierarchy, hs.scene, {}), std::invalid_argument);
}

}  // namespace
