// The Cornell box through meshing and the solver: reciprocity of its element form
// factors and the energy balance of the converged solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/solve.h"

using namespace rad;

namespace {

meshing::Scene cornell() {
  meshing::Scene s = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
  meshing::validate_scene(s);
  return s;
}

}  // namespace

// With one element per patch, patch_row gives the element-to-element matrix both ways.
// Without shadow rays the only error is the receiver quadrature's; with them, the
// visibility estimate adds its own (stratified, ~1/rays at a partly hidden pair).
struct ReciprocityError {
  double aggregate;  // sum |A_i F_ij - A_j F_ji| / sum (A_i F_ij + A_j F_ji)/2, all pairs
  double far;        // the same over pairs further apart than 4 element sizes
  double worst_far;  // worst single far pair carrying at least 1e-4 of the exchange
};

// `empty`: without the two blocks. Unoccluded factors (rays = 0) are only meaningful there:
// with the blocks, surfaces behind them would count as seen, rows would sum past 1 and be
// scaled back, which breaks reciprocity by construction.
ReciprocityError cornell_reciprocity(int rays, bool empty) {
  meshing::Scene scene = cornell();
  if (empty) {
    std::vector<meshing::Polygon> kept;
    for (const auto& poly : scene.polygons) {
      if (scene.surfaces[poly.surface].name.find("block") == std::string::npos) kept.push_back(poly);
    }
    scene.polygons = kept;
  }
  meshing::MeshingOptions opt;
  opt.patch_size = 70;
  opt.element_size = 70;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  EXPECT_EQ(h.patches.size(), h.elements.size());
  const int n = int(h.elements.size());
  solver::Visibility vis(h);
  std::vector<std::vector<float>> F(n, std::vector<float>(n, 0.f));
  for (int p = 0; p < n; ++p) {
    EXPECT_EQ(h.patches[p].element_count, 1);
    const int i = h.patches[p].first_element;
    for (const auto& e : solver::patch_row(h, vis, p, rays, 7)) F[i][e.element] = e.value;
  }
  double sum_abs = 0, sum = 0, far_abs = 0, far_sum = 0, max_exchange = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) max_exchange = std::max(max_exchange, h.elements[i].area * double(F[i][j]));
  ReciprocityError r{0, 0, 0};
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double a = h.elements[i].area * F[i][j], b = h.elements[j].area * F[j][i];
      EXPECT_TRUE(std::isfinite(a) && std::isfinite(b));
      EXPECT_GE(std::min(F[i][j], F[j][i]), 0.f);
      sum_abs += std::abs(a - b);
      sum += 0.5 * (a + b);
      const double d = meshing::length(h.elements[i].centroid - h.elements[j].centroid);
      const double size = std::sqrt(std::max(h.elements[i].area, h.elements[j].area));
      if (d > 4 * size) {
        far_abs += std::abs(a - b);
        far_sum += 0.5 * (a + b);
        if (std::max(a, b) > 1e-4 * max_exchange) {
          r.worst_far = std::max(r.worst_far, std::abs(a - b) / std::max(a, b));
        }
      }
    }
  }
  r.aggregate = sum_abs / sum;
  r.far = far_abs / far_sum;
  return r;
}

TEST(IntegrationCornell, ReciprocityOfUnoccludedElementFormFactors) {
  const ReciprocityError r = cornell_reciprocity(0, true);
  RecordProperty("aggregate", std::to_string(r.aggregate));
  RecordProperty("far", std::to_string(r.far));
  RecordProperty("worst_far", std::to_string(r.worst_far));
  std::printf("unoccluded: aggregate %.4g far %.4g worst far %.4g\n", r.aggregate, r.far, r.worst_far);
  // Measured 3.5e-6 / 9.7e-7 / 1.5e-4 (deterministic: no rays). Each direction is an
  // adaptive quadrature of the same double area integral with a budget of 1e-5 relative
  // per pair (patch_row's default), stored as float (6e-8): pairs agree to that budget,
  // the worst far pair (tiny exchange at grazing angles) to ~1e-4.
  EXPECT_LT(r.aggregate, 2e-5);
  EXPECT_LT(r.far, 1e-5);
  EXPECT_LT(r.worst_far, 5e-4);
}

TEST(IntegrationCornell, ReciprocityOfElementFormFactorsWithOcclusion) {
  const ReciprocityError r = cornell_reciprocity(64, false);
  std::printf("64 rays: aggregate %.4g far %.4g worst far %.4g\n", r.aggregate, r.far, r.worst_far);
  // Measured 0.0082 / 0.015: with the blocks the only error left is the visibility
  // estimate, 64 stratified rays drawn independently in each direction (~1/64 at a
  // partly hidden pair); single pairs can disagree fully where 4 agreeing rays settle
  // one direction and not the other, so no per-pair bound here.
  EXPECT_LT(r.aggregate, 0.015);
  EXPECT_LT(r.far, 0.025);
}

// The box is open at the front: at convergence, emitted = absorbed + escaped + unshot,
// where the escaped power is counted independently from the row sums.
TEST(IntegrationCornell, EnergyBalanceOfTheOpenBox) {
  const meshing::Scene scene = cornell();
  meshing::MeshingOptions opt;
  opt.patch_size = 140;
  opt.element_size = 70;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  // The two-level system, whose rows are recounted below (the hierarchy: its twin at the end).
  solver::SolverSettings st;
  st.tolerance = 1e-4;
  st.solver = solver::SolverKind::gauss_seidel;
  const solver::Solution sol = solver::solve(scene, h, st);
  ASSERT_TRUE(sol.report.converged);
  EXPECT_LT(sol.report.unshot_fraction, 1e-4);
  EXPECT_LT(sol.report.residual, 1e-2);
  EXPECT_GT(sol.report.absorbed_power, 0.5 * sol.report.emitted_power);
  EXPECT_LT(sol.report.absorbed_power, sol.report.emitted_power);

  // Escaped, recounted from the rows: each patch sends (B - unshot) A over its elements
  // (what it has shot so far), of which 1 - (row sum) reaches no element.
  solver::Visibility vis(h);
  const double m2 = scene.meters_per_unit * scene.meters_per_unit;
  double escaped = 0;
  for (int p = 0; p < int(h.patches.size()); ++p) {
    double row_sum = 0;
    for (const auto& e : solver::patch_row(h, vis, p, st.form_factors.visibility_rays, st.form_factors.seed)) row_sum += e.value;
    const auto& patch = h.patches[p];
    double sent = 0;
    for (int k = patch.first_element; k < patch.first_element + patch.element_count; ++k) {
      sent += (sol.radiosity[k] - sol.unshot[k]).sum() * h.elements[k].area * m2;
    }
    escaped += (1.0 - row_sum) * sent;
  }
  EXPECT_NEAR(escaped / sol.report.escaped_power, 1.0, 1e-6);
  // About a third of the light leaves through the open front: the walls face it.
  EXPECT_GT(escaped, 0.1 * sol.report.emitted_power);
  EXPECT_LT(escaped, 0.6 * sol.report.emitted_power);
  const double balance =
      sol.report.absorbed_power + escaped + sol.report.unshot_fraction * sol.report.injected_power;
  EXPECT_NEAR(balance / sol.report.emitted_power, 1.0, 1e-6)
      << "absorbed " << sol.report.absorbed_power << " escaped " << escaped << " emitted "
      << sol.report.emitted_power;

  // The hierarchy on the same mesh: its own balance (escaped from its links' deliveries)
  // closes, and the light through the open front is the two-level system's within 2%
  // (measured 0.6%: the hierarchy resolves what the patches average).
  solver::SolverSettings hs = st;
  hs.solver = solver::SolverKind::hierarchical;
  hs.tolerance = 1e-3;
  const solver::SolveReport hr = solver::solve(scene, h, hs).report;
  ASSERT_TRUE(hr.converged);
  EXPECT_NEAR((hr.absorbed_power + hr.escaped_power + hr.unshot_fraction * hr.injected_power) / hr.emitted_power, 1.0,
              1e-6);
  EXPECT_NEAR(hr.escaped_power / escaped, 1.0, 2e-2);
}
