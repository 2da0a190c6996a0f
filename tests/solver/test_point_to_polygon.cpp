// point_to_polygon: Lambert's contour integral against closed forms and brute-force
// quadrature, and its robustness on the degenerate inputs a mesher produces.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "analytic.h"
#include "rad/solver/form_factor.h"
#include "kernels.h"

namespace {

using rad::meshing::Vec3;
using rad::solver::point_to_polygon;

std::vector<Vec3> reversed(std::vector<Vec3> v) { return {v.rbegin(), v.rend()}; }

// Square of half-side s in the plane z = c, centred on the z axis, CCW seen from +z.
std::vector<Vec3> coaxial_square(double s, double c) {
  return {{-s, -s, c}, {s, -s, c}, {s, s, c}, {-s, s, c}};
}

TEST(SolverPointToPolygon, ParallelCoaxialSquareMatchesClosedForm) {
  // Four Howell B-3 corner rectangles make the coaxial square. The contour integral is
  // exact, so only rounding separates the two: 1e-12.
  for (double s : {0.1, 0.5, 1.0, 3.0}) {
    for (double c : {0.25, 1.0, 4.0}) {
      const double expected = 4 * rad::test::ff_point_parallel_rect_corner(s, s, c);
      const auto sq = coaxial_square(s, c);
      EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, sq), expected, 1e-12) << s << " " << c;
      EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, reversed(sq)), expected, 1e-12);
    }
  }
  // The textbook value for a unit square at distance 1/2 (2 s / c = 2): F = 0.5541...
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, coaxial_square(0.5, 0.5)),
              2 / M_PI * (1 / std::sqrt(2.0)) * std::atan(1 / std::sqrt(2.0)) * 2, 1e-12);
}

TEST(SolverPointToPolygon, CornerRectangleAndNumericQuadratureAgree) {
  // Off-axis rectangle [0,a] x [0,b] at height c: Howell B-3 and a 64-point
  // Gauss-Legendre rule (smooth integrand: converged to ~1e-14).
  const double a = 2, b = 0.7, c = 1.3;
  const std::vector<Vec3> rect = {{0, 0, c}, {a, 0, c}, {a, b, c}, {0, b, c}};
  const double f = point_to_polygon({0, 0, 0}, {0, 0, 1}, rect);
  EXPECT_NEAR(f, rad::test::ff_point_parallel_rect_corner(a, b, c), 1e-12);
  // Seen from below, the rectangle's normal must face the point: use the reversed one.
  EXPECT_NEAR(f, rad::test::ff_point_parallelogram_numeric({0, 0, 0}, {0, 0, 1}, {0, 0, c},
                                                           {0, b, 0}, {a, 0, 0}, 64),
              1e-10);
  // A tilted receiver normal: only the numeric reference exists.
  const Vec3 n = rad::meshing::normalized(Vec3{0.3, -0.2, 1});
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, n, rect),
              rad::test::ff_point_parallelogram_numeric({0, 0, 0}, n, {0, 0, c}, {0, b, 0},
                                                        {a, 0, 0}, 64),
              1e-10);
}

TEST(SolverPointToPolygon, PolygonStraddlingThePlaneIsClipped) {
  // A wall x = d spanning z in [-1, 1] in front of a floor point: only z >= 0 counts,
  // which is the perpendicular-rectangle closed form (two halves y < 0 and y > 0).
  const double d = 0.8, b = 0.6, c = 1.0;
  const std::vector<Vec3> wall = {{d, -b, -c}, {d, -b, c}, {d, b, c}, {d, b, -c}};
  const double expected = 2 * rad::test::ff_point_perpendicular_rect(d, b, c);
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, wall), expected, 1e-8);
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, reversed(wall)), expected, 1e-8);
  // The same as the already clipped upper half.
  const std::vector<Vec3> upper = {{d, -b, 0}, {d, -b, c}, {d, b, c}, {d, b, 0}};
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, {0, 0, 1}, wall),
              point_to_polygon({0, 0, 0}, {0, 0, 1}, upper), 1e-8);
  // Tilted so that the clip line crosses the wall obliquely: clipped result equals the
  // brute force over the front part only, which for this check we approximate by a fine
  // midpoint sum with the max(0, cos) weight (the kink limits it to ~1e-4).
  const Vec3 n = rad::meshing::normalized(Vec3{0.2, 0.3, 1});
  double brute = 0;
  const int m = 800;
  for (int i = 0; i < m; ++i)
    for (int k = 0; k < m; ++k) {
      const Vec3 q{d, -b + 2 * b * (i + 0.5) / m, -c + 2 * c * (k + 0.5) / m};
      const double r2 = dot(q, q), cp = dot(n, q), cq = q.x;
      if (cp > 0) brute += cp * cq / (M_PI * r2 * r2) * (2 * b / m) * (2 * c / m);
    }
  EXPECT_NEAR(point_to_polygon({0, 0, 0}, n, wall), brute, 2e-4);
}

TEST(SolverPointToPolygon, PolygonBehindGivesZero) {
  EXPECT_EQ(point_to_polygon({0, 0, 0}, {0, 0, 1}, coaxial_square(1, -1)), 0.0);
  EXPECT_EQ(point_to_polygon({0, 0, 0}, {0, 0, -1}, coaxial_square(1, 1)), 0.0);
  // In the point's own plane: seen edge-on.
  EXPECT_EQ(point_to_polygon({0, 0, 0}, {0, 0, 1}, coaxial_square(1, 0)), 0.0);
}

TEST(SolverPointToPolygon, DegenerateInputsNeverGiveNaN) {
  const std::vector<Vec3> floor = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<Vec3> wall = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};  // y = 0
  struct Case {
    Vec3 p, n;
    const std::vector<Vec3>* poly;
  };
  const Case cases[] = {
      {{0.5, 0, 0}, {0, 1, 0}, &floor},                  // on the floor's edge, wall normal
      {{0.5, 0, 0}, {0, 0, 1}, &wall},                   // on the wall's edge, floor normal
      {{0, 0, 0}, {0, 1, 0}, &floor},                    // at a vertex
      {{0.5, 0.5, 0}, {0, 0, 1}, &floor},                // inside, coplanar
      {{0.5, 0.5, 0}, rad::meshing::normalized(Vec3{1, 0, 1}), &floor},  // inside, tilted
      {{0.5, 0, 0.5}, {0, 0, 1}, &wall},                 // inside the wall, floor normal
      {{2, 0, 0}, {0, 0, 1}, &wall},                     // on the wall's bottom edge line
      {{0.5, 0, 1e-300}, {0, 1, 0}, &floor},             // denormal offsets
      {{0.5, 1e-12, 1e-12}, {0, 1, 0}, &floor},
      {{0.5, 0.5, 0.5}, {0, 0, 0}, &floor},              // zero normal
  };
  for (const Case& c : cases) {
    const double f = point_to_polygon(c.p, c.n, *c.poly);
    EXPECT_TRUE(std::isfinite(f));
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  // Approaching the shared edge of a wall/floor corner, F tends to 1/2 (the floor is a
  // half-plane seen from its edge, up to its finite size) with a log-singular slope. The
  // clip offset (1e-9 of the polygon's size) removes a strip that matters only at heights
  // z of the same order: the error is ~0.3 (1e-9 / z)^2, 3e-7 at z = 1e-6. Element
  // centroids sit half an element above such an edge, far above that.
  for (double z = 1e-1; z > 5e-6; z *= 0.1) {
    const double f = point_to_polygon({0.5, 0, z}, {0, 1, 0}, floor);
    EXPECT_NEAR(f, 2 * rad::test::ff_point_perpendicular_rect(z, 0.5, 1.0), 1e-8) << z;
  }
  // A point inside a polygon, tilted: the polygon is seen edge-on, F = 0 up to the
  // rounding noise of nearly antiparallel directions (~1e-16 / 1e-9).
  EXPECT_LT(point_to_polygon({0.5, 0.5, 0}, rad::meshing::normalized(Vec3{1, 0, 1}), floor),
            1e-7);
  // Fewer than 3 vertices, NaN input.
  EXPECT_EQ(point_to_polygon({0, 0, 0}, {0, 0, 1}, {{0, 0, 1}, {1, 0, 1}}), 0.0);
  const double nan = std::nan("");
  EXPECT_EQ(point_to_polygon({nan, 0, 0}, {0, 0, 1}, coaxial_square(1, 1)), 0.0);
}

TEST(SolverPointToPolygon, ClosedBoxFromInsideSumsToOne) {
  // Lambert's formula is exact for the point: the five other faces of a cube cover the
  // hemisphere of any point on the sixth, whatever the point.
  const double s = 1;
  const std::vector<std::vector<Vec3>> faces = {
      {{0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}},  // ceiling
      {{0, 0, 0}, {0, s, 0}, {0, s, s}, {0, 0, s}},  // x = 0
      {{s, 0, 0}, {s, 0, s}, {s, s, s}, {s, s, 0}},  // x = s
      {{0, 0, 0}, {0, 0, s}, {s, 0, s}, {s, 0, 0}},  // y = 0
      {{0, s, 0}, {s, s, 0}, {s, s, s}, {0, s, s}},  // y = s
  };
  for (const Vec3 p : {Vec3{0.5, 0.5, 0}, Vec3{0.01, 0.3, 0}, Vec3{0.999, 0.999, 0}}) {
    double sum = 0;
    for (const auto& f : faces) sum += point_to_polygon(p, {0, 0, 1}, f);
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

TEST(SolverPointToPolygon, RandomPolygonsStayInRangeForBothWindings) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20000; ++trial) {
    // A random planar convex polygon (regular n-gon, random frame, position, size).
    const int n = 3 + trial % 6;
    const Vec3 centre{u(rng), u(rng), u(rng)};
    const Vec3 a = rad::meshing::normalized(Vec3{u(rng), u(rng), u(rng)});
    const Vec3 b = rad::meshing::normalized(cross(a, Vec3{u(rng), u(rng), u(rng)}));
    const double r = std::pow(10.0, 2 * u(rng));
    std::vector<Vec3> poly;
    for (int k = 0; k < n; ++k) {
      const double t = 2 * M_PI * k / n;
      poly.push_back(centre + (a * std::cos(t) + b * std::sin(t)) * r);
    }
    const Vec3 p = trial % 7 == 0 ? poly[0] * 0.5 + poly[1] * 0.5 : Vec3{u(rng), u(rng), u(rng)};
    const Vec3 nn = rad::meshing::normalized(Vec3{u(rng), u(rng), u(rng)});
    const double f1 = point_to_polygon(p, nn, poly);
    const double f2 = point_to_polygon(p, nn, reversed(poly));
    ASSERT_TRUE(std::isfinite(f1));
    ASSERT_GE(f1, 0.0);
    ASSERT_LE(f1, 1.0);
    if (trial % 7 == 0) {
      // p on an edge, in the polygon's plane: exactly 0, up to the rounding noise of the
      // nearly antiparallel directions next to the clip offset (coordinate rounding
      // 1e-16 over an offset of 1e-9: ~1e-7; 7e-8 is the worst seen over these trials).
      // patch_row never meets this case: it culls elements in the patch's plane.
      ASSERT_LT(f1, 2e-7);
      ASSERT_LT(f2, 2e-7);
    } else {
      ASSERT_NEAR(f1, f2, 1e-12 + 1e-12 * f1);
    }
  }
}

TEST(SolverPointToPolygon, ScaleInvariant) {
  const auto sq = coaxial_square(0.5, 1);
  const double f = point_to_polygon({0.1, 0.2, 0}, {0, 0, 1}, sq);
  for (double k : {1e-6, 1e-3, 1e3, 1e6}) {
    std::vector<Vec3> scaled;
    for (const Vec3& v : sq) scaled.push_back(v * k);
    EXPECT_NEAR(point_to_polygon(Vec3{0.1, 0.2, 0} * k, {0, 0, 1}, scaled), f, 1e-13);
  }
}

}  // namespace

// The kernel's own atan2 (kernels.h) against libm over every octant and across scales:
// relative error within 1e-14 (its polynomial is good to 4e-16; 1e-14 leaves room for the
// reduction's rounding), exact at the axes.
TEST(Atan2NonNeg, MatchesLibmEverywhere) {
  using rad::solver::detail::atan2_nonneg;
  double worst = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double a = M_PI * i / 20000.0;
    for (double r : {1e-12, 1e-3, 1.0, 7.5e4}) {
      const double y = std::abs(r * std::sin(a)), x = r * std::cos(a);
      const double ref = std::atan2(y, x);
      if (ref > 0) worst = std::max(worst, std::abs(atan2_nonneg(y, x) - ref) / ref);
    }
  }
  EXPECT_LT(worst, 1e-14);
  for (double t : {1e-300, 1e-12, 1e-6, 0.1, 0.41421356, 0.4142136, 0.9, 1.0, 1.1, 2.4, 1e6})
    EXPECT_NEAR(atan2_nonneg(t, 1.0), std::atan(t), 2e-15 * std::atan(t)) << t;
  EXPECT_EQ(atan2_nonneg(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(atan2_nonneg(0.0, -1.0), M_PI);
  EXPECT_DOUBLE_EQ(atan2_nonneg(1.0, 0.0), M_PI / 2);
}

// element_to_polygon meets its per-element tolerance on triangles too, in the regime
// where it takes a single point (h/d below sqrt(tol / 0.31)): the one-point rule must be
// the centroid rule, second order, not the bilinear map's Gauss point of the collapsed
// quad, which is first order on a triangle (1.2e-3 at tol 1e-3 before the fix).
TEST(ElementQuadrature, OnePointRuleOnTrianglesMeetsTheTolerance) {
  using rad::solver::detail::element_to_polygon;
  using rad::solver::detail::QuadratureStats;
  const Vec3 sq[4] = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const Vec3 n{0, 0, 1}, pn{0, 0, -1};
  int one_point_cases = 0;
  for (double tol : {1e-3, 1e-4, 1e-5})
    for (double h : {0.002, 0.005, 0.01, 0.02, 0.04})
      for (int shape = 0; shape < 3; ++shape) {
        const Vec3 o{0.3, 0.2, 0};
        const Vec3 tri[3] = {o, o + Vec3{h, 0, 0},
                             o + (shape == 0 ? Vec3{0, 1.3 * h, 0}
                                             : shape == 1 ? Vec3{0.9 * h, 0.4 * h, 0} : Vec3{-0.5 * h, h, 0})};
        const double ref = element_to_polygon(tri, 3, n, sq, 4, pn, 1e-12, nullptr, 1e-11);
        QuadratureStats st;
        const double f = element_to_polygon(tri, 3, n, sq, 4, pn, 1e-12, &st, tol);
        EXPECT_LT(std::abs(f - ref) / ref, tol) << "tol " << tol << " h " << h << " shape " << shape;
        one_point_cases += st.kernel_evaluations == 1;
      }
  EXPECT_GE(one_point_cases, 10);  // the single-point regime was exercised
}

// The vectorised kernel (kernels.h point_to_polygon_batch) against the scalar one, over
// random points in front of, beside, close to and behind a tilted quad and a hexagon, in
// batches of 1..9 points: equal to 1e-10 relative. (Both are exact formulas evaluated
// differently -- half-angle polynomial against octant-reduced atan2 -- and far polygons
// cancel: F ~ (size/d)^2 from edge terms ~ size/d, which amplifies rounding by d/size.)
TEST(PointToPolygonBatch, MatchesTheScalarKernel) {
  using rad::solver::detail::point_to_polygon_batch;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  const std::vector<Vec3> quad{{0, 0, 1}, {1, 0, 1}, {1, 1, 1.2}, {0, 1, 1.2}};
  std::vector<Vec3> hex;
  for (int k = 0; k < 6; ++k) hex.push_back({0.3 * std::cos(k * M_PI / 3), 0.3 * std::sin(k * M_PI / 3), 0.5});
  double worst = 0;
  int evaluated = 0, nonzero = 0;
  for (const std::vector<Vec3>* poly : {&quad, static_cast<const std::vector<Vec3>*>(&hex)})
    for (int trial = 0; trial < 600; ++trial) {
      const int count = 1 + trial % 9;
      const double spread = trial % 3 == 0 ? 0.01 : (trial % 3 == 1 ? 1.0 : 5.0);
      Vec3 pts[9];
      for (int i = 0; i < count; ++i) pts[i] = {0.5 + spread * U(rng), 0.5 + spread * U(rng), 0.5 * U(rng)};
      const Vec3 n = rad::meshing::normalized(Vec3{0.2 * U(rng), 0.2 * U(rng), 1});
      double out[9];
      point_to_polygon_batch(pts, count, n, poly->data(), static_cast<int>(poly->size()), out);
      for (int i = 0; i < count; ++i) {
        const double ref = point_to_polygon(pts[i], n, *poly);
        ASSERT_TRUE(std::isfinite(out[i]));
        if (ref == 0) {
          EXPECT_EQ(out[i], 0.0);
        } else {
          worst = std::max(worst, std::abs(out[i] - ref) / ref);
          ++nonzero;
        }
        ++evaluated;
      }
    }
  EXPECT_GT(evaluated, 5000);
  EXPECT_GT(nonzero, 2000);
  EXPECT_LT(worst, 1e-10);
}

// The per-point-normal form, on the case it was widened for: receiving points on a floor
// and a wall meeting the shooter's edge, so that shooter corners lie in the points'
// planes (exactly, and at +-1e-13 -- rounding level -- on either side), the vector lanes
// taking them unclipped. Equal to the scalar kernel (which clips at its offset) to 1e-10
// relative; corners a real distance behind (1e-3) still go to the scalar clipping and
// match too.
TEST(PointToPolygonBatch, PerPointNormalsAndCornersInThePointsPlane) {
  using rad::solver::detail::point_to_polygon_batch;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.01, 1);
  double worst = 0;
  int nonzero = 0;
  for (double dz : {0.0, 1e-13, -1e-13, -1e-3}) {
    // Shooter: the wall x = 0, y in [0.2, 0.8], z in [dz, 1] (its bottom edge on the floor).
    const std::vector<Vec3> wall{{0, 0.2, dz}, {0, 0.8, dz}, {0, 0.8, 1}, {0, 0.2, 1}};
    Vec3 pts[23], normals[23];
    for (int i = 0; i < 23; ++i) {
      if (i % 2 == 0) {  // on the floor z = 0, facing up
        pts[i] = {U(rng), U(rng), 0};
        normals[i] = {0, 0, 1};
      } else {  // on the wall y = 0, normals tilted a little: a different normal per lane
        pts[i] = {U(rng), 0, U(rng)};
        normals[i] = rad::meshing::normalized(Vec3{0.1 * U(rng), 1, 0.1 * U(rng)});
      }
    }
    double out[23];
    point_to_polygon_batch(pts, normals, 23, wall.data(), 4, out);
    for (int i = 0; i < 23; ++i) {
      const double ref = point_to_polygon(pts[i], normals[i], wall);
      ASSERT_TRUE(std::isfinite(out[i]));
      ASSERT_GT(ref, 0) << i;
      worst = std::max(worst, std::abs(out[i] - ref) / ref);
      ++nonzero;
    }
  }
  EXPECT_EQ(nonzero, 4 * 23);
  EXPECT_LT(worst, 1e-10);
}

namespace {

// A_e F(e -> p) two ways: integrated over the element towards the patch, and by
// reciprocity over the patch towards the element. Both integrate the exact point kernel,
// over different domains with different cells, so they agree only where both are right.
struct TwoWays {
  double via_element, via_patch;
  int cells;
};
TwoWays two_ways(const std::vector<Vec3>& el, const std::vector<Vec3>& pa, double tol) {
  auto normal = [](const std::vector<Vec3>& p) {
    const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
    return n / length(n);
  };
  auto area = [](const std::vector<Vec3>& p) {
    double a = 0;
    for (size_t k = 1; k + 1 < p.size(); ++k) a += 0.5 * length(cross(p[k] - p[0], p[k + 1] - p[0]));
    return a;
  };
  rad::solver::detail::QuadratureStats st;
  const double fe = rad::solver::detail::element_to_polygon(el.data(), static_cast<int>(el.size()), normal(el), pa.data(),
                                                            static_cast<int>(pa.size()), normal(pa), 1e-9, &st, tol);
  const double fp = rad::solver::detail::element_to_polygon(pa.data(), static_cast<int>(pa.size()), normal(pa), el.data(),
                                                            static_cast<int>(el.size()), normal(el), 1e-9, nullptr, tol);
  return {area(el) * fe, area(pa) * fp, st.cells};
}

}  // namespace

// Issue 12 (awkward input): a sliver shooter (aspect 640) lying along the edge of a
// perpendicular receiver, its factor concentrated within the sliver's width of that edge
// and tapering to its tip. The recursive rules spent their 6000 cells depth first and left
// the rest of the element coarse: A F came out 0.27x (the 0.2 element) and 0.5x (the 0.05
// one) of the truth. The globally adaptive fallback (bisecting the worst cell) agrees with
// the reciprocal integration over the sliver to 1e-5.
TEST(ElementQuadrature, SliverShooterAlongTheReceiversEdge) {
  const std::vector<Vec3> sliver = {{0, 0, 0}, {0, 0, 0.45125}, {0.000700651, 0, 0.45125}};
  for (double ey : {0.05, 0.2}) {
    const std::vector<Vec3> el = {{0, 0, 0}, {0, ey, 0}, {0, ey, 0.2}, {0, 0, 0.2}};  // facing +x
    const TwoWays t = two_ways(el, sliver, 1e-5);
    EXPECT_NEAR(t.via_element, t.via_patch, 1e-5 * t.via_patch) << "element width " << ey;
    EXPECT_GT(t.via_patch, 0);
  }
}

// Two perpendicular polygons meeting along an edge through different points (two
// lattices): the shooter's corner lies inside the receiver's edge. Both rules agreed on a
// value 8% too high at the first cell; the cell is now quartered until that corner is a
// cell's corner. Several positions of the corner along the edge.
TEST(ElementQuadrature, ShooterCornerInsideTheReceiversEdge) {
  for (double y : {0.51, 0.554238, 0.56}) {
    // Receiver: a wall triangle facing -x whose top edge runs along the ceiling's edge;
    // shooter: a ceiling triangle facing -z with a corner at y on that edge.
    const std::vector<Vec3> el = {{1.59775, 0.569014, 0.874242}, {1.59775, 0.497887, 0.9025}, {1.59775, 0.569014, 0.9025}};
    const std::vector<Vec3> pa = {{1.59775, 0.831357, 0.9025}, {1.59775, y, 0.9025}, {1.4847, y, 0.9025}};
    const TwoWays t = two_ways(el, pa, 1e-5);
    EXPECT_NEAR(t.via_element, t.via_patch, 1e-5 * t.via_patch) << "corner at y = " << y;
    EXPECT_LT(t.cells, 6000) << "corner at y = " << y;
  }
}

// Two perpendicular polygons meeting along a line, the receiver's edge inside the
// shooter's (a floor element beside a wall element that runs past both its ends): the
// integrand's log singularity along the whole edge. Both rules agreed at the first cell
// on a value 1.3% too high (a floor triangle of an awkward room beside a wall triangle,
// the same value for every tolerance from 1e-3 to 1e-5), so the hierarchy's element links
// there were that far off; a cell of such a pair is now accepted only two levels down.
// Instances: that pair, the receiver's edge moved along the shooter's, and quads.
TEST(ElementQuadrature, ReceiverEdgeInsideTheShootersEdge) {
  const std::vector<Vec3> wall = {{0.163763, 0, 0}, {0.0818816, 0, 0}, {0.15415, 0, 0.0389546}};  // facing +y
  for (double shift : {0.0, -0.01, 0.012}) {
    const std::vector<Vec3> floor = {{0.0943381 + shift, 0.0768799, 0}, {0.0943381 + shift, 0, 0}, {0.141507 + shift, 0, 0}};
    for (double tol : {1e-3, 1e-5}) {
      const TwoWays t = two_ways(floor, wall, tol);
      const TwoWays fine = two_ways(floor, wall, 1e-9);
      EXPECT_NEAR(t.via_element, fine.via_element, 20 * tol * fine.via_element) << "shift " << shift << " tol " << tol;
      EXPECT_NEAR(fine.via_element, fine.via_patch, 1e-6 * fine.via_patch) << "shift " << shift;
    }
  }
  for (double a : {0.1, 0.3}) {
    const std::vector<Vec3> quad_wall = {{1, 0, 0}, {0, 0, 0}, {0, 0, 0.5}, {1, 0, 0.5}};
    const std::vector<Vec3> quad_floor = {{a, 0.2, 0}, {a, 0, 0}, {a + 0.4, 0, 0}, {a + 0.4, 0.2, 0}};
    const TwoWays t = two_ways(quad_floor, quad_wall, 1e-5);
    const TwoWays fine = two_ways(quad_floor, quad_wall, 1e-9);
    EXPECT_NEAR(t.via_element, fine.via_element, 2e-4 * fine.via_element) << "quad at " << a;
    EXPECT_NEAR(fine.via_element, fine.via_patch, 1e-6 * fine.via_patch) << "quad at " << a;
  }
}

// Two perpendicular polygons touching at one vertex: a floor triangle whose corner is a
// wall patch's corner, on the wall-floor line, neither of its edges along it. The
// integrand jumps there with the direction of approach, and both rules agreed on a value
// 9% high at every tolerance from 1e-3 to 3e-6 (an awkward room with a block; its furnace
// 0.86% off through the hierarchy's links). The cell at that corner is now quartered 8
// levels. Instances: that pair and the triangle's far corners moved.
TEST(ElementQuadrature, ShooterCornerAtTheReceiversCorner) {
  const std::vector<Vec3> wall = {{0, 0.703452, 0}, {0, 1.05518, 0}, {0, 1.05518, 0.395645}, {0, 0.703452, 0.395645}};
  for (const double dx : {0.0, 0.05, -0.03}) {
    const std::vector<Vec3> floor = {{0, 1.05518, 0}, {0.0702302 + dx, 0.857512, 0}, {0.168417 + dx, 0.857512 - dx, 0}};
    for (double tol : {1e-3, 1e-5}) {
      const TwoWays t = two_ways(wall, floor, tol);
      const TwoWays fine = two_ways(wall, floor, 1e-9);
      EXPECT_NEAR(t.via_element, fine.via_element, 20 * tol * fine.via_element) << "dx " << dx << " tol " << tol;
      EXPECT_NEAR(fine.via_element, fine.via_patch, 1e-6 * fine.via_patch) << "dx " << dx;
    }
  }
}
