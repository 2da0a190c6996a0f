// The conforming display mesh (issue 12, item 3): welded points, T-junctions resolved,
// one value per vertex and shading class. Hand-built cells with values chosen so that
// every expected vertex value is a small exact fraction.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "display_mesh.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/baked_solution.h"

using namespace rad;
using rad::io::detail::conforming_display_mesh;
using rad::io::detail::DisplayCell;
using rad::io::detail::DisplayMesh;
using meshing::Rgb;
using meshing::Vec3;

namespace {

DisplayCell cell(std::vector<int> v, double value, Vec3 normal, int surface, int material = 0) {
  return {std::move(v), Rgb{value, value, value}, normal, surface, material};
}

// The display point of `cell` at position p (the one its outline uses there).
int corner_at(const DisplayMesh& m, int c, Vec3 p) {
  for (int v : m.cells[static_cast<size_t>(c)])
    if (length(m.points[static_cast<size_t>(v)] - p) < 1e-12) return v;
  return -1;
}

double value_at(const DisplayMesh& m, int c, Vec3 p) {
  const int v = corner_at(m, c, p);
  EXPECT_GE(v, 0) << "cell " << c << " has no corner at " << p.x << " " << p.y << " " << p.z;
  return v < 0 ? -1 : m.point_value[static_cast<size_t>(v)].r;
}

}  // namespace

// Two coplanar surfaces of one material meet along x = 1, the left one cell tall, the
// right one split at y = 1: the right's point (1, 1) lies inside the left's edge (a
// T-junction). It is inserted into the left cell, and both sides carry one value at every
// point of the common edge: no crack, no seam.
TEST(DisplayMesh, TJunctionBetweenCoplanarSurfacesIsResolvedWithoutASeam) {
  const Vec3 up{0, 0, 1};
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0},             // left, surface 0
                                 {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {2, 2, 0}, {1, 2, 0}};  // right, 1
  const std::vector<DisplayCell> cells = {cell({0, 1, 2, 3}, 8, up, 0), cell({4, 5, 6, 7}, 2, up, 1),
                                          cell({7, 6, 8, 9}, 5, up, 1)};
  const DisplayMesh m = conforming_display_mesh(pts, {0, 0, 0, 0, 1, 1, 1, 1, 1, 1}, cells);
  EXPECT_EQ(m.inserted_corners, 1);
  ASSERT_EQ(m.cells[0].size(), 5u);
  EXPECT_EQ(m.cells[1].size(), 4u);
  EXPECT_EQ(m.cells[2].size(), 4u);
  // The inserted corner sits between (1,0) and (1,2), in order, through the right's point.
  EXPECT_EQ(m.cells[0][2], 7);
  // (1, 1): all three cells, by the angle each spans there: the left 180 degrees (the
  // corner is inside its edge), the right two 90 each: (180*8 + 90*2 + 90*5) / 360.
  EXPECT_DOUBLE_EQ(value_at(m, 0, {1, 1, 0}), 23.0 / 4);
  EXPECT_DOUBLE_EQ(value_at(m, 1, {1, 1, 0}), 23.0 / 4);
  // (1, 0): left and lower right, 90 degrees each, (8 + 2) / 2, on both sides; (1, 2) likewise.
  EXPECT_DOUBLE_EQ(value_at(m, 0, {1, 0, 0}), 5.0);
  EXPECT_DOUBLE_EQ(value_at(m, 1, {1, 0, 0}), 5.0);
  EXPECT_DOUBLE_EQ(value_at(m, 0, {1, 2, 0}), 6.5);
  EXPECT_DOUBLE_EQ(value_at(m, 2, {1, 2, 0}), 6.5);
  // Corners away from the seam keep their own cell's value.
  EXPECT_DOUBLE_EQ(value_at(m, 0, {0, 0, 0}), 8.0);
  EXPECT_DOUBLE_EQ(value_at(m, 1, {2, 0, 0}), 2.0);
  // No point moved, none added (the inserted corner reuses the right's point).
  ASSERT_EQ(m.points.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(m.points[i], pts[i]);
}

// A floor meets a wall along y = 0 (a crease): the wall's lattice point (0.5, 0, 0) lies
// inside the floor's edge. It is inserted for the crack, but with the floor's own value
// there (linear along the edge between its ends), so the floor's colours do not change,
// and the wall keeps its own value at the same place.
TEST(DisplayMesh, CornerInsertedAcrossACreaseKeepsTheCellsColour) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0},  // floor
                                 {0, 0, 0}, {0, 0, 1}, {0.5, 0, 1}, {0.5, 0, 0}, {2, 0, 1}, {2, 0, 0}};  // wall
  const Vec3 up{0, 0, 1}, fwd{0, 1, 0};
  const std::vector<DisplayCell> cells = {cell({0, 1, 2, 3}, 4, up, 0), cell({1, 4, 5, 2}, 8, up, 0),
                                          cell({6, 9, 8, 7}, 30, fwd, 1), cell({9, 11, 10, 8}, 50, fwd, 1)};
  const DisplayMesh m = conforming_display_mesh(pts, {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1}, cells);
  // Both ways: the wall's point into the floor's edge, the floor's (1, 0, 0) into the wall's.
  EXPECT_EQ(m.inserted_corners, 2);
  ASSERT_EQ(m.cells[0].size(), 5u);
  ASSERT_EQ(m.cells[3].size(), 5u);
  // Floor at (0,0): 4; at (1,0): (4 + 8) / 2 = 6; so halfway along the edge: 5.
  EXPECT_DOUBLE_EQ(value_at(m, 0, {0, 0, 0}), 4.0);
  EXPECT_DOUBLE_EQ(value_at(m, 0, {1, 0, 0}), 6.0);
  EXPECT_DOUBLE_EQ(value_at(m, 0, {0.5, 0, 0}), 5.0);
  EXPECT_DOUBLE_EQ(value_at(m, 2, {0.5, 0, 0}), 40.0);
  EXPECT_NE(corner_at(m, 0, {0.5, 0, 0}), corner_at(m, 2, {0.5, 0, 0}));
  // The wall at (1, 0, 0): a third of the way from its (0.5, 0, 0) (40) to (2, 0, 0) (50).
  EXPECT_DOUBLE_EQ(value_at(m, 3, {1, 0, 0}), 40 + 10.0 / 3);
  EXPECT_DOUBLE_EQ(value_at(m, 1, {1, 0, 0}), 6.0);
  EXPECT_EQ(m.points.size(), pts.size() + 2);  // the floor's point at (0.5, 0, 0), the wall's at (1, 0, 0)
}

// Inside one surface, a vertex is shared across a shallow fold (smooth, like a tessellated
// curve) but not across a crease sharper than kCreaseAngleDeg; across surfaces only
// coplanar cells of one material are joined.
TEST(DisplayMesh, CreasesAndColourBoundariesStaySharp) {
  for (double fold_deg : {10.0, 45.0, 90.0}) {
    const double a = fold_deg * 3.14159265358979323846 / 180;
    // Cell 0 in z = 0; cell 1 folded up about the x axis by `fold_deg`, sharing edge y = 0.
    const Vec3 n1{0, std::sin(a), std::cos(a)};
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {0, -std::cos(a), std::sin(a)}, {1, -std::cos(a), std::sin(a)}};
    const std::vector<DisplayCell> cells = {cell({0, 1, 2, 3}, 2, {0, 0, 1}, 0), cell({4, 5, 1, 0}, 6, n1, 0)};
    const DisplayMesh m = conforming_display_mesh(pts, {}, cells);
    const bool smooth = fold_deg < viewer::detail::kCreaseAngleDeg;
    EXPECT_DOUBLE_EQ(value_at(m, 0, {0, 0, 0}), smooth ? 4.0 : 2.0) << fold_deg;
    EXPECT_DOUBLE_EQ(value_at(m, 1, {0, 0, 0}), smooth ? 4.0 : 6.0) << fold_deg;
    EXPECT_EQ(m.points.size(), smooth ? 6u : 8u) << fold_deg;  // a crease splits both shared points
  }
  // Two coplanar surfaces sharing an edge: joined for one material, not for two.
  for (int material_b : {0, 1}) {
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
    const std::vector<DisplayCell> cells = {cell({0, 1, 2, 3}, 2, {0, 0, 1}, 0),
                                            cell({4, 5, 6, 7}, 6, {0, 0, 1}, 1, material_b)};
    const DisplayMesh m = conforming_display_mesh(pts, {0, 0, 0, 0, 1, 1, 1, 1}, cells);
    EXPECT_DOUBLE_EQ(value_at(m, 0, {1, 0, 0}), material_b == 0 ? 4.0 : 2.0);
    EXPECT_DOUBLE_EQ(value_at(m, 1, {1, 0, 0}), material_b == 0 ? 4.0 : 6.0);
  }
}

// A point's value is the mean of its cells' values weighted by the angle each spans there
// (not by their areas): 45 degrees of a small triangle, 90 of a larger one.
TEST(DisplayMesh, AnglesWeighTheAverage) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-2, 2, 0}};
  const std::vector<DisplayCell> cells = {cell({0, 1, 2}, 2, {0, 0, 1}, 0), cell({0, 2, 3}, 8, {0, 0, 1}, 0)};
  const DisplayMesh m = conforming_display_mesh(pts, {}, cells);
  EXPECT_NEAR(m.point_value[0].r, (45 * 2 + 90 * 8) / 135.0, 1e-14);  // 6; by area it would be 6.8
  EXPECT_DOUBLE_EQ(m.point_value[1].r, 2.0);
}

// Points a rounding error apart (OBJ groups written with a few digits, lattice points
// computed from different corners) are one point: moved onto one position, values joined.
// Points further apart than the tolerance stay where they are.
TEST(DisplayMesh, NearlyCoincidentPointsAreWelded) {
  for (double gap : {1e-12, 1e-9, 1e-5}) {
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {1 + gap, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1 + gap, 1, 0}};
    const std::vector<DisplayCell> cells = {cell({0, 1, 2, 3}, 2, {0, 0, 1}, 0), cell({4, 5, 6, 7}, 6, {0, 0, 1}, 1)};
    const DisplayMesh m = conforming_display_mesh(pts, {0, 0, 0, 0, 1, 1, 1, 1}, cells);
    const bool welded = gap < 1e-7 * std::sqrt(5.0);  // the tolerance: 1e-7 of the diagonal
    EXPECT_EQ(m.points[4] == m.points[1], welded) << gap;
    EXPECT_DOUBLE_EQ(m.point_value[4].r, welded ? 4.0 : 6.0) << gap;
    EXPECT_DOUBLE_EQ(m.point_value[1].r, welded ? 4.0 : 2.0) << gap;
  }
}

// The bundled Cornell box, baked coarsely: the display mesh is conforming. Every edge
// between two cells is used by exactly those two (no T-junction is left: an edge through a
// point of another cell would be used once), so the only edges used once are the box's
// open front, and every point the ceiling's four groups share has one value on all sides.
TEST(DisplayMesh, CornellBoxIsConformingAndItsCeilingSeamless) {
  meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
  meshing::MeshingOptions opt;
  opt.patch_size = 140;
  opt.element_size = 35;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  const solver::Solution sol = solver::solve(scene, h, solver::SolverSettings{});
  const viewer::BakedSolution s = viewer::make_baked_solution(scene, h, sol, {});
  using Key = std::tuple<double, double, double, double, double, double>;
  std::map<Key, int> uses;
  for (const auto& c : s.cells)
    for (size_t i = 0; i < c.size(); ++i) {
      Vec3 a = s.points[static_cast<size_t>(c[i])], b = s.points[static_cast<size_t>(c[(i + 1) % c.size()])];
      if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) std::swap(a, b);
      ++uses[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  int open = 0, bad = 0;
  for (const auto& [k, n] : uses) {
    // The open front is z = 0 in the box's coordinates (its camera looks along +z from z < 0).
    const bool front = std::get<2>(k) == 0 && std::get<5>(k) == 0;
    if (n == 2) continue;
    if (n == 1 && front) {
      ++open;
      continue;
    }
    ++bad;
    if (bad <= 5)
      ADD_FAILURE() << "edge used " << n << " times: (" << std::get<0>(k) << ", " << std::get<1>(k) << ", "
                    << std::get<2>(k) << ") - (" << std::get<3>(k) << ", " << std::get<4>(k) << ", "
                    << std::get<5>(k) << ")";
  }
  EXPECT_GT(open, 0);
  EXPECT_EQ(bad, 0);

  std::map<std::tuple<double, double, double>, std::vector<double>> ceiling_values;
  for (size_t c = 0; c < s.cells.size(); ++c) {
    if (s.surface_names[static_cast<size_t>(s.cell_surface[c])].rfind("ceiling_", 0) != 0) continue;
    for (int v : s.cells[c]) {
      const Vec3& p = s.points[static_cast<size_t>(v)];
      ceiling_values[{p.x, p.y, p.z}].push_back(s.point_radiosity[static_cast<size_t>(v)].r);
    }
  }
  int shared = 0;
  for (const auto& [p, vals] : ceiling_values) {
    for (double v : vals) EXPECT_EQ(v, vals.front());
    shared += vals.size() > 1;
  }
  EXPECT_GT(shared, 20);
}
