// The .vtp baked-solution file: VTK XML PolyData that ParaView opens as is, and the
// whole input of `radiosity view` / `render` / `export`.
//
// Layout (names are the contract; keep docs/ in step when changing them):
//   polys                      one polygon per element, CCW
//   point data  radiosity      3 x double, B per vertex (W/m^2), the active scalars
//   cell data   radiosity      3 x double, B per element (W/m^2)
//               reflectance    3 x double, rho
//               emission       3 x double, E (W/m^2)
//               surface_id     int, index into surface_names
//   field data  surface_names  string[]
//               unit           string[1]
//               meters_per_unit double[1]
//               camera_names   string[n]; cameras double[n x 10]: eye, look_at, up, fov_deg
//               meta:<key>     string[1], one per metadata entry
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "rad/meshing/atomic_file.h"
#include "rad/meshing/input_error.h"
#include "rad/viewer/baked_solution.h"
#include "vtk_support.h"

namespace rad::viewer {
namespace {

constexpr const char* kMetaPrefix = "meta:";
constexpr int kCameraComponents = 10;

vtkSmartPointer<vtkDoubleArray> rgb_array(const char* name, const std::vector<Rgb>& values) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double t[3] = {values[i].r, values[i].g, values[i].b};
    a->SetTypedTuple(static_cast<vtkIdType>(i), t);
  }
  return a;
}

vtkSmartPointer<vtkStringArray> string_array(const std::string& name,
                                             const std::vector<std::string>& values) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    a->SetValue(static_cast<vtkIdType>(i), values[i]);
  return a;
}

void check_size(std::size_t got, std::size_t want, const char* what, const char* per) {
  if (got != want) {
    throw std::runtime_error(std::string("write_solution: ") + std::to_string(got) + " " + what +
                             " for " + std::to_string(want) + " " + per);
  }
}

vtkSmartPointer<vtkPolyData> to_polydata(const BakedSolution& s) {
  check_size(s.cell_radiosity.size(), s.cells.size(), "cell radiosities", "cells");
  check_size(s.cell_reflectance.size(), s.cells.size(), "cell reflectances", "cells");
  check_size(s.cell_emission.size(), s.cells.size(), "cell emissions", "cells");
  check_size(s.cell_surface.size(), s.cells.size(), "cell surfaces", "cells");
  check_size(s.point_radiosity.size(), s.points.size(), "point radiosities", "points");

  vtkSmartPointer<vtkPolyData> poly = detail::make_geometry(s);

  vtkCellData* cd = poly->GetCellData();
  cd->AddArray(rgb_array("radiosity", s.cell_radiosity));
  cd->AddArray(rgb_array("reflectance", s.cell_reflectance));
  cd->AddArray(rgb_array("emission", s.cell_emission));
  vtkNew<vtkIntArray> surface;
  surface->SetName("surface_id");
  surface->SetNumberOfValues(static_cast<vtkIdType>(s.cell_surface.size()));
  for (std::size_t i = 0; i < s.cell_surface.size(); ++i)
    surface->SetValue(static_cast<vtkIdType>(i), s.cell_surface[i]);
  cd->AddArray(surface);

  // Active scalars: ParaView colours by them when the file is opened.
  poly->GetPointData()->SetScalars(rgb_array("radiosity", s.point_radiosity));

  vtkFieldData* fd = poly->GetFieldData();
  fd->AddArray(string_array("surface_names", s.surface_names));
  fd->AddArray(string_array("unit", {s.unit}));
  vtkNew<vtkDoubleArray> mpu;
  mpu->SetName("meters_per_unit");
  mpu->InsertNextValue(s.meters_per_unit);
  fd->AddArray(mpu);

  std::vector<std::string> camera_names;
  vtkNew<vtkDoubleArray> cameras;
  cameras->SetName("cameras");
  cameras->SetNumberOfComponents(kCameraComponents);
  for (const meshing::Camera& c : s.cameras) {
    camera_names.push_back(c.name);
    const double t[kCameraComponents] = {c.eye.x,     c.eye.y,     c.eye.z, c.look_at.x,
                                         c.look_at.y, c.look_at.z, c.up.x,  c.up.y,
                                         c.up.z,      c.fov_deg};
    cameras->InsertNextTypedTuple(t);
  }
  fd->AddArray(string_array("camera_names", camera_names));
  fd->AddArray(cameras);

  for (const auto& [key, value] : s.metadata) fd->AddArray(string_array(kMetaPrefix + key, {value}));
  return poly;
}

// --- reading --------------------------------------------------------------------------

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& message) {
  throw meshing::InputError(path.string(), 0, message);
}

std::vector<Rgb> read_rgb(const std::filesystem::path& path, vtkDataArray* a, const char* where,
                          vtkIdType expected) {
  if (a == nullptr) fail(path, std::string("missing ") + where + " array 'radiosity'");
  const std::string what = std::string(where) + " array '" + a->GetName() + "'";
  if (a->GetNumberOfComponents() != 3)
    fail(path, what + " has " + std::to_string(a->GetNumberOfComponents()) +
                   " components, expected 3");
  if (a->GetNumberOfTuples() != expected)
    fail(path, what + " has " + std::to_string(a->GetNumberOfTuples()) + " values, expected " +
                   std::to_string(expected));
  std::vector<Rgb> out(static_cast<std::size_t>(expected));
  for (vtkIdType i = 0; i < expected; ++i) {
    double t[3];
    a->GetTuple(i, t);
    out[static_cast<std::size_t>(i)] = {t[0], t[1], t[2]};
  }
  return out;
}

// Optional RGB cell arrays: a .vtp cut down in ParaView may have lost them; rendering
// needs only radiosity, so they default to zero rather than refusing the file.
std::vector<Rgb> read_optional_rgb(const std::filesystem::path& path, vtkCellData* cd,
                                   const char* name, vtkIdType expected) {
  vtkDataArray* a = cd->GetArray(name);
  if (a == nullptr) return std::vector<Rgb>(static_cast<std::size_t>(expected));
  return read_rgb(path, a, "cell data", expected);
}

std::vector<std::string> read_strings(vtkFieldData* fd, const char* name) {
  std::vector<std::string> out;
  auto* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(name));
  if (a == nullptr) return out;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i) out.push_back(a->GetValue(i));
  return out;
}

}  // namespace

void write_solution(const BakedSolution& solution, const std::filesystem::path& path) {
  vtkSmartPointer<vtkPolyData> poly = to_polydata(solution);
  meshing::write_atomically(path, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    vtkNew<detail::VtkMessages> messages;
    messages->watch(writer);
    writer->SetFileName(tmp.string().c_str());
    writer->SetInputData(poly);
    // Appended raw binary + zlib: compact and fast; ParaView reads it natively.
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    // 64-bit block headers: a fine bake can exceed the 4 GiB a UInt32 header allows.
    writer->SetHeaderTypeToUInt64();
    writer->SetIdTypeToInt64();
    const int ok = writer->Write();
    if (ok != 1 || writer->GetErrorCode() != 0 || messages->has_errors()) {
      std::string why = messages->first_error();
      if (why.empty()) why = vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode());
      throw std::runtime_error(path.string() + ": cannot write VTK XML PolyData: " + why);
    }
  });
}

BakedSolution read_solution(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || !std::ifstream(path, std::ios::binary).good())
    fail(path, "cannot open file");

  vtkNew<vtkXMLPolyDataReader> reader;
  vtkNew<detail::VtkMessages> messages;
  messages->watch(reader);
  if (reader->CanReadFile(path.string().c_str()) == 0)
    fail(path, "not a VTK XML PolyData (.vtp) file");
  reader->SetFileName(path.string().c_str());
  messages->watch(reader->GetExecutive());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  if (messages->has_errors() || reader->GetErrorCode() != 0 || poly == nullptr) {
    std::string why = messages->first_error();
    if (why.empty()) why = vtkErrorCode::GetStringFromErrorCode(reader->GetErrorCode());
    fail(path, "cannot read VTK XML PolyData: " + why);
  }
  if (poly->GetNumberOfVerts() + poly->GetNumberOfLines() + poly->GetNumberOfStrips() > 0)
    fail(path, "has vertex, line or strip cells; a baked solution holds only polygons");

  BakedSolution s;
  const vtkIdType n_points = poly->GetNumberOfPoints();
  const vtkIdType n_cells = poly->GetNumberOfPolys();
  s.points.resize(static_cast<std::size_t>(n_points));
  for (vtkIdType i = 0; i < n_points; ++i) {
    double p[3];
    poly->GetPoint(i, p);
    s.points[static_cast<std::size_t>(i)] = {p[0], p[1], p[2]};
  }
  s.cells.reserve(static_cast<std::size_t>(n_cells));
  {
    vtkCellArray* polys = poly->GetPolys();
    vtkNew<vtkIdList> ids;
    polys->InitTraversal();
    while (polys->GetNextCell(ids)) {
      std::vector<int> cell(static_cast<std::size_t>(ids->GetNumberOfIds()));
      for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
        cell[static_cast<std::size_t>(k)] = static_cast<int>(ids->GetId(k));
      s.cells.push_back(std::move(cell));
    }
  }

  vtkCellData* cd = poly->GetCellData();
  s.cell_radiosity = read_rgb(path, cd->GetArray("radiosity"), "cell data", n_cells);
  s.point_radiosity =
      read_rgb(path, poly->GetPointData()->GetArray("radiosity"), "point data", n_points);
  s.cell_reflectance = read_optional_rgb(path, cd, "reflectance", n_cells);
  s.cell_emission = read_optional_rgb(path, cd, "emission", n_cells);
  s.cell_surface.assign(static_cast<std::size_t>(n_cells), 0);
  if (vtkDataArray* a = cd->GetArray("surface_id")) {
    if (a->GetNumberOfComponents() != 1 || a->GetNumberOfTuples() != n_cells)
      fail(path, "cell data array 'surface_id' does not hold one value per cell");
    for (vtkIdType i = 0; i < n_cells; ++i) {
      const double v = a->GetTuple1(i);
      if (!(v >= 0) || v > 1e9) fail(path, "cell data array 'surface_id' has invalid ids");
      s.cell_surface[static_cast<std::size_t>(i)] = static_cast<int>(v);
    }
  }

  vtkFieldData* fd = poly->GetFieldData();
  s.surface_names = read_strings(fd, "surface_names");
  for (int id : s.cell_surface)
    while (s.surface_names.size() <= static_cast<std::size_t>(id))
      s.surface_names.push_back("surface_" + std::to_string(s.surface_names.size()));
  if (auto unit = read_strings(fd, "unit"); !unit.empty()) s.unit = unit.front();
  if (vtkDataArray* a = fd->GetArray("meters_per_unit"); a && a->GetNumberOfTuples() > 0)
    s.meters_per_unit = a->GetTuple1(0);

  const std::vector<std::string> camera_names = read_strings(fd, "camera_names");
  if (vtkDataArray* a = fd->GetArray("cameras"); a && a->GetNumberOfTuples() > 0) {
    if (a->GetNumberOfComponents() != kCameraComponents ||
        a->GetNumberOfTuples() != static_cast<vtkIdType>(camera_names.size()))
      fail(path, "field data 'cameras' does not match 'camera_names' (10 values per camera)");
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) {
      double t[kCameraComponents];
      a->GetTuple(i, t);
      meshing::Camera c;
      c.name = camera_names[static_cast<std::size_t>(i)];
      c.eye = {t[0], t[1], t[2]};
      c.look_at = {t[3], t[4], t[5]};
      c.up = {t[6], t[7], t[8]};
      c.fov_deg = t[9];
      s.cameras.push_back(c);
    }
  }

  const std::string prefix = kMetaPrefix;
  for (int i = 0; i < fd->GetNumberOfArrays(); ++i) {
    auto* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(i));
    if (a == nullptr || a->GetName() == nullptr) continue;
    const std::string name = a->GetName();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    s.metadata[name.substr(prefix.size())] = a->GetNumberOfValues() > 0 ? a->GetValue(0) : "";
  }
  return s;
}

}  // namespace rad::viewer
