// The hemicube engine: its delta form factors, and its rows against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "analytic.h"
#include "hand_scene.h"
#include "hemicube.h"
#include "polygon_scene.h"
#include "rad/solver/form_factors.h"

namespace {

using rad::solver::FormFactorEntry;
using rad::solver::FormFactorMethod;
using rad::solver::FormFactorSettings;
using rad::test::HandScene;

std::unique_ptr<rad::solver::FormFactorEngine> hemicube(const HandScene& hs, int res, uint64_t seed = 1,
                                                        bool jitter = false) {
  FormFactorSettings s;
  s.method = FormFactorMethod::hemicube;
  s.hemicube_resolution = res;
  s.hemicube_jitter = jitter;
  s.seed = seed;
  return rad::solver::make_form_factor_engine(hs.hierarchy, s);
}

double surface_ff(const HandScene& hs, const rad::solver::FormFactorEngine& eng, int s, int t) {
  const auto& H = hs.hierarchy;
  const auto& rs = hs.rects[size_t(s)];
  double num = 0, area = 0;
  for (int p = rs.first_patch; p < rs.first_patch + rs.patch_count; ++p) {
    double f = 0;
    for (const FormFactorEntry& e : eng.row(p))
      if (H.elements[size_t(e.element)].surface == hs.rects[size_t(t)].surface) f += e.value;
    num += H.patches[size_t(p)].area * f;
    area += H.patches[size_t(p)].area;
  }
  return num / area;
}

// Each delta is the exact form factor of its pixel, so they sum to 1 before the rescale
// (to ~1e-12: the contour integral's rounding over 3 res^2 pixels) and are symmetric under
// the cube's symmetries. The classic cos/(pi r^4) midpoint deltas are off by up to ~1% at
// the corners of a 16-pixel face; these are exact at any resolution.
TEST(SolverHemicube, DeltaFormFactorsAreExactAndSumToOne) {
  for (int res : {2, 16, 64, 256}) {
    const auto d = rad::solver::detail::hemicube_deltas(res);
    double sum = 0;
    for (double v : d.top) {
      EXPECT_GT(v, 0);
      sum += v;
    }
    for (double v : d.side) {
      EXPECT_GT(v, 0);
      sum += 4 * v;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12) << res;
    for (int i = 0; i < res; ++i)
      for (int j = 0; j < res; ++j) {
        EXPECT_NEAR(d.top[size_t(i * res + j)], d.top[size_t(j * res + i)], 1e-15);
        EXPECT_NEAR(d.top[size_t(i * res + j)], d.top[size_t(i * res + (res - 1 - j))], 1e-15);
      }
  }
  // res 2: the top face (a square of half-side 1 at height 1) is 4 x B-3(1, 1, 1).
  const auto d = rad::solver::detail::hemicube_deltas(2);
  double top = 0;
  for (double v : d.top) top += v;
  EXPECT_NEAR(top, 4 * rad::test::ff_point_parallel_rect_corner(1, 1, 1), 1e-12);
  EXPECT_THROW(rad::solver::detail::hemicube_deltas(1), std::invalid_argument);
}

// In a closed box every pixel hits a front face: rows sum to 1 to float rounding.
// C-11 / C-14 between the faces (3 x 3 placements per face, midpoint rule over the
// shooter: ~3% low/high at h/d = 1/3), so only the sum is held tight here.
TEST(SolverHemicube, ClosedBoxRowsSumToOne) {
  HandScene hs = rad::test::make_box(1.0, 3, 1, {0.5, 0.5, 0.5}, {});
  const auto eng = hemicube(hs, 64);
  for (int p = 0; p < 6; ++p) {
    double sum = 0;
    for (const auto& e : eng->row(p)) {
      EXPECT_NE(hs.hierarchy.elements[size_t(e.element)].polygon, hs.hierarchy.patches[size_t(p)].polygon);
      sum += e.value;
    }
    EXPECT_NEAR(sum, 1.0, 1e-5) << p;  // float sums of 9 entries per face
  }
  EXPECT_EQ(eng->rays_cast(), 6u * 9u * 3u * 64u * 64u / 1u);
  EXPECT_EQ(eng->method(), FormFactorMethod::hemicube);
}

// C-11 at distance 2 with 4 x 4 placements on the sender (h/d = 1/8: the midpoint rule
// over the sender costs ~0.3 (1/8)^2 / 2 ~ 2e-3, see point_to_polygon.cpp's table) at the
// default resolution 256: within the 1% (measured 0.2%). Different seeds rotate
// the hemicubes differently (different rows) but agree to the same tolerance.
TEST(SolverHemicube, ParallelSquaresWithinOnePercentOfHowellC11) {
  HandScene hs;
  hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 4, 4, 1, 1, {0.5, 0.5, 0.5}, {}, "bottom"});
  hs.add({{0, 0, 2}, {0, 1, 0}, {1, 0, 0}, 4, 4, 1, 1, {0.5, 0.5, 0.5}, {}, "top"});
  const double exact = rad::test::ff_parallel_rects(1, 1, 2);
  const auto a = hemicube(hs, FormFactorSettings{}.hemicube_resolution, 1);
  const auto b = hemicube(hs, FormFactorSettings{}.hemicube_resolution, 2, true);
  const double fa = surface_ff(hs, *a, 0, 1), fb = surface_ff(hs, *b, 0, 1);
  std::printf("hemicube C-11 1x1 c=2: F=%.6f (seed 2, jittered: %.6f) exact %.6f: rel %.1e, %.1e\n",
              fa, fb, exact, std::abs(fa - exact) / exact, std::abs(fb - exact) / exact);
  EXPECT_NEAR(fa, exact, 0.01 * exact);
  EXPECT_NEAR(fb, exact, 0.01 * exact);
  EXPECT_NE(fa, fb);
}

// The sphere: from any point on it the area fraction is exact, so the hemicube's only
// errors are pixel aliasing and the facets. Row sums are 1 (closed).
TEST(SolverHemicube, SphereInteriorRowsSumToOne) {
  HandScene hs;
  rad::test::add_sphere_inside(hs, 1.0, 1);
  const auto eng = hemicube(hs, 64);
  for (int p = 0; p < static_cast<int>(hs.hierarchy.patches.size()); p += 7) {
    double sum = 0;
    for (const auto& e : eng->row(p)) sum += e.value;
    EXPECT_NEAR(sum, 1.0, 1e-5) << p;
  }
}

// A back-to-back plate (two coplanar polygons facing away from each other) inside a box:
// every hemicube ray that reaches the plate is received by the side facing it, so rows
// of the closed scene still sum to 1, and the back faces block (nothing passes through).
TEST(SolverHemicube, BackToBackPlateReceivesOnTheFacingSide) {
  HandScene hs = rad::test::make_box(1.0, 2, 1, {0.5, 0.5, 0.5}, {});
  const int top = hs.add({{0.25, 0.25, 0.5}, {0.5, 0, 0}, {0, 0.5, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "top"});
  const int bottom = hs.add({{0.25, 0.25, 0.5}, {0, 0.5, 0}, {0.5, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "bottom"});
  const auto eng = hemicube(hs, 64);
  const int floor_patch = hs.rects[4].first_patch;
  double sum = 0, to_top = 0, to_bottom = 0;
  for (const auto& e : eng->row(floor_patch)) {
    sum += e.value;
    const int s = hs.hierarchy.elements[size_t(e.element)].surface;
    if (s == hs.rects[size_t(top)].surface) to_top += e.value;
    if (s == hs.rects[size_t(bottom)].surface) to_bottom += e.value;
  }
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_EQ(to_top, 0.0);
  EXPECT_GT(to_bottom, 0.1);
}

}  // namespace
