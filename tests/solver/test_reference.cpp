// The reference path tracer (rad/solver/reference.h) against closed forms it shares
// nothing with: furnaces (B = E / (1 - rho)), Lambert's exact point-to-polygon factor for
// the direct term, the inverse square law of a point light, sidedness, the camera, and
// the 1/sqrt(N) law of its error. Agreement is asked "within 3 standard errors" (the
// estimator's own) and, so that a test can fail for a noisy estimator too, with a
// standard error below a stated fraction. Seeds are fixed: each test is deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hand_scene.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/reference.h"

namespace {

using rad::meshing::Rgb;
using rad::meshing::Vec3;
using rad::solver::ProbePoint;
using rad::solver::ReferenceSettings;
using rad::solver::ReferenceStop;
using rad::solver::ReferenceTracer;
using rad::test::HandScene;
using rad::test::Rect;

constexpr double kPi = 3.14159265358979323846;

ReferenceStop samples(std::uint64_t n) {
  ReferenceStop s;
  s.samples = n;
  return s;
}

ReferenceSettings seeded(std::uint64_t seed, int threads = 0) {
  ReferenceSettings s;
  s.seed = seed;
  s.threads = threads;
  return s;
}

void expect_within_3se(double value, double se, double exact, const char* what) {
  EXPECT_LE(std::abs(value - exact), 3 * se + 1e-12 * std::abs(exact))
      << what << ": " << value << " +- " << se << " against " << exact;
}

// One rectangle of the hand-built scenes: origin, two edges (normal = edge_u x edge_v).
Rect rect(Vec3 o, Vec3 u, Vec3 v, Rgb rho, Rgb emission = {}, const std::string& name = "") {
  Rect r;
  r.origin = o;
  r.edge_u = u;
  r.edge_v = v;
  r.rho = rho;
  r.emission = emission;
  r.name = name;
  return r;
}

Rgb grey(double x) { return {x, x, x}; }

// ------------------------------------------------------------------- furnaces --------
class Furnace : public ::testing::TestWithParam<double> {};

TEST_P(Furnace, EverySurfaceHasEOverOneMinusRho) {
  const double rho = GetParam();
  const Rgb E{1.0, 2.0, 0.5};
  // Not a cube: a box 1 x 2 x 3 (non-uniform form factors), emission and reflectance
  // the same everywhere.
  HandScene hs;
  const Vec3 ex{1, 0, 0}, ey{0, 2, 0}, ez{0, 0, 3}, o{0, 0, 0};
  const Vec3 faces[6][3] = {{o, ey, ez}, {o + ex, ez, ey}, {o, ez, ex}, {o + ey, ex, ez}, {o, ex, ey}, {o + ez, ey, ex}};
  for (const auto& f : faces) hs.add(rect(f[0], f[1], f[2], grey(rho), E));
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  rad::solver::ReferenceRun run;
  const auto surf = tracer.surfaces(samples(rho > 0.95 ? 4000 : 2000), seeded(7), {}, &run);
  ASSERT_EQ(surf.size(), 6u);
  for (const auto& s : surf) {
    for (int c = 0; c < 3; ++c) {
      const double exact = E[c] / (1 - rho);
      expect_within_3se(s.radiosity.mean[c], s.radiosity.se[c], exact, s.name.c_str());
      // rho = 0.99: the path length is geometric with mean 100; the relative error of
      // one sample is ~sqrt(rho) (sum of a geometric number of equal terms), so 4000
      // samples give ~1.6%.
      EXPECT_LT(s.radiosity.se[c], 0.02 * exact) << s.name;
      expect_within_3se(s.reflected.mean[c], s.reflected.se[c], exact - E[c], s.name.c_str());
    }
    EXPECT_EQ(s.radiosity.samples, rho > 0.95 ? 4000u : 2000u);
  }
  EXPECT_EQ(run.stop_reason, "samples");
  EXPECT_GT(run.rays, run.paths);
}

INSTANTIATE_TEST_SUITE_P(Rho, Furnace, ::testing::Values(0.5, 0.9, 0.99));

// Closed rooms that are not convex, with uniform E and rho: B = E / (1 - rho) at every
// visible point however the room is shaped (the class of issue 11's L-shaped room).
// Parts hidden inside an object get B = E (they see only its black inside).

TEST(ReferenceClosedRooms, LShapedRoomIsAFurnace) {
  const double rho = 0.9, e = 1.0;
  HandScene hs;
  // The L: [0,2]x[0,1] and [0,1]x[1,2] in x, y; height 1 in z; every normal inward.
  hs.add(rect({0, 0, 0}, {2, 0, 0}, {0, 1, 0}, grey(rho), grey(e), "floor_a"));
  hs.add(rect({0, 1, 0}, {1, 0, 0}, {0, 1, 0}, grey(rho), grey(e), "floor_b"));
  hs.add(rect({0, 0, 1}, {0, 1, 0}, {2, 0, 0}, grey(rho), grey(e), "ceiling_a"));
  hs.add(rect({0, 1, 1}, {0, 1, 0}, {1, 0, 0}, grey(rho), grey(e), "ceiling_b"));
  hs.add(rect({0, 0, 0}, {0, 0, 1}, {2, 0, 0}, grey(rho), grey(e), "wall_y0"));
  hs.add(rect({2, 0, 0}, {0, 0, 1}, {0, 1, 0}, grey(rho), grey(e), "wall_x2"));
  hs.add(rect({1, 1, 0}, {1, 0, 0}, {0, 0, 1}, grey(rho), grey(e), "wall_y1_reentrant"));
  hs.add(rect({1, 1, 0}, {0, 0, 1}, {0, 1, 0}, grey(rho), grey(e), "wall_x1_reentrant"));
  hs.add(rect({0, 2, 0}, {1, 0, 0}, {0, 0, 1}, grey(rho), grey(e), "wall_y2"));
  hs.add(rect({0, 0, 0}, {0, 2, 0}, {0, 0, 1}, grey(rho), grey(e), "wall_x0"));
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const auto surf = tracer.surfaces(samples(3000), seeded(4));
  ASSERT_EQ(surf.size(), 10u);
  for (const auto& s : surf) {
    expect_within_3se(s.radiosity.mean.r, s.radiosity.se.r, e / (1 - rho), s.name.c_str());
    EXPECT_LT(s.radiosity.se.r, 0.02 * e / (1 - rho)) << s.name;
  }
  // A point on the re-entrant wall 1e-6 from the re-entrant edge, and one in mid-air in
  // the far corner of the L: there every direction sees radiance B / pi, so H = B.
  const auto v = tracer.points({{{1.0 + 1e-6, 1.0, 0.5}, {0, -1, 0}}, {{0.999, 1.999, 0.999}, {0, 0, -1}}},
                               samples(6000), seeded(6));
  ASSERT_EQ(v[0].surface, 6);
  expect_within_3se(v[0].radiosity.mean.r, v[0].radiosity.se.r, e / (1 - rho), "re-entrant edge");
  EXPECT_EQ(v[1].surface, -1);
  expect_within_3se(v[1].irradiance.mean.r, v[1].irradiance.se.r, e / (1 - rho), "corner, mid-air");
}

TEST(ReferenceClosedRooms, RoomWithABlockCountsTheHiddenFootprint) {
  const double rho = 0.8, e = 1.0, B = e / (1 - rho);
  HandScene hs = rad::test::make_box(1.0, 1, 1, Rgb{rho, rho, rho}, Rgb{e, e, e});
  // A block over [0.4, 0.6]^2, 0.5 high, standing on the floor: five outward faces, no
  // bottom, like the Cornell box's blocks.
  const Vec3 dx{0.2, 0, 0}, dy{0, 0.2, 0}, dz{0, 0, 0.5};
  hs.add(rect({0.4, 0.4, 0.5}, dx, dy, grey(rho), grey(e), "block_top"));  // normal +z
  hs.add(rect({0.4, 0.4, 0}, dx, dz, grey(rho), grey(e), "block_y0"));     // normal -y
  hs.add(rect({0.4, 0.6, 0}, dz, dx, grey(rho), grey(e), "block_y1"));     // normal +y
  hs.add(rect({0.4, 0.4, 0}, dz, dy, grey(rho), grey(e), "block_x0"));     // normal -x
  hs.add(rect({0.6, 0.4, 0}, dy, dz, grey(rho), grey(e), "block_x1"));     // normal +x
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const auto surf = tracer.surfaces(samples(4000), seeded(8));
  for (const auto& s : surf) {
    // 4% of the floor lies under the block, where it sees only the block's black inside:
    // B = E there.
    const double exact = s.name == "floor" ? 0.96 * B + 0.04 * e : B;
    expect_within_3se(s.radiosity.mean.r, s.radiosity.se.r, exact, s.name.c_str());
    EXPECT_LT(s.radiosity.se.r, 0.02 * B) << s.name;
  }
}

// ------------------------------------------------------------ direct, area light ----
// One emissive square (black, rho 0) over a black floor: H at a floor point is
// E * F(point -> square) exactly (L = E / pi), the closed form being Lambert's contour
// integral.
struct DirectCase {
  Vec3 point, normal;
};

TEST(ReferenceDirect, AreaLightMatchesLambertsPointToPolygonFactor) {
  HandScene hs;
  // Tilted, facing down: edge_u x edge_v = (0.04, 0, -0.2).
  const Rect light = rect({0.2, 0.3, 1.0}, {0, 0.4, 0}, {0.5, 0, 0.1}, grey(0), {10, 5, 1});
  hs.add(light);
  hs.add(rect({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, grey(0)));  // the floor
  const auto& poly = hs.scene.polygons[0].vertices;
  ASSERT_LT(rad::meshing::cross(poly[1] - poly[0], poly[2] - poly[0]).z, 0);

  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const std::vector<DirectCase> cases = {
      {{0.4, 0.5, 0}, {0, 0, 1}},                     // under the light
      {{1.5, -1.0, 0}, {0, 0, 1}},                    // far to the side
      {{0.4, 0.5, 0.2}, rad::meshing::normalized({1, 0.5, 2})},  // tilted receiver in mid-air
      {{0.9, 0.5, 0.5}, rad::meshing::normalized({-1, 0, 0.3})}, // sees part of the light
  };
  std::vector<ProbePoint> probes;
  for (const auto& c : cases) probes.push_back({c.point, c.normal});
  // Both estimators: next-event estimation alone, and the full estimator (MIS with the
  // cosine-sampled hits; the floor and the light are black, so nothing else is added).
  const auto full = tracer.points(probes, samples(20000), seeded(3));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double F = rad::solver::point_to_polygon(cases[i].point, cases[i].normal, poly);
    ASSERT_GT(F, 0.001) << i;
    const auto nee = tracer.direct_irradiance(probes[i], 20000, 11);
    for (int c = 0; c < 3; ++c) {
      const double exact = light.emission[c] * F;
      expect_within_3se(nee.mean[c], nee.se[c], exact, "light sampling");
      EXPECT_LT(nee.se[c], 0.01 * exact) << i;
      expect_within_3se(full.at(i).irradiance.mean[c], full.at(i).irradiance.se[c], exact, "MIS");
      EXPECT_LT(full.at(i).irradiance.se[c], 0.02 * exact) << i;
    }
    // A point in mid-air is on no surface; floor points are on the floor.
    EXPECT_EQ(full.at(i).surface, cases[i].point.z == 0 ? 1 : -1) << i;
  }
}

// ------------------------------------------------------------------ point lights ----
TEST(ReferenceDirect, PointLightIsIntensityTimesCosineOverDistanceSquared) {
  HandScene hs;
  const Rect floor = rect({-2000, -2000, 0}, {4000, 0, 0}, {0, 4000, 0}, {0.6, 0.5, 0.4});
  hs.add(floor);
  hs.scene.unit = "mm";
  hs.scene.meters_per_unit = 0.001;
  rad::meshing::PointLight L;
  L.position = {100, -200, 1500};
  L.power_W = 100;
  L.color = {1, 0.5, 0.25};
  hs.scene.lights.push_back(L);
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const std::vector<Vec3> at = {{0, 0, 0}, {1200, 300, 0}, {-1900, 1900, 0}};
  std::vector<ProbePoint> probes;
  for (const Vec3& p : at) probes.push_back({p, {0, 0, 1}});
  const auto v = tracer.points(probes, samples(64), seeded(1));
  for (std::size_t i = 0; i < at.size(); ++i) {
    const Vec3 d = L.position - at[i];
    const double r_m = rad::meshing::length(d) * 0.001;
    const double cosine = d.z / rad::meshing::length(d);
    for (int c = 0; c < 3; ++c) {
      const double exact = L.power_W * L.color[c] / (4 * kPi) * cosine / (r_m * r_m);
      // One plane sees nothing of itself: H is the point light alone, with no variance.
      EXPECT_NEAR(v[i].irradiance.mean[c], exact, 1e-9 * exact) << i;
      EXPECT_NEAR(v[i].radiosity.mean[c], floor.rho[c] * exact, 1e-9 * exact) << i;
      EXPECT_LT(v[i].irradiance.se[c], 1e-7 * exact);  // rounding of the variance only
    }
    EXPECT_EQ(v[i].surface, 0);
  }
}

TEST(ReferenceDirect, OccluderBlocksThePointLightAndBackFacesAreBlack) {
  HandScene hs;
  hs.add(rect({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, grey(0)));  // the floor
  // A grey plate facing up at z = 1 over [-0.5, 0.5]^2: its back is towards the floor.
  hs.add(rect({-0.5, -0.5, 1}, {1, 0, 0}, {0, 1, 0}, grey(0.8)));
  rad::meshing::PointLight L;
  L.position = {0, 0, 2};
  L.power_W = 50;
  hs.scene.lights.push_back(L);
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const auto v = tracer.points({{{0, 0, 0}, {0, 0, 1}}, {{1.5, 0, 0}, {0, 0, 1}}, {{0, 0, 1}, {0, 0, 1}}},
                               samples(4000), seeded(5));
  // Under the plate: the light is hidden and the plate's back (what the floor sees) is
  // black, although its front is lit.
  EXPECT_EQ(v[0].irradiance.mean.r, 0.0);
  EXPECT_GT(v[1].irradiance.mean.r, 0.0);
  // The plate's top: lit by the light at 1 m straight above.
  EXPECT_NEAR(v[2].irradiance.mean.r, 50 / (4 * kPi), 1e-9);
  EXPECT_EQ(v[2].surface, 1);
}

TEST(ReferenceSurfaces, HiddenPartOfAFloorCountsWithZero) {
  // A floor 2 x 1 with a closed box (five outward faces, no bottom) standing on its left
  // half, lit from above by a point light far away: the floor's mean radiosity is the
  // right half's only, i.e. half of what a floor without the box gets at its right half.
  HandScene hs;
  hs.add(rect({0, 0, 0}, {2, 0, 0}, {0, 1, 0}, grey(0.5), {}, "floor"));
  auto face = [&](Vec3 o, Vec3 u, Vec3 v) { hs.add(rect(o, u, v, grey(0))); };
  const double h = 0.5;
  face({0, 0, h}, {1, 0, 0}, {0, 1, 0});    // top, +z
  face({0, 0, 0}, {1, 0, 0}, {0, 0, h});    // y = 0, normal -y
  face({0, 1, 0}, {0, 0, h}, {1, 0, 0});    // y = 1, normal +y
  face({0, 0, 0}, {0, 0, h}, {0, 1, 0});    // x = 0, normal -x
  face({1, 0, 0}, {0, 1, 0}, {0, 0, h});    // x = 1, normal +x
  rad::meshing::PointLight L;
  L.position = {1.5, 0.5, 1e4};
  L.power_W = 4 * kPi * 1e8;  // 1 W/m^2 at the floor
  hs.scene.lights.push_back(L);
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const auto surf = tracer.surfaces(samples(20000), seeded(2));
  // The lit half: B = rho * 1 (the black box adds nothing; the light is straight above).
  // Over the whole floor: half of it.
  expect_within_3se(surf[0].radiosity.mean.r, surf[0].radiosity.se.r, 0.25, "floor");
  EXPECT_LT(surf[0].radiosity.se.r, 0.01);
  EXPECT_NEAR(surf[0].area_m2, 2.0, 1e-12);
}

// ------------------------------------------------------------------- the camera ----
TEST(ReferenceImage, CameraConventionsRowZeroAtTheTop) {
  HandScene hs;
  // An emitter (rho 0) in the plane z = 0 facing +z, in the upper half of the view.
  hs.add(rect({-0.45, 0.2, 0}, {0.9, 0, 0}, {0, 0.6, 0}, grey(0), {kPi, 2 * kPi, 0}));
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  rad::solver::ImageOptions o;
  o.camera.eye = {0, 0, 2};
  o.camera.look_at = {0, 0, 0};
  o.camera.up = {0, 1, 0};
  o.camera.fov_deg = 90;  // the view spans [-2, 2] at z = 0, both ways
  o.width = 40;
  o.height = 20;  // aspect 2: [-4, 4] x [-2, 2]
  o.antialias = false;
  const auto img = tracer.image(o, samples(4), seeded(1));
  ASSERT_EQ(img.width, 40);
  ASSERT_EQ(img.rgb.size(), 40u * 20u * 3u);
  auto at = [&](int x, int y, int c) { return img.rgb[3 * (std::size_t(y) * 40 + std::size_t(x)) + std::size_t(c)]; };
  // Pixel (x, y) centre looks at X = (2 (x + 0.5) / 40 - 1) * 4, Y = (1 - 2 (y + 0.5) / 20) * 2.
  int lit = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 40; ++x) {
      const double X = (2 * (x + 0.5) / 40 - 1) * 4, Y = (1 - 2 * (y + 0.5) / 20) * 2;
      const bool inside = X > -0.45 && X < 0.45 && Y > 0.2 && Y < 0.8;
      EXPECT_FLOAT_EQ(at(x, y, 0), inside ? 1.0f : 0.0f) << x << "," << y;  // L = E / pi
      EXPECT_FLOAT_EQ(at(x, y, 1), inside ? 2.0f : 0.0f);
      EXPECT_EQ(img.coverage[std::size_t(y) * 40 + std::size_t(x)], inside ? 1 : 0);
      lit += inside;
    }
  EXPECT_EQ(lit, 4 * 3);  // columns X = -0.3, -0.1, 0.1, 0.3; rows Y = 0.7, 0.5, 0.3
  // Seen from behind, the emitter is a black back face.
  o.camera.eye = {0, 0, -2};
  const auto back = tracer.image(o, samples(4), seeded(1));
  for (float v : back.rgb) EXPECT_EQ(v, 0.0f);
}

// ------------------------------------------------------- statistics and seeds ------
TEST(ReferenceStatistics, ErrorOfTheMeanFallsAsOneOverSqrtN) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, Rgb{0.8, 0.8, 0.8}, Rgb{1, 1, 1});
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const std::vector<ProbePoint> probe = {{{0.3, 0.6, 0}, {0, 0, 1}}};
  const double exact = 1 + 0.8 / (1 - 0.8);  // B at a floor point: E + rho H, H = E / (1 - rho)
  const int seeds = 48;
  std::vector<double> rms;
  for (std::uint64_t n : {32u, 128u, 512u}) {
    double sq = 0, se2 = 0;
    for (int s = 0; s < seeds; ++s) {
      const auto v = tracer.points(probe, samples(n), seeded(100 + std::uint64_t(s)));
      sq += (v[0].radiosity.mean.r - exact) * (v[0].radiosity.mean.r - exact);
      se2 += v[0].radiosity.se.r * v[0].radiosity.se.r;
    }
    rms.push_back(std::sqrt(sq / seeds));
    // The reported standard error is the real scatter over seeds (within the ~20% a
    // 48-seed RMS can tell).
    EXPECT_NEAR(std::sqrt(se2 / seeds) / rms.back(), 1.0, 0.35) << n;
  }
  // Four times the samples: half the error (the RMS of 48 seeds is good to ~10%).
  EXPECT_NEAR(rms[0] / rms[1], 2.0, 0.6);
  EXPECT_NEAR(rms[1] / rms[2], 2.0, 0.6);
  EXPECT_NEAR(rms[0] / rms[2], 4.0, 1.2);
}

TEST(ReferenceStatistics, SameSeedSameNumbersAtAnyThreadCount) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, Rgb{0.7, 0.6, 0.5}, Rgb{0, 0, 0});
  hs.scene.materials[5].emission = {3, 3, 3};  // the ceiling glows
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  const auto a = tracer.surfaces(samples(1000), seeded(9, 1));
  const auto b = tracer.surfaces(samples(1000), seeded(9, 2));
  const auto c = tracer.surfaces(samples(1000), seeded(10, 2));
  bool differs = false;
  for (std::size_t s = 0; s < a.size(); ++s)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a[s].radiosity.mean[k], b[s].radiosity.mean[k]);
      EXPECT_EQ(a[s].radiosity.se[k], b[s].radiosity.se[k]);
      differs |= a[s].radiosity.mean[k] != c[s].radiosity.mean[k];
      // Two seeds: independent estimates of one value.
      const double both = std::hypot(a[s].radiosity.se[k], c[s].radiosity.se[k]);
      EXPECT_LE(std::abs(a[s].radiosity.mean[k] - c[s].radiosity.mean[k]), 3 * both) << a[s].name;
    }
  EXPECT_TRUE(differs);
}

TEST(ReferenceStatistics, RelativeErrorTargetIsMet) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, Rgb{0.5, 0.5, 0.5}, Rgb{0, 0, 0});
  hs.scene.materials[5].emission = {1, 1, 1};
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  ReferenceStop stop;
  stop.rel_error = 0.01;
  rad::solver::ReferenceRun run;
  const auto surf = tracer.surfaces(stop, seeded(1), {}, &run);
  for (const auto& s : surf) {
    const double m = s.radiosity.mean.r + s.radiosity.mean.g + s.radiosity.mean.b;
    ASSERT_GT(m, 0);
    // The criterion is on r+g+b; grey here, so each channel's relative error is the same.
    EXPECT_LE(s.radiosity.se.r / s.radiosity.mean.r, 0.0102) << s.name;
    EXPECT_GE(s.radiosity.samples, 256u);
  }
  EXPECT_EQ(run.stop_reason, "rel-error");
  EXPECT_LE(run.worst_rel_error, 0.0102);
  // Judged on B, the glowing ceiling's reflected part is far noisier than the target
  // (its B is mostly its own E); judged on B - E, every reflected mean meets it.
  const double ceiling_refl = surf[5].reflected.se.r / surf[5].reflected.mean.r;
  EXPECT_GT(ceiling_refl, 0.015);
  stop.reflected = true;
  const auto refl = tracer.surfaces(stop, seeded(1));
  for (const auto& s : refl) {
    EXPECT_LE(s.reflected.se.r / s.reflected.mean.r, 0.0102) << s.name;
    EXPECT_NEAR(s.radiosity.mean.r - s.reflected.mean.r, s.name == "ceiling" ? 1.0 : 0.0, 1e-9) << s.name;
  }
  EXPECT_GT(refl[5].reflected.samples, surf[5].reflected.samples);
}

TEST(ReferenceStatistics, RefusesRunsThatCannotStopAndBadPoints) {
  HandScene hs = rad::test::make_box(1.0, 1, 1, Rgb{0.5, 0.5, 0.5}, Rgb{1, 1, 1});
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  EXPECT_THROW(tracer.surfaces(ReferenceStop{}, seeded(1)), std::invalid_argument);
  EXPECT_THROW(tracer.points({{{0.5, 0.5, 0.5}, {0, 0, 0}}}, samples(4), seeded(1)), std::invalid_argument);
  EXPECT_THROW(tracer.points({{{0.5, 0.5, 0.5}, {NAN, 0, 1}}}, samples(4), seeded(1)), std::invalid_argument);
}

}  // namespace
