// Geometry that breaks naive form factors, for both engines: contact, extreme size
// ratios, back-to-back, coplanar and behind-the-plane surfaces. The invariants: no NaN,
// no negative entry, no row sum above 1 + 1e-5 (float storage), and the zeros that
// geometry demands.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "analytic.h"
#include "hand_scene.h"
#include "rad/solver/form_factors.h"

namespace {

using rad::meshing::Vec3;
using rad::solver::FormFactorEntry;
using rad::solver::FormFactorMethod;
using rad::solver::FormFactorSettings;
using rad::test::HandScene;
using rad::test::Rect;

std::unique_ptr<rad::solver::FormFactorEngine> engine(const HandScene& hs, FormFactorMethod m) {
  FormFactorSettings s;
  s.method = m;
  s.hemicube_resolution = 64;  // the invariants hold at any resolution; keep it quick
  return rad::solver::make_form_factor_engine(hs.hierarchy, s);
}

// Every row of `hs`: finite, positive, sorted, and summing to at most 1 + 1e-5.
void check_rows(const HandScene& hs, const rad::solver::FormFactorEngine& eng, const char* what) {
  for (int p = 0; p < static_cast<int>(hs.hierarchy.patches.size()); ++p) {
    double sum = 0;
    int prev = -1;
    for (const FormFactorEntry& e : eng.row(p)) {
      EXPECT_TRUE(std::isfinite(e.value)) << what << " patch " << p;
      EXPECT_GT(e.value, 0.0f) << what << " patch " << p;
      EXPECT_GT(e.element, prev) << what;
      prev = e.element;
      sum += e.value;
    }
    EXPECT_LE(sum, 1.0 + 1e-5) << what << " patch " << p;
  }
}

double to_surface(const HandScene& hs, const rad::solver::FormFactorEngine& eng, int patch, int rect) {
  double f = 0;
  for (const FormFactorEntry& e : eng.row(patch))
    if (hs.hierarchy.elements[size_t(e.element)].surface == hs.rects[size_t(rect)].surface) f += e.value;
  return f;
}

const FormFactorMethod kMethods[] = {FormFactorMethod::raycast, FormFactorMethod::hemicube};

// Parallel unit plates 1e-3 apart (and 1e-6): F is C-11 = 0.998..., the kernel nearly
// singular over the whole receiver. Ray cast within 1e-4 (the quadrature's forced splits
// across the edges' footprints; measured 3e-9 at 1e-3); hemicube within 1% (every pixel
// sees the opposite plate: F = 1, off by the 0.2% that escapes at the edges). Touching
// plates (gap 0) are coplanar back to back: F = 0 for both, no NaN.
TEST(SolverHardCases, NearlyTouchingParallelPlates) {
  for (const auto m : kMethods)
    for (double gap : {1e-3, 1e-6, 0.0}) {
      HandScene hs;
      hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "a"});
      hs.add({{0, 0, gap}, {0, 1, 0}, {1, 0, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "b"});
      const auto eng = engine(hs, m);
      check_rows(hs, *eng, "plates");
      const double f = to_surface(hs, *eng, 0, 1);
      if (gap == 0) {
        EXPECT_EQ(f, 0.0) << rad::solver::to_string(m);
        continue;
      }
      const double exact = rad::test::ff_parallel_rects(1, 1, gap);
      std::printf("%s gap %g: F=%.7f exact %.7f\n", rad::solver::to_string(m).c_str(), gap, f, exact);
      EXPECT_NEAR(f, exact, (m == FormFactorMethod::raycast ? 1e-4 : 1e-2) * exact) << gap;
    }
}

// A patch of 1e-6 of the area (1e-3 x 1e-3) 1e-4 above the middle of a 1 x 1 plate
// (4 x 4 elements), facing it, on the corner where four elements meet. Seen from the tiny
// patch the plate is a half-space to within ~1e-7: F(tiny -> big) = 1 - O(1e-7). Ray cast
// within 1e-4 (each big element's quadrature is forced down to the tiny patch's
// footprint); the big plate's row to it is A_tiny / A_big F(tiny -> big) by reciprocity,
// to 1e-4. The hemicube from the big plate's element centroids (0.18 away) sees the tiny
// patch as 1e-5 of a pixel: mostly missed, so only the bounds are held there.
TEST(SolverHardCases, TinyPatchNextToAHugeOne) {
  for (const auto m : kMethods) {
    HandScene hs;
    hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 4, 4, 1, 1, {0.5, 0.5, 0.5}, {}, "big"});
    hs.add({{0.5, 0.5, 1e-4}, {0, 1e-3, 0}, {1e-3, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "tiny"});
    const auto eng = engine(hs, m);
    check_rows(hs, *eng, "tiny");
    const int tiny_patch = hs.rects[1].first_patch;
    const double f_small = to_surface(hs, *eng, tiny_patch, 0);
    EXPECT_NEAR(f_small, 1.0, m == FormFactorMethod::raycast ? 1e-4 : 1e-2) << rad::solver::to_string(m);
    // A_big F(big -> tiny), A_big = 1: the big plate is one patch.
    ASSERT_EQ(hs.rects[0].patch_count, 1);
    const double big_to_tiny = to_surface(hs, *eng, hs.rects[0].first_patch, 1);
    EXPECT_GE(big_to_tiny, 0.0);
    EXPECT_LE(big_to_tiny, 1e-6 * (1 + 1e-5));  // <= A_tiny / A_big
    if (m == FormFactorMethod::raycast) {
      EXPECT_NEAR(big_to_tiny, f_small * 1e-6, 1e-4 * 1e-6);
    }
  }
}

// Back-to-back plates, coplanar neighbours, and a surface wholly behind the shooter's
// plane: F = 0 exactly, both ways.
TEST(SolverHardCases, BackToBackCoplanarAndBehindGiveZero) {
  for (const auto m : kMethods) {
    HandScene hs;
    hs.add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "up"});
    hs.add({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "down"});      // back-to-back
    hs.add({{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "beside"});    // coplanar
    hs.add({{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "below"});    // behind "up"
    hs.add({{0, 0, 2}, {1, 0, 0}, {0, 1, 0}, 2, 2, 1, 1, {0.5, 0.5, 0.5}, {}, "above_up"});  // faces away
    const auto eng = engine(hs, m);
    check_rows(hs, *eng, "zeros");
    const int up = hs.rects[0].first_patch;
    EXPECT_EQ(to_surface(hs, *eng, up, 1), 0.0);
    EXPECT_EQ(to_surface(hs, *eng, up, 2), 0.0);
    EXPECT_EQ(to_surface(hs, *eng, up, 3), 0.0);
    EXPECT_EQ(to_surface(hs, *eng, up, 4), 0.0);  // its back faces "up"
    EXPECT_EQ(to_surface(hs, *eng, hs.rects[1].first_patch, 0), 0.0);
    EXPECT_EQ(to_surface(hs, *eng, hs.rects[2].first_patch, 0), 0.0);
  }
}

// A wall straddling the shooter's plane: only its part in front receives. Wall x = 2,
// z in [-1, 1], facing -x; floor [0,1]^2 at z = 0 facing up. The upper half is C-14-like
// geometry offset by 1 (not in the catalogue): compare with the same wall cut at z = 0.
TEST(SolverHardCases, ReceiverStraddlingTheShootersPlane) {
  const auto m = FormFactorMethod::raycast;
  HandScene straddle, cut;
  for (HandScene* hs : {&straddle, &cut}) {
    hs->add({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "floor"});
    const double z0 = hs == &straddle ? -1 : 0, hgt = hs == &straddle ? 2 : 1;
    // One element spanning the plane (straddle) vs the upper half alone.
    hs->add({{2, 0, z0}, {0, 0, hgt}, {0, 1, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "wall"});
  }
  const auto a = engine(straddle, m), b = engine(cut, m);
  check_rows(straddle, *a, "straddle");
  const double fa = to_surface(straddle, *a, 0, 1), fb = to_surface(cut, *b, 0, 1);
  EXPECT_GT(fb, 0.0);
  EXPECT_NEAR(fa, fb, 1e-4 * fb);
}

}  // namespace
