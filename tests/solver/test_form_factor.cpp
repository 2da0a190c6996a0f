// Ray-cast rows (patch_row) and the visibility BVH against analytic form factors.
#include <gtest/gtest.h>

#include <chrono>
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

// C-11. F_12 = sum_j A_j F(c_j -> square 0) / A_0: the midpoint rule over square 1 of a
// smooth integrand, error O(h^2) (h = 1/n). Measured: n = 2: 4.0e-2 relative (centroids
// see more than the average: overestimate), then /4 per halving of h; n = 16: 5.9e-4,
// n = 32: 1.5e-4. Asserted: a drop of at least 0.6 per halving, < 1e-3 at n = 16.
TEST(SolverFormFactor, ParallelSquaresConvergeToHowellC11) {
  const double exact = rad::test::ff_parallel_rects(1, 1, 1);
  double prev_err = 1;
  for (int n : {2, 4, 8, 16, 32}) {
    HandScene hs = parallel_squares(1.0, n);
    Visibility vis(hs.hierarchy);
    const auto row = patch_row(hs.hierarchy, vis, 0, 16, 7);
    const double f = row_sum_to(hs, row, 1);
    const double err = std::abs(f - exact) / exact;
    std::printf("C-11 n=%2d F=%.6f rel.err=%.2e\n", n, f, err);
    EXPECT_LT(err, 0.6 * prev_err) << n;  // O(h^2): the ratio tends to 1/4
    prev_err = err;
    if (n == 16) {
      EXPECT_LT(err, 1e-3);
    }
    // No occluder: all 4 first rays agree, exactly 4 rays per element (and none for the
    // bottom square's own element).
    EXPECT_EQ(vis.rays_cast(), 4u * n * n);
  }
}

// C-14. The integrand F(x -> floor) rises to 1/2 at the shared edge with a slope that is
// logarithmically singular, which costs the first row of elements a log(1/h) factor on
// top of h^2; in practice the rate stays close to 1/4 per halving (measured: 1.0e-2 at
// n = 2, 1.5e-4 at n = 16, 3.7e-5 at n = 32). The centroid underestimates (the integrand
// is concave near the edge). Asserted: a drop of at least 0.6 per halving, < 5e-4 at 16.
TEST(SolverFormFactor, PerpendicularSquaresConvergeToHowellC14) {
  const double exact = rad::test::ff_perpendicular_rects_common_edge(1, 1, 1);
  double prev_err = 1;
  for (int n : {2, 4, 8, 16, 32}) {
    HandScene hs = perpendicular_squares(n);
    Visibility vis(hs.hierarchy);
    const auto row = patch_row(hs.hierarchy, vis, 0, 16, 7);
    const double f = row_sum_to(hs, row, 1);
    const double err = std::abs(f - exact) / exact;
    std::printf("C-14 n=%2d F=%.6f rel.err=%.2e\n", n, f, err);
    EXPECT_LT(err, 0.6 * prev_err) << n;
    prev_err = err;
    if (n == 16) {
      EXPECT_LT(err, 5e-4);
    }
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

// Reciprocity A_P F_PQ = A_Q F_QP between the 24 patches (2 x 2 per face) of a unit box.
// A_P F_PQ is the sum over Q's elements of A_j F(c_j -> P): a midpoint rule over Q; the
// other side is a midpoint rule over P. The two are different quadratures of one double
// integral, so their gap is the quadrature error, and it must shrink as the elements
// shrink. Measured (max relative gap over the pairs, h = element size):
//   k = 1 element per patch (h = 1/2): 0.26, k = 2: 0.067, k = 4: 0.017, k = 8: 0.0042,
// i.e. O(h^2) (the largest gaps are pairs next to a shared edge, where the cosine of one
// side varies by O(1) across an element of the other). Asserted: at least a 3x drop per
// halving of h, and < 1% at h = 1/16.
TEST(SolverFormFactor, ReciprocityGapIsQuadratureErrorAndShrinks) {
  double prev = 1;
  for (int k : {1, 2, 4, 8}) {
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
    std::printf("reciprocity k=%d (h=1/%d): worst relative gap %.4f\n", k, 2 * k, worst);
    EXPECT_LT(worst, prev / 3) << k;
    prev = worst;
    if (k == 8) {
      EXPECT_LT(worst, 0.01);
    }
  }
}

// In a closed box every element sees the whole hemisphere, so the gather sums
// sum_p F_jp = sum_p F(c_j -> p) V are exactly 1: the kernel is exact for the point and
// nothing inside occludes. Only the float storage of the entries (~1e-7) remains. (The
// shooting sums sum_j F_pj carry the midpoint error instead; see the energy tests.)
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
  // No effort on culled pairs: 4 rays for each of the 4 facing elements only.
  EXPECT_EQ(vis.rays_cast(), 16u);
  // rays <= 0: unoccluded factors, no rays at all.
  const auto unoccluded = patch_row(hs.hierarchy, vis, 0, 0, 1);
  EXPECT_EQ(vis.rays_cast(), 16u);
  ASSERT_EQ(unoccluded.size(), row.size());
  for (size_t k = 0; k < row.size(); ++k) EXPECT_EQ(unoccluded[k].value, row[k].value);
}

// Not a pass/fail check: prints the throughput of patch_row on a box of 6 x 32 x 32
// elements in 96 patches with 6 floating plates (about a third of the pairs partly
// occluded), every row with 16 rays, on however many cores the test gets.
TEST(SolverSpeed, PatchRowThroughput) {
  const int n = 32;
  HandScene hs = rad::test::make_box(1.0, n, 4, {0.5, 0.5, 0.5}, {});
  for (int k = 0; k < 3; ++k) {
    const Vec3 o{0.15 + 0.25 * k, 0.2, 0.3 + 0.15 * k};
    hs.add({o, {0.2, 0, 0}, {0, 0.5, 0}, n / 4, n / 4, 1, 1, {0.5, 0.5, 0.5}, {}, ""});
    hs.add({o, {0, 0.5, 0}, {0.2, 0, 0}, n / 4, n / 4, 1, 1, {0.5, 0.5, 0.5}, {}, ""});
  }
  const auto& H = hs.hierarchy;
  Visibility vis(H);
  const auto t0 = std::chrono::steady_clock::now();
  size_t entries = 0;
  for (int p = 0; p < static_cast<int>(H.patches.size()); ++p)
    entries += patch_row(H, vis, p, 16, 1).size();
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double pairs = double(H.elements.size()) * double(H.patches.size());
  std::printf("patch_row: %zu elements x %zu patches, %.2f s: %.2f M rays/s (%.1f rays per "
              "stored entry), %.2f M pairs/s, %zu entries\n",
              H.elements.size(), H.patches.size(), t, vis.rays_cast() / t * 1e-6,
              double(vis.rays_cast()) / double(entries), pairs / t * 1e-6, entries);
  RecordProperty("rays_per_second", std::to_string(vis.rays_cast() / t));
  EXPECT_GT(vis.rays_cast(), 0u);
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

TEST(SolverVisibility, EmptySceneSeesEverything) {
  rad::meshing::Hierarchy empty;
  Visibility vis(empty);
  EXPECT_TRUE(vis.visible({0, 0, 0}, {1, 2, 3}));
}

}  // namespace
