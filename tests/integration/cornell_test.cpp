// The Cornell box through meshing and the solver: reciprocity of its element form
// factors and the energy balance of the converged solution.
#include <gtest/gtest.h>

#include <algorithm>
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
TEST(IntegrationCornell, ReciprocityOfElementFormFactors) {
  const meshing::Scene scene = cornell();
  meshing::MeshingOptions opt;
  opt.patch_size = 70;
  opt.element_size = 70;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  ASSERT_EQ(h.patches.size(), h.elements.size());
  const int n = int(h.elements.size());
  solver::Visibility vis(h);
  std::vector<std::vector<float>> F(n, std::vector<float>(n, 0.f));
  for (int p = 0; p < n; ++p) {
    ASSERT_EQ(h.patches[p].element_count, 1);
    const int i = h.patches[p].first_element;
    for (const auto& e : solver::patch_row(h, vis, p, 64, 7)) F[i][e.element] = e.value;
  }
  // The centroid rule's error in A_i F_ij is O((size/distance)^2); far pairs must agree
  // closely, near ones (adjacent elements on perpendicular walls) only roughly. The
  // visibility fraction is a 64-ray stratified estimate: ~1/64 absolute where partly hidden.
  double sum_abs = 0, sum = 0, worst_far = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double a = h.elements[i].area * F[i][j], b = h.elements[j].area * F[j][i];
      ASSERT_TRUE(std::isfinite(a) && std::isfinite(b));
      ASSERT_GE(F[i][j], 0.f);
      sum_abs += std::abs(a - b);
      sum += 0.5 * (a + b);
      const double d = meshing::length(h.elements[i].centroid - h.elements[j].centroid);
      const double size = std::sqrt(std::max(h.elements[i].area, h.elements[j].area));
      if (d > 4 * size && std::max(a, b) > 0) {
        worst_far = std::max(worst_far, std::abs(a - b) / std::max(a, b));
      }
    }
  }
  const double aggregate = sum_abs / sum;
  RecordProperty("aggregate_reciprocity_error", std::to_string(aggregate));
  RecordProperty("worst_far_reciprocity_error", std::to_string(worst_far));
  EXPECT_LT(aggregate, 0.05);
  EXPECT_LT(worst_far, 0.05);
}

// The box is open at the front: at convergence, emitted = absorbed + escaped + unshot,
// where the escaped power is counted independently from the row sums.
TEST(IntegrationCornell, EnergyBalanceOfTheOpenBox) {
  const meshing::Scene scene = cornell();
  meshing::MeshingOptions opt;
  opt.patch_size = 140;
  opt.element_size = 70;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  solver::SolverSettings st;
  st.tolerance = 1e-4;
  const solver::Solution sol = solver::solve(scene, h, st);
  ASSERT_TRUE(sol.report.converged);
  EXPECT_LT(sol.report.unshot_fraction, 1e-4);
  EXPECT_LT(sol.report.residual, 1e-2);
  EXPECT_GT(sol.report.absorbed_power, 0.5 * sol.report.emitted_power);
  EXPECT_LT(sol.report.absorbed_power, sol.report.emitted_power);

  // Escaped: what each patch sends past every element, per unit of its reflected+emitted power.
  solver::Visibility vis(h);
  double escaped = 0;
  for (int p = 0; p < int(h.patches.size()); ++p) {
    double row_sum = 0;
    for (const auto& e : solver::patch_row(h, vis, p, st.visibility_rays, st.seed)) row_sum += e.value;
    const auto& patch = h.patches[p];
    double power = 0;
    for (int k = patch.first_element; k < patch.first_element + patch.element_count; ++k) {
      power += sol.radiosity[k].sum() * h.elements[k].area;
    }
    escaped += std::max(0.0, 1.0 - row_sum) * power;
  }
  const double balance = sol.report.absorbed_power + escaped;
  // Tolerance: the unshot power (1e-4 of emitted) plus the row-sum error of the centroid
  // rule and the ray estimate of visibility.
  EXPECT_NEAR(balance / sol.report.emitted_power, 1.0, 5e-3)
      << "absorbed " << sol.report.absorbed_power << " escaped " << escaped << " emitted "
      << sol.report.emitted_power;
}
