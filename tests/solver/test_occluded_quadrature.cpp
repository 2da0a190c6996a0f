// The occluded kernel and its quadrature where blocks stand on surfaces (issue 11): the
// shadow subtraction where shadows share corners, the jump where an occluder meets the
// receiver's plane, the error budget of a pair mostly in shadow, and shadows too small for
// the rule points. References are independent of the code under test: brute-force
// shadow-ray integration over the patch, or an unoccluded integral over the part a wall
// leaves visible.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "kernels.h"
#include "rooms.h"

namespace {

using rad::meshing::Vec3;
using rad::solver::detail::element_to_polygon;
using rad::solver::detail::occluded_point_to_polygon;
using rad::solver::detail::point_to_polygon;
using rad::solver::detail::QuadratureStats;
using rad::solver::detail::ShadowScratch;

constexpr double kPi = 3.14159265358979323846;

// Whether the open segment o -> o + d meets triangle t (Moller-Trumbore).
bool segment_hits(const Vec3& o, const Vec3& d, const Vec3* t) {
  const Vec3 e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Vec3 p = cross(d, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1 / det;
  const Vec3 s = o - t[0];
  const double u = dot(s, p) * inv;
  if (u < 0 || u > 1) return false;
  const Vec3 q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < 0 || u + v > 1) return false;
  const double tt = dot(e2, q) * inv;
  return tt > 1e-12 && tt < 1 - 1e-12;
}

// F from x (normal n) to the parallelogram p0 + u e1 + v e2 (normal pn) past `tris`:
// the midpoint rule on an N x N grid with a shadow ray per point. Its error is O(1/N)
// along shadow edges: ~1e-3 relative at N = 600 for these shapes.
double brute_force(const Vec3& x, const Vec3& n, const Vec3& p0, const Vec3& e1, const Vec3& e2,
                   const Vec3& pn, const std::vector<Vec3>& tris, int N) {
  const double cell = length(cross(e1, e2)) / (double(N) * N);
  double f = 0;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const Vec3 y = p0 + e1 * ((i + 0.5) / N) + e2 * ((j + 0.5) / N);
      const Vec3 d = y - x;
      const double r2 = dot(d, d);
      const double k = std::max(0.0, dot(n, d)) * std::max(0.0, -dot(pn, d)) / (kPi * r2 * r2);
      bool blocked = false;
      for (size_t t = 0; t < tris.size() && !blocked; t += 3) blocked = segment_hits(x, d, &tris[t]);
      if (!blocked) f += k * cell;
    }
  return f;
}

// A box (no bottom face) of footprint corners c[0..3] (counter-clockwise from above) and
// height h standing on z = 0: the triangles of its top and four sides.
std::vector<Vec3> block_on_floor(const Vec3 c[4], double h) {
  std::vector<Vec3> t;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 cc, Vec3 d) { t.insert(t.end(), {a, b, cc, a, cc, d}); };
  const Vec3 up{0, 0, h};
  quad(c[0] + up, c[1] + up, c[2] + up, c[3] + up);
  for (int k = 0; k < 4; ++k) quad(c[k], c[(k + 1) % 4], c[(k + 1) % 4] + up, c[k] + up);
  return t;
}

// The class of the Cornell bug: a rotated block standing on the patch's plane seen from
// above its top, so that the shadows of its top and sides meet at common corners and the
// clipped side faces leave vertex pairs a rounding error apart. Before drop_repeats the
// subtraction cut along the noise "edge" between such a pair and counted 40% too much of
// the patch as visible at some points. Random blocks, patches and viewpoints.
TEST(OccludedKernel, AgreesWithShadowRaysWhereShadowsShareCorners) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  ShadowScratch s;
  int shadowed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double a = 2 * kPi * U(rng), w = 0.5 + U(rng), d = 0.5 + U(rng), h = 1 + 2 * U(rng);
    const Vec3 u{std::cos(a), std::sin(a), 0}, v{-std::sin(a), std::cos(a), 0};
    const Vec3 c0{-0.5 * w * u.x - 0.5 * d * v.x, -0.5 * w * u.y - 0.5 * d * v.y, 0};
    const Vec3 c[4] = {c0, c0 + u * w, c0 + u * w + v * d, c0 + v * d};
    const std::vector<Vec3> tris = block_on_floor(c, h);
    // A viewpoint above the block's top on a wall facing down and sideways, and a 1 x 1
    // patch on the floor facing up, around the shadow of one of the top's corners (where
    // the shadows of the top and of two sides meet).
    const Vec3 x{-3 + 6 * U(rng), 3 + U(rng), h * (1.2 + U(rng))};
    const Vec3 top = c[trial % 4] + Vec3{0, 0, h};
    const Vec3 corner = x + (top - x) * (x.z / (x.z - top.z));
    const Vec3 p0{corner.x - 0.2 - 0.6 * U(rng), corner.y - 0.2 - 0.6 * U(rng), 0}, e1{1, 0, 0}, e2{0, 1, 0},
        pn{0, 0, 1};
    const Vec3 patch[4] = {p0, p0 + e1, p0 + e1 + e2, p0 + e2};
    const Vec3 n = normalized(Vec3{0, -1, -0.3 - U(rng)});
    const double exact = occluded_point_to_polygon(x, n, patch, 4, pn, tris.data(), int(tris.size() / 3), s);
    ASSERT_FALSE(s.overflow);
    const double unoccluded = point_to_polygon(x, n, patch, 4);
    const double reference = brute_force(x, n, p0, e1, e2, pn, tris, 160);
    if (exact < 0.999 * unoccluded) ++shadowed;
    EXPECT_NEAR(exact, reference, 1e-2 * unoccluded + 1e-12) << "trial " << trial;
  }
  EXPECT_GE(shadowed, 4) << "too few trials had the block's shadow on the patch";
}

// The recorded instance (the Cornell box, Y up: a point on the back wall above the tall
// block, a floor patch in front of it, the four faces of the block in the pair's shaft):
// 0.00136 before, 44% above the shadow-ray value 0.000948.
TEST(OccludedKernel, CornellPointBehindTheTallBlock) {
  ShadowScratch s;
  // The point: a bilinear sample of the element's corners, every bit as in the bake
  // (the failure needs a shadow edge through a piece's corner to round just so).
  const Vec3 e[4] = {{462.22222222222223, 434.46666666666664, 559.20000000000005},
                     {439.11111111111114, 434.46666666666658, 559.20000000000005},
                     {439.32222222222219, 457.33333333333331, 559.20000000000005},
                     {462.44444444444446, 457.33333333333337, 559.20000000000005}};
  const double u = 0.5, w = 0.9;
  const Vec3 x = e[0] * ((1 - u) * (1 - w)) + e[1] * (u * (1 - w)) + e[2] * (u * w) + e[3] * ((1 - u) * w);
  const Vec3 n{0, 0, -1}, pn{0, 1, 0};
  const Vec3 p0{552.79999999999995, 0, 0}, p1{460.66666666666663, 0, 0}, p2{460.22222222222229, 0, 93.200000000000003},
      p3{552.26666666666665, 0, 93.199999999999989};
  const Vec3 patch[4] = {p0, p1, p2, p3};
  const std::vector<Vec3> tris = {{423, 330, 247}, {314, 330, 456}, {472, 330, 406}, {423, 0, 247},
                                  {423, 330, 247}, {472, 330, 406}, {423, 0, 247},   {472, 330, 406},
                                  {472, 0, 406},   {472, 0, 406},   {472, 330, 406}, {314, 330, 456}};
  const double exact = occluded_point_to_polygon(x, n, patch, 4, pn, tris.data(), 4, s);
  // The patch is a parallelogram to 0.1 mm in 93: the brute force's own error is ~1e-3.
  const double reference = brute_force(x, n, p1, p0 - p1, p2 - p1, pn, tris, 600);
  EXPECT_NEAR(exact, reference, 3e-3 * reference);
}

// F(element -> patch) past a wall through the element's plane: the integrand jumps along
// the wall's trace (points on one side see the patch, on the other side nothing). The
// quadrature cuts the element there; without the cut it refined along the line to the
// cell limit (6000 cells) and still missed. Exact: the unoccluded integral over the part
// of the element on the patch's side, times its area fraction.
TEST(OccludedQuadrature, WallThroughTheReceiverIsCutNotRefined) {
  ShadowScratch s;
  const Vec3 en{0, 0, 1}, pn{-1, 0, 0};
  // Element [0,1]^2 on z = 0; patch on x = 2 facing -x; a wall x = xw from z = -1 to 3
  // (through the floor), y from -5 to 6: it hides the patch from every point x < xw.
  const Vec3 elem[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const Vec3 patch[4] = {{2, -0.5, 0}, {2, 1.5, 0}, {2, 1.5, 1}, {2, -0.5, 1}};
  for (double xw : {0.5, 0.3141, 0.77}) {
    const std::vector<Vec3> wall = {{xw, -5, -1}, {xw, 6, -1}, {xw, 6, 3}, {xw, -5, -1}, {xw, 6, 3}, {xw, -5, 3}};
    QuadratureStats st;
    const double f = element_to_polygon(elem, 4, en, patch, 4, pn, 1e-9, &st, 1e-5, wall.data(), 2, &s);
    const Vec3 part[4] = {{xw, 0, 0}, {1, 0, 0}, {1, 1, 0}, {xw, 1, 0}};
    const double expect = (1 - xw) * element_to_polygon(part, 4, en, patch, 4, pn, 1e-9, nullptr, 1e-8);
    EXPECT_NEAR(f, expect, 2e-5 * expect) << "wall at x = " << xw;
    EXPECT_LT(st.cells, 400) << "wall at x = " << xw;
  }
}

// A wall element touching the floor, receiving from a floor patch past a block standing on
// the floor (two pairs of the Cornell box that each ran to the cell limit, ~50,000 kernel
// evaluations): a first piece in full shadow left no error budget, and a sliver cut off by
// the shooter's plane gave a budget of its own area. Now bounded, and as accurate as a
// run at a 100 times tighter tolerance.
TEST(OccludedQuadrature, PairsMostlyInShadowCostLittle) {
  ShadowScratch s;
  const Vec3 cbox[4] = {{423, 247, 0}, {472, 406, 0}, {314, 456, 0}, {265, 296, 0}};
  const std::vector<Vec3> block = block_on_floor(cbox, 330);  // the Cornell tall block, z up
  struct Pair {
    Vec3 e[3];
    Vec3 p[4];
  };
  const Pair pairs[] = {
      {{{551.556, 217.467, 0}, {551.644, 233, 15.2444}, {551.733, 217.467, 15.2444}},
       {{367.467, 279.6, 0}, {275.6, 279.6, 0}, {275.333, 372.8, 0}, {367.111, 372.8, 0}}},
      {{{550.133, 466, 0}, {550.222, 481.533, 15.2444}, {550.311, 466, 15.2444}},
       {{550.667, 372.8, 0}, {458.889, 372.8, 0}, {458.444, 466, 0}, {550.133, 466, 0}}},
  };
  for (const Pair& pr : pairs) {
    const Vec3 en = normalized(cross(pr.e[1] - pr.e[0], pr.e[2] - pr.e[0]));
    const Vec3 n = dot(en, Vec3{-1, 0, 0}) > 0 ? en : en * -1.0;  // the wall faces -x
    const Vec3 pn{0, 0, 1};
    QuadratureStats st;
    const double f = element_to_polygon(pr.e, 3, n, pr.p, 4, pn, 1e-5, &st, 1e-5, block.data(),
                                        int(block.size() / 3), &s);
    const double tight = element_to_polygon(pr.e, 3, n, pr.p, 4, pn, 1e-5, nullptr, 1e-7, block.data(),
                                            int(block.size() / 3), &s);
    const double unoccluded = element_to_polygon(pr.e, 3, n, pr.p, 4, pn, 1e-5, nullptr, 1e-7);
    EXPECT_LT(st.kernel_evaluations, 5000);
    // Against the pair's unoccluded value, the bound the diagnostics report with.
    EXPECT_NEAR(f, tight, 1e-5 * unoccluded);
    EXPECT_LE(f, unoccluded * (1 + 1e-6));
  }
}

// A shadow that falls between the rule points: the doorway rooms' jamb casts a corner of
// shadow into an element of the doorway's head, seen from the far wall. All 13 points of
// the first cell were lit, so the rules agreed on the unoccluded value (1.5% high) at
// every tolerance. Now such a cell is split until the shadow is seen or cannot matter.
TEST(OccludedQuadrature, ShadowBetweenTheRulePointsIsFound) {
  ShadowScratch s;
  const Vec3 elem[4] = {{1, 0.625, 1}, {1, 0.75, 1}, {1.0625, 0.75, 1}, {1.0625, 0.625, 1}};
  const Vec3 en{0, 0, -1};
  const Vec3 patch[4] = {{0, 0.5, 0}, {0, 1, 0}, {0, 1, 0.5}, {0, 0.5, 0.5}};
  const Vec3 pn{1, 0, 0};
  // The jamb (y = 0.75, x in [1, 1.25]) and the partition's face (x = 1, y in [0.75, 1]).
  const std::vector<Vec3> occ = {{1, 0.75, 0}, {1, 0.75, 1}, {1, 1, 1}, {1, 0.75, 0}, {1.25, 0.75, 1}, {1, 0.75, 1}};
  const double f = element_to_polygon(elem, 4, en, patch, 4, pn, 1e-8, nullptr, 1e-5, occ.data(), 2, &s);
  const double tight = element_to_polygon(elem, 4, en, patch, 4, pn, 1e-8, nullptr, 1e-8, occ.data(), 2, &s);
  const double unoccluded = element_to_polygon(elem, 4, en, patch, 4, pn, 1e-8, nullptr, 1e-8);
  EXPECT_GT(unoccluded - tight, 1e-2 * unoccluded) << "the jamb's shadow should take ~1.5%";
  EXPECT_NEAR(f, tight, 1e-5 * unoccluded);
}

}  // namespace

// ------------------------------------------------------------ hidden-pair proof ----
// A pair that one convex piece of an input polygon covers whole (its plane separates the
// two, every vertex pair's segment crosses it inside) gets V = 0 with no rays and no
// quadrature. The plain reference is the same row with the proof off: with rays the rows
// must be identical (every ray of a covered pair is blocked), with exact visibility equal
// to the quadrature (the occluded kernel of a covered pair is 0 to its budget). The
// class: rooms whose walls hide whole pairs (the doorway's partition, the pillar), and
// boxes with free-floating two-sided plates at random places and tilts, some of which
// cover pairs, some of which only partly hide them.
namespace {

rad::test::HandScene box_with_plates(uint32_t seed) {
  using rad::test::Rect;
  rad::test::HandScene hs = rad::test::make_box(2.0, 4, 2, rad::meshing::Rgb{0.5, 0.5, 0.5},
                                                rad::meshing::Rgb{1, 1, 1});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < 3; ++k) {
    // A plate of 0.4..1.2 across, its centre well inside the box, tilted at random.
    const Vec3 c{0.6 + 0.8 * U(rng), 0.6 + 0.8 * U(rng), 0.6 + 0.8 * U(rng)};
    const double a = 2 * kPi * U(rng), b = 0.5 * kPi * U(rng);
    const Vec3 u{std::cos(a), std::sin(a), 0};
    const Vec3 w = normalized(cross(u, Vec3{0, 0, 1})) * std::cos(b) + Vec3{0, 0, std::sin(b)};
    const double su = 0.4 + 0.8 * U(rng), sw = 0.4 + 0.8 * U(rng);
    Rect r;
    r.origin = c - u * (0.5 * su) - w * (0.5 * sw);
    r.elements_u = r.elements_v = 2;
    for (int side = 0; side < 2; ++side) {
      r.edge_u = side == 0 ? u * su : w * sw;
      r.edge_v = side == 0 ? w * sw : u * su;
      hs.add(r);
    }
  }
  return hs;
}

}  // namespace

TEST(HiddenPairs, ProofAgreesWithThePlainRowsOnEveryScene) {
  std::vector<rad::test::HandScene> scenes;
  const rad::meshing::Rgb g{0.5, 0.5, 0.5}, e{1, 1, 1};
  // Two closed rooms a cell apart: each room's walls hide the other room whole.
  scenes.push_back(rad::test::plan_room({{0, 0}, {2, 0}}, 1.0, 1.0, 4, 2, g, e));
  scenes.push_back(rad::test::doorway_rooms(2, 1, g, e));
  scenes.push_back(rad::test::pillar_room(2, 1, g, e));
  for (uint32_t seed = 1; seed <= 4; ++seed) scenes.push_back(box_with_plates(seed));
  uint64_t hidden = 0, rays_with = 0, rays_without = 0;
  for (size_t s = 0; s < scenes.size(); ++s) {
    const auto& h = scenes[s].hierarchy;
    const rad::solver::Visibility vis(h);
    for (const auto method : {rad::solver::VisibilityMethod::rays, rad::solver::VisibilityMethod::exact}) {
      const bool rays = method == rad::solver::VisibilityMethod::rays;
      if (!rays && s != 0 && s != 3) continue;  // exact (slow) on two of them
      for (int p = 0; p < static_cast<int>(h.patches.size()); ++p) {
        rad::solver::RowVisibilityStats with, without;
        uint64_t before = vis.rays_cast();
        const auto a = rad::solver::detail::patch_row(h, vis, p, 16, 3, 1e-5, method, &with, true);
        rays_with += vis.rays_cast() - before;
        before = vis.rays_cast();
        const auto b = rad::solver::detail::patch_row(h, vis, p, 16, 3, 1e-5, method, &without, false);
        rays_without += vis.rays_cast() - before;
        hidden += with.hidden;
        EXPECT_EQ(without.hidden, 0u);
        // Entries by element (a hidden pair has none; the plain row may hold a rounding
        // residue for it with exact visibility).
        std::vector<double> fa(h.elements.size(), 0.0), fb(h.elements.size(), 0.0);
        for (const auto& f : a) fa[static_cast<size_t>(f.element)] = f.value;
        for (const auto& f : b) fb[static_cast<size_t>(f.element)] = f.value;
        for (size_t j = 0; j < fa.size(); ++j) {
          if (rays)
            ASSERT_EQ(fa[j], fb[j]) << "scene " << s << " patch " << p << " element " << j;
          else
            ASSERT_NEAR(fa[j], fb[j], 1e-9 + 1e-5 * fb[j]) << "scene " << s << " patch " << p << " element " << j;
        }
      }
    }
  }
  EXPECT_GT(hidden, 100u);             // the proof found pairs to hide
  EXPECT_LT(rays_with, rays_without);  // and they took no rays
  std::printf("hidden pairs %llu; rays %llu with the proof, %llu without\n",
              static_cast<unsigned long long>(hidden), static_cast<unsigned long long>(rays_with),
              static_cast<unsigned long long>(rays_without));
}
