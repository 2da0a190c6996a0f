// The hierarchical solver (issue 13: links between the nodes of the patches' trees,
// split where the oracle asks) against closed forms and the two-level system.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "rad/solver/solve.h"
#include "rooms.h"
#include "system.h"

using namespace rad;
using rad::solver::SolverKind;
using rad::solver::SolverSettings;
using rad::solver::VisibilityMethod;
using meshing::Rgb;

namespace {

Rgb grey(double x) { return {x, x, x}; }

SolverSettings settings(SolverKind kind, double tol) {
  SolverSettings s;
  s.solver = kind;
  s.tolerance = tol;
  s.form_factors.visibility = VisibilityMethod::exact;
  return s;
}

double worst_relative(const std::vector<Rgb>& B, double exact) {
  double w = 0;
  for (const Rgb& b : B) w = std::max(w, std::abs(b.r - exact) / exact);
  return w;
}

void expect_energy_balance(const rad::solver::SolveReport& r) {
  const double rhs = r.absorbed_power + r.escaped_power + r.unshot_fraction * r.injected_power;
  EXPECT_NEAR(r.emitted_power, rhs, 1e-9 * r.emitted_power);
}

}  // namespace

// A convex closed room, every face emitting E with reflectance rho: B = E / (1 - rho)
// everywhere. The oracle sums each receiving node's deviations across it with their signs
// (in a closed room of one radiosity they cancel at every point) and the shooters' B is
// uniform, so the patch-to-patch links are already exact and stay coarse: B within the
// tolerance, up to the links' row sums (measured 1e-6 at rho 0.5, 8e-5 at 0.99).
TEST(Hierarchical, ConvexFurnaceIsExact) {
  for (double tol : {1e-2, 1e-3})
    for (double rho : {0.5, 0.9, 0.99}) {
      const rad::test::HandScene hs = rad::test::plan_room({{0, 0}}, 1.0, 1.0, 8, 2, grey(rho), grey(1.0));
      const auto sol = rad::solver::solve(hs.scene, hs.hierarchy, settings(SolverKind::hierarchical, tol));
      ASSERT_TRUE(sol.report.converged) << rho;
      EXPECT_LT(worst_relative(sol.radiosity, 1 / (1 - rho)), tol) << tol << " " << rho;
      EXPECT_GT(sol.report.links_coarse, 0u);
      EXPECT_EQ(sol.report.links_element, 0u) << tol << " " << rho;
      expect_energy_balance(sol.report);
    }
}

// With a tolerance so tight that every link that can carry an error is refined on both
// sides, the hierarchical solution is the element-to-element system: the two-level one
// with one-element patches (the same elements, the same kernel: the estimator equals
// patch_row's entries to 6e-8, test_pair_estimator). A room lit by one wall, where the
// kernel's spread and B's matter everywhere; elements matched by centroid.
TEST(Hierarchical, EveryLinkRefinedIsTheElementToElementSystem) {
  auto lit = [](int patches) {
    rad::test::HandScene hs = rad::test::plan_room({{0, 0}, {1, 0}}, 1.0, 1.0, 4, patches, grey(0.7), grey(0.0));
    for (size_t k = 0; k < hs.hierarchy.elements.size(); ++k) {
      const auto& e = hs.hierarchy.elements[k];
      if (e.centroid.x < 1e-9) hs.scene.materials[static_cast<size_t>(e.material)].emission = grey(1.0);
    }
    return hs;
  };
  const rad::test::HandScene coarse = lit(2), fine = lit(4);
  const auto hier = rad::solver::solve(coarse.scene, coarse.hierarchy, settings(SolverKind::hierarchical, 1e-9));
  const auto flat = rad::solver::solve(fine.scene, fine.hierarchy, settings(SolverKind::gauss_seidel, 1e-9));
  ASSERT_TRUE(hier.report.converged);
  EXPECT_GT(hier.report.links_refined, 0u);
  ASSERT_EQ(coarse.hierarchy.elements.size(), fine.hierarchy.elements.size());
  auto key = [](const meshing::Vec3& c) {
    return std::make_tuple(std::round(c.x * 1e6), std::round(c.y * 1e6), std::round(c.z * 1e6));
  };
  std::map<std::tuple<double, double, double>, double> by_centroid;
  for (size_t j = 0; j < fine.hierarchy.elements.size(); ++j)
    by_centroid[key(fine.hierarchy.elements[j].centroid)] = flat.radiosity[j].r;
  double worst = 0, scale = 0;
  for (const Rgb& b : flat.radiosity) scale = std::max(scale, b.r);
  for (size_t j = 0; j < coarse.hierarchy.elements.size(); ++j) {
    const auto it = by_centroid.find(key(coarse.hierarchy.elements[j].centroid));
    ASSERT_NE(it, by_centroid.end());
    worst = std::max(worst, std::abs(hier.radiosity[j].r - it->second) / scale);
  }
  EXPECT_LT(worst, 1e-5);
  expect_energy_balance(hier.report);
}

// At a loose tolerance most links stay coarse or patch to element, and element to element
// only where the light changes fast: far fewer links than the element-to-element system
// (the two-level one with one-element patches), whose answer it approaches from the
// two-level one's -- a room lit from its ceiling, surface means compared.
TEST(Hierarchical, FewLinksTowardsTheElementToElementAnswer) {
  auto lit = [](int patches) {
    rad::test::HandScene hs = rad::test::l_room(8, patches, grey(0.5), grey(0.0));
    for (size_t k = 0; k < hs.hierarchy.elements.size(); ++k) {
      const auto& e = hs.hierarchy.elements[k];
      if (e.centroid.z > 1 - 1e-9) hs.scene.materials[static_cast<size_t>(e.material)].emission = grey(1.0);
    }
    return hs;
  };
  const rad::test::HandScene hs = lit(2), flat_hs = lit(8);
  SolverSettings s2 = settings(SolverKind::gauss_seidel, 1e-6), sh = settings(SolverKind::hierarchical, 3e-2 / rad::solver::detail::kLinkBoundScale);
  const auto two = rad::solver::solve(hs.scene, hs.hierarchy, s2);
  const auto flat = rad::solver::solve(flat_hs.scene, flat_hs.hierarchy, s2);
  const auto hier = rad::solver::solve(hs.scene, hs.hierarchy, sh);
  ASSERT_TRUE(hier.report.converged);
  const auto m2 = rad::solver::summarize_surfaces(hs.scene, hs.hierarchy, two);
  const auto mf = rad::solver::summarize_surfaces(flat_hs.scene, flat_hs.hierarchy, flat);
  const auto mh = rad::solver::summarize_surfaces(hs.scene, hs.hierarchy, hier);
  ASSERT_EQ(m2.size(), mh.size());
  ASSERT_EQ(mf.size(), mh.size());
  double off_two = 0, off_hier = 0;
  for (size_t k = 0; k < mf.size(); ++k) {
    if (!(mf[k].radiosity.r > 0)) continue;
    off_two = std::max(off_two, std::abs(m2[k].radiosity.r - mf[k].radiosity.r) / mf[k].radiosity.r);
    off_hier = std::max(off_hier, std::abs(mh[k].radiosity.r - mf[k].radiosity.r) / mf[k].radiosity.r);
  }
  // Measured: 40,109 links against the element system's 559,024 (the two-level: 35,904);
  // the worst surface mean 0.20% from the element system's, the two-level's 0.59%.
  EXPECT_LT(hier.report.form_factors_stored, flat.report.form_factors_stored / 4);
  EXPECT_LT(off_hier, off_two / 2);
  expect_energy_balance(hier.report);
}

// Stopped while the links are made (a cancel, the time budget): a valid first iterate,
// marked not converged with the reason, the energy balance intact.
TEST(Hierarchical, StopsEarlyWithAValidSolution) {
  const rad::test::HandScene hs = rad::test::l_room(4, 2, grey(0.5), grey(1.0));
  SolverSettings s = settings(SolverKind::hierarchical, 1e-3);
  s.max_seconds = 1e-9;
  const auto timed = rad::solver::solve(hs.scene, hs.hierarchy, s);
  EXPECT_FALSE(timed.report.converged);
  EXPECT_EQ(timed.report.stop_reason, "max_seconds");
  for (const Rgb& b : timed.radiosity) EXPECT_NEAR(b.r, 1.0, 1e-12);  // B = E: nothing gathered yet
  expect_energy_balance(timed.report);
  std::atomic<bool> cancel{true};
  s.max_seconds = 0;
  s.cancel = &cancel;
  const auto cancelled = rad::solver::solve(hs.scene, hs.hierarchy, s);
  EXPECT_FALSE(cancelled.report.converged);
  EXPECT_EQ(cancelled.report.stop_reason, "cancelled");
  expect_energy_balance(cancelled.report);
}

// The memory budget: refinement stops once the links would pass max_matrix_MiB, and the
// solve goes on with the links it has -- a valid, energy-balanced solution, reported as
// capped; with room to spare the same scene refines further.
TEST(Hierarchical, RefinementStopsAtTheMemoryBudget) {
  auto lit = [] {
    rad::test::HandScene hs = rad::test::l_room(8, 2, grey(0.5), grey(0.0));
    for (size_t k = 0; k < hs.hierarchy.elements.size(); ++k)
      if (hs.hierarchy.elements[k].centroid.z > 1 - 1e-9)
        hs.scene.materials[static_cast<size_t>(hs.hierarchy.elements[k].material)].emission = grey(1.0);
    return hs;
  };
  const rad::test::HandScene hs = lit();
  SolverSettings s = settings(SolverKind::hierarchical, 1e-3);
  const auto free = rad::solver::solve(hs.scene, hs.hierarchy, s);
  s.max_matrix_MiB = 0.5;  // ~2,400 links; the patch pairs alone are 2,318 (measured: 2,521 kept)
  const auto tight = rad::solver::solve(hs.scene, hs.hierarchy, s);
  EXPECT_FALSE(free.report.links_capped);
  EXPECT_TRUE(tight.report.links_capped);
  EXPECT_TRUE(tight.report.converged);
  EXPECT_LT(tight.report.form_factors_stored, free.report.form_factors_stored / 10);  // 185,983 free
  EXPECT_LT(tight.report.form_factors_stored, 3000u);
  expect_energy_balance(tight.report);
}
