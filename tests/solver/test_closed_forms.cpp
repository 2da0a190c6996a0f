// Ray-cast rows (patch_row) against the closed forms of Howell's catalogue, at the
// default 16 visibility rays. The bar is 1e-4 relative; the receiver quadrature
// (kernels.h element_to_polygon) is built for ~1e-5 per element, so the bounds below are
// 1e-4 unless a comment says why. Each case prints its error (the table in
// docs/performance.md comes from these lines).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "analytic.h"
#include "hand_scene.h"
#include "polygon_scene.h"
#include "rad/solver/form_factor.h"

namespace {

using rad::meshing::Vec3;
using rad::solver::FormFactorEntry;
using rad::solver::patch_row;
using rad::solver::Visibility;
using rad::test::HandScene;

constexpr int kRays = 16;  // the default FormFactorSettings::visibility_rays

// F(surface s -> surface t) = sum over s's patches of A_p F_pt / A_s.
double surface_ff(const HandScene& hs, const Visibility& vis, int s, int t, int rays = kRays) {
  const auto& H = hs.hierarchy;
  const auto& rs = hs.rects[size_t(s)];
  double num = 0, area = 0;
  for (int p = rs.first_patch; p < rs.first_patch + rs.patch_count; ++p) {
    double f = 0;
    for (const FormFactorEntry& e : patch_row(H, vis, p, rays, 1))
      if (H.elements[size_t(e.element)].surface == hs.rects[size_t(t)].surface) f += e.value;
    num += H.patches[size_t(p)].area * f;
    area += H.patches[size_t(p)].area;
  }
  return num / area;
}

double rel(double f, double exact) { return std::abs(f - exact) / exact; }

// C-11 at three aspect ratios, distances from 10x down to 1e-3 of the larger side, with
// each rectangle one element and 4 x 4 elements.
TEST(SolverClosedForms, ParallelRectanglesHowellC11) {
  struct Case {
    double a, b;
  };
  for (const Case k : {Case{1, 1}, Case{1, 4}, Case{0.2, 3}}) {
    for (double c_rel : {10.0, 1.0, 0.1, 0.01, 0.001}) {
      const double c = c_rel * std::max(k.a, k.b);
      for (int n : {1, 4}) {
        HandScene hs;
        hs.add({{0, 0, 0}, {k.a, 0, 0}, {0, k.b, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "bottom"});
        hs.add({{0, 0, c}, {0, k.b, 0}, {k.a, 0, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "top"});
        Visibility vis(hs.hierarchy);
        const double exact = rad::test::ff_parallel_rects(k.a, k.b, c);
        const double f = surface_ff(hs, vis, 0, 1);
        std::printf("C-11 %gx%g c=%g n=%d: F=%.8f exact=%.8f rel %.1e\n", k.a, k.b, c, n, f,
                    exact, rel(f, exact));
        EXPECT_LT(rel(f, exact), 1e-4) << k.a << "x" << k.b << " c=" << c << " n=" << n;
      }
    }
  }
}

// C-14, equal and unequal sizes: sender w wide, receiver h high, common edge l.
TEST(SolverClosedForms, PerpendicularRectanglesHowellC14) {
  struct Case {
    double l, w, h;
  };
  for (const Case k : {Case{1, 1, 1}, Case{1, 0.5, 2}, Case{2, 1, 0.25}, Case{1, 0.1, 1}, Case{1, 3, 0.2}}) {
    for (int n : {1, 4}) {
      HandScene hs;
      hs.add({{0, 0, 0}, {k.l, 0, 0}, {0, k.w, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "floor"});
      hs.add({{0, 0, 0}, {0, 0, k.h}, {k.l, 0, 0}, n, n, 1, 1, {0.5, 0.5, 0.5}, {}, "wall"});
      Visibility vis(hs.hierarchy);
      const double exact = rad::test::ff_perpendicular_rects_common_edge(k.l, k.w, k.h);
      const double f = surface_ff(hs, vis, 0, 1);
      std::printf("C-14 l=%g w=%g h=%g n=%d: F=%.8f exact=%.8f rel %.1e\n", k.l, k.w, k.h, n, f,
                  exact, rel(f, exact));
      EXPECT_LT(rel(f, exact), 1e-4) << k.l << " " << k.w << " " << k.h << " n=" << n;
    }
  }
}

// C-41, coaxial discs as 64-sector fans (area-matched, so the polygon's own error is
// ~6e-6, see polygon_scene.h), sender below facing up.
TEST(SolverClosedForms, CoaxialDiscsHowellC41) {
  struct Case {
    double r1, r2, h;
  };
  for (const Case k : {Case{1, 1, 1}, Case{0.5, 1, 0.2}, Case{1, 2, 0.5}, Case{1, 0.3, 2}}) {
    HandScene hs;
    rad::test::add_disc(hs, {0, 0, 0}, k.r1, true, 64, "d1");
    rad::test::add_disc(hs, {0, 0, k.h}, k.r2, false, 64, "d2");
    Visibility vis(hs.hierarchy);
    const double exact = rad::test::ff_coaxial_discs(k.r1, k.r2, k.h);
    const double f = surface_ff(hs, vis, 0, 1);
    std::printf("C-41 r1=%g r2=%g h=%g: F=%.8f exact=%.8f rel %.1e\n", k.r1, k.r2, k.h, f, exact,
                rel(f, exact));
    EXPECT_LT(rel(f, exact), 1e-4);
  }
}

// B-3: a receiving element of side 1e-4 c centred under the corner of an a x b rectangle
// at distance c. Its mean F differs from the point value by O(side^2 / c^2) (the linear
// terms cancel over the symmetric square): ~1e-8. The row stores F_pe = (A_e/A_p) F(e->p).
TEST(SolverClosedForms, DifferentialAreaToParallelRectangleHowellB3) {
  for (double a : {0.5, 1.0, 3.0})
    for (double c : {0.2, 1.0}) {
      const double b = 1.0, s = 1e-4 * c;
      HandScene hs;
      hs.add({{0, 0, c}, {0, b, 0}, {a, 0, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "rect"});
      hs.add({{-s / 2, -s / 2, 0}, {s, 0, 0}, {0, s, 0}, 1, 1, 1, 1, {0.5, 0.5, 0.5}, {}, "dA"});
      Visibility vis(hs.hierarchy);
      const auto row = patch_row(hs.hierarchy, vis, 0, kRays, 1);
      ASSERT_EQ(row.size(), 1u);
      const double f = row[0].value * (a * b) / (s * s);
      const double exact = rad::test::ff_point_parallel_rect_corner(a, b, c);
      std::printf("B-3 a=%g b=%g c=%g: F=%.8f exact=%.8f rel %.1e\n", a, b, c, f, exact, rel(f, exact));
      EXPECT_LT(rel(f, exact), 1e-4);
    }
}

// The six faces of a cube, one patch and one element each: every row sums to 1, opposite
// faces by C-11, adjacent ones by C-14.
TEST(SolverClosedForms, CubeFacesRowsSumToOne) {
  for (int n : {1, 3}) {
    HandScene hs = rad::test::make_box(1.0, n, 1, {0.5, 0.5, 0.5}, {});
    Visibility vis(hs.hierarchy);
    const double opposite = rad::test::ff_parallel_rects(1, 1, 1);
    const double adjacent = rad::test::ff_perpendicular_rects_common_edge(1, 1, 1);
    for (int s = 0; s < 6; ++s) {
      double sum = 0;
      for (int t = 0; t < 6; ++t) {
        const double f = surface_ff(hs, vis, s, t);
        sum += f;
        if (t == s) EXPECT_EQ(f, 0.0);
        else if (t == (s ^ 1)) EXPECT_LT(rel(f, opposite), 1e-4) << s << " " << t;
        else EXPECT_LT(rel(f, adjacent), 1e-4) << s << " " << t;
      }
      // Float storage of a handful of entries plus the quadrature: 1e-5.
      EXPECT_NEAR(sum, 1.0, 1e-5) << s;
    }
  }
}

// The inside of a sphere: F_ij = A_j / A for a true sphere (cos_i cos_j / r^2 is
// 1/(4R^2) for any two points on it). Flat facets depart from it most between neighbours
// (nearly coplanar, they barely see each other: 30% at 80 faces), so the check is on
// what each face sends to the far hemisphere (faces whose centroids are more than 90
// degrees away), which must approach its area fraction as the tessellation is refined
// (measured worst relative gap: 20 faces 5.5e-2, 80 faces 2.5e-2: about O(h), the facets'
// offsets from the sphere; bounds 1.8x per level and 3e-2), while
// every row sums to 1 to quadrature accuracy (measured 5e-6; bound 1e-4).
TEST(SolverClosedForms, SphereInteriorApproachesAreaFraction) {
  double prev = 1;
  for (int level : {0, 1}) {
    HandScene hs;
    rad::test::add_sphere_inside(hs, 1.0, level);
    const auto& H = hs.hierarchy;
    Visibility vis(H);
    double total = 0;
    for (const auto& e : H.elements) total += e.area;
    double worst = 0, worst_sum = 0;
    for (int p = 0; p < static_cast<int>(H.patches.size()); ++p) {
      const Vec3 cp = H.patches[size_t(p)].centroid;
      double sum = 0, far = 0, far_area = 0;
      for (const FormFactorEntry& f : patch_row(H, vis, p, kRays, 1)) {
        sum += f.value;
        if (dot(cp, H.elements[size_t(f.element)].centroid) < 0) far += f.value;
      }
      for (const auto& e : H.elements)
        if (dot(cp, e.centroid) < 0) far_area += e.area;
      worst = std::max(worst, std::abs(far / (far_area / total) - 1));
      worst_sum = std::max(worst_sum, std::abs(sum - 1));
    }
    std::printf("sphere level %d (%zu faces): worst far-hemisphere gap %.2e, worst |row sum - 1| = %.1e\n",
                level, H.patches.size(), worst, worst_sum);
    EXPECT_LT(worst_sum, 1e-4);
    EXPECT_LT(worst, prev / 1.8);
    prev = worst;
  }
  EXPECT_LT(prev, 3e-2);
}

}  // namespace
