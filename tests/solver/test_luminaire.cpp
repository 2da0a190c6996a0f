// Luminaires (PointLight with an IntensityDistribution): the solver's direct term and the
// path-traced reference give E = I(C, gamma) cos(theta) / d^2 at element centroids, I in
// W/sr per channel = I_cd / 683 x color / Y(color), with the luminaire's frame (nadir, c0)
// rotated and aimed, and shadow rays. Every expected value is worked out by hand below.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "hand_scene.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"

namespace {

using namespace rad::solver;
using rad::meshing::Rgb;
using rad::meshing::Vec3;

constexpr double kPi = 3.14159265358979323846;
const Rgb kColor{1, 0.5, 0.25};
const double kY = 0.2126 * 1 + 0.7152 * 0.5 + 0.0722 * 0.25;  // CIE Y of kColor (Rec.709)

// The table (cd), gamma 0/45/90/180 by C plane (no symmetry: C90 and C270 differ, so a
// mirrored frame fails); 360 repeats 0.
std::shared_ptr<const rad::meshing::IntensityDistribution> table() {
  auto d = std::make_shared<rad::meshing::IntensityDistribution>();
  d->file = "hand";
  d->c_deg = {0, 90, 180, 270, 360};
  d->gamma_deg = {0, 45, 90, 180};
  d->candela = {{1000, 800, 100, 0}, {1000, 600, 50, 0}, {1000, 400, 20, 0}, {1000, 700, 70, 0},
                {1000, 800, 100, 0}};
  return d;
}

// A 4 x 4 floor at z = 0 (facing +z, 16 x 16 elements: centroids at -1.875 + 0.25 k, so
// 0.125, 1.125 and -0.875 are centroids), rho 0.5 (a plane sees nothing of itself: H is
// the direct term alone); the luminaire 1 m above (0.125, 0.125).
struct LumScene {
  rad::test::HandScene hs;
  LumScene(const Vec3& nadir, const Vec3& c0, bool occluder = false) {
    rad::test::Rect floor;
    floor.origin = {-2, -2, 0};
    floor.edge_u = {4, 0, 0};
    floor.edge_v = {0, 4, 0};
    floor.elements_u = floor.elements_v = 16;
    floor.patches_u = floor.patches_v = 4;
    hs.add(floor);
    if (occluder) {
      // A black plate at z = 0.5 over [0.5, 0.75] x [0, 0.25]: the ray from the light to
      // (1.125, 0.125, 0) crosses z = 0.5 at (0.625, 0.125), inside it.
      rad::test::Rect plate;
      plate.origin = {0.5, 0, 0.5};
      plate.edge_u = {0.25, 0, 0};
      plate.edge_v = {0, 0.25, 0};
      plate.rho = {0, 0, 0};
      hs.add(plate);
    }
    rad::meshing::PointLight l;
    l.position = {0.125, 0.125, 1};
    l.color = kColor;
    l.distribution = table();
    l.nadir = nadir;
    l.c0 = c0;
    l.power_W = 1;  // unused by the direct term of a luminaire (its table gives I)
    hs.scene.lights.push_back(l);
  }
  /// The solver's irradiance at the element whose centroid is (x, y, 0).
  Rgb solved(const Solution& s, double x, double y) const {
    for (size_t j = 0; j < hs.hierarchy.elements.size(); ++j) {
      const Vec3 c = hs.hierarchy.elements[j].centroid;
      if (std::abs(c.x - x) < 1e-9 && std::abs(c.y - y) < 1e-9 && std::abs(c.z) < 1e-9)
        return s.irradiance[j];
    }
    ADD_FAILURE() << "no element centred at " << x << ", " << y;
    return {};
  }
};

/// E per channel from I cd at cos(theta) and d^2 (m^2): I / 683 x color / Y x cos / d^2.
Rgb hand(double cd, double cos_theta, double d2) {
  return kColor * (cd / 683 / kY * cos_theta / d2);
}

struct Expect {
  double x, y;  ///< floor point (a centroid)
  Rgb e;        ///< by hand
};

void check(const LumScene& s, const Solution& sol, const std::vector<Expect>& points) {
  for (const Expect& p : points) {
    const Rgb got = s.solved(sol, p.x, p.y);
    for (int c = 0; c < 3; ++c) {
      // Evaluated at the centroid exactly as by hand; only rounding (of acos/atan2 and
      // the interpolation) differs: 1e-9 relative.
      EXPECT_NEAR(got[c], p.e[c], 1e-9 * p.e[c] + 1e-15) << p.x << ", " << p.y << " channel " << c;
    }
  }
}

// gamma = atan(sqrt 2) at (1, 1) from the foot: t = (gamma - 45) / 45 between the 45 and
// 90 degree columns.
const double kGamma11 = std::atan(std::sqrt(2.0)) * 180 / kPi;
const double kT11 = (kGamma11 - 45) / 45;

std::vector<Expect> straight_down_expectations() {
  const double r2 = std::sqrt(0.5), r3 = 1 / std::sqrt(3.0);
  return {
      {0.125, 0.125, hand(1000, 1, 1)},         // nadir
      {1.125, 0.125, hand(800, r2, 2)},         // gamma 45 in C0 (+x)
      {0.125, 1.125, hand(600, r2, 2)},         // C90 = cross(c0, nadir) = +y
      {-0.875, 0.125, hand(400, r2, 2)},        // C180
      {0.125, -0.875, hand(700, r2, 2)},        // C270
      // C45 at gamma 54.7: halfway between C0 (800 -> 100) and C90 (600 -> 50).
      {1.125, 1.125, hand(0.5 * ((800 + kT11 * (100 - 800)) + (600 + kT11 * (50 - 600))), r3, 3)},
      // C225: halfway between C180 (400 -> 20) and C270 (700 -> 70).
      {-0.875, -0.875, hand(0.5 * ((400 + kT11 * (20 - 400)) + (700 + kT11 * (70 - 700))), r3, 3)},
  };
}

SolverSettings settings() {
  SolverSettings st;
  st.solver = SolverKind::gauss_seidel;
  return st;
}

TEST(Luminaire, SolverDirectTermAgainstHandValues) {
  LumScene s({0, 0, -1}, {1, 0, 0});
  const Solution sol = solve(s.hs.scene, s.hs.hierarchy, settings());
  check(s, sol, straight_down_expectations());
  // Above the horizon of the table's 90 degree column the floor gets light; nothing gets
  // more than the nadir.
  for (const Rgb& h : sol.irradiance) EXPECT_LE(h.r, hand(1000, 1, 1).r * (1 + 1e-12));
}

TEST(Luminaire, RotatedLightGivesTheRotatedPattern) {
  // rotate_deg = 90: C0 along +y, so C90 = cross(+y, -z) = -x.
  LumScene s({0, 0, -1}, {0, 1, 0});
  const Solution sol = solve(s.hs.scene, s.hs.hierarchy, settings());
  const double r2 = std::sqrt(0.5);
  check(s, sol, {{0.125, 1.125, hand(800, r2, 2)},    // +y is now C0
                 {-0.875, 0.125, hand(600, r2, 2)},   // -x: C90
                 {0.125, -0.875, hand(400, r2, 2)},   // -y: C180
                 {1.125, 0.125, hand(700, r2, 2)}});  // +x: C270
  // And element by element: the rotated solution at R p is the original's at p
  // (R = +90 degrees about the light's vertical through (0.125, 0.125)).
  LumScene o({0, 0, -1}, {1, 0, 0});
  const Solution orig = solve(o.hs.scene, o.hs.hierarchy, settings());
  for (double x = -0.875; x <= 1.2; x += 0.25)
    for (double y = -0.875; y <= 1.2; y += 0.25) {
      const double rx = 0.125 - (y - 0.125), ry = 0.125 + (x - 0.125);
      const double a = o.solved(orig, x, y).g, b = s.solved(sol, rx, ry).g;
      EXPECT_NEAR(b, a, 1e-9 * a + 1e-15) << x << ", " << y;
    }
}

TEST(Luminaire, AimedLightAndShadowRays) {
  // Nadir tilted 45 degrees towards +x, C0 up the tilt: (1, 0, 1) / sqrt 2.
  const double r2 = std::sqrt(0.5);
  LumScene s({r2, 0, -r2}, {r2, 0, r2});
  const Solution sol = solve(s.hs.scene, s.hs.hierarchy, settings());
  check(s, sol, {{1.125, 0.125, hand(1000, r2, 2)},  // along the nadir
                 {0.125, 0.125, hand(400, 1, 1)},    // straight down: gamma 45 in C180
                 {-0.875, 0.125, hand(20, r2, 2)}}); // gamma 90 in C180
  // The occluder: (1.125, 0.125) in its shadow gets nothing, its neighbours the hand value.
  LumScene o({0, 0, -1}, {1, 0, 0}, true);
  const Solution shadowed = solve(o.hs.scene, o.hs.hierarchy, settings());
  EXPECT_EQ(o.solved(shadowed, 1.125, 0.125).r, 0.0);
  check(o, shadowed, {{0.125, 0.125, hand(1000, 1, 1)}, {0.125, 1.125, hand(600, r2, 2)}});
}

TEST(Luminaire, ReferenceTracerDirectTermAgainstHandValues) {
  const std::vector<Expect> want = straight_down_expectations();
  for (bool occluder : {false, true}) {
    LumScene s({0, 0, -1}, {1, 0, 0}, occluder);
    const ReferenceTracer tracer(s.hs.scene, s.hs.hierarchy);
    std::vector<ProbePoint> probes;
    for (const Expect& p : want) probes.push_back({{p.x, p.y, 0}, {0, 0, 1}});
    ReferenceStop stop;
    stop.samples = 16;
    ReferenceSettings rs;
    rs.seed = 5;
    const auto v = tracer.points(probes, stop, rs);
    ASSERT_EQ(v.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      const bool dark = occluder && i == 1;  // (1.125, 0.125) behind the plate
      for (int c = 0; c < 3; ++c) {
        // The floor sees nothing but the light (the plate is black): next-event estimation
        // alone, the same for every sample -- no variance, so rounding (1e-9) is the tolerance.
        const double e = dark ? 0.0 : want[i].e[c];
        EXPECT_NEAR(v[i].irradiance.mean[c], e, 1e-9 * want[0].e[c]) << i << " channel " << c;
      }
    }
  }
}

}  // namespace

namespace {

TEST(Luminaire, DirectTermOverAClosedBoxAddsUpToTheDistributionsFlux) {
  // A black 2 m box (rho 0: H is the direct term alone), 40 x 40 elements a face, the
  // luminaire off-centre. Every ray from the light lands on a wall, so sum(H_j A_j) is the
  // light's radiant flux per channel, distribution_lumens / 683 x color / Y -- the table's
  // closed-form integral against the solver's centroid-rule sum over 9600 elements.
  rad::test::HandScene hs = rad::test::make_box(2.0, 40, 4, Rgb{0, 0, 0}, Rgb{0, 0, 0});
  rad::meshing::PointLight l;
  l.position = {0.9, 1.2, 1.3};
  l.color = kColor;
  l.distribution = table();
  l.power_W = 1;
  hs.scene.lights.push_back(l);
  const Solution sol = solve(hs.scene, hs.hierarchy, settings());
  Rgb sum{};
  for (size_t j = 0; j < sol.irradiance.size(); ++j) sum += sol.irradiance[j] * hs.hierarchy.elements[j].area;
  const double phi_lm = rad::meshing::distribution_lumens(*l.distribution);
  for (int c = 0; c < 3; ++c) {
    const double want = phi_lm / 683 * kColor[c] / kY;
    // The midpoint rule over 5 cm elements at >= 0.7 m from the light: its error is
    // O((h / d)^2) ~ 0.5% of the integrand's relative curvature, well below 0.1% summed
    // over the walls (measured 3e-4, with the table's kinks at 45 and 90 degrees); 0.2%.
    EXPECT_NEAR(sum[c], want, 2e-3 * want) << c;
  }
  std::printf("closed box: sum H A = %.6f W (g), distribution %.6f W (g)\n", sum.g,
              phi_lm / 683 * kColor.g / kY);
}

}  // namespace

namespace {

TEST(Luminaire, ReferenceInAClosedGreyBoxBalancesTheDistributionsFlux) {
  // A closed box of uniform rho = 0.5 around the luminaire: all flux Phi lands on the
  // walls and every bounce returns rho of it, so the total arriving is Phi / (1 - rho)
  // and the reflected power sum_s (rho H)_s A_s = rho Phi / (1 - rho) = Phi: a closed form
  // for the reference's inter-reflected light from a luminaire.
  rad::test::HandScene hs = rad::test::make_box(2.0, 2, 1, Rgb{0.5, 0.5, 0.5}, Rgb{0, 0, 0});
  rad::meshing::PointLight l;
  l.position = {0.9, 1.2, 1.3};
  l.color = kColor;
  l.distribution = table();
  l.power_W = 1;
  hs.scene.lights.push_back(l);
  const ReferenceTracer tracer(hs.scene, hs.hierarchy);
  ReferenceStop stop;
  stop.samples = 20000;
  ReferenceSettings rs;
  rs.seed = 11;
  rs.threads = 2;
  const auto surfaces = tracer.surfaces(stop, rs);
  ASSERT_EQ(surfaces.size(), 6u);
  const double phi_lm = rad::meshing::distribution_lumens(*l.distribution);
  for (int c = 0; c < 3; ++c) {
    double sum = 0, var = 0;
    for (const SurfaceReference& s : surfaces) {
      sum += s.reflected.mean[c] * s.area_m2;
      var += std::pow(s.reflected.se[c] * s.area_m2, 2);  // surfaces sampled independently
    }
    const double want = phi_lm / 683 * kColor[c] / kY;
    // Unbiased estimate: within 4 standard errors (a false failure ~ 1 in 16000).
    EXPECT_NEAR(sum, want, 4 * std::sqrt(var)) << c;
    EXPECT_LT(std::sqrt(var), 0.02 * want);  // and the test is sharp: se below 2%
    if (c == 1) std::printf("grey box: reference sum rho H A = %.5f +- %.5f W (g), Phi = %.5f W (g)\n", sum, std::sqrt(var), want);
  }
}

}  // namespace
