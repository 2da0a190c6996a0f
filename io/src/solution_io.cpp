// The .vtp baked-solution file: VTK XML PolyData that ParaView opens as is, and the
// whole input of `radiosity view` / `render` / `export`.
//
// Layout (names are the contract; keep docs/ in step when changing them):
//   polys                      one polygon per element, CCW
//   point data  radiosity      3 x double, B per vertex (W/m^2), the active scalars
//   cell data   radiosity      3 x double, B per element (W/m^2)
//               reflectance    3 x double, rho
//               emission       3 x double, E (W/m^2)
//               irradiance     3 x double, H (W/m^2), when the solution has it
//               surface_id     int, index into surface_names
//   every array: its unit in its information (vtkDataArray::UNITS_LABEL) and in
//   field data  array_units    string[], "cell:radiosity=W/m^2", ...
//   field data  format_version int[1] (kSolutionFormatVersion; absent: version 1)
//   field data  surface_names  string[]
//               unit           string[1]
//               meters_per_unit double[1]
//               camera_names   string[n]; cameras double[n x 10]: eye, look_at, up, fov_deg
//               meta:<key>     one per metadata entry: int64[1] / double[1] for a number that
//                              reads back to the same text, else string[1]
//   the user's input mesh (only when the solution has one; a .vtp without reads empty):
//   field data  input_points   3 x double, scene units
//               input_polygon_offsets  int64[n+1], polygon k = connectivity[offsets[k]..offsets[k+1])
//               input_polygon_connectivity  int32, indices into input_points
//               input_polygon_surface, input_polygon_material  int32[n]
//   cell data   input_polygon  int32, the input polygon each element was cut from
#include <cctype>
#include <cstdint>
#include <optional>
#include <cstdio>
#include <cstdlib>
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
#include <vtkInformation.h>
#include <vtkInformationStringKey.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/core/input_error.h"
#include "rad/io/baked_solution.h"
#include "vtk_support.h"

namespace rad::io {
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

// VTK 9.1 writes array names into XML attributes verbatim, so a metadata key with a
// quote or '<' would make an unreadable file. Escape the name as XML: the reader's
// parser (expat) decodes the entities again, so the key reads back exactly. Control
// characters other than tab/newline/return cannot appear in XML 1.0 at all.
std::string xml_escaped_name(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      case '\n': out += "&#10;"; break;
      case '\r': out += "&#13;"; break;
      case '\t': out += "&#9;"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20)
          throw std::runtime_error("write_solution: metadata key '" + name +
                                   "' has a control character, which XML cannot hold");
        out += ch;
    }
  }
  return out;
}

// vtkStringArray stores each value NUL-terminated: an embedded NUL would cut it short.
void check_no_nul(const std::string& text, const char* what) {
  if (text.find('\0') != std::string::npos)
    throw std::runtime_error(std::string("write_solution: ") + what + " contains a NUL character");
}

void check_size(std::size_t got, std::size_t want, const char* what, const char* per) {
  if (got != want) {
    throw std::runtime_error(std::string("write_solution: ") + std::to_string(got) + " " + what +
                             " for " + std::to_string(want) + " " + per);
  }
}

vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<int>& values) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
  return a;
}

// The user's input mesh (BakedSolution::input_*), written only when there is one.
void write_input_mesh(const BakedSolution& s, vtkPolyData* poly) {
  const std::size_t n = s.input_polygons.size();
  if (n == 0 && s.cell_input_polygon.empty()) return;
  check_size(s.input_polygon_surface.size(), n, "input polygon surfaces", "input polygons");
  check_size(s.input_polygon_material.size(), n, "input polygon materials", "input polygons");
  check_size(s.cell_input_polygon.size(), s.cells.size(), "cell input polygons", "cells");
  for (int k : s.cell_input_polygon)
    if (k < 0 || static_cast<std::size_t>(k) >= n)
      throw std::runtime_error("write_solution: cell input polygon " + std::to_string(k) +
                               " of " + std::to_string(n));
  vtkNew<vtkTypeInt64Array> offsets;
  offsets->SetName("input_polygon_offsets");
  std::vector<int> connectivity;
  offsets->InsertNextValue(0);
  for (const auto& outline : s.input_polygons) {
    for (int v : outline) {
      if (v < 0 || static_cast<std::size_t>(v) >= s.input_points.size())
        throw std::runtime_error("write_solution: input polygon refers to point " +
                                 std::to_string(v) + " of " + std::to_string(s.input_points.size()));
      connectivity.push_back(v);
    }
    offsets->InsertNextValue(static_cast<vtkTypeInt64>(connectivity.size()));
  }
  vtkFieldData* fd = poly->GetFieldData();
  std::vector<Rgb> points;
  points.reserve(s.input_points.size());
  for (const Vec3& p : s.input_points) points.push_back({p.x, p.y, p.z});
  fd->AddArray(rgb_array("input_points", points));
  fd->AddArray(offsets);
  fd->AddArray(int_array("input_polygon_connectivity", connectivity));
  fd->AddArray(int_array("input_polygon_surface", s.input_polygon_surface));
  fd->AddArray(int_array("input_polygon_material", s.input_polygon_material));
  poly->GetCellData()->AddArray(int_array("input_polygon", s.cell_input_polygon));
}

// A unit on an array: in its information (ParaView shows it) and in the list written as
// field data `array_units`, for readers that do not look at array information.
void set_unit(vtkAbstractArray* a, const std::string& where, const std::string& unit,
              std::vector<std::string>& listing) {
  a->GetInformation()->Set(vtkDataArray::UNITS_LABEL(), unit.c_str());
  listing.push_back(where + ":" + (a->GetName() ? a->GetName() : "") + "=" + unit);
}

// A metadata value as a number when it is one that reads back to the same text.
vtkSmartPointer<vtkAbstractArray> meta_array(const std::string& name, const std::string& value) {
  bool integer = !value.empty() && value.size() <= 15;  // exact as a double too (< 2^53)
  for (std::size_t i = 0; i < value.size() && integer; ++i)
    integer = std::isdigit(static_cast<unsigned char>(value[i])) || (i == 0 && value[i] == '-' && value.size() > 1);
  if (integer && (value == "0" || (value[0] != '0' && value.rfind("-0", 0) != 0))) {
    auto a = vtkSmartPointer<vtkTypeInt64Array>::New();
    a->SetName(name.c_str());
    a->InsertNextValue(std::stoll(value));
    return a;
  }
  if (const std::optional<double> v = core::parse_finite(value); v && core::format_exact(*v) == value) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name.c_str());
    a->InsertNextValue(*v);
    return a;
  }
  return string_array(name, {value});
}

vtkSmartPointer<vtkPolyData> to_polydata(const BakedSolution& s) {
  check_size(s.cell_radiosity.size(), s.cells.size(), "cell radiosities", "cells");
  check_size(s.cell_reflectance.size(), s.cells.size(), "cell reflectances", "cells");
  check_size(s.cell_emission.size(), s.cells.size(), "cell emissions", "cells");
  check_size(s.cell_surface.size(), s.cells.size(), "cell surfaces", "cells");
  check_size(s.point_radiosity.size(), s.points.size(), "point radiosities", "points");

  vtkSmartPointer<vtkPolyData> poly = detail::make_geometry(s);

  vtkCellData* cd = poly->GetCellData();
  std::vector<std::string> units;
  set_unit(poly->GetPoints()->GetData(), "points", s.unit, units);
  auto add_cell_rgb = [&](const char* name, const std::vector<Rgb>& v, const char* unit) {
    auto a = rgb_array(name, v);
    set_unit(a, "cell", unit, units);
    cd->AddArray(a);
  };
  add_cell_rgb("radiosity", s.cell_radiosity, "W/m^2");
  add_cell_rgb("reflectance", s.cell_reflectance, "1");
  add_cell_rgb("emission", s.cell_emission, "W/m^2");
  if (!s.cell_irradiance.empty()) {
    check_size(s.cell_irradiance.size(), s.cells.size(), "cell irradiances", "cells");
    add_cell_rgb("irradiance", s.cell_irradiance, "W/m^2");
  }
  vtkNew<vtkIntArray> surface;
  surface->SetName("surface_id");
  surface->SetNumberOfValues(static_cast<vtkIdType>(s.cell_surface.size()));
  for (std::size_t i = 0; i < s.cell_surface.size(); ++i)
    surface->SetValue(static_cast<vtkIdType>(i), s.cell_surface[i]);
  set_unit(surface, "cell", "index", units);
  cd->AddArray(surface);

  // Active scalars: ParaView colours by them when the file is opened.
  {
    auto b = rgb_array("radiosity", s.point_radiosity);
    set_unit(b, "point", "W/m^2", units);
    poly->GetPointData()->SetScalars(b);
  }

  vtkFieldData* fd = poly->GetFieldData();
  vtkNew<vtkIntArray> version;
  version->SetName("format_version");
  version->InsertNextValue(kSolutionFormatVersion);
  fd->AddArray(version);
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

  write_input_mesh(s, poly);
  fd->AddArray(string_array("array_units", units));

  for (const std::string& name : s.surface_names) check_no_nul(name, "a surface name");
  for (const meshing::Camera& c : s.cameras) check_no_nul(c.name, "a camera name");
  check_no_nul(s.unit, "the unit");
  for (const auto& [key, value] : s.metadata) {
    check_no_nul(value, ("the value of metadata key '" + key + "'").c_str());
    fd->AddArray(meta_array(kMetaPrefix + xml_escaped_name(key), value));
  }
  return poly;
}

// --- reading --------------------------------------------------------------------------

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& message) {
  throw core::InputError(path.string(), 0, message);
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

// Integer values of a one-component array, each checked to lie in [lo, hi].
std::vector<long long> read_ints(const std::filesystem::path& path, vtkDataArray* a,
                                 const std::string& what, long long lo, long long hi) {
  if (a->GetNumberOfComponents() != 1)
    fail(path, what + " has " + std::to_string(a->GetNumberOfComponents()) + " components, expected 1");
  std::vector<long long> out(static_cast<std::size_t>(a->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i) {
    const double v = a->GetTuple1(i);
    if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)) || v != static_cast<double>(static_cast<long long>(v)))
      fail(path, what + " value " + std::to_string(i) + " (" + std::to_string(v) +
                     ") is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out[static_cast<std::size_t>(i)] = static_cast<long long>(v);
  }
  return out;
}

// The input mesh (write_input_mesh); absent arrays leave it empty.
void read_input_mesh(const std::filesystem::path& path, vtkPolyData* poly, BakedSolution& s) {
  vtkFieldData* fd = poly->GetFieldData();
  vtkDataArray* points = fd->GetArray("input_points");
  vtkDataArray* offsets = fd->GetArray("input_polygon_offsets");
  vtkDataArray* connectivity = fd->GetArray("input_polygon_connectivity");
  vtkDataArray* surface = fd->GetArray("input_polygon_surface");
  vtkDataArray* material = fd->GetArray("input_polygon_material");
  vtkDataArray* cell_polygon = poly->GetCellData()->GetArray("input_polygon");
  const bool any = points || offsets || connectivity || surface || material || cell_polygon;
  if (!any) return;
  if (!(points && offsets && connectivity && surface && material && cell_polygon))
    fail(path, "incomplete input mesh: needs field data 'input_points', 'input_polygon_offsets', "
               "'input_polygon_connectivity', 'input_polygon_surface', 'input_polygon_material' "
               "and cell data 'input_polygon'");
  if (points->GetNumberOfComponents() != 3)
    fail(path, "field data array 'input_points' has " +
                   std::to_string(points->GetNumberOfComponents()) + " components, expected 3");
  const long long n_points = points->GetNumberOfTuples();
  s.input_points.resize(static_cast<std::size_t>(n_points));
  for (vtkIdType i = 0; i < n_points; ++i) {
    double t[3];
    points->GetTuple(i, t);
    s.input_points[static_cast<std::size_t>(i)] = {t[0], t[1], t[2]};
  }
  const long long n_conn = connectivity->GetNumberOfTuples();
  const std::vector<long long> off =
      read_ints(path, offsets, "field data array 'input_polygon_offsets'", 0, n_conn);
  const std::vector<long long> conn = read_ints(
      path, connectivity, "field data array 'input_polygon_connectivity'", 0, n_points - 1);
  if (off.empty() || off.front() != 0 || off.back() != n_conn)
    fail(path, "field data array 'input_polygon_offsets' must start at 0 and end at " +
                   std::to_string(n_conn) + " (the connectivity's size)");
  const std::size_t n = off.size() - 1;
  s.input_polygons.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (off[k + 1] < off[k])
      fail(path, "field data array 'input_polygon_offsets' decreases at value " + std::to_string(k + 1));
    for (long long i = off[k]; i < off[k + 1]; ++i)
      s.input_polygons[k].push_back(static_cast<int>(conn[static_cast<std::size_t>(i)]));
  }
  auto per_polygon = [&](vtkDataArray* a, const char* name, long long hi) {
    const std::string what = std::string("field data array '") + name + "'";
    if (a->GetNumberOfTuples() != static_cast<vtkIdType>(n))
      fail(path, what + " has " + std::to_string(a->GetNumberOfTuples()) + " values for " +
                     std::to_string(n) + " input polygons");
    std::vector<int> out;
    for (long long v : read_ints(path, a, what, 0, hi)) out.push_back(static_cast<int>(v));
    return out;
  };
  s.input_polygon_surface = per_polygon(surface, "input_polygon_surface", 1000000000);
  s.input_polygon_material = per_polygon(material, "input_polygon_material", 1000000000);
  if (cell_polygon->GetNumberOfTuples() != static_cast<vtkIdType>(s.cells.size()))
    fail(path, "cell data array 'input_polygon' has " +
                   std::to_string(cell_polygon->GetNumberOfTuples()) + " values for " +
                   std::to_string(s.cells.size()) + " cells");
  for (long long v : read_ints(path, cell_polygon, "cell data array 'input_polygon'", 0,
                               static_cast<long long>(n) - 1))
    s.cell_input_polygon.push_back(static_cast<int>(v));
}

std::vector<std::string> read_strings(vtkFieldData* fd, const char* name) {
  std::vector<std::string> out;
  auto* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(name));
  if (a == nullptr) return out;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i) out.push_back(a->GetValue(i));
  return out;
}

// VTK 9.1's XML reader trusts its input more than a viewer of arbitrary files may: a
// damaged `type` attribute or a damaged block header in the appended binary data makes
// it dereference null or read past its buffers (a segfault, not an error). So before
// VTK sees a file we check what it would trust: every array names a known type, and
// every appended array's block header describes data that lies inside the file.
// Files in other encodings (ASCII, base64, big endian) get only the type check.

std::string attribute(const std::string& tag, const char* name) {
  const std::string key = std::string(" ") + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos) return {};
  const std::size_t begin = at + key.size();
  const std::size_t end = tag.find('"', begin);
  return end == std::string::npos ? std::string() : tag.substr(begin, end - begin);
}

void check_vtk_xml(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot open file");

  // The XML part ends where the raw appended data begins ('_' after <AppendedData ...>).
  std::string xml;
  constexpr std::size_t kChunk = 1 << 16;
  constexpr std::size_t kMaxXml = std::size_t(256) << 20;  // that of any sane .vtp is far less
  std::string chunk(kChunk, '\0');
  std::size_t appended = std::string::npos;
  while (in && xml.size() < kMaxXml) {
    in.read(chunk.data(), static_cast<std::streamsize>(kChunk));
    const std::size_t before = xml.size() > 16 ? xml.size() - 16 : 0;
    xml.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    appended = xml.find("<AppendedData", before);
    if (appended != std::string::npos) break;
  }
  std::uint64_t data_start = 0;
  bool raw = false;
  if (appended != std::string::npos) {
    const std::size_t tag_end = xml.find('>', appended);
    raw = tag_end != std::string::npos &&
          attribute(xml.substr(appended, tag_end - appended), "encoding") == "raw";
    if (raw) {
      // The '_' may lie just past what was read; reading more is not needed for it.
      data_start = static_cast<std::uint64_t>(tag_end) + 1;
      while (data_start < file_size) {
        in.clear();
        in.seekg(static_cast<std::streamoff>(data_start));
        const int ch = in.get();
        ++data_start;
        if (ch == '_') break;
        if (ch != ' ' && ch != '\n' && ch != '\r' && ch != '\t') fail(path, "damaged file: no appended data marker");
      }
    }
    xml.resize(appended);
  }

  const std::size_t file_tag = xml.find("<VTKFile");
  const std::string vtk_file =
      file_tag == std::string::npos ? std::string() : xml.substr(file_tag, xml.find('>', file_tag) - file_tag);
  const bool little_endian = attribute(vtk_file, "byte_order") != "BigEndian";
  const bool compressed = !attribute(vtk_file, "compressor").empty();
  const std::string header_type = attribute(vtk_file, "header_type");
  const std::uint64_t h = header_type == "UInt64" ? 8 : 4;
  const bool check_blocks = raw && little_endian;

  auto read_uint = [&](std::uint64_t at) -> std::uint64_t {
    if (at + h > file_size) fail(path, "damaged file: appended data ends early");
    unsigned char b[8] = {};
    in.clear();
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(h));
    if (!in) fail(path, "damaged file: appended data ends early");
    std::uint64_t v = 0;
    for (std::uint64_t k = h; k-- > 0;) v = (v << 8) | b[k];
    return v;
  };

  static const char* const kTypes[] = {"Int8",   "Int16",  "Int32",  "Int64",   "UInt8",
                                       "UInt16", "UInt32", "UInt64", "Float32", "Float64",
                                       "String", "Bit",    "Char",   "IdType"};
  for (std::size_t at = 0; (at = xml.find('<', at)) != std::string::npos; ++at) {
    const bool data_array = xml.compare(at, 11, "<DataArray ") == 0;
    if (!data_array && xml.compare(at, 7, "<Array ") != 0) continue;
    const std::size_t end = xml.find('>', at);
    const std::string tag = xml.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const std::string type = attribute(tag, "type");
    bool known = false;
    for (const char* k : kTypes) known = known || type == k;
    if (!known) fail(path, "damaged file: an array has the unknown type '" + type + "'");
    if (!check_blocks || attribute(tag, "format") != "appended") continue;

    const std::string offset_text = attribute(tag, "offset");
    char* parse_end = nullptr;
    const unsigned long long offset = std::strtoull(offset_text.c_str(), &parse_end, 10);
    if (offset_text.empty() || *parse_end != '\0')
      fail(path, "damaged file: array '" + attribute(tag, "Name") + "' has no valid offset");
    const std::uint64_t pos = data_start + offset;
    std::uint64_t payload_end = 0;
    if (compressed) {
      const std::uint64_t blocks = read_uint(pos);
      // Header: block count, block size, last block size, then one size per block.
      if (blocks > (file_size - std::min(file_size, pos)) / h)
        fail(path, "damaged file: compressed block header of array '" + attribute(tag, "Name") + "'");
      // VTK sizes its buffers from the (uncompressed) block sizes before zlib could
      // object, so they must be consistent: last <= full, none for an empty array.
      const std::uint64_t block_size = read_uint(pos + h);
      const std::uint64_t last_size = read_uint(pos + 2 * h);
      if (block_size > (std::uint64_t(1) << 31) || last_size > block_size ||
          (blocks == 0 && last_size != 0))
        fail(path, "damaged file: compressed block header of array '" + attribute(tag, "Name") + "'");
      std::uint64_t sum = 0;
      for (std::uint64_t b = 0; b < blocks; ++b) sum += read_uint(pos + (3 + b) * h);
      payload_end = pos + (3 + blocks) * h + sum;
      if (sum > file_size) payload_end = file_size + 1;
    } else {
      const std::uint64_t size = read_uint(pos);
      payload_end = size > file_size ? file_size + 1 : pos + h + size;
    }
    if (payload_end > file_size)
      fail(path, "damaged file: data of array '" + attribute(tag, "Name") + "' runs past the end");
  }
}

}  // namespace

void write_solution(const BakedSolution& solution, const std::filesystem::path& path) {
  vtkSmartPointer<vtkPolyData> poly = to_polydata(solution);
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    vtkNew<detail::VtkMessages> messages;
    messages->watch(writer);
    detail::ScopedVtkOutputCapture capture(*messages);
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
  detail::ScopedVtkOutputCapture capture(*messages);
  // The XML parser (a file's syntax errors) and the per-piece readers are VTK-internal
  // objects created per read; these hooks are how their messages reach us.
  reader->SetParserErrorObserver(messages);
  reader->SetReaderErrorObserver(messages);
  if (reader->CanReadFile(path.string().c_str()) == 0)
    fail(path, "not a VTK XML PolyData (.vtp) file");
  check_vtk_xml(path);
  reader->SetFileName(path.string().c_str());
  messages->watch(reader->GetExecutive());
  try {
    reader->Update();
  } catch (const std::exception& e) {
    // Damaged block headers make VTK size vectors from garbage (std::length_error,
    // std::bad_alloc); to a user that is simply a damaged file.
    fail(path, std::string("cannot read VTK XML PolyData: damaged data (") + e.what() + ")");
  }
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
  if (cd->GetArray("irradiance")) s.cell_irradiance = read_rgb(path, cd->GetArray("irradiance"), "cell data", n_cells);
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

  read_input_mesh(path, poly, s);

  vtkFieldData* fd = poly->GetFieldData();
  if (vtkDataArray* v = fd->GetArray("format_version"); v && v->GetNumberOfTuples() > 0) {
    const double version = v->GetTuple1(0);
    if (!(version >= 1) || version > kSolutionFormatVersion)
      fail(path, "solution format version " + core::format_g(version, 6) + ", newer than this radiosity reads (up to " +
                     std::to_string(kSolutionFormatVersion) + "): use a newer radiosity");
  }
  s.surface_names = read_strings(fd, "surface_names");
  for (int id : s.cell_surface)
    while (s.surface_names.size() <= static_cast<std::size_t>(id))
      s.surface_names.push_back("surface_" + std::to_string(s.surface_names.size()));
  for (int id : s.input_polygon_surface)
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
    vtkAbstractArray* any = fd->GetAbstractArray(i);
    if (any == nullptr || any->GetName() == nullptr) continue;
    const std::string name = any->GetName();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::string value;
    if (auto* a = vtkStringArray::SafeDownCast(any)) {
      value = a->GetNumberOfValues() > 0 ? a->GetValue(0) : "";
    } else if (auto* n = vtkDataArray::SafeDownCast(any); n && n->GetDataTypeSize() == 8 &&
                                                              n->GetDataType() != VTK_DOUBLE && n->GetNumberOfTuples() > 0) {
      value = std::to_string(static_cast<long long>(n->GetTuple1(0)));  // Int64 (<= 15 digits: exact)
    } else if (auto* d = vtkDataArray::SafeDownCast(any); d && d->GetNumberOfTuples() > 0) {
      value = core::format_exact(d->GetTuple1(0));
    }
    s.metadata[name.substr(prefix.size())] = value;
  }
  return s;
}

}  // namespace rad::io
