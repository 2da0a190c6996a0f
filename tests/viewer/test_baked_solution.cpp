#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/baked_solution.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;

namespace {

meshing::Element quad(std::vector<int> v, double area, int surface, int material) {
  meshing::Element e;
  e.vertices = std::move(v);
  e.area = area;
  e.normal = {0, 0, 1};
  e.surface = surface;
  e.material = material;
  return e;
}

// Surface 0 ("floor"): two elements side by side sharing the edge x = 1, areas 1 and 3.
// Surface 1 ("lamp"): one element whose corner sits on the floor's vertex (1,1,0) but,
// as the hierarchy promises, through a vertex of its own.
struct Fixture {
  meshing::Scene scene;
  meshing::Hierarchy hierarchy;
  solver::Solution solution;

  Fixture() {
    scene.surfaces = {{"floor"}, {"lamp"}};
    scene.materials = {{"white", {0.5, 0.6, 0.7}, {}}, {"lamp", {0.1, 0.1, 0.1}, {10, 20, 30}}};
    meshing::Camera cam;
    cam.name = "front";
    cam.eye = {1, 2, 3};
    cam.look_at = {0, 0, 0};
    cam.up = {0, 0, 1};
    cam.fov_deg = 30;
    scene.cameras = {cam};
    scene.unit = "mm";
    scene.meters_per_unit = 0.001;
    scene.source = "/scenes/room.toml";

    hierarchy.vertices = {{0, 0, 0}, {1, 0, 0}, {4, 0, 0}, {4, 1, 0}, {1, 1, 0}, {0, 1, 0},
                          {1, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
    hierarchy.vertex_surface = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1};
    hierarchy.elements = {quad({0, 1, 4, 5}, 1.0, 0, 0), quad({1, 2, 3, 4}, 3.0, 0, 0),
                          quad({6, 7, 8, 9}, 1.0, 1, 1)};

    solution.radiosity = {{1, 2, 3}, {5, 6, 7}, {100, 200, 300}};
    solution.report.iterations = 42;
    solution.report.residual = 0.1;
    solution.report.converged = true;
    solution.report.rays_cast = 1ull << 40;
    solution.report.emitted_power = 1.0 / 3.0;
  }
};

void expect_rgb(const Rgb& got, const Rgb& want, const char* what) {
  EXPECT_DOUBLE_EQ(got.r, want.r) << what;
  EXPECT_DOUBLE_EQ(got.g, want.g) << what;
  EXPECT_DOUBLE_EQ(got.b, want.b) << what;
}

}  // namespace

TEST(ViewerBakedSolution, PointAveragesWithinOneSurface) {
  Fixture f;
  const BakedSolution s = make_baked_solution(f.scene, f.hierarchy, f.solution, {});
  // The lamp's corner (2, 1, 0) lies inside the floor's edge (4,1)-(1,1): inserted there
  // (display_mesh.h) as point 10, with the floor's own value there, 1/3 of the way
  // from (4, 1) to (1, 1): (5, 6, 7) / 3 + (3, 4, 5) * 2 / 3.
  ASSERT_EQ(s.point_radiosity.size(), 11u);
  EXPECT_EQ(s.points[10], (Vec3{2, 1, 0}));
  expect_rgb(s.point_radiosity[10], {11.0 / 3, 14.0 / 3, 17.0 / 3}, "v10");
  // Corners touched by one element keep its value.
  expect_rgb(s.point_radiosity[0], {1, 2, 3}, "v0");
  expect_rgb(s.point_radiosity[5], {1, 2, 3}, "v5");
  expect_rgb(s.point_radiosity[2], {5, 6, 7}, "v2");
  expect_rgb(s.point_radiosity[3], {5, 6, 7}, "v3");
  // The shared edge: both elements span 90 degrees there, so the mean (3, 4, 5) whatever
  // their areas (1 and 3) -- the weighting is by angle (DisplayMesh.AnglesWeighTheAverage).
  expect_rgb(s.point_radiosity[1], {3, 4, 5}, "v1");
  expect_rgb(s.point_radiosity[4], {3, 4, 5}, "v4");
  // The lamp's corner at the same place keeps the lamp's value: no bleeding across surfaces.
  expect_rgb(s.point_radiosity[6], {100, 200, 300}, "v6");
  expect_rgb(s.point_radiosity[8], {100, 200, 300}, "v8");
}

TEST(ViewerBakedSolution, AveragesStayWithinSurfaceEvenIfAVertexWereShared) {
  // Defensive: if meshing ever welded across surfaces, vertex_surface still decides.
  Fixture f;
  f.hierarchy.elements[2].vertices = {4, 7, 8, 9};  // lamp now uses the floor's vertex 4
  const BakedSolution s = make_baked_solution(f.scene, f.hierarchy, f.solution, {});
  expect_rgb(s.point_radiosity[4], {3, 4, 5}, "v4");
  // The lamp got a copy of the point with its own value.
  EXPECT_NE(s.cells[2][0], 4);
  expect_rgb(s.point_radiosity[static_cast<size_t>(s.cells[2][0])], {100, 200, 300}, "lamp's copy");
}

TEST(ViewerBakedSolution, CellsValuesNamesCamerasUnit) {
  Fixture f;
  const BakedSolution s = make_baked_solution(f.scene, f.hierarchy, f.solution, {});
  ASSERT_EQ(s.points.size(), f.hierarchy.vertices.size() + 1);
  EXPECT_TRUE(std::equal(f.hierarchy.vertices.begin(), f.hierarchy.vertices.end(), s.points.begin()));
  ASSERT_EQ(s.cells.size(), 3u);
  EXPECT_EQ(s.cells[0], (std::vector<int>{0, 1, 4, 5}));
  EXPECT_EQ(s.cells[1], (std::vector<int>{1, 2, 3, 10, 4}));  // the lamp's corner inserted
  EXPECT_EQ(s.cells[2], (std::vector<int>{6, 7, 8, 9}));
  expect_rgb(s.cell_radiosity[1], {5, 6, 7}, "B");
  expect_rgb(s.cell_reflectance[0], {0.5, 0.6, 0.7}, "rho");
  expect_rgb(s.cell_reflectance[2], {0.1, 0.1, 0.1}, "rho lamp");
  expect_rgb(s.cell_emission[0], {0, 0, 0}, "E");
  expect_rgb(s.cell_emission[2], {10, 20, 30}, "E lamp");
  EXPECT_EQ(s.cell_surface, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(s.surface_names, (std::vector<std::string>{"floor", "lamp"}));
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].name, "front");
  EXPECT_EQ(s.cameras[0].eye, (Vec3{1, 2, 3}));
  EXPECT_EQ(s.unit, "mm");
  EXPECT_EQ(s.meters_per_unit, 0.001);
}

TEST(ViewerBakedSolution, MetadataHoldsSettingsAndReportAtFullPrecision) {
  Fixture f;
  const BakedSolution s =
      make_baked_solution(f.scene, f.hierarchy, f.solution, {{"patch_size", "0.25"}, {"method", "progressive"}});
  EXPECT_EQ(s.metadata.at("patch_size"), "0.25");
  EXPECT_EQ(s.metadata.at("method"), "progressive");
  EXPECT_EQ(s.metadata.at("scene.source"), "/scenes/room.toml");
  EXPECT_EQ(s.metadata.at("report.iterations"), "42");
  EXPECT_EQ(s.metadata.at("report.converged"), "true");
  EXPECT_EQ(s.metadata.at("report.rays_cast"), "1099511627776");
  EXPECT_EQ(s.metadata.at("report.residual"), "0.10000000000000001");
  EXPECT_EQ(std::stod(s.metadata.at("report.emitted_power")), 1.0 / 3.0);  // exact round trip
  for (const char* key :
       {"report.input_polygons", "report.patches", "report.elements", "report.form_factors_stored",
        "report.form_factor_seconds", "report.solve_seconds", "report.unshot_fraction",
        "report.absorbed_power", "report.tolerance", "report.injected_power",
        "report.escaped_power", "report.residual_seconds"}) {
    EXPECT_EQ(s.metadata.count(key), 1u) << key;
  }
}

TEST(ViewerBakedSolution, RejectsInconsistentInput) {
  Fixture f;
  f.solution.radiosity.pop_back();
  EXPECT_THROW(make_baked_solution(f.scene, f.hierarchy, f.solution, {}), std::invalid_argument);
  Fixture g;
  g.hierarchy.elements[0].material = 7;
  EXPECT_THROW(make_baked_solution(g.scene, g.hierarchy, g.solution, {}), std::invalid_argument);
  Fixture h;
  h.hierarchy.elements[0].vertices[0] = 99;
  EXPECT_THROW(make_baked_solution(h.scene, h.hierarchy, h.solution, {}), std::invalid_argument);
}

// Across surfaces: a second floor group of the same material beside the first (sharing
// the edge x = 4 through vertices of its own) is averaged with it there -- no seam where
// one surface is split into several groups (issue 12: the Cornell ceiling) -- while a wall
// of the same material meeting the floor at that edge (a crease) and the lamp (another
// material) keep their own values.
TEST(ViewerBakedSolution, CoplanarSurfacesOfOneMaterialMeetWithoutASeam) {
  Fixture f;
  f.scene.surfaces.push_back({"floor_b"});
  f.scene.surfaces.push_back({"wall"});
  auto& v = f.hierarchy.vertices;
  v.insert(v.end(), {{4, 0, 0}, {6, 0, 0}, {6, 1, 0}, {4, 1, 0}});  // 10..13: floor_b
  v.insert(v.end(), {{4, 0, 0}, {4, 1, 0}, {4, 1, 1}, {4, 0, 1}});  // 14..17: wall
  f.hierarchy.vertex_surface.insert(f.hierarchy.vertex_surface.end(), {2, 2, 2, 2, 3, 3, 3, 3});
  f.hierarchy.elements.push_back(quad({10, 11, 12, 13}, 2.0, 2, 0));
  meshing::Element wall = quad({14, 15, 16, 17}, 1.0, 3, 0);
  wall.normal = {-1, 0, 0};
  f.hierarchy.elements.push_back(wall);
  f.solution.radiosity.push_back({11, 12, 13});
  f.solution.radiosity.push_back({50, 50, 50});
  const BakedSolution s = make_baked_solution(f.scene, f.hierarchy, f.solution, {});
  // x = 4: (B_b + B_floor_b) / 2 on both sides (90 degrees each).
  const Rgb edge{8, 9, 10};
  expect_rgb(s.point_radiosity[2], edge, "floor at x = 4");
  expect_rgb(s.point_radiosity[10], edge, "floor_b at x = 4");
  expect_rgb(s.point_radiosity[3], edge, "floor at (4, 1)");
  expect_rgb(s.point_radiosity[13], edge, "floor_b at (4, 1)");
  expect_rgb(s.point_radiosity[11], {11, 12, 13}, "floor_b's far corner");
  // The crease and the other material stay sharp.
  expect_rgb(s.point_radiosity[14], {50, 50, 50}, "wall");
  expect_rgb(s.point_radiosity[6], {100, 200, 300}, "lamp");
}
