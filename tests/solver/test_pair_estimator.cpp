// The pair estimator (issue 13's unit of transport work) against closed forms and exact
// symmetric cases: F, visibility, the error bound's honesty, the variation oracles.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analytic.h"
#include "rooms.h"
#include "rad/solver/pair_estimator.h"

using namespace rad;
using rad::solver::estimate;
using rad::solver::EstimateSettings;
using rad::solver::make_node_shape;
using rad::solver::NodeShape;
using rad::solver::PairVisibility;
using rad::solver::Visibility;
using meshing::Vec3;

namespace {

// The square [x0, x1] x [y0, y1] at height z, facing +z (up) or -z.
std::vector<Vec3> square_z(double x0, double x1, double y0, double y1, double z, bool up) {
  if (up) return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  return {{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}};
}

// Triangles of quads, for a Visibility.
std::vector<Vec3> soup(const std::vector<std::vector<Vec3>>& quads) {
  std::vector<Vec3> t;
  for (const auto& q : quads) t.insert(t.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
  return t;
}

}  // namespace

// Two opposed unit squares 1 apart, nothing else: F is Howell's C-11, the visibility 1
// by proof (no candidate occluder: no rays), the bound the quadrature's budget and no
// smaller than the error.
TEST(PairEstimator, OpposedSquaresAreExactWithoutRays) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 1, false);
  const Visibility vis(soup({lower, upper}));
  const auto e = estimate(make_node_shape(lower), make_node_shape(upper), vis);
  const double exact = test::ff_parallel_rects(1, 1, 1);
  EXPECT_EQ(e.kind, PairVisibility::clear);
  EXPECT_EQ(e.rays, 0);
  EXPECT_EQ(e.visibility, 1.0);
  EXPECT_NEAR(e.f, exact, 1e-5 * exact);
  EXPECT_GE(e.error, std::abs(e.f - exact));
  EXPECT_LE(e.error, 1.01e-4 * exact);  // 10 x the quadrature tolerance
  // Reciprocity (equal areas): the other way round the same.
  const auto back = estimate(make_node_shape(upper), make_node_shape(lower), vis);
  EXPECT_NEAR(back.f, e.f, 1e-5 * exact);
}

// Perpendicular rectangles sharing an edge (Howell C-14), both ways, through the shared
// edge's near-singular kernel.
TEST(PairEstimator, PerpendicularRectanglesSharingAnEdge) {
  // Floor 1 x w (y in [0, w]) facing +z; wall 1 x h at y = 0 (z in [0, h]) facing +y.
  for (const auto& [w, h] : {std::pair{1.0, 1.0}, std::pair{0.5, 2.0}, std::pair{3.0, 0.25}}) {
    const std::vector<Vec3> floor = {{0, 0, 0}, {1, 0, 0}, {1, w, 0}, {0, w, 0}};
    const std::vector<Vec3> wall = {{0, 0, 0}, {0, 0, h}, {1, 0, h}, {1, 0, 0}};
    const Visibility vis(soup({floor, wall}));
    const auto fw = estimate(make_node_shape(floor), make_node_shape(wall), vis);
    const double exact = test::ff_perpendicular_rects_common_edge(1, w, h);
    EXPECT_EQ(fw.kind, PairVisibility::clear) << w << " " << h;
    EXPECT_NEAR(fw.f, exact, 2e-5 * exact) << w << " " << h;  // measured 1.5e-5 at the worst
    EXPECT_GE(fw.error, std::abs(fw.f - exact)) << w << " " << h;
    const auto wf = estimate(make_node_shape(wall), make_node_shape(floor), vis);
    EXPECT_NEAR(h * wf.f, w * fw.f, 2e-5 * w * exact) << w << " " << h;  // A_w F_wf = A_f F_fw
    // The kernel varies across both (the shared edge): more than across a far pair.
    EXPECT_GT(fw.receiver_variation, 0.5) << w << " " << h;
    EXPECT_GT(fw.shooter_variation, 0.5) << w << " " << h;
  }
}

// Facing away, or side by side in one plane: F = 0 exactly, no rays.
TEST(PairEstimator, PairsThatDoNotFaceEachOtherCarryNothing) {
  const auto a = square_z(0, 1, 0, 1, 0, true);
  const Visibility vis(soup({a}));
  for (const auto& b : {square_z(0, 1, 0, 1, 1, true),   // above, facing away
                        square_z(2, 3, 0, 1, 0, true),   // beside, coplanar
                        square_z(0, 1, 0, 1, -1, false)}) {  // below a's back
    const auto e = estimate(make_node_shape(a), make_node_shape(b), vis);
    EXPECT_EQ(e.kind, PairVisibility::facing);
    EXPECT_EQ(e.f, 0.0);
    EXPECT_EQ(e.rays, 0);
  }
}

// Opposed squares z = 0 and z = 2 with a plate at z = 1 covering x < 0.5 (wider than both
// in y): a segment is blocked exactly when its midpoint's x < 0.5, and x -> 1 - x maps the
// blocked pairs of points onto the clear ones with the same kernel, so V = 1/2 exactly.
// Over 64 seeds the estimates scatter about F_unoccluded / 2 within their reported
// errors, and their mean is unbiased.
TEST(PairEstimator, HalfHiddenPairIsUnbiasedWithAnHonestBound) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 2, false);
  const auto plate = square_z(-1, 0.5, -1, 2, 1, true);
  const Visibility vis(soup({lower, upper, plate}));
  const NodeShape r = make_node_shape(lower), s = make_node_shape(upper);
  const double exact = 0.5 * test::ff_parallel_rects(1, 1, 2);
  double sum = 0, sum2 = 0, bound = 0;
  int outside = 0;
  const int seeds = 64;
  for (int seed = 1; seed <= seeds; ++seed) {
    EstimateSettings st;
    st.seed = static_cast<uint64_t>(seed);
    const auto e = estimate(r, s, vis, st);
    ASSERT_EQ(e.kind, PairVisibility::rays);
    EXPECT_EQ(e.rays, 16);
    EXPECT_NEAR(e.f_unoccluded, 2 * exact, 2e-5 * exact);
    outside += std::abs(e.f - exact) > e.error;
    bound += e.error / 3;
    sum += e.f;
    sum2 += e.f * e.f;
  }
  const double mean = sum / seeds, sd = std::sqrt(std::max(0.0, sum2 / seeds - mean * mean));
  // A 3-sigma bound is exceeded by chance in ~0.3% of estimates: allow 2 of 64.
  EXPECT_LE(outside, 2);
  EXPECT_NEAR(mean, exact, 4 * sd / std::sqrt(seeds) + 1e-6);
  // The reported standard error is the scatter's size, not a blanket: within 2x of it.
  // (16 rays: sd ~0.22 of F here; the two ends' strata are paired at random, so the ray
  // midpoints that decide are not stratified.)
  const double reported = bound / seeds;
  EXPECT_GT(reported, 0.5 * sd);
  EXPECT_LT(reported, 2 * sd);
}

// A plate covering everything between the two: every ray blocked; the estimate is 0 and
// its bound says what 16 agreeing rays can say (the rule of three), not 0.
TEST(PairEstimator, AgreeingRaysKeepABound) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 2, false);
  const auto plate = square_z(-1, 2, -1, 2, 1, true);
  const Visibility vis(soup({lower, upper, plate}));
  const auto e = estimate(make_node_shape(lower), make_node_shape(upper), vis);
  EXPECT_EQ(e.kind, PairVisibility::rays);
  EXPECT_EQ(e.f, 0.0);
  EXPECT_EQ(e.visibility, 0.0);
  EXPECT_GE(e.error, 3.0 / 16 * e.f_unoccluded * 0.99);
}

// A wall beside the pair, outside the shaft between them (the closed box's side walls):
// it cannot block, so the pair stays exact with no rays.
TEST(PairEstimator, SurfacesOutsideTheShaftDoNotCostRays) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 1, false);
  const std::vector<Vec3> side = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};  // x = 0, facing +x
  const Visibility vis(soup({lower, upper, side}));
  const auto e = estimate(make_node_shape(lower), make_node_shape(upper), vis);
  EXPECT_EQ(e.kind, PairVisibility::clear);
  EXPECT_EQ(e.rays, 0);
}

TEST(PairEstimator, ShapesAreCheckedAndMeasured) {
  const NodeShape s = make_node_shape({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}});
  EXPECT_DOUBLE_EQ(s.area, 2.0);
  EXPECT_EQ(s.normal, (Vec3{0, 0, 1}));
  EXPECT_NEAR(s.centroid.x, 1.0, 1e-15);
  EXPECT_NEAR(s.centroid.y, 0.5, 1e-15);
  EXPECT_NEAR(s.radius, std::sqrt(1.25), 1e-15);
  EXPECT_THROW(make_node_shape({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(make_node_shape({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), std::invalid_argument);
  const auto sq = square_z(0, 1, 0, 1, 0, true);
  const Visibility vis(soup({sq}));
  EstimateSettings bad;
  bad.rays = 0;
  EXPECT_THROW(estimate(make_node_shape(sq), make_node_shape(square_z(0, 1, 0, 1, 1, false)), vis, bad),
               std::invalid_argument);
}

// The two-level rows are the depth-2 case of the estimator: patch_row's F_pj for a patch
// and an element equals (A_j / A_p) estimate(element, patch).f wherever the estimator
// proves the pair clear -- every pair of the L-shaped room that sees past no corner --
// and the row sums agree. (patch_row keeps its own fast path; this holds them equal.)
TEST(PairEstimator, PatchRowsAreItsDepthTwoCase) {
  const rad::test::HandScene hs = rad::test::l_room(4, 2, {0.5, 0.5, 0.5}, {1, 1, 1});
  const auto& h = hs.hierarchy;
  const Visibility vis(h.triangle_vertices);
  auto shape_of = [](const std::vector<Vec3>& c) { return make_node_shape(c); };
  int compared = 0;
  double worst = 0;
  for (int p = 0; p < static_cast<int>(h.patches.size()); ++p) {
    const NodeShape ps = shape_of(h.patches[static_cast<size_t>(p)].corners);
    for (const auto& entry : rad::solver::patch_row(h, vis, p, 16, 1)) {
      const auto& el = h.elements[static_cast<size_t>(entry.element)];
      std::vector<Vec3> c;
      for (int v : el.vertices) c.push_back(h.vertices[static_cast<size_t>(v)]);
      const auto e = estimate(shape_of(c), ps, vis);
      if (e.kind != PairVisibility::clear) continue;
      const double f = el.area / ps.area * e.f;
      worst = std::max(worst, std::abs(f - entry.value) / std::max(f, 1e-12));
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_LT(worst, 1e-6);  // measured 5.8e-8 over 7,392 pairs: the rows' float storage
}

// The exact mode on the half-hidden pair: integrated past the plate, F_unoccluded / 2 to
// the quadrature's accuracy, no rays, and a bound that holds.
TEST(PairEstimator, ExactModeIntegratesPastTheOccluders) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 2, false);
  const auto plate = square_z(-1, 0.5, -1, 2, 1, true);
  const Visibility vis(soup({lower, upper, plate}));
  EstimateSettings st;
  st.exact = true;
  const auto e = estimate(make_node_shape(lower), make_node_shape(upper), vis, st);
  const double exact = 0.5 * test::ff_parallel_rects(1, 1, 2);
  EXPECT_EQ(e.kind, PairVisibility::exact);
  EXPECT_EQ(e.rays, 0);
  EXPECT_NEAR(e.f, exact, 1e-5 * exact);
  EXPECT_GE(e.error, std::abs(e.f - exact));
  EXPECT_NEAR(e.visibility, 0.5, 1e-5);
}

// skip_hidden (the hierarchy's patch pairs, which drop what every ray finds blocked):
// rays first, so a wholly hidden pair returns F = 0 without its quadrature, and any other
// pair is the default estimate exactly (the same rays, the same integration after them).
TEST(PairEstimator, SkipHiddenChangesNothingButTheCostOfHiddenPairs) {
  const auto lower = square_z(0, 1, 0, 1, 0, true), upper = square_z(0, 1, 0, 1, 2, false);
  for (double half : {0.5, 2.0}) {  // a plate over half the pair; over all of it
    const auto plate = square_z(-1, half, -1, 2, 1, true);
    const Visibility vis(soup({lower, upper, plate}));
    EstimateSettings plain, skip;
    skip.skip_hidden = true;
    const auto a = estimate(make_node_shape(lower), make_node_shape(upper), vis, plain);
    const auto b = estimate(make_node_shape(lower), make_node_shape(upper), vis, skip);
    EXPECT_EQ(a.f, b.f) << half;
    EXPECT_EQ(a.kind, b.kind) << half;
    EXPECT_EQ(a.rays, b.rays) << half;
    if (half > 1) {
      EXPECT_EQ(b.f, 0.0);
      EXPECT_EQ(b.f_unoccluded, 0.0);  // not integrated
      EXPECT_GT(a.f_unoccluded, 0.0);
    } else {
      EXPECT_GT(b.f, 0.0);
      EXPECT_EQ(a.f_unoccluded, b.f_unoccluded);
      EXPECT_EQ(a.receiver_variation, b.receiver_variation);
      EXPECT_EQ(a.error, b.error);
    }
  }
}
