#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkInformationStringKey.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkType.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "rad/meshing/input_error.h"
#include "rad/viewer/baked_solution.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;

namespace {

BakedSolution sample() {
  BakedSolution s;
  // Values chosen to fail any float or text truncation on the way.
  s.points = {{0.1, 0.2, 0.3}, {1.0 / 3, 0, -1e-300}, {1e300, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  s.cells = {{0, 1, 2}, {1, 3, 4, 2}};
  s.cell_radiosity = {{1.0 / 7, 2, 3}, {4, 5, std::nextafter(6.0, 7.0)}};
  s.cell_reflectance = {{0.5, 0.25, 0.125}, {0.9, 0.8, 0.7}};
  s.cell_emission = {{0, 0, 0}, {3.14159, 0, 1e-20}};
  s.cell_surface = {1, 0};
  s.point_radiosity = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {0.1, 0.2, 0.3}, {1e-9, 0, 1e9}};
  s.surface_names = {"floor", "left wall (red) ü"};
  meshing::Camera a;
  a.name = "front";
  a.eye = {278, 273, -800};
  a.look_at = {278, 273, 0};
  a.up = {0, 1, 0};
  a.fov_deg = 39.3077;
  meshing::Camera b;
  b.name = "top view";
  b.eye = {0.1, 0.2, 0.3};
  b.look_at = {1, 1, 1};
  b.up = {0, 0, 1};
  b.fov_deg = 1.0 / 3;
  s.cameras = {a, b};
  s.unit = "mm";
  s.meters_per_unit = 0.001;
  s.metadata = {{"report.residual", "0.10000000000000001"},
                {"scene.source", "/a b/c.toml"},
                {"empty", ""},
                {"multi", "line one\nline two"},
                {"odd \"key\" <&> 'x'\tnew\nline ü", "value \"quoted\" <&>"}};
  return s;
}

void expect_same(const BakedSolution& a, const BakedSolution& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.cells, b.cells);
  auto same_rgb = [](const std::vector<Rgb>& x, const std::vector<Rgb>& y, const char* what) {
    ASSERT_EQ(x.size(), y.size()) << what;
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].r, y[i].r) << what << "[" << i << "]";
      EXPECT_EQ(x[i].g, y[i].g) << what << "[" << i << "]";
      EXPECT_EQ(x[i].b, y[i].b) << what << "[" << i << "]";
    }
  };
  same_rgb(a.cell_radiosity, b.cell_radiosity, "cell_radiosity");
  same_rgb(a.cell_reflectance, b.cell_reflectance, "cell_reflectance");
  same_rgb(a.cell_emission, b.cell_emission, "cell_emission");
  same_rgb(a.point_radiosity, b.point_radiosity, "point_radiosity");
  EXPECT_EQ(a.cell_surface, b.cell_surface);
  EXPECT_EQ(a.surface_names, b.surface_names);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    EXPECT_EQ(a.cameras[i].name, b.cameras[i].name);
    EXPECT_EQ(a.cameras[i].eye, b.cameras[i].eye);
    EXPECT_EQ(a.cameras[i].look_at, b.cameras[i].look_at);
    EXPECT_EQ(a.cameras[i].up, b.cameras[i].up);
    EXPECT_EQ(a.cameras[i].fov_deg, b.cameras[i].fov_deg);
  }
  EXPECT_EQ(a.unit, b.unit);
  EXPECT_EQ(a.meters_per_unit, b.meters_per_unit);
  EXPECT_EQ(a.metadata, b.metadata);
}

// A minimal ASCII VTK XML PolyData file: one triangle and the given cell/point data.
std::string vtp_text(const std::string& cell_data, const std::string& point_data) {
  return R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PolyData>
    <Piece NumberOfPoints="3" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="1">
      <PointData>)" + point_data + R"(</PointData>
      <CellData>)" + cell_data + R"(</CellData>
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
}

const std::string kCellRadiosity =
    R"(<DataArray type="Float64" Name="radiosity" NumberOfComponents="3" format="ascii">1 2 3</DataArray>)";
const std::string kPointRadiosity =
    R"(<DataArray type="Float32" Name="radiosity" NumberOfComponents="3" format="ascii">1 2 3 4 5 6 7 8 9</DataArray>)";

// Expects read_solution(path) to throw InputError naming the file and containing `what`.
void expect_input_error(const std::filesystem::path& path, const std::string& what) {
  try {
    read_solution(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const meshing::InputError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": ", 0), 0u) << e.what();
  }
}

}  // namespace

TEST(ViewerSolutionIo, RoundTripIsExact) {
  TempDir dir;
  const BakedSolution s = sample();
  write_solution(s, dir / "s.vtp");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"s.vtp"});  // no temporary left over
  expect_same(s, read_solution(dir / "s.vtp"));
}

TEST(ViewerSolutionIo, RoundTripWithoutCamerasMetadataOrCells) {
  TempDir dir;
  BakedSolution s;
  s.points = {{0, 0, 0}};
  s.point_radiosity = {{1, 1, 1}};
  s.unit = "m";
  write_solution(s, dir / "empty.vtp");
  expect_same(s, read_solution(dir / "empty.vtp"));
}

TEST(ViewerSolutionIo, WriteReplacesAnExistingFileAndIsViewableAsVtkXml) {
  TempDir dir;
  test::spit(dir / "s.vtp", "old");
  write_solution(sample(), dir / "s.vtp");
  const std::string text = test::slurp(dir / "s.vtp");
  EXPECT_NE(text.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_NE(text.find("vtkZLibDataCompressor"), std::string::npos);
  EXPECT_NE(text.find("Name=\"meta:report.residual\""), std::string::npos);
}

TEST(ViewerSolutionIo, WriteErrors) {
  TempDir dir;
  EXPECT_THROW(write_solution(sample(), dir / "no" / "such" / "s.vtp"), std::runtime_error);
  BakedSolution bad = sample();
  bad.cell_radiosity.pop_back();
  EXPECT_THROW(write_solution(bad, dir / "bad.vtp"), std::runtime_error);
  bad = sample();
  bad.metadata["bell\a"] = "x";  // XML cannot hold a control character
  EXPECT_THROW(write_solution(bad, dir / "bad.vtp"), std::runtime_error);
  bad = sample();
  bad.surface_names[0] += std::string(1, '\0');
  EXPECT_THROW(write_solution(bad, dir / "bad.vtp"), std::runtime_error);
  bad = sample();
  bad.cells[0][1] = 17;
  EXPECT_THROW(write_solution(bad, dir / "bad.vtp"), std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ViewerSolutionIo, MissingFile) {
  TempDir dir;
  expect_input_error(dir / "nope.vtp", "cannot open file");
  expect_input_error(dir.path(), "cannot open file");  // a folder is not a file
}

TEST(ViewerSolutionIo, NotAVtkFile) {
  TempDir dir;
  test::spit(dir / "text.vtp", "this is not VTK\n");
  expect_input_error(dir / "text.vtp", "VTK XML PolyData");
  test::spit(dir / "empty.vtp", "");
  expect_input_error(dir / "empty.vtp", "VTK XML PolyData");
  // Another kind of VTK XML file is not a baked solution either.
  test::spit(dir / "image.vtp",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\"><ImageData "
             "WholeExtent=\"0 0 0 0 0 0\"></ImageData></VTKFile>\n");
  expect_input_error(dir / "image.vtp", "VTK XML PolyData");
}

TEST(ViewerSolutionIo, TruncatedFile) {
  TempDir dir;
  write_solution(sample(), dir / "s.vtp");
  const std::string full = test::slurp(dir / "s.vtp");
  test::spit(dir / "cut.vtp", full.substr(0, full.size() / 2));
  EXPECT_THROW(read_solution(dir / "cut.vtp"), meshing::InputError);
  // Intact XML, damaged compressed data: zlib notices, and so must we.
  std::string damaged = full;
  const std::size_t data = damaged.find("<AppendedData");
  ASSERT_NE(data, std::string::npos);
  for (std::size_t i = data + 200; i < data + 260 && i < damaged.size(); ++i) damaged[i] = 'x';
  test::spit(dir / "damaged.vtp", damaged);
  EXPECT_THROW(read_solution(dir / "damaged.vtp"), meshing::InputError);
}

// VTK 9.1's reader segfaults on these two kinds of damage; read_solution must catch
// them first (found by flipping bytes over a whole file).
TEST(ViewerSolutionIo, DamageVtkWouldCrashOnIsAnError) {
  TempDir dir;
  BakedSolution s = sample();
  s.cameras.clear();  // an empty array: its block header has no blocks
  write_solution(s, dir / "s.vtp");
  const std::string full = test::slurp(dir / "s.vtp");

  std::string bad_type = full;
  const std::size_t t = bad_type.find("<Array type=\"String\" Name=\"unit\"");
  ASSERT_NE(t, std::string::npos);
  bad_type[t + 15] = '#';  // type="St#ing"
  test::spit(dir / "type.vtp", bad_type);
  expect_input_error(dir / "type.vtp", "unknown type 'St#ing'");

  // The header of the (empty) cameras array: UInt64 blocks = 0, block size, last size.
  const std::size_t name = full.find("Name=\"cameras\"");
  const std::size_t off = full.find("offset=\"", name) + 8;
  const std::size_t data = full.find('_', full.find("<AppendedData")) + 1;
  const std::size_t header = data + std::stoull(full.substr(off));
  std::string bad_block = full;
  bad_block[header + 2 * 8 + 5] = '\x5a';  // last-block size becomes huge
  test::spit(dir / "block.vtp", bad_block);
  expect_input_error(dir / "block.vtp", "compressed block header of array 'cameras'");

  // And a sweep: one flipped byte every few bytes never crashes; it either reads or
  // throws InputError.
  for (std::size_t at = 0; at < full.size(); at += 13) {
    std::string d = full;
    d[at] = static_cast<char>(d[at] ^ 0xff);
    test::spit(dir / "d.vtp", d);
    try {
      read_solution(dir / "d.vtp");
    } catch (const meshing::InputError&) {
    }
  }
}

TEST(ViewerSolutionIo, MissingRadiosityArraysAreNamed) {
  TempDir dir;
  test::spit(dir / "none.vtp", vtp_text("", ""));
  expect_input_error(dir / "none.vtp", "missing cell data array 'radiosity'");
  test::spit(dir / "nopoint.vtp", vtp_text(kCellRadiosity, ""));
  expect_input_error(dir / "nopoint.vtp", "missing point data array 'radiosity'");
  test::spit(dir / "twocomp.vtp",
             vtp_text(R"(<DataArray type="Float64" Name="radiosity" NumberOfComponents="2" format="ascii">1 2</DataArray>)",
                      kPointRadiosity));
  expect_input_error(dir / "twocomp.vtp", "2 components, expected 3");
}

TEST(ViewerSolutionIo, MinimalForeignFileGetsDefaults) {
  // A .vtp made elsewhere (or trimmed in ParaView) with only the two radiosity arrays.
  TempDir dir;
  test::spit(dir / "min.vtp", vtp_text(kCellRadiosity, kPointRadiosity));
  const BakedSolution s = read_solution(dir / "min.vtp");
  ASSERT_EQ(s.cells.size(), 1u);
  EXPECT_EQ(s.cells[0], (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(s.cell_radiosity[0].g, 2.0);
  EXPECT_EQ(s.point_radiosity[2].b, 9.0);
  EXPECT_EQ(s.cell_reflectance[0].r, 0.0);
  EXPECT_EQ(s.cell_surface, std::vector<int>{0});
  EXPECT_EQ(s.surface_names.size(), 1u);
  EXPECT_EQ(s.unit, "m");
  EXPECT_TRUE(s.cameras.empty());
}

// Format 2 (issue 14): irradiance, units on every array, numbers stored as numbers that
// read back as the same text, and a version newer than this build refused.
TEST(ViewerSolutionIo, FormatTwoIrradianceUnitsTypedMetadata) {
  TempDir dir;
  BakedSolution s = sample();
  s.cell_irradiance.assign(s.cells.size(), Rgb{0.25, 0.5, 0.75});
  s.metadata["n.int"] = "12345";
  s.metadata["n.neg"] = "-7";
  s.metadata["n.real"] = "0.001";
  s.metadata["n.exact"] = "0.10000000000000001";  // %.17g of 0.1
  s.metadata["s.leading_zero"] = "007";            // not what an integer reads back as
  s.metadata["s.text"] = "1e-3";                   // a number, but %.17g writes 0.001
  s.metadata["s.word"] = "hierarchical";
  const auto path = dir / "v2.vtp";
  write_solution(s, path);
  const BakedSolution r = read_solution(path);
  ASSERT_EQ(r.cell_irradiance.size(), s.cells.size());
  EXPECT_EQ(r.cell_irradiance[0].g, 0.5);
  for (const auto& [k, v] : s.metadata) EXPECT_EQ(r.metadata.at(k), v) << k;
  // What is in the file, read with VTK's own reader.
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  vtkFieldData* fd = poly->GetFieldData();
  ASSERT_TRUE(vtkIntArray::SafeDownCast(fd->GetAbstractArray("format_version")));
  EXPECT_EQ(fd->GetArray("format_version")->GetTuple1(0), kSolutionFormatVersion);
  ASSERT_TRUE(fd->GetArray("meta:n.int"));
  EXPECT_EQ(fd->GetArray("meta:n.int")->GetDataType(), VTK_TYPE_INT64);
  EXPECT_TRUE(vtkDoubleArray::SafeDownCast(fd->GetAbstractArray("meta:n.real")));
  EXPECT_TRUE(vtkStringArray::SafeDownCast(fd->GetAbstractArray("meta:s.text")));
  EXPECT_TRUE(vtkStringArray::SafeDownCast(fd->GetAbstractArray("meta:s.leading_zero")));
  auto* units = vtkStringArray::SafeDownCast(fd->GetAbstractArray("array_units"));
  ASSERT_TRUE(units);
  std::vector<std::string> listed;
  for (vtkIdType i = 0; i < units->GetNumberOfValues(); ++i) listed.push_back(units->GetValue(i));
  for (const std::string& want : std::vector<std::string>{"cell:radiosity=W/m^2", "cell:irradiance=W/m^2", "cell:reflectance=1",
                                 "point:radiosity=W/m^2", std::string("points:") + "Points=" + s.unit})
    EXPECT_NE(std::find(listed.begin(), listed.end(), want), listed.end()) << want;
  vtkDataArray* b = poly->GetCellData()->GetArray("radiosity");
  ASSERT_TRUE(b && b->GetInformation()->Has(vtkDataArray::UNITS_LABEL()));
  EXPECT_STREQ(b->GetInformation()->Get(vtkDataArray::UNITS_LABEL()), "W/m^2");

  // A file from a newer radiosity: refused, naming both versions. (Rewritten by VTK from a
  // plain solution: the sample's metadata keys need the XML escaping write_solution does.)
  BakedSolution plain;
  plain.points = {{0, 0, 0}};
  plain.point_radiosity = {{1, 1, 1}};
  write_solution(plain, dir / "plain.vtp");
  vtkNew<vtkXMLPolyDataReader> again;
  again->SetFileName((dir / "plain.vtp").c_str());
  again->Update();
  again->GetOutput()->GetFieldData()->GetArray("format_version")->SetTuple1(0, 9);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(again->GetOutput());
  writer->SetFileName((dir / "v9.vtp").c_str());
  writer->SetDataModeToAscii();
  ASSERT_EQ(writer->Write(), 1);
  expect_input_error(dir / "v9.vtp", "solution format version 9, newer than this radiosity reads (up to 2)");
}
