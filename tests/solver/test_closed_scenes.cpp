// Closed scenes exact (issue 11): closed rooms that are not convex, at reflectances where
// a lost fraction of a row is amplified 10-1000x, against their exact answer
// B = E / (1 - rho); the energy of a point light in a closed enclosure; the exact
// occluded kernel against closed forms; the ray path beside it, unbiased; and the
// mechanisms that biased the rows before (each shown by the test that would fail).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "analytic.h"
#include "kernels.h"
#include "rad/solver/diagnostics.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/form_factors.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"
#include "rad/solver/view_factors.h"
#include "rooms.h"
#include "sampling.h"

namespace {

using rad::meshing::Rgb;
using rad::meshing::Vec3;
using rad::solver::FormFactorEntry;
using rad::solver::SolverKind;
using rad::solver::SolverSettings;
using rad::solver::VisibilityMethod;
using rad::test::HandScene;

Rgb grey(double x) { return {x, x, x}; }

using RoomMaker = HandScene (*)(int, int, Rgb, Rgb);
struct Room {
  const char* name;
  RoomMaker make;
};
const Room kRooms[] = {{"L", rad::test::l_room},
                       {"U", rad::test::u_room},
                       {"pillar", rad::test::pillar_room},
                       {"doorway", rad::test::doorway_rooms}};

SolverSettings settings(SolverKind kind, VisibilityMethod vis = VisibilityMethod::exact, double tol = 1e-6) {
  SolverSettings s;
  s.solver = kind;
  s.tolerance = tol;
  s.form_factors.visibility = vis;
  return s;
}

// Every row of a hand-built scene.
std::vector<std::vector<FormFactorEntry>> all_rows(const HandScene& hs, VisibilityMethod vis, int rays = 16,
                                                   uint64_t seed = 1,
                                                   rad::solver::RowVisibilityStats* total = nullptr,
                                                   double full_ray_share = rad::solver::detail::kFullRayShare) {
  rad::solver::Visibility v(hs.hierarchy);
  std::vector<std::vector<FormFactorEntry>> rows;
  for (int p = 0; p < static_cast<int>(hs.hierarchy.patches.size()); ++p) {
    rad::solver::RowVisibilityStats st;
    rows.push_back(rad::solver::detail::patch_row(hs.hierarchy, v, p, rays, seed, 1e-5, vis, &st, true,
                                                  full_ray_share));
    if (total) total->add(st);
  }
  return rows;
}

double row_sum(const std::vector<FormFactorEntry>& row) {
  double s = 0;
  for (const FormFactorEntry& f : row) s += f.value;
  return s;
}

// ---------------------------------------------------------------- stability suite ----
class ClosedRoom : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(ClosedRoom, EverySurfaceIsEOverOneMinusRhoAndRowsSumToOne) {
  const Room& room = kRooms[std::get<0>(GetParam())];
  const double rho = std::get<1>(GetParam()), e = 1.0, exact = e / (1 - rho);
  // 4 x 4 elements per unit face; the bounds for every room. (The doorway's jambs
  // once needed 4e-3 and 2e-5: a shadow corner between the rule points, now found --
  // test_occluded_quadrature.cpp. Measured now at rho = 0.999: B within 1.5e-4..6.2e-4,
  // rows max 2.1e-6..4.3e-6, mean 5.8e-7..1.3e-6.)
  const HandScene hs = room.make(4, 2, grey(rho), grey(e));
  const double b_tol = 1e-3, row_tol = 1e-5;
  // The default: auto picks exact at these reflectances.
  EXPECT_EQ(rad::solver::automatic_visibility(hs.scene, hs.hierarchy), VisibilityMethod::exact);
  const auto sol = rad::solver::solve(hs.scene, hs.hierarchy, settings(SolverKind::gauss_seidel));
  ASSERT_TRUE(sol.report.converged) << room.name;
  double worst = 0;
  for (size_t j = 0; j < sol.radiosity.size(); ++j)
    worst = std::max(worst, std::abs(sol.radiosity[j].r - exact) / exact);
  // Issue 11: within 1e-3 of E / (1 - rho) everywhere at rho = 0.999 (measured: 2e-5..2e-4).
  EXPECT_LT(worst, b_tol) << room.name << " rho " << rho;
  const auto& d = sol.report.form_factor_diagnostics;
  EXPECT_LT(d.max_row_sum_deviation, row_tol) << room.name;
  EXPECT_LT(d.mean_row_sum_deviation, 0.2 * row_tol) << room.name;
  // What escapes is A B (1 - row sum) summed: a fraction of the power that circulates,
  // emitted / (1 - rho), not of the emitted power (at rho = 0.999 that would ask rows
  // exact to 1e-8, below the float storage of F).
  EXPECT_LT(std::abs(sol.report.escaped_power), row_tol * sol.report.emitted_power / (1 - rho)) << room.name;
  EXPECT_GT(d.visibility.exact, 0u) << room.name << ": no pair was partly hidden?";
  EXPECT_EQ(d.visibility.rays, 0u);
}

INSTANTIATE_TEST_SUITE_P(Rooms, ClosedRoom,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3), ::testing::Values(0.9, 0.99, 0.999)),
                         [](const auto& param_info) {
                           const double rho = std::get<1>(param_info.param);
                           return std::string(kRooms[std::get<0>(param_info.param)].name) + "_rho" +
                                  (rho == 0.9 ? "90" : rho == 0.99 ? "99" : "999");
                         });

// Every solver that claims rho -> 1: the same L-shaped furnace at rho = 0.999.
TEST(ClosedRoomSolvers, EverySolverHoldsTheLShapedFurnace) {
  const double rho = 0.999, exact = 1 / (1 - rho);
  const HandScene hs = rad::test::l_room(4, 2, grey(rho), grey(1.0));
  for (SolverKind kind : {SolverKind::gauss_seidel, SolverKind::jacobi, SolverKind::direct, SolverKind::progressive,
                          SolverKind::hierarchical}) {
    SolverSettings s = settings(kind, VisibilityMethod::exact, 1e-5);
    s.max_iterations = 2000000;
    const auto sol = rad::solver::solve(hs.scene, hs.hierarchy, s);
    double worst = 0;
    for (const Rgb& b : sol.radiosity) worst = std::max(worst, std::abs(b.r - exact) / exact);
    EXPECT_LT(worst, 1e-3) << rad::solver::to_string(kind);
  }
}

// A point light in a closed enclosure: everything emitted is absorbed, however high rho;
// the inter-reflected irradiance averages rho Phi / (S (1 - rho)) over the walls.
TEST(ClosedRoomEnergy, PointLightInsideIsAllAbsorbed) {
  const double rho = 0.999;
  for (int shape = 0; shape < 2; ++shape) {
    HandScene hs = shape == 0 ? rad::test::make_box(1.0, 4, 2, grey(rho), Rgb{})
                              : rad::test::l_room(4, 2, grey(rho), Rgb{});
    hs.scene.lights.push_back({{0.3, 0.4, 0.6}, 1.0, {1, 1, 1}});
    const auto sol = rad::solver::solve(hs.scene, hs.hierarchy, settings(SolverKind::gauss_seidel));
    const auto& r = sol.report;
    ASSERT_GT(r.emitted_power, 0);
    // Rows exact to ~1e-7 lose ~1e-7 / (1 - rho) = 1e-4 of the power to "escape".
    EXPECT_NEAR(r.absorbed_power / r.emitted_power, 1.0, 5e-4) << shape;
    EXPECT_LT(std::abs(r.escaped_power), 1e-5 * r.emitted_power / (1 - rho)) << shape;
    double s_area = 0, h_indirect = 0;
    for (size_t j = 0; j < sol.radiosity.size(); ++j) {
      const double a = hs.hierarchy.elements[j].area;
      s_area += a;
      // H = direct + reflected; B = rho H, so the inter-reflected part is B / rho - direct.
      h_indirect += a * (sol.irradiance[j].r);
    }
    // Sum over channels of the direct power is r.emitted_power (3 channels, white light).
    const double phi = r.emitted_power / 3;
    EXPECT_NEAR(h_indirect / s_area * (1 - rho) * s_area / phi, 1.0, 5e-4) << shape;
  }
}

// An open room (no ceiling) against the independent path tracer, which shares nothing
// with the form factors: the visibility at the open top is exact as inside.
TEST(OpenRoom, AgreesWithThePathTracedReference) {
  // The unit box's floor and four walls (make_box's frames without the ceiling).
  HandScene open;
  const Vec3 ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1}, o{0, 0, 0};
  const Vec3 faces[5][3] = {{o, ey, ez}, {o + ex, ez, ey}, {o, ez, ex}, {o + ey, ex, ez}, {o, ex, ey}};
  for (const auto& q : faces)
    open.add(rad::test::room_face(q[0], q[1], q[2], rad::meshing::cross(q[1], q[2]), 6, 3, grey(0.9), grey(1.0)));
  const auto sol = rad::solver::solve(open.scene, open.hierarchy, settings(SolverKind::gauss_seidel));
  rad::solver::ReferenceTracer tracer(open.scene, open.hierarchy);
  rad::solver::ReferenceStop stop;
  stop.samples = 4000;
  rad::solver::ReferenceSettings rs;
  rs.seed = 3;
  const auto ref = tracer.surfaces(stop, rs);
  for (size_t s = 0; s < ref.size(); ++s) {
    double b = 0, a = 0;
    for (size_t j = 0; j < sol.radiosity.size(); ++j)
      if (open.hierarchy.elements[j].surface == static_cast<int>(s)) {
        b += sol.radiosity[j].r * open.hierarchy.elements[j].area;
        a += open.hierarchy.elements[j].area;
      }
    b /= a;
    // The surface mean within 3 standard errors of the reference plus 1% for the mesh
    // (B varies across each face here; 6 x 6 elements).
    EXPECT_NEAR(b, ref[s].radiosity.mean.r, 3 * ref[s].radiosity.se.r + 0.01 * b) << ref[s].name;
  }
}

// ------------------------------------------------------- the exact occluded kernel ----
std::vector<Vec3> square_z(double x0, double x1, double y0, double y1, double z) {
  return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
}
void add_quad_tris(std::vector<Vec3>& tris, const std::vector<Vec3>& q) {
  tris.insert(tris.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
}

TEST(OccludedKernel, PlateHidingExactlyHalf) {
  const Vec3 x{0, 0, 0}, n{0, 0, 1}, pn{0, 0, -1};
  const auto target = square_z(-1, 1, -1, 1, 2);
  rad::solver::detail::ShadowScratch s;
  const double full = rad::solver::detail::point_to_polygon(x, n, target.data(), 4);
  std::vector<Vec3> tris;
  add_quad_tris(tris, square_z(0, 1, -1, 1, 1));  // shadow: x >= 0 on the target
  const double half = rad::solver::detail::occluded_point_to_polygon(x, n, target.data(), 4, pn, tris.data(), 2, s);
  EXPECT_NEAR(half, 0.5 * full, 1e-13);
  // A second plate nearer the target, overlapping the first one's shadow: the union's
  // shadow is x >= -2/3 (the plate's edge at x = -0.5, z = 1.5, cast to z = 2).
  add_quad_tris(tris, square_z(-0.5, 0.5, -1, 1, 1.5));
  const auto strip = square_z(-1, -2.0 / 3, -1, 1, 2);
  EXPECT_NEAR(rad::solver::detail::occluded_point_to_polygon(x, n, target.data(), 4, pn, tris.data(), 4, s),
              rad::solver::detail::point_to_polygon(x, n, strip.data(), 4), 1e-13);
  EXPECT_FALSE(s.overflow);
  // A plate covering the whole cone: nothing seen; one outside the cone: all seen.
  std::vector<Vec3> cover, aside;
  add_quad_tris(cover, square_z(-0.6, 0.6, -0.6, 0.6, 1));
  add_quad_tris(aside, square_z(0.6, 2, -1, 1, 1));
  EXPECT_EQ(rad::solver::detail::occluded_point_to_polygon(x, n, target.data(), 4, pn, cover.data(), 2, s), 0.0);
  EXPECT_NEAR(rad::solver::detail::occluded_point_to_polygon(x, n, target.data(), 4, pn, aside.data(), 2, s), full,
              1e-15);
}

TEST(OccludedKernel, ShaftTestKeepsWhatBlocksAndDropsWhatCannot) {
  using rad::solver::detail::hulls_intersect;
  using rad::solver::detail::may_block;
  const auto a = square_z(0, 1, 0, 1, 0), b = square_z(0, 1, 0, 1, 1);
  const Vec3 up{0, 0, 1}, down{0, 0, -1};
  const Vec3 mid[3] = {{0.2, 0.2, 0.5}, {0.8, 0.2, 0.5}, {0.5, 0.8, 0.5}};
  const Vec3 beside[3] = {{1.2, 0.2, 0.5}, {1.8, 0.2, 0.5}, {1.5, 0.8, 0.4}};
  const Vec3 under[3] = {{0.2, 0.2, -0.5}, {0.8, 0.2, -0.5}, {0.5, 0.8, -0.1}};
  // A wall through the shaft's side, standing on a's plane: it blocks.
  const Vec3 wall[3] = {{0.5, -1, 0}, {0.5, 2, 0}, {0.5, 0.5, 1}};
  EXPECT_TRUE(may_block(mid, a.data(), 4, up, b.data(), 4, down, 1e-9));
  EXPECT_FALSE(may_block(beside, a.data(), 4, up, b.data(), 4, down, 1e-9));
  EXPECT_FALSE(may_block(under, a.data(), 4, up, b.data(), 4, down, 1e-9));
  EXPECT_TRUE(may_block(wall, a.data(), 4, up, b.data(), 4, down, 1e-9));
  // GJK on its own: apart, touching (kept), overlapping, and a diagonal near miss.
  const Vec3 t1[3] = {{2, 0, 0}, {3, 0, 0}, {2, 1, 0}};
  const Vec3 t2[3] = {{1, 0, 0.5}, {3, 0, 0.5}, {2, 1, 0.5}};
  std::vector<Vec3> cube;
  for (int k = 0; k < 8; ++k) cube.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
  EXPECT_FALSE(hulls_intersect(t1, 3, cube.data(), 8, 1e-12));
  EXPECT_TRUE(hulls_intersect(t2, 3, cube.data(), 8, 1e-12));
  const Vec3 touch[3] = {{1, 0.5, 0.5}, {2, 0.5, 0.5}, {2, 0.6, 0.5}};
  EXPECT_TRUE(hulls_intersect(touch, 3, cube.data(), 8, 1e-12));
  const Vec3 diag[3] = {{1.6, 0, 0}, {0, 1.6, 0}, {0.8, 0.8, 2.0}};  // x + y = 1.6 > 1 at z <= 1? no:
  // its plane cuts the cube corner (1, 1, z) where x + y = 2: it meets the cube.
  EXPECT_TRUE(hulls_intersect(diag, 3, cube.data(), 8, 1e-12));
  const Vec3 miss[3] = {{2.05, 0, 0}, {0, 2.05, 0}, {2.05, 0, 1}};  // x + y = 2.05 > 2
  EXPECT_FALSE(hulls_intersect(miss, 3, cube.data(), 8, 1e-12));
}

// Two unit squares facing each other 1 apart with a wall between them in the plane
// x = 0.5, standing on one and reaching the other: each half sees only the half opposite,
// F = F(0.5 x 1 strip -> the strip opposite), a closed form (Howell C-11). Both with the
// wall on element boundaries and through the middle of elements.
TEST(OccludedViewFactor, WallBetweenPlatesToOneInTenThousand) {
  for (int n : {4, 3, 5}) {
    HandScene hs;
    rad::test::Rect a, b, w;
    a.origin = {0, 0, 0}; a.edge_u = {1, 0, 0}; a.edge_v = {0, 1, 0};
    b.origin = {0, 0, 1}; b.edge_u = {0, 1, 0}; b.edge_v = {1, 0, 0};
    a.elements_u = a.elements_v = b.elements_u = b.elements_v = n;
    w.origin = {0.5, -1, 0}; w.edge_u = {0, 3, 0}; w.edge_v = {0, 0, 1};
    hs.add(a);
    hs.add(b);
    hs.add(w);
    const double exact = rad::test::ff_parallel_rects(0.5, 1, 1);
    rad::solver::Visibility v(hs.hierarchy);
    double f_exact = 0, f_rays = 0;
    const auto& P = hs.hierarchy.patches;
    for (int p = 0; p < static_cast<int>(P.size()); ++p) {
      if (P[static_cast<size_t>(p)].surface != 1) continue;
      for (auto [vis, out] : {std::pair<VisibilityMethod, double*>{VisibilityMethod::exact, &f_exact},
                              {VisibilityMethod::rays, &f_rays}}) {
        for (const FormFactorEntry& f : rad::solver::patch_row(hs.hierarchy, v, p, 256, 1, 1e-6, vis))
          if (hs.hierarchy.elements[static_cast<size_t>(f.element)].surface == 0)
            *out += P[static_cast<size_t>(p)].area * f.value;
      }
    }
    EXPECT_NEAR(f_exact, exact, 1e-4 * exact) << n << " elements";
    // The rays, beside it (the plain reference of the exact path): 256 rays per pair.
    EXPECT_NEAR(f_rays, exact, 5e-3 * exact) << n << " elements";
  }
}

// ------------------------------------------------ the ray path, unbiased, and why ----
// The signed mean of (row sum - 1) over a closed room's rows, per seed, over `seeds` seeds
// of ray visibility: its mean, its scatter and standard error, and the fraction of rows
// above 1 (st: the pairs' counts, summed).
struct RowScatter {
  double mean, sd, se, above;
};
RowScatter row_scatter(const HandScene& hs, int seeds, double full_ray_share, rad::solver::RowVisibilityStats& st) {
  double sum = 0, sum2 = 0, above = 0, rows = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    double room = 0;
    const auto all = all_rows(hs, VisibilityMethod::rays, 16, static_cast<uint64_t>(seed), &st, full_ray_share);
    for (const auto& r : all) {
      room += row_sum(r) - 1;
      above += row_sum(r) > 1;
    }
    rows += static_cast<double>(all.size());
    const double mean = room / static_cast<double>(all.size());
    sum += mean;
    sum2 += mean * mean;
  }
  const double mean = sum / seeds, sd = std::sqrt(std::max(0.0, sum2 / seeds - mean * mean));
  return {mean, sd, sd / std::sqrt(seeds - 1.0), above / rows};
}

// The rows with rays scatter about 1 in a closed room, above as often as below: their
// signed mean, over 16 seeds of the whole room, is within its noise of 0. Before, (a) the
// 4-ray decision set a pair to 0 or 1 on its first rays and (b) rows above 1 were scaled
// back while rows below were not -- at first every row above 1, then (c) every row above
// 1 + 1e-3, which on this mesh (0.5 m patches, 16 rays a pair: 6e-4 of noise a row) was
// still 5% of the rows and cost 1.1e-4 a row (measured -1.1e-4 +- 1.2e-5 over 20 seeds;
// -2e-6 +- 1e-5 once the guard allows for the row's own noise).
TEST(RayVisibility, RowsScatterAboutOneWithoutBias) {
  const HandScene hs = rad::test::pillar_room(4, 2, grey(0.5), grey(1.0));
  rad::solver::RowVisibilityStats st;
  const RowScatter r = row_scatter(hs, 16, rad::solver::detail::kFullRayShare, st);
  const double mean = r.mean, se = r.se;
  // 3.5 standard errors (a false alarm once in ~2000 runs; the seeds are fixed, so the
  // verdict is too), and the old bias was 9 of them.
  EXPECT_LT(std::abs(mean), 3.5 * se) << "mean " << mean << " se " << se;
  EXPECT_LT(std::abs(mean), 4e-5) << "mean " << mean << " se " << se;
  EXPECT_GT(r.sd, 1e-5);  // the rows are noisy: this test would see a bias
  EXPECT_GT(r.above, 0.3);  // rows above 1 stay above 1 (no scaling back)
  EXPECT_GT(st.rays, 0u);
  EXPECT_EQ(st.exact, 0u);
  // The exact rows of the same room: all at 1 to the quadrature.
  for (const auto& row : all_rows(hs, VisibilityMethod::exact)) EXPECT_NEAR(row_sum(row), 1.0, 1e-5);
}

// Every ray pair takes the rays its share of the row gives it, fixed before any is traced
// (no early decision): at share 0 (the plain reference) all 16; the larger the share
// below which a far pair takes fewer, the fewer rays in all, never below 4 a pair; the
// ray pairs themselves are the same at every share (the count is not what decides them).
// A pair nothing can block takes none.
TEST(RayVisibility, EveryRayPairTakesTheRaysItsShareGivesIt) {
  const HandScene hs = rad::test::pillar_room(4, 2, grey(0.5), grey(1.0));
  rad::solver::Visibility v(hs.hierarchy);
  const double shares[3] = {0.0, rad::solver::detail::kFullRayShare, 1.0};
  uint64_t total[3] = {0, 0, 0}, pairs = 0;
  for (int p = 0; p < static_cast<int>(hs.hierarchy.patches.size()); ++p) {
    uint64_t count[3];
    for (int k = 0; k < 3; ++k) {
      const uint64_t before = v.rays_cast();
      rad::solver::RowVisibilityStats st;
      rad::solver::detail::patch_row(hs.hierarchy, v, p, 16, 1, 1e-5, VisibilityMethod::rays, &st, true, shares[k]);
      EXPECT_EQ(v.rays_cast() - before, st.ray_count) << p;
      EXPECT_GE(st.ray_count, rad::solver::detail::kMinPairRays * st.rays) << p;
      if (k == 0) {
        EXPECT_EQ(st.ray_count, 16 * st.rays) << p;
        pairs += st.rays;
      }
      count[k] = st.ray_count;
      total[k] += st.ray_count;
    }
    EXPECT_LE(count[2], count[1]) << p;
    EXPECT_LE(count[1], count[0]) << p;
  }
  ASSERT_GT(pairs, 0u);
  EXPECT_LT(total[1], total[0]);      // some pairs of this room carry less than the share
  EXPECT_LT(total[2], total[1]);      // and at share 1 every far one does
}

// With fewer rays for the far pairs that carry little, the rows stay unbiased: the
// scatter test above with the full-ray share at 1, so that every far pair of the pillar
// room takes 4 rays (measured over 64 seeds: -1.7e-5 +- 1.3e-5 a row, against -1.0e-5 +-
// 8.7e-6 with every pair at 16; with the near pairs at 4 as well, the doorway rooms'
// rows were +3.1e-4 +- 7.4e-5: the kernel-weighted ratio's O(1/N) bias, why near pairs
// keep every ray). 32 seeds: 3.5 standard errors, and the old guard's bias (1.1e-4)
// would be 6 of them.
TEST(RayVisibility, RowsStayUnbiasedWithFewerRaysForSmallPairs) {
  const HandScene hs = rad::test::pillar_room(4, 2, grey(0.5), grey(1.0));
  rad::solver::RowVisibilityStats st;
  const RowScatter r = row_scatter(hs, 32, 1.0, st);
  EXPECT_LT(std::abs(r.mean), 3.5 * r.se) << "mean " << r.mean << " se " << r.se;
  EXPECT_LT(std::abs(r.mean), 6e-5) << "mean " << r.mean << " se " << r.se;
  EXPECT_GT(r.sd, 1e-5);
  // Most ray pairs took fewer than 16 rays.
  ASSERT_GT(st.rays, 0u);
  EXPECT_LT(static_cast<double>(st.ray_count), 0.6 * 16 * static_cast<double>(st.rays));
}

// A convex closed box: nothing can block, every pair is clear, the rows sum to 1 to the
// quadrature tolerance -- which at the old bake default (1e-3) left them 1.3e-5 off.
TEST(RowSums, ConvexBoxIsExactAtTheDefaultTolerance) {
  const HandScene hs = rad::test::make_box(1.0, 6, 3, grey(0.5), grey(1.0));
  rad::solver::RowVisibilityStats st;
  const auto rows = all_rows(hs, VisibilityMethod::exact, 16, 1, &st);
  for (const auto& r : rows) EXPECT_NEAR(row_sum(r), 1.0, 1e-6);
  EXPECT_EQ(st.exact + st.rays, 0u);
}

// The sampler behind the ray ends is uniform in area on any convex quad: a trapezoid's
// samples have the area centroid for mean (the bilinear map, used before for every quad,
// puts it 4% of the height off for this one).
TEST(RaySampling, TrapezoidIsSampledUniformly) {
  const Vec3 q[4] = {{0, 0, 0}, {3, 0, 0}, {2, 1, 0}, {1, 1, 0}};
  rad::solver::detail::ConvexSampler s;
  ASSERT_TRUE(s.init(q, 4));
  EXPECT_NEAR(s.area(), 2.0, 1e-12);
  const int n = 1 << 16;
  double my = 0;
  for (int i = 0; i < n; ++i) {
    double u, v;
    rad::solver::detail::sample_2d(static_cast<uint32_t>(i), rad::solver::detail::make_scramble(99), 16, false, u, v);
    my += s.sample(u, v).y;
  }
  my /= n;
  // Area centroid of the trapezoid: y = (1/3)(b1 + 2 b2)/(b1 + b2) = (3 + 2)/(3*4) = 5/12.
  EXPECT_NEAR(my, 5.0 / 12, 2e-3);
}

}  // namespace

namespace {

// The enclosure correction (optional, `viewfactors --enclosure-correction`): a closed room's
// noisy ray-cast matrix made closed and reciprocal, zeros kept, and no further from the
// exact matrix than the raw one was.
TEST(EnclosureCorrection, ClosesAndSymmetrisesARaysMatrix) {
  const HandScene hs = rad::test::l_room(4, 2, grey(0.5), grey(1.0));
  rad::solver::FormFactorSettings rays, exact;
  rays.visibility = VisibilityMethod::rays;
  rays.visibility_rays = 4;
  exact.visibility = VisibilityMethod::exact;
  const auto raw = rad::solver::compute_view_factors(hs.scene, hs.hierarchy, rays);
  const auto ref = rad::solver::compute_view_factors(hs.scene, hs.hierarchy, exact);
  int sweeps = 0;
  const auto fixed = rad::solver::enclosure_corrected(raw, 1e-12, &sweeps);
  EXPECT_GT(sweeps, 0);
  const auto c = rad::solver::view_factor_checks(fixed);
  EXPECT_NEAR(c.max_row_sum, 1.0, 1e-11);
  EXPECT_NEAR(c.min_row_sum, 1.0, 1e-11);
  EXPECT_LT(c.max_reciprocity_error, 1e-9);
  double raw_err = 0, fixed_err = 0;
  const size_t n = raw.F.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      if (raw.F[i][j] == 0) {
        EXPECT_EQ(fixed.F[i][j], 0.0);
      }
      EXPECT_GE(fixed.F[i][j], 0.0);
      raw_err = std::max(raw_err, std::abs(raw.F[i][j] - ref.F[i][j]));
      fixed_err = std::max(fixed_err, std::abs(fixed.F[i][j] - ref.F[i][j]));
    }
  EXPECT_GT(raw_err, 1e-5);  // 4 rays a pair: visibly noisy
  EXPECT_LT(fixed_err, 1.5 * raw_err);
  // The raw matrix itself, exact visibility: closed without any correction.
  const auto cr = rad::solver::view_factor_checks(ref);
  EXPECT_NEAR(cr.max_row_sum, 1.0, 1e-5);
  EXPECT_NEAR(cr.min_row_sum, 1.0, 1e-5);
}

}  // namespace
