// Issue 12: no light leaks at contacts and intersections. Scenes whose polygons do not
// meet edge to edge -- a partition through a floor, ceiling and walls that are single
// polygons spanning two rooms, a wall standing on a floor that runs under it, a table whose
// legs pass through the floor, a block on a floor -- through meshing and the solver: no
// patch or element straddles a contact line, the covered parts are hidden (no elements,
// their area reported), and a room with no light gets none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "scene_builder.h"

using namespace rad;
using meshing::Vec3;

namespace {

// A scene assembled polygon by polygon: each polygon its own surface (named) and
// material.
struct Builder {
  meshing::Scene scene;
  void quad(const std::string& name, Vec3 a, Vec3 b, Vec3 c, Vec3 d, double rho = 0.5, double emission = 0) {
    test::add_polygon(scene, {a, b, c, d}, test::add_grey_surface(scene, name, rho, emission), "contacts_test");
  }
  // An axis-aligned box lo..hi, its faces facing out (a solid), `faces` a bit mask of
  // which to make: 1 -x, 2 +x, 4 -y, 8 +y, 16 -z (bottom), 32 +z (top).
  void box(const std::string& name, Vec3 lo, Vec3 hi, int faces = 63) {
    const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    if (faces & 1) quad(name + "_x0", {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0});
    if (faces & 2) quad(name + "_x1", {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1});
    if (faces & 4) quad(name + "_y0", {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1});
    if (faces & 8) quad(name + "_y1", {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0});
    if (faces & 16) quad(name + "_z0", {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0});
    if (faces & 32) quad(name + "_z1", {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1});
  }
  // The inside of the room lo..hi: six faces facing in, each one polygon; the x = lo.x
  // wall emits.
  void room(Vec3 lo, Vec3 hi, double emission) {
    const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    quad("floor", {x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0});
    quad("ceiling", {x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, {x1, y0, z1});
    quad("wall_y0", {x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0});
    quad("wall_y1", {x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1});
    quad("lamp_wall", {x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}, 0.5, emission);
    quad("end_wall", {x1, y0, z0}, {x1, y0, z1}, {x1, y1, z1}, {x1, y1, z0});
  }
};

// Two 1 x 1 x 1 rooms side by side along x, x in [0, 1] and [1 + t, 2 + t], their floor,
// ceiling and long walls single polygons spanning both, the x = 0 wall a lamp; the
// partition x in [1, 1 + t] is a box: through everything (`through`), or standing on the
// floor and touching the rest (not through).
meshing::Scene two_rooms(double t, bool through) {
  Builder b;
  b.room({0, 0, 0}, {2 + t, 1, 1}, 1.0);
  if (t > 0) {
    const double m = through ? 0.25 : 0;
    b.box("partition", {1, -m, -m}, {1 + t, 1 + m, 1 + m});
  } else {
    // A thin partition: two polygons back to back, through floor and ceiling.
    b.quad("partition_a", {1, -0.25, -0.25}, {1, -0.25, 1.25}, {1, 1.25, 1.25}, {1, 1.25, -0.25});
    b.quad("partition_b", {1, -0.25, -0.25}, {1, 1.25, -0.25}, {1, 1.25, 1.25}, {1, -0.25, 1.25});
  }
  return b.scene;
}

struct Rooms {
  double lit_mean, dark_mean, dark_max;
};

Rooms solve_rooms(const meshing::Scene& scene, double t, double patch_size) {
  meshing::MeshingOptions opt;
  opt.patch_size = patch_size;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  solver::SolverSettings s;
  // The iteration to 1e-9; the hierarchy's tolerance also drives its refinement, which
  // at 1e-9 would link every element pair (79 s), so 1e-4 there.
  s.tolerance = s.solver == solver::SolverKind::hierarchical ? 1e-4 : 1e-9;
  s.form_factors.visibility = solver::VisibilityMethod::exact;
  const solver::Solution sol = solver::solve(scene, h, s);
  EXPECT_TRUE(sol.report.converged);
  Rooms r{0, 0, 0};
  double lit_area = 0, dark_area = 0;
  for (size_t j = 0; j < h.elements.size(); ++j) {
    const meshing::Element& e = h.elements[j];
    const double x = e.centroid.x, y = e.centroid.y, z = e.centroid.z;
    if (y < 0 || y > 1 || z < 0 || z > 1) continue;  // the partition's faces outside the rooms
    const double b = sol.radiosity[j].r - scene.materials[static_cast<size_t>(e.material)].emission.r;
    if (x < 1) {
      r.lit_mean += b * e.area;
      lit_area += e.area;
    } else if (x > 1 + t) {
      r.dark_mean += b * e.area;
      dark_area += e.area;
      r.dark_max = std::max(r.dark_max, b);
    }
  }
  r.lit_mean /= lit_area;
  r.dark_mean /= dark_area;
  return r;
}

}  // namespace

// The case: the dark room got 1.1% of the lit room's mean radiosity (2.6% at its
// brightest element) at default settings, 5% with coarse patches -- elements and patches
// straddling the partition's foot averaged light from one side and shot it into the other.
// Exact answer 0. Default patch size (1/10 of the diagonal, 0.25 m) and coarse (1.5 m: more
// than 10 times the partition's thickness), a thick partition through everything, one
// standing on the floor, and a thin two-sided one.
TEST(Contacts, NoLightReachesTheRoomWithoutALamp) {
  struct Case {
    double t;
    bool through;
  };
  for (const Case c : {Case{0.1, true}, Case{0.1, false}, Case{0.0, true}}) {
    const meshing::Scene scene = two_rooms(c.t, c.through);
    for (double patch : {0.0, 1.5}) {
      const Rooms r = solve_rooms(scene, c.t, patch);
      ASSERT_GT(r.lit_mean, 0.01);
      EXPECT_LT(r.dark_mean, 1e-4 * r.lit_mean) << "t " << c.t << " through " << c.through << " patch " << patch;
      EXPECT_LT(r.dark_max, 1e-3 * r.lit_mean) << "t " << c.t << " through " << c.through << " patch " << patch;
    }
  }
}

// A wall standing on a floor that runs under it: the floor under the wall's foot is
// hidden (no elements there, its area counted), no floor element reaches under the wall,
// and the wall's bottom face, which faces the floor, is not hidden by that alone (it
// faces down into nothing: no light ever reaches it, and it blocks none).
TEST(Contacts, FloorUnderAWallIsHidden) {
  const meshing::Scene scene = two_rooms(0.1, false);
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, {});
  int floor = -1;
  for (size_t s = 0; s < scene.surfaces.size(); ++s)
    if (scene.surfaces[s].name == "floor") floor = static_cast<int>(s);
  ASSERT_GE(floor, 0);
  double floor_area = 0;
  for (const meshing::Element& e : h.elements) {
    if (e.surface != floor) continue;
    floor_area += e.area;
    // Every vertex on one side of the wall's foot (x in [1, 1.1]) or on its edge.
    bool inside = false;
    for (int v : e.vertices) inside = inside || (h.vertices[static_cast<size_t>(v)].x > 1 + 1e-9 &&
                                                 h.vertices[static_cast<size_t>(v)].x < 1.1 - 1e-9);
    EXPECT_FALSE(inside) << "a floor element reaches under the wall at " << e.centroid.x;
  }
  EXPECT_NEAR(h.hidden_area[static_cast<size_t>(floor)], 0.1, 1e-9);
  EXPECT_NEAR(floor_area, 2.1 - 0.1, 1e-9);
  // Every patch is made of whole elements of one side.
  for (const meshing::Patch& p : h.patches) {
    if (p.surface != floor) continue;
    bool left = false, right = false;
    for (int k = p.first_element; k < p.first_element + p.element_count; ++k) {
      left = left || h.elements[static_cast<size_t>(k)].centroid.x < 1;
      right = right || h.elements[static_cast<size_t>(k)].centroid.x > 1.1;
    }
    EXPECT_FALSE(left && right) << "a floor patch spans the wall";
  }
}

// A table whose four legs (closed boxes) pass through the floor, in a closed room with a
// lamp wall: the floor inside each leg is hidden, none of its elements straddles a leg's
// outline, the elements and the hidden parts add up to the floor, and the solution keeps
// its energy balance (closed room: nothing escapes but the rays' noise).
TEST(Contacts, TableLegsThroughTheFloor) {
  Builder b;
  b.room({0, 0, 0}, {3, 2, 2}, 1.0);
  b.box("top", {1, 0.5, 0.7}, {2, 1.5, 0.75});
  const double w = 0.05;
  for (double x : {1.05, 1.9})
    for (double y : {0.55, 1.4}) b.box("leg", {x, y, -0.2}, {x + w, y + w, 0.7});
  const meshing::Hierarchy h = meshing::build_hierarchy(b.scene, {});
  int floor = 0;
  double floor_area = 0;
  for (const meshing::Element& e : h.elements) {
    if (e.surface != floor) continue;
    floor_area += e.area;
    for (double x : {1.05, 1.9})
      for (double y : {0.55, 1.4}) {
        bool in = false, out = false;
        for (int v : e.vertices) {
          const Vec3& p = h.vertices[static_cast<size_t>(v)];
          const bool inside = p.x > x + 1e-9 && p.x < x + w - 1e-9 && p.y > y + 1e-9 && p.y < y + w - 1e-9;
          const bool outside = p.x < x - 1e-9 || p.x > x + w + 1e-9 || p.y < y - 1e-9 || p.y > y + w + 1e-9;
          in = in || inside;
          out = out || outside;
        }
        EXPECT_FALSE(in) << "a floor element inside a leg";
        EXPECT_FALSE(in && out);
      }
  }
  EXPECT_NEAR(h.hidden_area[0], 4 * w * w, 1e-9);
  EXPECT_NEAR(floor_area + h.hidden_area[0], 6.0, 1e-9);
  solver::SolverSettings s;
  s.form_factors.visibility = solver::VisibilityMethod::rays;
  const solver::Solution sol = solver::solve(b.scene, h, s);
  const auto& r = sol.report;
  // Measured 9e-5 of the emitted power (16 rays a pair: the rows' noise); without the
  // contact pre-pass 1.6e-3 (light shot from inside the legs).
  EXPECT_LT(std::abs(r.escaped_power), 5e-4 * r.emitted_power);

  // The hierarchy at the default tolerance holds the same bound. Measured over seeds 1-4:
  // -2e-4..+4e-5; before its links' visibility was estimated again after refinement
  // (reestimate_visibility: the links kept were those whose own rays all agreed, so a
  // link that looked clear by chance stayed too bright) -2.6e-3..-2.9e-3, every seed.
  for (const uint64_t seed : {1u, 3u}) {
    solver::SolverSettings hs = s;
    hs.solver = solver::SolverKind::hierarchical;
    hs.form_factors.seed = seed;
    const solver::SolveReport hr = solver::solve(b.scene, h, hs).report;
    EXPECT_LT(std::abs(hr.escaped_power), 5e-4 * hr.emitted_power) << "seed " << seed;
  }
}

// The hidden test itself on the classic cases: a block (no bottom face) on a floor hides
// the floor under it; a two-sided plate lying on nothing hides neither side (two coplanar
// polygons facing away from each other are not a contact); walls meeting a floor at its
// edges split nothing.
TEST(Contacts, HiddenOnlyWhereCovered) {
  {
    Builder b;
    b.room({0, 0, 0}, {2, 2, 2}, 1.0);
    b.box("block", {0.5, 0.5, 0}, {1.0, 1.2, 0.6}, 1 | 2 | 4 | 8 | 32);
    const meshing::Hierarchy h = meshing::build_hierarchy(b.scene, {});
    EXPECT_NEAR(h.hidden_area[0], 0.5 * 0.7, 1e-9);
    double hidden = 0;
    for (double a : h.hidden_area) hidden += a;
    EXPECT_NEAR(hidden, 0.35, 1e-9);  // nothing else
  }
  {
    Builder b;
    b.room({0, 0, 0}, {2, 2, 2}, 1.0);
    b.quad("plate_top", {0.5, 0.5, 1}, {1.5, 0.5, 1}, {1.5, 1.5, 1}, {0.5, 1.5, 1});
    b.quad("plate_bottom", {0.5, 0.5, 1}, {0.5, 1.5, 1}, {1.5, 1.5, 1}, {1.5, 0.5, 1});
    const meshing::Hierarchy h = meshing::build_hierarchy(b.scene, {});
    for (double a : h.hidden_area) EXPECT_EQ(a, 0.0);
    EXPECT_EQ(h.hidden_pieces, 0);
  }
  {
    Builder b;
    b.room({0, 0, 0}, {2, 2, 2}, 1.0);
    const meshing::Hierarchy cut = meshing::build_hierarchy(b.scene, {});
    // A plain closed room: each face 2 x 2 m, default patches (0.35 m: 6 x 6 a face).
    EXPECT_EQ(cut.patches.size(), 6u * 36u);
    EXPECT_EQ(cut.hidden_pieces, 0);
  }
}

// A thin wall (two polygons back to back) standing on the floor and ending inside the
// room: its foot divides no part of the floor, yet no floor element or patch may straddle
// it (light would pass under it); past its end they may.
TEST(Contacts, ThinWallEndingInTheRoomCutsTheFloorUnderIt) {
  Builder b;
  b.room({0, 0, 0}, {2, 1, 1}, 1.0);
  b.quad("wall_a", {1, 0, 0}, {1, 0, 1}, {1, 0.6, 1}, {1, 0.6, 0});
  b.quad("wall_b", {1, 0, 0}, {1, 0.6, 0}, {1, 0.6, 1}, {1, 0, 1});
  meshing::MeshingOptions opt;
  opt.patch_size = 0.3;  // patch and element lines not on x = 1
  opt.element_size = 0.07;
  const meshing::Hierarchy h = meshing::build_hierarchy(b.scene, opt);
  auto straddles = [&](const std::vector<Vec3>& pts) {
    bool left = false, right = false, beside = false;
    for (const Vec3& p : pts) {
      left = left || p.x < 1 - 1e-9;
      right = right || p.x > 1 + 1e-9;
      beside = beside || p.y < 0.6 - 1e-9;
    }
    return left && right && beside;
  };
  int cut = 0;
  for (const meshing::Element& e : h.elements) {
    if (e.surface != 0) continue;
    std::vector<Vec3> pts;
    for (int v : e.vertices) pts.push_back(h.vertices[static_cast<size_t>(v)]);
    // An element that reaches past the wall's end (y > 0.6) may lie across x = 1 there
    // only if it was cut at the wall's line: so every element across x = 1 is beyond it.
    if (straddles(pts)) {
      bool beyond = true;
      for (const Vec3& p : pts) beyond = beyond && p.y > 0.6 - 1e-9;
      EXPECT_TRUE(beyond) << "a floor element straddles the wall's foot at " << e.centroid.y;
    }
    for (const Vec3& p : pts) cut += std::abs(p.x - 1) < 1e-12;
  }
  EXPECT_GT(cut, 0);  // elements end on the wall's line
  for (const meshing::Patch& p : h.patches)
    if (p.surface == 0 && p.corners.size() >= 3) {
      bool left = false, right = false, low = true;
      for (const Vec3& c : p.corners) {
        left = left || c.x < 1 - 1e-9;
        right = right || c.x > 1 + 1e-9;
        low = low && c.y < 0.6 + 1e-9;
      }
      EXPECT_FALSE(left && right && low) << "a floor patch straddles the wall's foot";
    }
}
