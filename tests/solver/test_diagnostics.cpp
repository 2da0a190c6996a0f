// form_factor_diagnostics on hand-made rows (exact expectations) and on a closed box.
#include <gtest/gtest.h>

#include "hand_scene.h"
#include "rad/solver/diagnostics.h"
#include "rad/solver/form_factor.h"

namespace {

using rad::solver::FormFactorEntry;
using rad::test::HandScene;

TEST(SolverDiagnostics, RowSumsAndReciprocityOfHandRows) {
  HandScene hs;  // two unit squares (one patch, one element each) and a 2 x 1 plate
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "a"});
  hs.add({{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "b"});
  hs.add({{0, 0, 2}, {0, 2, 0}, {1, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "c"});
  // A_a F_ab = 0.2 vs A_b F_ba = 0.25: error 0.05 / 0.25 = 0.2. a -> c: 0.1 vs 2 * 0.05.
  const std::vector<std::vector<FormFactorEntry>> rows = {
      {{1, 0.2f}, {2, 0.1f}}, {{0, 0.25f}}, {{0, 0.05f}}};
  const auto d = rad::solver::form_factor_diagnostics(hs.hierarchy, rows);
  EXPECT_EQ(d.rows, 3);
  EXPECT_EQ(d.form_factors_stored, 4u);
  EXPECT_EQ(d.bytes_per_form_factor, 8);
  EXPECT_NEAR(d.max_row_sum, 0.3, 1e-7);
  EXPECT_NEAR(d.max_row_sum_deviation, 0.95, 1e-7);
  EXPECT_NEAR(d.mean_row_sum_deviation, (0.7 + 0.75 + 0.95) / 3, 1e-7);
  EXPECT_EQ(d.reciprocity_pairs, 2);
  EXPECT_NEAR(d.max_reciprocity_error, 0.2, 1e-6);
  EXPECT_EQ(d.worst_reciprocity_patch[0], 0);
  EXPECT_EQ(d.worst_reciprocity_patch[1], 1);
  // Weighted: (|0.2 - 0.25| + |0.1 - 0.1|) / (0.25 + 0.1).
  EXPECT_NEAR(d.weighted_reciprocity_error, 0.05 / 0.35, 1e-6);
  // Only rows 0 and 2 stored: the (a, b) pair drops out; a one-sided pair is error 1.
  const auto e = rad::solver::form_factor_diagnostics(hs.hierarchy, rows, {true, false, true});
  EXPECT_EQ(e.rows, 2);
  EXPECT_EQ(e.reciprocity_pairs, 1);
  EXPECT_NEAR(e.max_reciprocity_error, 0.0, 1e-6);
  const std::vector<std::vector<FormFactorEntry>> one_sided = {{{1, 0.2f}}, {}, {}};
  EXPECT_EQ(rad::solver::form_factor_diagnostics(hs.hierarchy, one_sided).max_reciprocity_error, 1.0);
  EXPECT_EQ(rad::solver::form_factor_diagnostics(hs.hierarchy, one_sided).weighted_reciprocity_error, 1.0);
  // A strong reciprocal pair next to a weak one-sided one: max 1, weighted 1e-3 / 0.201.
  const std::vector<std::vector<FormFactorEntry>> mixed = {{{1, 0.2f}, {2, 0.001f}}, {{0, 0.2f}}, {}};
  const auto m = rad::solver::form_factor_diagnostics(hs.hierarchy, mixed);
  EXPECT_EQ(m.max_reciprocity_error, 1.0);
  EXPECT_NEAR(m.weighted_reciprocity_error, 0.001 / 0.201, 1e-6);
}

// A closed box with the ray-cast rows: row sums 1 and reciprocity to the quadrature's
// accuracy (1e-5, see test_form_factor.cpp).
TEST(SolverDiagnostics, ClosedBoxIsConsistent) {
  HandScene hs = rad::test::make_box(1.0, 4, 2, {0.5, 0.5, 0.5}, {});
  rad::solver::Visibility vis(hs.hierarchy);
  std::vector<std::vector<FormFactorEntry>> rows;
  for (int p = 0; p < static_cast<int>(hs.hierarchy.patches.size()); ++p)
    rows.push_back(rad::solver::patch_row(hs.hierarchy, vis, p, 16, 1));
  const auto d = rad::solver::form_factor_diagnostics(hs.hierarchy, rows);
  EXPECT_EQ(d.rows, 24);
  EXPECT_LT(d.max_row_sum_deviation, 1e-5);
  EXPECT_LE(d.mean_row_sum_deviation, d.max_row_sum_deviation);
  EXPECT_LT(d.max_reciprocity_error, 1e-5);
  EXPECT_LE(d.weighted_reciprocity_error, d.max_reciprocity_error);
  EXPECT_GT(d.reciprocity_pairs, 200);
}

}  // namespace
