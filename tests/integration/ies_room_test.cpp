// Issue 15's done-when for luminaires and grids, on data/ies_room (two IES downlights and
// an asymmetric, rotated EULUMDAT luminaire in a furnished room): the work plane's direct
// illuminance against a hand computation E = sum I(C, gamma) cos(theta) / d^2 at ten
// points, and its inter-reflected part against the path-traced reference there.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rad/core/photometry.h"
#include "rad/io/bake.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/scene.h"
#include "rad/solver/reference.h"

namespace {

using rad::meshing::Vec3;
namespace fs = std::filesystem;

const fs::path kRoom = fs::path(RAD_SOURCE_DIR) / "data/ies_room/ies_room.toml";
const fs::path kLuminaires = fs::path(RAD_SOURCE_DIR) / "data/luminaires";

// The published table, interpolated bilinearly by hand: the test's own lookup, not
// meshing::intensity_cd. C in [0, 360), gamma in [0, 180]; outside the gammas: 0.
double table_cd(const rad::meshing::IntensityDistribution& d, double c, double g) {
  if (g < d.gamma_deg.front() || g > d.gamma_deg.back()) return 0;
  size_t i = 0, j = 0;
  while (i + 2 < d.c_deg.size() && d.c_deg[i + 1] <= c) ++i;
  while (j + 2 < d.gamma_deg.size() && d.gamma_deg[j + 1] <= g) ++j;
  const double tc = (c - d.c_deg[i]) / (d.c_deg[i + 1] - d.c_deg[i]);
  const double tg = (g - d.gamma_deg[j]) / (d.gamma_deg[j + 1] - d.gamma_deg[j]);
  const auto& a = d.candela[i];
  const auto& b = d.candela[i + 1];
  return (1 - tc) * ((1 - tg) * a[j] + tg * a[j + 1]) + tc * ((1 - tg) * b[j] + tg * b[j + 1]);
}

struct HandLuminaire {
  rad::meshing::IntensityDistribution table;
  Vec3 position, nadir, c0;
};

// The scene file's three luminaires, their frames written out from docs/scene-format.md:
// aim (0,-1,0) is the nadir; C0 is +X made perpendicular to it, spun by rotate_deg towards
// C90 = C0 x nadir (= -Z here).
std::vector<HandLuminaire> hand_luminaires() {
  const auto ies = rad::meshing::read_luminaire(kLuminaires / "downlight_cos2.ies");
  const auto ldt = rad::meshing::read_luminaire(kLuminaires / "asym_wallwash.ldt");
  const double a = 60 * M_PI / 180;
  return {{ies, {1.1, 2.79, 1.5}, {0, -1, 0}, {1, 0, 0}},
          {ies, {2.9, 2.79, 1.5}, {0, -1, 0}, {1, 0, 0}},
          {ldt, {2.0, 2.79, 0.3}, {0, -1, 0}, {std::cos(a), 0, -std::sin(a)}}};
}

double hand_direct_lx(const std::vector<HandLuminaire>& lums, const Vec3& p, const Vec3& n) {
  double e = 0;
  for (const HandLuminaire& L : lums) {
    const Vec3 d = p - L.position;  // from the luminaire to the point
    const double r = length(d);
    const Vec3 w = d / r;
    const double cos_p = -dot(w, n);
    if (cos_p <= 0) continue;
    const double gamma = std::acos(std::clamp(dot(w, L.nadir), -1.0, 1.0)) * 180 / M_PI;
    const Vec3 c90 = cross(L.c0, L.nadir);
    double c = std::atan2(dot(w, c90), dot(w, L.c0)) * 180 / M_PI;
    if (c < 0) c += 360;
    e += table_cd(L.table, c, gamma) * cos_p / (r * r);  // metres: the scene is in m
  }
  return e;
}

TEST(IesRoom, WorkPlaneDirectMatchesHandAndInterreflectedMatchesThePathTracer) {
  const rad::meshing::Scene scene = rad::meshing::load_scene(kRoom);
  ASSERT_EQ(scene.lights.size(), 3u);
  ASSERT_EQ(scene.grids.size(), 1u);
  const rad::io::BakeResult bake = rad::io::bake(scene, {});
  ASSERT_TRUE(bake.solution.report.converged);
  const rad::io::BakeMeasures m = rad::io::measure_bake(scene, bake.hierarchy, bake.solution);
  ASSERT_EQ(m.grids.size(), 1u);
  const auto& grid = scene.grids[0];
  const auto& values = m.grids[0].result.values;
  ASSERT_EQ(values.size(), 48u);  // 8 x 6 cells of 0.5 m

  // Ten points spread over the plane (every fifth), under and between the luminaires.
  const auto lums = hand_luminaires();
  std::vector<size_t> picks;
  for (size_t i = 0; i < values.size() && picks.size() < 10; i += 5) picks.push_back(i);
  std::vector<rad::solver::ProbePoint> probes;
  for (size_t i : picks) {
    const Vec3 p = grid.positions[i], n = grid.normals[i];
    const double hand = hand_direct_lx(lums, p, n);
    const double direct = rad::core::photometric(values[i].direct);
    // The bar is 1%; with nothing between the luminaires and the plane the two
    // are the same bilinear interpolation of the same table, so they agree to rounding.
    EXPECT_NEAR(direct, hand, 1e-9 * hand) << "point " << i << " at " << p.x << "," << p.y << "," << p.z;
    EXPECT_GT(hand, 20) << i;  // every point is lit
    probes.push_back({p, n});
  }

  // The inter-reflected part against the path tracer (its direct part removed with the
  // hand value): 2% (the bar); the tracer's standard error on the total is held at
  // 0.2%, i.e. about 0.5% of the inter-reflected part at these points.
  rad::solver::ReferenceTracer tracer(scene, bake.hierarchy);
  rad::solver::ReferenceStop stop;
  stop.rel_error = 0.002;
  stop.min_samples = 4096;
  stop.samples = 2000000;
  const auto ref = tracer.points(probes, stop, {});
  double worst = 0;
  for (size_t k = 0; k < picks.size(); ++k) {
    const size_t i = picks[k];
    const double traced = rad::core::photometric(ref[k].irradiance.mean) - hand_direct_lx(lums, probes[k].position, probes[k].normal);
    const double gathered = rad::core::photometric(values[i].indirect);
    ASSERT_GT(traced, 0);
    worst = std::max(worst, std::abs(gathered / traced - 1));
    EXPECT_NEAR(gathered, traced, 0.02 * traced)
        << "point " << i << ": se " << rad::core::photometric(ref[k].irradiance.se) << " lx";
  }
  RecordProperty("worst_interreflected_rel_diff", std::to_string(worst));
  std::printf("inter-reflected part: worst relative difference %.4f over %zu points\n", worst, picks.size());
}

}  // namespace
