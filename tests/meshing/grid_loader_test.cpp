// `[scene] quantities` and `[[grid]]` in a .toml scene: both grid forms, the cell-centre
// layout, and every error with its file:line.
#include <gtest/gtest.h>

#include <cmath>

#include "meshing_test_util.h"
#include "rad/meshing/grid.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using test::ScratchDir;

const char* kBoxObj =
    "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\n"
    "g floor\nf 1 4 3 2\n"
    "g wall\nf 1 2 6 5\n";

class MeshingGrid : public ::testing::Test {
 protected:
  void SetUp() override { dir_.write("box.obj", kBoxObj); }
  /// A valid mesh section (lines 1-2) followed by `rest`, which starts on line 3.
  fs::path with_mesh(const std::string& rest) { return dir_.write("s.toml", "[[mesh]]\nfile = \"box.obj\"\n" + rest); }
  ScratchDir dir_;
};

TEST_F(MeshingGrid, QuantitiesDefaultAndPhotometric) {
  EXPECT_EQ(load_scene(with_mesh("")).quantities, core::QuantitySystem::radiometric);
  EXPECT_EQ(load_scene(with_mesh("[scene]\nquantities = \"photometric\"\n")).quantities,
            core::QuantitySystem::photometric);
  EXPECT_EQ(load_scene(with_mesh("[scene]\nquantities = \"radiometric\"\n")).quantities,
            core::QuantitySystem::radiometric);
  const fs::path p = with_mesh("[scene]\nquantities = \"lumens\"\n");
  expect_input_error([&] { load_scene(p); }, p, 4, "unknown quantities 'lumens' (expected radiometric or photometric)");
  const fs::path q = with_mesh("[scene]\nquantity = \"photometric\"\n");
  expect_input_error([&] { load_scene(q); }, q, 4, "unknown key 'quantity' in [scene]");
}

TEST_F(MeshingGrid, HorizontalRectangleAtCellCentres) {
  // 4 x 5 at 0.5 spacing: 8 columns x 10 rows, the first point half a cell in from the
  // corner (1, 0.75, 2), the last half a cell in from the far corner (5, 0.75, 7).
  const Scene s = load_scene(with_mesh("[[grid]]\nname = \"desk\"\nsize = [4, 5]\nheight = 0.75\n"
                                       "origin = [1, 2]\nspacing = 0.5\n"));
  ASSERT_EQ(s.grids.size(), 1u);
  const CalculationGrid& g = s.grids[0];
  EXPECT_EQ(g.name, "desk");
  EXPECT_EQ(g.columns, 8);
  EXPECT_EQ(g.rows, 10);
  EXPECT_EQ(g.line, 3);
  ASSERT_EQ(g.positions.size(), 80u);
  ASSERT_EQ(g.normals.size(), 80u);
  const Vec3 first = g.positions.front(), second = g.positions[1], last = g.positions.back();
  EXPECT_NEAR(first.x, 1.25, 1e-12);
  EXPECT_NEAR(first.y, 0.75, 1e-12);
  EXPECT_NEAR(first.z, 2.25, 1e-12);
  EXPECT_NEAR(second.x, 1.75, 1e-12);  // row-major: the next point along u (x)
  EXPECT_NEAR(second.z, 2.25, 1e-12);
  EXPECT_NEAR(last.x, 4.75, 1e-12);
  EXPECT_NEAR(last.z, 6.75, 1e-12);
  EXPECT_EQ(g.normals[17], (Vec3{0, 1, 0}));  // the up axis by default
}

TEST_F(MeshingGrid, GeneralRectangleWithNormal) {
  // A wall grid: u along x (3 m), v up (2 m), spacing 0.8 -> ceil(3.75) = 4 x ceil(2.5) = 3
  // cells of 0.75 x 0.6667; the normal as given, normalised.
  const Scene s = load_scene(with_mesh("[[grid]]\nname = \"wall-1\"\norigin = [0, 0, 0.5]\nu = [3, 0, 0]\n"
                                       "v = [0, 2, 0]\nspacing = 0.8\nnormal = [0, 0, 2]\n"));
  ASSERT_EQ(s.grids.size(), 1u);
  const CalculationGrid& g = s.grids[0];
  EXPECT_EQ(g.columns, 4);
  EXPECT_EQ(g.rows, 3);
  EXPECT_NEAR(g.positions[0].x, 0.375, 1e-12);
  EXPECT_NEAR(g.positions[0].y, 1.0 / 3, 1e-12);
  EXPECT_NEAR(g.positions[0].z, 0.5, 1e-12);
  EXPECT_EQ(g.normals[0], (Vec3{0, 0, 1}));
  // An exact multiple: 4 m at 0.5 m is 8 cells, not 9 (no rounding up of 8.0000000001).
  EXPECT_EQ(make_rectangle_grid("g", {0, 0, 0}, {4, 0, 0}, {0, 0, 0.3}, 0.5, {0, 1, 0}).columns, 8);
  EXPECT_EQ(make_rectangle_grid("g", {0, 0, 0}, {0.1, 0, 0}, {0, 0, 0.1}, 0.5, {0, 1, 0}).positions.size(), 1u);
}

TEST_F(MeshingGrid, PointFile) {
  dir_.write("pts.csv", "x,y,z,nx,ny,nz\n0.5,0,0.5,0,2,0\n# a comment\n0.25,0.5,0.1,0,0,1\n");
  const Scene s = load_scene(with_mesh("[[grid]]\nname = \"probes\"\npoints = \"pts.csv\"\n"));
  ASSERT_EQ(s.grids.size(), 1u);
  const CalculationGrid& g = s.grids[0];
  EXPECT_EQ(g.columns, 0);
  EXPECT_EQ(g.rows, 0);
  ASSERT_EQ(g.positions.size(), 2u);
  EXPECT_EQ(g.positions[1], (Vec3{0.25, 0.5, 0.1}));
  EXPECT_EQ(g.normals[0], (Vec3{0, 1, 0}));  // normalised
  // Its errors are the point file's, with its line.
  const fs::path bad = dir_.write("bad.csv", "0,0,0,0,1,0\n0,0,nan,0,1,0\n");
  const fs::path p = with_mesh("[[grid]]\nname = \"probes\"\npoints = \"bad.csv\"\n");
  expect_input_error([&] { load_scene(p); }, bad, 2, "");
}

// tests/data/meshing/all_keys.toml holds every key of docs/scene-format.md, these too.
TEST_F(MeshingGrid, EveryKeyOfTheFormat) {
  const Scene s = load_scene(test::data_dir() / "all_keys.toml");
  EXPECT_EQ(s.quantities, core::QuantitySystem::photometric);
  ASSERT_EQ(s.grids.size(), 3u);
  EXPECT_EQ(s.grids[0].name, "desk");
  EXPECT_EQ(s.grids[0].columns, 4);  // 1 / 0.25
  EXPECT_EQ(s.grids[0].rows, 2);     // 0.5 / 0.25
  EXPECT_NEAR(s.grids[0].positions[0].x, 0.375, 1e-12);
  EXPECT_NEAR(s.grids[0].positions[0].y, 0.75, 1e-12);
  EXPECT_NEAR(s.grids[0].positions[0].z, 0.625, 1e-12);
  EXPECT_EQ(s.grids[1].name, "wall");
  EXPECT_EQ(s.grids[1].positions.size(), 4u);
  EXPECT_EQ(s.grids[2].name, "probes");
  ASSERT_EQ(s.grids[2].positions.size(), 2u);
  EXPECT_EQ(s.grids[2].normals[1], (Vec3{0, 0, 1}));
}

TEST_F(MeshingGrid, Errors) {
  struct Case {
    std::string toml;
    int line;
    std::string message;
  };
  const Case cases[] = {
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = 1\nspacing = 0\n", 7, "'spacing' must be > 0"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = 1\nspacing = -0.5\n", 7, "'spacing' must be > 0"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = nan\nspacing = 1\n", 6, "'height' must be finite"},
      {"[[grid]]\nname = \"a\"\nsize = [0, 5]\nheight = 1\nspacing = 1\n", 5, "'size' must be two numbers > 0"},
      {"[[grid]]\nname = \"a\"\norigin = [0, 0, 0]\nu = [1, 0, 0]\nv = [2, 0, 0]\nspacing = 1\n", 3,
       "zero size (its edges are parallel)"},
      {"[[grid]]\nname = \"a\"\norigin = [0, 0, 0]\nu = [0, 0, 0]\nv = [2, 0, 0]\nspacing = 1\n", 3, "zero size"},
      {"[[grid]]\nname = \"a\"\nsize = [1000, 1000]\nheight = 1\nspacing = 0.5\n", 3,
       "2000 x 2000 points at spacing 0.5 is more than the 1000000"},
      {"[[grid]]\nsize = [4, 5]\nheight = 1\nspacing = 1\n", 3, "[[grid]] needs 'name'"},
      {"[[grid]]\nname = \"a b\"\nsize = [4, 5]\nheight = 1\nspacing = 1\n", 4, "grid name 'a b' must be"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = 1\nspacing = 1\n[[grid]]\nname = \"a\"\nsize = [1, 1]\n"
       "height = 1\nspacing = 1\n",
       9, "grid name 'a' is already used at line 3"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nspacing = 1\n", 5, "needs 'height'"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = 1\n", 3, "needs 'spacing'"},
      {"[[grid]]\nname = \"a\"\nsize = [4, 5]\nheight = 1\nspacing = 1\nspacng = 1\n", 8, "unknown key 'spacng' in [[grid]]"},
      {"[[grid]]\nname = \"a\"\npoints = \"p.csv\"\nspacing = 1\n", 6, "'spacing' does not go with 'points'"},
      {"[[grid]]\nname = \"a\"\norigin = [0, 0, 0]\nu = [1, 0, 0]\nspacing = 1\n", 3, "needs 'origin', 'u' and 'v'"},
      {"[[grid]]\nname = \"a\"\norigin = [0, 0, 0]\nu = [1, 0, 0]\nv = [0, 0, 1]\nspacing = 1\nnormal = [0, 0, 0]\n",
       3, "the normal is zero"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.toml);
    const fs::path p = with_mesh(c.toml);
    expect_input_error([&] { load_scene(p); }, p, c.line, c.message);
  }
  const fs::path p = dir_.write("t.toml", "grid = 3\n[[mesh]]\nfile = \"box.obj\"\n");
  expect_input_error([&] { load_scene(p); }, p, 1, "'grid' must be written as [[grid]]");
}

}  // namespace
}  // namespace rad::meshing
