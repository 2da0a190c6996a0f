// Calculation grids on a solution (solver/grid.h): the direct part against I cos / d^2 by
// hand (isotropic and spot, with an occluder's shadow found by hand), the gather against
// closed forms (the corner formula for a rectangle above a point, a shadowed centre, a
// closed uniformly bright box: H = B), the statistics on a hand case, and the
// inter-reflected part against the path tracer in a closed room lit by a point light.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hand_scene.h"
#include "rad/core/photometry.h"
#include "rad/solver/grid.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"
#include "rooms.h"

namespace {

using namespace rad::solver;
using rad::meshing::Rgb;
using rad::meshing::Vec3;
using rad::test::HandScene;
using rad::test::Rect;

constexpr double kPi = 3.14159265358979323846;

// Form factor from a point to a w x d rectangle parallel to its plane, at height h, with
// the point under one corner (the standard table formula, e.g. Howell's catalogue B-?):
//   F = 1/(2 pi) [ a/sqrt(1+a^2) atan(b/sqrt(1+a^2)) + b/sqrt(1+b^2) atan(a/sqrt(1+b^2)) ],
// a = w/h, b = d/h.
double corner_factor(double w, double d, double h) {
  const double a = w / h, b = d / h;
  const double sa = std::sqrt(1 + a * a), sb = std::sqrt(1 + b * b);
  return (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2 * kPi);
}
// The same for a point under the centre of an s x s square: four corner rectangles.
double centre_factor(double s, double h) { return 4 * corner_factor(s / 2, s / 2, h); }

Solution uniform_solution(const HandScene& hs, const std::vector<int>& rects, const Rgb& b) {
  Solution sol;
  sol.radiosity.assign(hs.hierarchy.elements.size(), Rgb{});
  sol.irradiance.assign(hs.hierarchy.elements.size(), Rgb{});
  for (int r : rects) {
    const auto& info = hs.rects[static_cast<size_t>(r)];
    for (int j = info.first_element; j < info.first_element + info.element_count; ++j) sol.radiosity[j] = b;
  }
  return sol;
}

rad::meshing::CalculationGrid point_list(const std::vector<Vec3>& p, const Vec3& n) {
  rad::meshing::CalculationGrid g;
  g.name = "points";
  g.positions = p;
  g.normals.assign(p.size(), n);
  return g;
}

// --- direct -------------------------------------------------------------------------

// A 4 x 4 floor at z = 0 (facing +z), a 0.6 x 0.6 plate at z = 1 (facing down) and the
// light at (0.2, 0.1, 2): the plate shades the floor around (0.2, 0.1) -- the shadow found
// by hand below, by where the segment crosses z = 1.
struct DirectScene {
  HandScene hs;
  rad::meshing::PointLight light;
  DirectScene() {
    Rect floor;
    floor.origin = {-2, -2, 0};
    floor.edge_u = {4, 0, 0};
    floor.edge_v = {0, 4, 0};
    floor.elements_u = floor.elements_v = 8;
    hs.add(floor);
    Rect plate;
    plate.origin = {-0.3, -0.3, 1};
    plate.edge_u = {0, 0.6, 0};
    plate.edge_v = {0.6, 0, 0};  // u x v = -z: facing the floor
    hs.add(plate);
    light.position = {0.2, 0.1, 2};
    light.power_W = 120;
    light.color = {1, 0.5, 0.25};
  }
  bool shadowed(const Vec3& p) const {
    const double t = (1 - p.z) / (light.position.z - p.z);  // where the segment meets z = 1
    const Vec3 q = p + (light.position - p) * t;
    return std::abs(q.x) < 0.3 && std::abs(q.y) < 0.3;
  }
};

// 7 x 7 floor points at z = 0 (on the surface) and 0.5 (above it), through the shadow.
std::vector<Vec3> direct_points() {
  std::vector<Vec3> p;
  for (double z : {0.0, 0.5})
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) p.push_back({-1.5 + 0.5 * i, -1.45 + 0.5 * j, z});
  return p;
}

TEST(Grid, DirectIsotropicLightByHandWithAShadow) {
  DirectScene s;
  s.hs.scene.lights.push_back(s.light);
  const auto pts = direct_points();
  const Solution sol = uniform_solution(s.hs, {}, {});
  const GridResult res = evaluate_grid(s.hs.scene, s.hs.hierarchy, sol, point_list(pts, {0, 0, 1}));
  ASSERT_EQ(res.values.size(), pts.size());
  int lit = 0, dark = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = s.light.position - pts[i];
    const double r2 = rad::meshing::dot(d, d), cosv = d.z / std::sqrt(r2);
    const double e = s.shadowed(pts[i]) ? 0.0 : 120.0 / (4 * kPi) * cosv / r2;  // I cos / d^2, white part
    (e > 0 ? lit : dark)++;
    // One ray, a closed formula: equal to rounding.
    EXPECT_NEAR(res.values[i].direct.r, e, 1e-12 * 120) << i;
    EXPECT_NEAR(res.values[i].direct.g, 0.5 * e, 1e-12 * 120) << i;
    EXPECT_NEAR(res.values[i].direct.b, 0.25 * e, 1e-12 * 120) << i;
    EXPECT_EQ(res.values[i].indirect.r, 0.0);  // every B is 0
    EXPECT_NEAR(res.values[i].illuminance_lx, rad::core::photometric(res.values[i].total), 1e-12);
  }
  EXPECT_GE(lit, 10);
  EXPECT_GE(dark, 4);  // the plate's shadow covers some points, at both heights
}

TEST(Grid, DirectSpotLightByHandWithAShadow) {
  DirectScene s;
  rad::meshing::PointLight spot = s.light;
  const double tilt = 25 * kPi / 180;
  spot.spot_direction = {std::sin(tilt), 0, -std::cos(tilt)};
  spot.spot_inner_rad = 20 * kPi / 180;
  spot.spot_outer_rad = 40 * kPi / 180;
  s.light = spot;
  s.hs.scene.lights.push_back(spot);
  const auto pts = direct_points();
  const GridResult res =
      evaluate_grid(s.hs.scene, s.hs.hierarchy, uniform_solution(s.hs, {}, {}), point_list(pts, {0, 0, 1}));
  int inner = 0, edge = 0, outside = 0, shade = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = s.light.position - pts[i];
    const double r = std::sqrt(rad::meshing::dot(d, d));
    // The cone by hand: the angle to the axis, glTF's smooth step squared between the cones.
    const double a = rad::meshing::dot(d / -r, spot.spot_direction);
    const double co = std::cos(spot.spot_outer_rad), ci = std::cos(spot.spot_inner_rad);
    const double t = std::clamp((a - co) / (ci - co), 0.0, 1.0);
    const bool sh = s.shadowed(pts[i]);
    const double e = sh ? 0.0 : 120.0 / (4 * kPi) * t * t * (d.z / r) / (r * r);
    inner += !sh && t == 1;
    edge += !sh && t > 0 && t < 1;
    outside += t == 0;
    shade += sh && t > 0;
    EXPECT_NEAR(res.values[i].direct.r, e, 1e-12 * 120) << i;
    EXPECT_NEAR(res.values[i].direct.b, 0.25 * e, 1e-12 * 120) << i;
  }
  // The points sample every regime: full cone, the fall-off, outside, shadow in the cone.
  EXPECT_GE(inner, 3);
  EXPECT_GE(edge, 3);
  EXPECT_GE(outside, 10);
  EXPECT_GE(shade, 1);
}

// --- gather -------------------------------------------------------------------------

// A 1 x 2 m emitter (12 x 24 elements) 0.8 m above points on the floor plane: the
// gather sums exact point-to-element factors, so it equals the rectangle's closed form
// to rounding (1e-9 relative allows for the sum over 288 elements).
TEST(Grid, GatherUnderABrightRectangleMatchesTheCornerFormula) {
  HandScene hs;
  Rect lum;
  lum.origin = {0, 0, 0.8};
  lum.edge_u = {0, 2, 0};
  lum.edge_v = {1, 0, 0};  // facing -z
  lum.elements_u = 24;
  lum.elements_v = 12;
  lum.emission = {10, 10, 10};
  hs.add(lum);
  const Rgb b{50, 20, 5};
  const Solution sol = uniform_solution(hs, {0}, b);
  // Under a corner, under the middle of an edge (two corner rectangles), under the centre.
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 2, 0}, {0.5, 0, 0}, {0.5, 1, 0}};
  const std::vector<double> exact = {corner_factor(1, 2, 0.8), corner_factor(1, 2, 0.8),
                                     2 * corner_factor(0.5, 2, 0.8), 4 * corner_factor(0.5, 1, 0.8)};
  const GridResult res = evaluate_grid(hs.scene, hs.hierarchy, sol, point_list(pts, {0, 0, 1}));
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(res.values[i].indirect.r, 50 * exact[i], 1e-9 * 50 * exact[i]) << i;
    EXPECT_NEAR(res.values[i].indirect.b, 5 * exact[i], 1e-9 * 5 * exact[i]) << i;
    EXPECT_EQ(res.values[i].direct.r, 0.0);
  }
  EXPECT_EQ(res.ray_gathered, 0u);
}

// The same above a plate that hides the middle: a 0.25 square plate at half the height,
// centred under a 1 x 1 emitter at 1 m, hides from the centre point exactly the central
// 0.5 x 0.5 square of the emitter (central projection doubles it): F = F(1) - F(0.5).
TEST(Grid, GatherPastAnOccluderMatchesTheClosedForm) {
  HandScene hs;
  Rect lum;
  lum.origin = {-0.5, -0.5, 1};
  lum.edge_u = {0, 1, 0};
  lum.edge_v = {1, 0, 0};
  lum.elements_u = lum.elements_v = 10;  // element edges cross the shadow's outline
  hs.add(lum);
  Rect plate;
  plate.origin = {-0.125, -0.125, 0.5};
  plate.edge_u = {0.25, 0, 0};
  plate.edge_v = {0, 0.25, 0};  // facing up, towards the emitter; B = 0
  hs.add(plate);
  const Solution sol = uniform_solution(hs, {0}, {1, 1, 1});
  const GridResult res = evaluate_grid(hs.scene, hs.hierarchy, sol, point_list({{0, 0, 0}}, {0, 0, 1}));
  const double exact = centre_factor(1, 1) - centre_factor(0.5, 1);
  EXPECT_NEAR(res.values[0].indirect.g, exact, 1e-9) << centre_factor(1, 1);
  EXPECT_EQ(res.ray_gathered, 0u);  // exact past the occluder, no rays

  // The shadow-ray fallback (forced: no pair exact): every element with a candidate
  // occluder (here all 100) by stratified rays (F ~ 0.003 each: 32 rays), the shadow's
  // outline crossing some. Measured 1.2e-5 from the closed form; 0.5% is the accuracy
  // asked of the gather.
  GridSettings rays;
  rays.max_exact_occluders = 0;
  const GridResult by_rays = evaluate_grid(hs.scene, hs.hierarchy, sol, point_list({{0, 0, 0}}, {0, 0, 1}), rays);
  EXPECT_EQ(by_rays.ray_gathered, 100u);
  EXPECT_NEAR(by_rays.values[0].indirect.g, exact, 0.005 * exact);
}

// Inside a closed box whose every element has radiosity B, every point sees H = B
// whatever its position and normal (the factors to the whole enclosure sum to 1),
// points on the floor (z = 0) included.
TEST(Grid, ClosedUniformBoxGivesHEqualB) {
  HandScene hs = rad::test::plan_room({{0, 0}}, 2.0, 2.0, 6, 1, {0.5, 0.5, 0.5}, {});
  std::vector<int> all(hs.rects.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const Rgb b{3, 2, 1};
  const Solution sol = uniform_solution(hs, all, b);
  rad::meshing::CalculationGrid g = rad::meshing::make_rectangle_grid("floor", {0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0.5,
                                                                      {0, 0, 1});
  // Mid-air points with tilted normals too.
  for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{0.3, -0.4, 0.5}, Vec3{0, 0, -1}}) {
    g.positions.push_back({0.7, 1.3, 0.9});
    g.normals.push_back(rad::meshing::normalized(n));
  }
  const GridResult res = evaluate_grid(hs.scene, hs.hierarchy, sol, g);
  for (size_t i = 0; i < g.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(res.values[i].indirect[c], b[c], 1e-9 * b[c]) << i << " " << c;
}

TEST(Grid, StatisticsByHand) {
  const GridStatistics s = grid_statistics({300, 100, 400, 200});
  EXPECT_EQ(s.points, 4u);
  EXPECT_DOUBLE_EQ(s.min_lx, 100);
  EXPECT_DOUBLE_EQ(s.max_lx, 400);
  EXPECT_DOUBLE_EQ(s.avg_lx, 250);
  EXPECT_DOUBLE_EQ(s.u0, 0.4);
  EXPECT_DOUBLE_EQ(s.min_over_max, 0.25);
  const GridStatistics z = grid_statistics({0, 0});
  EXPECT_EQ(z.u0, 0.0);
  EXPECT_EQ(z.min_over_max, 0.0);
  EXPECT_EQ(grid_statistics({}).points, 0u);
}

// The lamps' flux: power_W x colour for an isotropic light; for a spot, I times the
// cone's solid-angle integral of glTF's curve: with a = cos(angle), full inside ci, ((a -
// co) / (ci - co))^2 between: 2 pi [(1 - ci) + (ci - co) / 3]. The midpoint rule on 4096
// bands of a: 3.1e-6 relative for this cone (the same sum in Python; the kinks at co and
// ci cost O(h^2) each).
TEST(Grid, LightFluxIsotropicAndSpot) {
  rad::meshing::PointLight iso;
  iso.power_W = 80;
  iso.color = {1, 0.5, 0.25};
  const Rgb fi = light_flux(iso);
  EXPECT_NEAR(fi.r, 80, 1e-9 * 80);
  EXPECT_NEAR(fi.b, 20, 1e-9 * 20);
  rad::meshing::PointLight spot = iso;
  spot.spot_direction = rad::meshing::normalized(Vec3{0.3, -1, 0.2});
  spot.spot_inner_rad = 20 * kPi / 180;
  spot.spot_outer_rad = 35 * kPi / 180;
  const double ci = std::cos(spot.spot_inner_rad), co = std::cos(spot.spot_outer_rad);
  const double exact = 80 / (4 * kPi) * 2 * kPi * ((1 - ci) + (ci - co) / 3);
  EXPECT_NEAR(light_flux(spot).r, exact, 1e-5 * exact);
  EXPECT_LT(exact, 0.1 * 80);  // a narrow cone: far less than the isotropic light
}

// --- against the path tracer ----------------------------------------------------------

// A closed 3 x 3 x 2.5 room (rho 0.6 grey walls) lit by a point light: the inter-reflected
// irradiance at work-plane points 0.8 m up, the solver's B gathered by the grid, against
// the path tracer's H minus the exact direct part at the same points. 2%: the solution's
// piecewise-constant B on 0.25 m elements and its ray-cast form factors (measured: the
// gather 0.4 to 1.3% from the tracer over these points) plus the tracer's noise at
// 400000 paths a point (standard error 0.3% of the indirect part; 3 sigma 0.9%).
HandScene closed_room(const Rgb& rho, const Rgb& ceiling_emission) {
  HandScene hs;
  const double w = 3, h = 2.5;
  const int el = 12;
  hs.add(rad::test::room_face({0, 0, 0}, {w, 0, 0}, {0, w, 0}, {0, 0, 1}, el, 3, rho, {}));
  hs.add(rad::test::room_face({0, 0, h}, {w, 0, 0}, {0, w, 0}, {0, 0, -1}, el, 3, rho, ceiling_emission));
  hs.add(rad::test::room_face({0, 0, 0}, {0, w, 0}, {0, 0, h}, {1, 0, 0}, el, 3, rho, {}));
  hs.add(rad::test::room_face({w, 0, 0}, {0, w, 0}, {0, 0, h}, {-1, 0, 0}, el, 3, rho, {}));
  hs.add(rad::test::room_face({0, 0, 0}, {w, 0, 0}, {0, 0, h}, {0, 1, 0}, el, 3, rho, {}));
  hs.add(rad::test::room_face({0, w, 0}, {w, 0, 0}, {0, 0, h}, {0, -1, 0}, el, 3, rho, {}));
  return hs;
}

// The grid's values at `pts` (normal up) and the tracer's H there, for a solved scene.
struct TracedGrid {
  GridResult grid;
  std::vector<PointReference> ref;
};
TracedGrid trace_grid(HandScene& hs, const std::vector<Vec3>& pts) {
  SolverSettings st;
  st.solver = SolverKind::gauss_seidel;
  st.tolerance = 1e-6;
  const Solution sol = solve(hs.scene, hs.hierarchy, st);
  TracedGrid out;
  out.grid = evaluate_grid(hs.scene, hs.hierarchy, sol, point_list(pts, {0, 0, 1}));
  ReferenceTracer tracer(hs.scene, hs.hierarchy);
  std::vector<ProbePoint> probes;
  for (const Vec3& p : pts) probes.push_back({p, {0, 0, 1}});
  ReferenceStop stop;
  stop.rel_error = 0.001;
  stop.min_samples = 4096;
  stop.samples = 400000;
  out.ref = tracer.points(probes, stop, {});
  return out;
}

TEST(Grid, InterreflectedPartMatchesThePathTracer) {
  HandScene hs = closed_room({0.6, 0.6, 0.6}, {});
  rad::meshing::PointLight light;
  light.position = {1.1, 1.7, 2.1};
  light.power_W = 100;
  hs.scene.lights.push_back(light);
  const std::vector<Vec3> pts = {{0.5, 0.5, 0.8}, {1.5, 1.5, 0.8}, {2.5, 0.7, 0.8}, {0.4, 2.6, 0.8}, {1.1, 1.7, 0.8}};
  const TracedGrid t = trace_grid(hs, pts);
  const GridResult& res = t.grid;
  const std::vector<PointReference>& ref = t.ref;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double traced = ref[i].irradiance.mean.g - res.values[i].direct.g;
    const double gathered = res.values[i].indirect.g;
    EXPECT_NEAR(gathered, traced, 0.02 * traced) << i << " direct " << res.values[i].direct.g << " se "
                                                   << ref[i].irradiance.se.g;
  }
}

// A luminous ceiling (E = 100 W/m^2, an element like any other, B = E + rho H): no point
// light, so the grid's whole value is the gather, the ceiling's own light included,
// against the tracer's H, a floor point (z = 0) included. Same 2% as above: measured
// -0.19, -0.12, +1.14 (the corner point, 0.1 m from two walls, where the walls' B varies
// most inside their elements) and -0.13%, tracer standard errors 0.10 to 0.15%.
TEST(Grid, LuminousCeilingIsGatheredAndMatchesThePathTracer) {
  HandScene hs = closed_room({0.6, 0.6, 0.6}, {100, 100, 100});
  const std::vector<Vec3> pts = {{0.5, 0.5, 0.8}, {1.5, 1.5, 0.8}, {2.9, 0.1, 0.8}, {1.5, 1.5, 0}};
  const TracedGrid t = trace_grid(hs, pts);
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(t.grid.values[i].direct.g, 0.0);
    const double traced = t.ref[i].irradiance.mean.g;
    EXPECT_NEAR(t.grid.values[i].indirect.g, traced, 0.02 * traced) << i << " se " << t.ref[i].irradiance.se.g;
  }
}

}  // namespace
