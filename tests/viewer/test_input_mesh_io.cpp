// The user's input mesh in the .vtp (BakedSolution::input_*): written as field data with
// offsets and a cell data array `input_polygon`, read back exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "rad/meshing/input_error.h"
#include "rad/viewer/baked_solution.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;

namespace {

BakedSolution with_input_mesh() {
  BakedSolution s = test::square_solution(1, [](double x, double) { return Rgb{x + 1, 0, 0}; },
                                          {1, 1, 1});
  s.cells = {{0, 1, 2}, {0, 2, 3}};
  s.cell_radiosity = {{1, 1, 1}, {2, 2, 2}};
  s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}};
  s.cell_surface = {0, 1};
  s.surface_names = {"a", "b"};
  // Values that fail any float truncation; a triangle and a pentagon, not sharing points.
  s.input_points = {{1.0 / 3, 0, -1e-300}, {1e300, 2, 3}, {0.1, 0.2, 0.3},
                    {4, 5, 6}, {7, 8, 9}, {std::nextafter(1.0, 2.0), 0, 0}, {-1, -2, -3}, {0, 0, 1}};
  s.input_polygons = {{0, 1, 2}, {3, 4, 5, 6, 7}};
  s.input_polygon_surface = {1, 0};
  s.input_polygon_material = {7, 3};
  s.cell_input_polygon = {1, 0};
  return s;
}

void expect_input_error(const std::filesystem::path& path, const std::string& what) {
  try {
    read_solution(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const meshing::InputError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(ViewerInputMeshIo, RoundTripIsExact) {
  TempDir dir;
  const BakedSolution s = with_input_mesh();
  write_solution(s, dir / "s.vtp");
  const BakedSolution r = read_solution(dir / "s.vtp");
  EXPECT_EQ(r.input_points, s.input_points);
  EXPECT_EQ(r.input_polygons, s.input_polygons);
  EXPECT_EQ(r.input_polygon_surface, s.input_polygon_surface);
  EXPECT_EQ(r.input_polygon_material, s.input_polygon_material);
  EXPECT_EQ(r.cell_input_polygon, s.cell_input_polygon);
  EXPECT_EQ(r.cells, s.cells);
  EXPECT_EQ(r.surface_names, s.surface_names);
}

TEST(ViewerInputMeshIo, AVtpWithoutItReadsWithItEmpty) {
  TempDir dir;
  BakedSolution s = with_input_mesh();
  s.input_points.clear();
  s.input_polygons.clear();
  s.input_polygon_surface.clear();
  s.input_polygon_material.clear();
  s.cell_input_polygon.clear();
  write_solution(s, dir / "s.vtp");
  EXPECT_EQ(test::slurp(dir / "s.vtp").find("input_"), std::string::npos);
  const BakedSolution r = read_solution(dir / "s.vtp");
  EXPECT_TRUE(r.input_points.empty());
  EXPECT_TRUE(r.input_polygons.empty());
  EXPECT_TRUE(r.input_polygon_surface.empty());
  EXPECT_TRUE(r.input_polygon_material.empty());
  EXPECT_TRUE(r.cell_input_polygon.empty());
  EXPECT_EQ(r.cells.size(), 2u);
}

TEST(ViewerInputMeshIo, InconsistentInputMeshIsRefusedOnWrite) {
  TempDir dir;
  BakedSolution s = with_input_mesh();
  s.cell_input_polygon = {0, 2};  // polygon 2 does not exist
  EXPECT_THROW(write_solution(s, dir / "a.vtp"), std::runtime_error);
  s = with_input_mesh();
  s.input_polygons[1].push_back(8);  // point 8 does not exist
  EXPECT_THROW(write_solution(s, dir / "b.vtp"), std::runtime_error);
  s = with_input_mesh();
  s.input_polygon_material.pop_back();
  EXPECT_THROW(write_solution(s, dir / "c.vtp"), std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ViewerInputMeshIo, DamagedInputMeshIsAnInputErrorNamingTheArray) {
  TempDir dir;
  // A foreign file with the arrays in text form; the bad one has a point index out of range.
  const std::string head = R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PolyData>
    <FieldData>
      <DataArray type="Float64" Name="input_points" NumberOfComponents="3" NumberOfTuples="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray>
      <DataArray type="Int64" Name="input_polygon_offsets" NumberOfTuples="2" format="ascii">0 3</DataArray>
      <DataArray type="Int32" Name="input_polygon_connectivity" NumberOfTuples="3" format="ascii">0 1 )";
  const std::string tail = R"(</DataArray>
      <DataArray type="Int32" Name="input_polygon_surface" NumberOfTuples="1" format="ascii">0</DataArray>
      <DataArray type="Int32" Name="input_polygon_material" NumberOfTuples="1" format="ascii">0</DataArray>
    </FieldData>
    <Piece NumberOfPoints="3" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="1">
      <PointData><DataArray type="Float32" Name="radiosity" NumberOfComponents="3" format="ascii">1 2 3 4 5 6 7 8 9</DataArray></PointData>
      <CellData><DataArray type="Float64" Name="radiosity" NumberOfComponents="3" format="ascii">1 2 3</DataArray>
        <DataArray type="Int32" Name="input_polygon" format="ascii">0</DataArray></CellData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray>
      </Points>
      <Polys>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">3</DataArray>
      </Polys>
    </Piece>
  </PolyData>
</VTKFile>
)";
  test::spit(dir / "good.vtp", head + "2" + tail);
  const BakedSolution good = read_solution(dir / "good.vtp");
  EXPECT_EQ(good.input_polygons, (std::vector<std::vector<int>>{{0, 1, 2}}));
  EXPECT_EQ(good.cell_input_polygon, std::vector<int>{0});
  test::spit(dir / "bad.vtp", head + "3" + tail);
  expect_input_error(dir / "bad.vtp", "'input_polygon_connectivity' value 2");
}
