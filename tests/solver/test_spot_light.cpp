// Spot lights (PointLight's cone, from glTF KHR_lights_punctual): the solver's direct
// term and the path-traced reference both give E = I cos(theta) / d^2 inside the inner
// cone and 0 outside the outer one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hand_scene.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"

namespace {

using namespace rad::solver;
using rad::meshing::Rgb;
using rad::meshing::Vec3;

constexpr double kPi = 3.14159265358979323846;

// A 4 x 4 floor of 16 x 16 elements at z = 0 (facing +z, rho 0.5: a plane sees nothing
// of itself, so H is the light's direct term alone), and a spot 1 m above (0.3, 0.2)
// tilted 20 degrees towards +x, inner cone 25 degrees, outer 35.
struct SpotScene {
  rad::test::HandScene hs;
  rad::meshing::PointLight light;
  SpotScene() {
    rad::test::Rect floor;
    floor.origin = {-2, -2, 0};
    floor.edge_u = {4, 0, 0};
    floor.edge_v = {0, 4, 0};
    floor.elements_u = floor.elements_v = 16;
    floor.patches_u = floor.patches_v = 4;
    hs.add(floor);
    light.position = {0.3, 0.2, 1};
    light.power_W = 100;
    light.color = {1, 0.5, 0.25};
    const double tilt = 20 * kPi / 180;
    light.spot_direction = {std::sin(tilt), 0, -std::cos(tilt)};
    light.spot_inner_rad = 25 * kPi / 180;
    light.spot_outer_rad = 35 * kPi / 180;
    hs.scene.lights.push_back(light);
  }
  /// The exact direct irradiance at p (on the floor, normal +z), channel c.
  double exact(const Vec3& p, int c) const {
    const Vec3 d = light.position - p;
    const double r = rad::meshing::length(d);
    return light.power_W * light.color[c] / (4 * kPi) * rad::meshing::spot_attenuation(light, d / -r) *
           (d.z / r) / (r * r);
  }
  double angle(const Vec3& p) const {
    const Vec3 to = rad::meshing::normalized(p - light.position);
    return std::acos(rad::meshing::dot(to, light.spot_direction));
  }
};

TEST(SpotLight, SolverDirectTermInsideAndOutsideTheCone) {
  SpotScene s;
  SolverSettings st;
  st.solver = SolverKind::gauss_seidel;
  const Solution sol = solve(s.hs.scene, s.hs.hierarchy, st);
  int inside = 0, outside = 0;
  for (size_t j = 0; j < sol.irradiance.size(); ++j) {
    const Vec3 p = s.hs.hierarchy.elements[j].centroid;
    const double a = s.angle(p);
    for (int c = 0; c < 3; ++c) {
      if (a < s.light.spot_inner_rad) {
        const Vec3 d = s.light.position - p;
        const double r = rad::meshing::length(d);
        const double e = s.light.power_W * s.light.color[c] / (4 * kPi) * (d.z / r) / (r * r);
        // Evaluated at the centroid, as the direct term is: exact up to rounding.
        EXPECT_NEAR(sol.irradiance[j][c], e, 1e-12 * e) << j;
        inside += c == 0;
      } else if (a > s.light.spot_outer_rad) {
        EXPECT_EQ(sol.irradiance[j][c], 0.0) << j;
        outside += c == 0;
      } else {
        EXPECT_NEAR(sol.irradiance[j][c], s.exact(p, c), 1e-12 * s.exact(p, 0));
      }
    }
  }
  // The cone covers part of the floor, not all of it and not none.
  EXPECT_GT(inside, 10);
  EXPECT_GT(outside, 10);
}

TEST(SpotLight, ReferenceTracerInsideAndOutsideTheCone) {
  SpotScene s;
  const ReferenceTracer tracer(s.hs.scene, s.hs.hierarchy);
  const std::vector<Vec3> at = {{0.5, 0.2, 0}, {0.3, 0.5, 0}, {-1.5, 0.2, 0}, {1.8, -1.8, 0}, {0.3 + std::tan(0.5236), 0.2, 0}};
  std::vector<ProbePoint> probes;
  for (const Vec3& p : at) probes.push_back({p, {0, 0, 1}});
  ReferenceStop stop;
  stop.samples = 16;
  ReferenceSettings rs;
  rs.seed = 3;
  const auto v = tracer.points(probes, stop, rs);
  for (size_t i = 0; i < at.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double e = s.exact(at[i], c);
      // One plane: the light is the only contribution, without variance (rounding only).
      EXPECT_NEAR(v[i].irradiance.mean[c], e, 1e-9 * s.exact(at[0], 0)) << i;
    }
  }
  EXPECT_LT(s.angle(at[0]), s.light.spot_inner_rad);
  EXPECT_GT(s.angle(at[2]), s.light.spot_outer_rad);
  EXPECT_GT(v[0].irradiance.mean.r, 0);
  EXPECT_EQ(v[2].irradiance.mean.r, 0.0);
  EXPECT_EQ(v[3].irradiance.mean.r, 0.0);
}

}  // namespace
