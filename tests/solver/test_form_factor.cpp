// Ray-cast rows (patch_row) and the visibility BVH against analytic form factors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "analytic.h"
#include "hand_scene.h"
#include "rad/solver/form_factor.h"

namespace {

using rad::meshing::Vec3;
using rad::solver::FormFactorEntry;
using rad::solver::patch_row;
using rad::solver::Visibility;
using rad::test::HandScene;
using rad::test::Rect;

// Sum of a row over the elements of one rectangle of the hand scene.
double row_sum_to(const HandScene& hs, const std::vector<FormFactorEntry>& row, int rect) {
  double s = 0;
  for (const FormFactorEntry& f : row)
    if (hs.rect_of_element(f.element) == rect) s += f.value;
  return s;
}

// Square 0: unit square at z = 0 facing +z, one patch, one element. Square 1: at z = c
// facing down, n x n elements.
HandScene parallel_squares(double c, int n) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "bottom"});
  hs.add({{0, 0, c}, {0, 1, 0}, {1, 0, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "top"});
  return hs;
}

// Square 0: unit floor at z = 0 facing +z. Square 1: unit wall y = 0 facing +y, sharing
// the edge y = z = 0, n x n elements.
HandScene perpendicular_squares(int n) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "floor"});
  hs.add({{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "wall"});
  return hs;
}

TEST(SolverFormFactor, AnalyticReferencesAreTheTabulatedValues) {
  EXPECT_NEAR(rad::test::ff_parallel_rects(1, 1, 1), 0.199825, 1e-6);
  EXPECT_NEAR(rad::test::ff_perpendicular_rects_common_edge(1, 1, 1), 0.200044, 1e-6);
}

// C-11 and C-14 with the receiver split into n x n elements: the receiver quadrature
// (kernels.h element_to_polygon) makes each element's F exact to ~1e-7, so the error no
// longer depends on n (the centroid rule it replaced was 4e-2 at n = 2, O(h^2)). The
// closed forms at other sizes and distances are in test_closed_forms.cpp. Bound 1e-5:
// 100x the measured error (2e-8 .. 6e-7: float storage of n^2 entries), 10x below the
// issue's 1e-4.
TEST(SolverFormFactor, ParallelSquaresMatchHowellC11AtEveryElementSize) {
  const double exact = rad::test::ff_parallel_rects(1, 1, 1);
  for (int n : {1, 2, 4, 16}) {
    HandScene hs = parallel_squares(1.0, n);
    Visibility vis(hs.hierarchy);
    const auto row = patch_row(hs.hierarchy, vis, 0, 16, 7);
    const double f = row_sum_to(hs, row, 1);
    EXPECT_NEAR(f, exact, 1e-5 * exact) << n;
    // No occluder: no triangle can block any pair, V = 1 exactly, no rays at all.
    EXPECT_EQ(vis.rays_cast(), 0u);
  }
}

TEST(SolverFormFactor, PerpendicularSquaresMatchHowellC14AtEveryElementSize) {
  const double exact = rad::test::ff_perpendicular_rects_common_edge(1, 1, 1);
  for (int n : {1, 2, 8}) {
    HandScene hs = perpendicular_squares(n);
    Visibility vis(hs.hierarchy);
    const auto row = patch_row(hs.hierarchy, vis, 0, 16, 7);
    EXPECT_NEAR(row_sum_to(hs, row, 1), exact, 1e-5 * exact) << n;
  }
}

TEST(SolverFormFactor, RowIsDeterministicAndIndependentOfThreadCount) {
  // An occluded scene so that the ray pattern matters.
  HandScene hs = parallel_squares(2.0, 8);
  hs.add({{-1, -1, 1}, {1.5, 0, 0}, {0, 3, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "plate"});
  Visibility vis(hs.hierarchy);
  const auto a = patch_row(hs.hierarchy, vis, 0, 32, 99);
  const auto b = patch_row(hs.hierarchy, vis, 0, 32, 99);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].element, b[k].element);
    EXPECT_EQ(a[k].value, b[k].value);
    if (k > 0) {
      EXPECT_LT(a[k - 1].element, a[k].element);  // sorted
    }
  }
  // Another seed gives another (statistically equal) pattern. The two differ mostly
  // where the 4 first rays happen to agree on a partly blocked pair (see below): 2-3%.
  const auto c = patch_row(hs.hierarchy, vis, 0, 32, 100);
  EXPECT_NEAR(row_sum_to(hs, c, 1), row_sum_to(hs, a, 1), 0.05 * row_sum_to(hs, a, 1));
}

// A plate at mid-height covering x < 1/2 between two unit squares 2 apart. A ray from
// x2 on the top square to x1 on the bottom one crosses z = 1 at (x1 + x2) / 2, so it is
// blocked iff x1 + x2 < 1; the map x -> 1 - x on both squares swaps blocked and open
// pairs and preserves the kernel, so exactly half of F is blocked. The estimator keeps
// that symmetry (F(c_j) is symmetric in x2, the visible fraction of rays is ~x2, and a
// misclassification at x2 is mirrored at 1 - x2), so only sampling noise separates the
// result from 1/2: measured 0.4996 with 64 rays and 16 x 16 elements.
//
// Per element, the 4-ray early acceptance is the known bias of this estimator: when
// less than about a quarter of the patch is blocked (or open), all 4 stratified rays can
// agree and the pair is taken as fully visible (or hidden). Elsewhere the fraction from
// 64 rays is within ~1/16 of x2.
TEST(SolverFormFactor, HalfBlockingPlateHalvesTheFormFactor) {
  const int n = 16;
  HandScene open = parallel_squares(2.0, n);
  HandScene blocked = parallel_squares(2.0, n);
  blocked.add({{-1, -1, 1}, {1.5, 0, 0}, {0, 3, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "plate"});
  Visibility vis_open(open.hierarchy), vis_blocked(blocked.hierarchy);
  const auto row_open = patch_row(open.hierarchy, vis_open, 0, 64, 3);
  const auto row_blocked = patch_row(blocked.hierarchy, vis_blocked, 0, 64, 3);
  const double f_open = row_sum_to(open, row_open, 1);
  const double f_blocked = row_sum_to(blocked, row_blocked, 1);
  // The unblocked row against C-11 (X = Y = 1/2), midpoint rule with h = 1/16.
  EXPECT_NEAR(f_open, rad::test::ff_parallel_rects(1, 1, 2), 1e-3 * f_open);
  EXPECT_NEAR(f_blocked / f_open, 0.5, 0.01);
  std::printf("blocked/open = %.5f\n", f_blocked / f_open);

  std::map<int, float> open_by_element;
  for (const auto& f : row_open) open_by_element[f.element] = f.value;
  for (const auto& f : row_blocked) {
    ASSERT_TRUE(std::isfinite(f.value));
    ASSERT_GT(f.value, 0.0f);
    if (blocked.rect_of_element(f.element) != 1) continue;
    // Same element numbering in both scenes for rects 0 and 1 (the plate comes last).
    const double v = f.value / open_by_element.at(f.element);
    const double x2 = blocked.hierarchy.elements[static_cast<size_t>(f.element)].centroid.x;
    EXPECT_LE(v, 1.0 + 1e-6);
    if ((v == 1.0 && x2 > 0.7) || (v == 0.0 && x2 < 0.3)) continue;  // early acceptance
    EXPECT_NEAR(v, x2, 0.06) << "element at x = " << x2;
  }
}

// Reciprocity A_p F_pq = A_q F_qp between the patches of a closed box. With the centroid
// rule the gap was O(h^2) (0.26 at one element per patch); the receiver quadrature makes
// both sides exact integrals of the same double integral, so only float storage and the
// 1e-7-level quadrature error remain (measured 1e-8 .. 7e-7). Bound 1e-5.
TEST(SolverFormFactor, ReciprocityHoldsToQuadratureAccuracy) {
  for (int k : {1, 2, 4}) {
    HandScene hs = rad::test::make_box(1.0, 2 * k, 2, {0.5, 0.5, 0.5}, {});
    Visibility vis(hs.hierarchy);
    const auto& H = hs.hierarchy;
    const int np = static_cast<int>(H.patches.size());
    // AF[p][q] = A_p F_pq = sum over q's elements of A_p * row_p[j].
    std::vector<std::vector<double>> AF(size_t(np), std::vector<double>(size_t(np), 0.0));
    for (int p = 0; p < np; ++p)
      for (const auto& f : patch_row(H, vis, p, 16, 5))
        AF[size_t(p)][size_t(H.elements[size_t(f.element)].patch)] +=
            H.patches[size_t(p)].area * f.value;
    double worst = 0;
    for (int p = 0; p < np; ++p)
      for (int q = p + 1; q < np; ++q) {
        const double a = AF[size_t(p)][size_t(q)], b = AF[size_t(q)][size_t(p)];
        if (H.patches[size_t(p)].polygon == H.patches[size_t(q)].polygon) {
          EXPECT_EQ(a, 0.0);
          EXPECT_EQ(b, 0.0);
          continue;
        }
        ASSERT_GT(a, 0.0);
        ASSERT_GT(b, 0.0);
        worst = std::max(worst, std::abs(a - b) / std::max(a, b));
      }
    EXPECT_LT(worst, 1e-5) << k;
  }
}

// In a closed box every element sees the whole hemisphere, so the gather sums
// sum_p F_jp = sum_p F(c_j -> p) V are exactly 1: the kernel is exact for the point and
// nothing inside occludes. Only the float storage of the entries (~1e-7) and the
// receiver quadrature (~1e-7 per element) remain.
TEST(SolverFormFactor, GatherSumsOfAClosedBoxAreOne) {
  HandScene hs = rad::test::make_box(1.0, 4, 2, {0.5, 0.5, 0.5}, {});
  const auto& H = hs.hierarchy;
  Visibility vis(H);
  std::vector<double> gather(H.elements.size(), 0.0);
  for (int p = 0; p < static_cast<int>(H.patches.size()); ++p)
    for (const auto& f : patch_row(H, vis, p, 16, 5))
      gather[size_t(f.element)] +=
          f.value * H.patches[size_t(p)].area / H.elements[size_t(f.element)].area;
  for (double g : gather) EXPECT_NEAR(g, 1.0, 1e-6);
}

TEST(SolverFormFactor, CullsPairsThatCannotSeeEachOther) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "a"});
  // Behind the patch's plane; in front of it but turned away (every patch corner behind
  // its plane); coplanar with it (another polygon); and one that sees it.
  hs.add({{0, 0, -1}, {0, 1, 0}, {1, 0, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "behind"});
  hs.add({{2, 0, 1}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "away"});
  hs.add({{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "coplanar"});
  hs.add({{0, 0, 2}, {0, 1, 0}, {1, 0, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "facing"});
  Visibility vis(hs.hierarchy);
  const auto row = patch_row(hs.hierarchy, vis, 0, 16, 1);
  ASSERT_EQ(row.size(), 4u);
  for (const auto& f : row) EXPECT_EQ(hs.rect_of_element(f.element), 4);
  // No effort on culled pairs, and none on the facing ones: nothing stands between.
  EXPECT_EQ(vis.rays_cast(), 0u);
  // rays <= 0: unoccluded factors, no rays at all.
  const auto unoccluded = patch_row(hs.hierarchy, vis, 0, 0, 1);
  EXPECT_EQ(vis.rays_cast(), 0u);
  ASSERT_EQ(unoccluded.size(), row.size());
  for (size_t k = 0; k < row.size(); ++k) EXPECT_EQ(unoccluded[k].value, row[k].value);
}

TEST(SolverVisibility, SegmentsAndBatchesAgree) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "plate"});
  Visibility vis(hs.hierarchy);
  EXPECT_FALSE(vis.visible({0.5, 0.5, -1}, {0.5, 0.5, 1}));  // through the plate
  EXPECT_FALSE(vis.visible({0.5, 0.5, 1}, {0.5, 0.5, -1}));  // double-sided
  EXPECT_TRUE(vis.visible({1.5, 0.5, -1}, {1.5, 0.5, 1}));   // beside it
  EXPECT_TRUE(vis.visible({0.5, 0.5, 0}, {0.5, 0.5, 1}));    // starting on it: trimmed
  EXPECT_TRUE(vis.visible({0.5, 0.5, 1}, {0.2, 0.7, 0}));    // ending on it
  EXPECT_TRUE(vis.visible({0.5, 0.5, 1}, {0.5, 0.5, 1}));    // zero length
  EXPECT_EQ(vis.rays_cast(), 6u);
  // Batches of every packet size give the same answers as single rays.
  std::vector<Vec3> from, to;
  std::vector<uint8_t> expect;
  for (int k = 0; k < 37; ++k) {
    const double x = -0.5 + 2.0 * k / 37;
    from.push_back({x, 0.3, -1});
    to.push_back({x, 0.6, 1});
    expect.push_back(vis.visible(from.back(), to.back()));
  }
  for (int count : {1, 3, 4, 5, 8, 11, 16, 17, 37}) {
    std::vector<uint8_t> out(static_cast<size_t>(count), 7);
    const int seen = vis.count_visible(from.data(), to.data(), count, out.data());
    int expected_seen = 0;
    for (int k = 0; k < count; ++k) {
      EXPECT_EQ(out[size_t(k)], expect[size_t(k)]) << count << " " << k;
      expected_seen += expect[size_t(k)];
    }
    EXPECT_EQ(seen, expected_seen);
  }
}

// A ray from a wall point 2e-5 from the corner to a point on the neighbouring wall grazes
// that wall (sin ~ 4e-4): its trimmed end lies ~2e-9 off the wall, below float rounding,
// so the plain query may report a hit; naming the planes it starts and ends on makes it
// robust, while a real occluder still blocks.
TEST(SolverVisibility, PlanesOfTheEndsAreIgnored) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, {0.5, 0.5, 0.5}, {});
  const Vec3 a{0, 0.999978051, 0.372853166}, b{0.0285462739, 1, 0.421376724};
  const rad::solver::SurfacePlane wall_x0{{0, 0, 0}, {1, 0, 0}}, wall_y1{{0, 1, 0}, {0, -1, 0}};
  {
    Visibility vis(hs.hierarchy);
    EXPECT_EQ(vis.count_visible_between(&a, &b, 1, &wall_x0, &wall_y1), 1);
  }
  hs.add({{0.01, 0.9, 0.3}, {0, 0.2, 0}, {0, 0, 0.2}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "blocker"});
  Visibility vis(hs.hierarchy);
  EXPECT_EQ(vis.count_visible_between(&a, &b, 1, &wall_x0, &wall_y1), 0);
  const Vec3 c{0.5, 0.5, 0}, d{0.5, 0.5, 1};
  const rad::solver::SurfacePlane floor{{0, 0, 0}, {0, 0, 1}}, ceiling{{0, 0, 1}, {0, 0, -1}};
  EXPECT_EQ(vis.count_visible_between(&c, &d, 1, &floor, &ceiling), 1);
}

// "In the plane" means coplanar, not merely touching the plane: a ray from a wall that
// lands on the floor just behind a second wall standing on it (1e-4 before its end, past
// the relative trim) crosses that wall 1.7e-6 above the floor -- within the plane
// tolerance (2.2e-6 here) of the floor it ends on -- and must still be blocked: the
// standing wall's normal is perpendicular to the floor's. Without the standing wall the
// same grazing ray (1 degree) is unoccluded, the floor triangles it skims being ignored.
TEST(SolverVisibility, WallStandingOnTheEndPlaneStillBlocks) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, {0.5, 0.5, 0.5}, {});
  const Vec3 a{0, 0.5, 0.01}, b{0.6, 0.5, 0};
  const rad::solver::SurfacePlane wall_x0{{0, 0, 0}, {1, 0, 0}}, floor{{0, 0, 0}, {0, 0, 1}};
  {
    Visibility vis(hs.hierarchy);
    EXPECT_EQ(vis.count_visible_between(&a, &b, 1, &wall_x0, &floor), 1);
  }
  hs.add({{0.6 - 1e-4, 0, 0}, {0, 1, 0}, {0, 0, 0.5}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "standing"});
  Visibility vis(hs.hierarchy);
  EXPECT_EQ(vis.count_visible_between(&a, &b, 1, &wall_x0, &floor), 0);
  // Batched, with the start plane per segment, the same.
  const rad::solver::SurfacePlane* starts[1] = {&wall_x0};
  EXPECT_EQ(vis.count_visible_batch(&a, &b, 1, starts, &floor), 0);
}

TEST(SolverVisibility, EmptySceneSeesEverything) {
  rad::meshing::Hierarchy empty;
  Visibility vis(empty);
  EXPECT_TRUE(vis.visible({0, 0, 0}, {1, 2, 3}));
}

}  // namespace
