// Mesh exports (export.h): every file written is read back with an independent reader
// (VTK's glTF, OBJ and PLY readers; the glTF JSON with nlohmann-json).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDataObjectTreeIterator.h>
#include <vtkGLTFReader.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "export_test_util.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/export.h"
#include "rad/viewer/lightmap.h"
#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;
using nlohmann::json;

namespace {

constexpr double kPi = test::kPi;

// The polydata leaves of VTK's glTF reader output (one per primitive).
std::vector<vtkSmartPointer<vtkPolyData>> read_gltf_vtk(const std::filesystem::path& path) {
  vtkNew<vtkGLTFReader> reader;
  reader->SetFileName(path.string().c_str());
  reader->Update();
  std::vector<vtkSmartPointer<vtkPolyData>> out;
  vtkDataObject* data = reader->GetOutputDataObject(0);
  auto* mb = vtkMultiBlockDataSet::SafeDownCast(data);
  if (mb == nullptr) return out;
  vtkSmartPointer<vtkDataObjectTreeIterator> it;
  it.TakeReference(mb->NewTreeIterator());
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    if (auto* pd = vtkPolyData::SafeDownCast(it->GetCurrentDataObject())) out.push_back(pd);
  return out;
}

vtkDataArray* point_array(vtkPolyData* pd, const char* name) {
  return pd->GetPointData()->GetArray(name);
}

vtkSmartPointer<vtkPolyData> read_ply_vtk(const std::filesystem::path& path) {
  vtkNew<vtkPLYReader> r;
  r->SetFileName(path.string().c_str());
  r->Update();
  return r->GetOutput();
}

vtkSmartPointer<vtkPolyData> read_obj_vtk(const std::filesystem::path& path) {
  vtkNew<vtkOBJReader> r;
  r->SetFileName(path.string().c_str());
  r->Update();
  return r->GetOutput();
}

// Every cell of `pd` is a triangle.
bool all_triangles(vtkPolyData* pd) {
  vtkCellArray* polys = pd->GetPolys();
  vtkNew<vtkIdList> ids;
  polys->InitTraversal();
  while (polys->GetNextCell(ids))
    if (ids->GetNumberOfIds() != 3) return false;
  return pd->GetNumberOfPolys() > 0;
}

std::size_t triangle_count(const BakedSolution& s) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < s.cells.size(); ++c) n += cell_triangles(s, c).size();
  return n;
}

// The solution point at scene position p (exact: the box's coordinates are exact in
// float after the unit scale only to float precision, so compare within 1e-6 m).
std::size_t point_at(const BakedSolution& s, const Vec3& p_out, double to_out, const std::vector<std::size_t>& among) {
  for (std::size_t i : among)
    if (length(s.points[i] * to_out - p_out) < 1e-6) return i;
  ADD_FAILURE() << "no point at " << p_out.x << " " << p_out.y << " " << p_out.z;
  return 0;
}

std::vector<std::size_t> surface_points(const BakedSolution& s, int surface) {
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < s.cells.size(); ++c)
    if (s.cell_surface[c] == surface)
      for (int v : s.cells[c])
        if (std::find(out.begin(), out.end(), static_cast<std::size_t>(v)) == out.end())
          out.push_back(static_cast<std::size_t>(v));
  return out;
}

// --- glTF as JSON + binary, read without tinygltf ---------------------------------------

struct Gltf {
  json doc;
  std::string bin;
};

std::uint32_t u32_at(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

Gltf load_gltf(const std::filesystem::path& path) {
  Gltf g;
  const std::string file = test::slurp(path);
  if (path.extension() == ".glb") {
    // 12-byte header (magic, version, length), then the JSON chunk and the BIN chunk.
    EXPECT_EQ(file.substr(0, 4), "glTF");
    EXPECT_EQ(u32_at(file, 4), 2u);
    EXPECT_EQ(u32_at(file, 8), file.size());
    const std::uint32_t json_len = u32_at(file, 12);
    EXPECT_EQ(u32_at(file, 16), 0x4E4F534Au);  // "JSON"
    EXPECT_EQ(json_len % 4, 0u);
    g.doc = json::parse(file.substr(20, json_len));
    const std::size_t bin_at = 20 + json_len;
    if (bin_at < file.size()) {
      EXPECT_EQ(u32_at(file, bin_at + 4), 0x004E4942u);  // "BIN\0"
      g.bin = file.substr(bin_at + 8, u32_at(file, bin_at));
    }
  } else {
    g.doc = json::parse(file);
    const std::string uri = g.doc["buffers"][0]["uri"];
    EXPECT_EQ(uri.rfind("data:", 0), std::string::npos) << "buffer should be a file beside";
    g.bin = test::slurp(path.parent_path() / uri);
  }
  return g;
}

std::vector<float> accessor_floats(const Gltf& g, int index) {
  const json& a = g.doc["accessors"][static_cast<std::size_t>(index)];
  const json& v = g.doc["bufferViews"][a["bufferView"].get<std::size_t>()];
  const std::size_t offset = v.value("byteOffset", 0u) + a.value("byteOffset", 0u);
  const std::map<std::string, std::size_t> comps = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}};
  const std::size_t n = a["count"].get<std::size_t>() * comps.at(a["type"].get<std::string>());
  std::vector<float> out(n);
  std::memcpy(out.data(), g.bin.data() + offset, n * 4);  // little endian, as every test host
  return out;
}

// The structural rules of glTF 2.0 this exporter must keep.
void check_structure(const Gltf& g) {
  const json& d = g.doc;
  EXPECT_EQ(d["asset"]["version"], "2.0");
  const std::size_t byte_length = d["buffers"][0]["byteLength"];
  EXPECT_EQ(byte_length % 4, 0u);
  EXPECT_LE(byte_length, g.bin.size());
  EXPECT_LT(g.bin.size() - byte_length, 4u);  // a GLB BIN chunk pads to 4 at most
  for (const json& v : d["bufferViews"]) {
    const std::size_t off = v.value("byteOffset", 0u), len = v["byteLength"];
    EXPECT_LE(off + len, byte_length);
    EXPECT_EQ(off % 4, 0u);
  }
  const std::map<std::string, std::size_t> comps = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}};
  for (const json& a : d["accessors"]) {
    const json& v = d["bufferViews"][a["bufferView"].get<std::size_t>()];
    // Tightly packed 4-byte components: the view holds exactly count x components.
    EXPECT_EQ(v["byteLength"].get<std::size_t>(),
              a["count"].get<std::size_t>() * comps.at(a["type"].get<std::string>()) * 4);
  }
  EXPECT_NE(std::find(d["extensionsUsed"].begin(), d["extensionsUsed"].end(), "KHR_materials_unlit"),
            d["extensionsUsed"].end());
  for (const json& m : d["materials"]) EXPECT_TRUE(m["extensions"].contains("KHR_materials_unlit"));
  for (const json& mesh : d["meshes"])
    for (const json& prim : mesh["primitives"]) {
      const int pos = prim["attributes"]["POSITION"];
      const std::size_t count = d["accessors"][static_cast<std::size_t>(pos)]["count"];
      for (const auto& [name, index] : prim["attributes"].items())
        EXPECT_EQ(d["accessors"][index.get<std::size_t>()]["count"].get<std::size_t>(), count) << name;
      // min/max (required for POSITION) equal the data's.
      const json& a = d["accessors"][static_cast<std::size_t>(pos)];
      const std::vector<float> p = accessor_floats(g, pos);
      for (std::size_t k = 0; k < 3; ++k) {
        float lo = 1e30f, hi = -1e30f;
        for (std::size_t i = k; i < p.size(); i += 3) lo = std::min(lo, p[i]), hi = std::max(hi, p[i]);
        EXPECT_EQ(a["min"][k].get<double>(), lo);
        EXPECT_EQ(a["max"][k].get<double>(), hi);
      }
      const json& ia = d["accessors"][prim["indices"].get<std::size_t>()];
      EXPECT_EQ(ia["componentType"], 5125);  // UNSIGNED_INT
      EXPECT_EQ(ia["count"].get<std::size_t>() % 3, 0u);
      const json& iv = d["bufferViews"][ia["bufferView"].get<std::size_t>()];
      std::vector<std::uint32_t> idx(ia["count"].get<std::size_t>());
      std::memcpy(idx.data(), g.bin.data() + iv.value("byteOffset", 0u), idx.size() * 4);
      for (std::uint32_t i : idx) EXPECT_LT(i, count);
    }
}

}  // namespace

TEST(ViewerExport, ExposureScaleModes) {
  const BakedSolution s = test::box_solution();
  const double automatic = solution_exposure_scale(s);
  // Powers of two and pi / white are single roundings: compare to 1e-15 relative.
  EXPECT_NEAR(exposure_scale(s, {Exposure::Mode::automatic, 0}), automatic, 1e-15 * automatic);
  EXPECT_NEAR(exposure_scale(s, {Exposure::Mode::automatic, -1.5}), automatic * std::pow(2.0, -1.5),
              1e-15 * automatic);
  EXPECT_DOUBLE_EQ(exposure_scale(s, {Exposure::Mode::ev, 2}), 4.0);
  EXPECT_DOUBLE_EQ(exposure_scale(s, {Exposure::Mode::ev, -1}), 0.5);
  // white: B = white shows as display 1.0.
  EXPECT_DOUBLE_EQ(12.5 / kPi * exposure_scale(s, {Exposure::Mode::white, 12.5}), 1.0);
  EXPECT_DOUBLE_EQ(exposure_scale(s, {Exposure::Mode::scale, 0.25}), 0.25);
  // ev is absolute: another bake with 10x the light gets the same factor.
  BakedSolution brighter = s;
  for (Rgb& b : brighter.cell_radiosity) b *= 10;
  EXPECT_EQ(exposure_scale(brighter, {Exposure::Mode::ev, 1}), exposure_scale(s, {Exposure::Mode::ev, 1}));
  EXPECT_NEAR(exposure_scale(brighter, {Exposure::Mode::automatic, 0}), automatic / 10, 1e-12 * automatic);
  EXPECT_THROW(exposure_scale(s, {Exposure::Mode::white, 0}), std::invalid_argument);
  EXPECT_THROW(exposure_scale(s, {Exposure::Mode::scale, -1}), std::invalid_argument);
  EXPECT_THROW(exposure_scale(s, {Exposure::Mode::ev, std::nan("")}), std::invalid_argument);
  EXPECT_EQ(exposure_record({Exposure::Mode::white, 12.5}, kPi / 12.5),
            "exposure mode=white value=12.5 scale=0.25132741228718347");
}

TEST(ViewerExport, GlbReadByVtkIsMetresYUpWithTheColoursWritten) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  ExportOptions o;
  o.exposure = {Exposure::Mode::ev, 1.5};
  export_mesh(s, dir / "box.glb", o);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"box.glb"});
  const double scale = std::pow(2.0, 1.5);

  const auto blocks = read_gltf_vtk(dir / "box.glb");
  ASSERT_EQ(blocks.size(), 2u);  // one mesh per surface
  std::size_t triangles = 0;
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    vtkPolyData* pd = blocks[b];
    EXPECT_TRUE(all_triangles(pd));
    triangles += static_cast<std::size_t>(pd->GetNumberOfPolys());
    double bb[6];
    pd->GetBounds(bb);
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], bb[2 * k]), hi[k] = std::max(hi[k], bb[2 * k + 1]);
    vtkDataArray* color = point_array(pd, "COLOR_0");
    vtkDataArray* radiosity = point_array(pd, "_RADIOSITY");
    ASSERT_NE(color, nullptr);
    ASSERT_NE(radiosity, nullptr);
    const std::vector<std::size_t> among = surface_points(s, static_cast<int>(b));
    for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
      double p[3];
      pd->GetPoint(i, p);
      const Rgb& want = s.point_radiosity[point_at(s, {p[0], p[1], p[2]}, 0.001, among)];
      // Stored as float: 1e-6 relative covers the rounding (6e-8) with margin.
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(radiosity->GetComponent(i, k), want[k], 1e-6 * std::max(1.0, want[k]));
        EXPECT_NEAR(color->GetComponent(i, k), std::clamp(want[k] / kPi * scale, 0.0, 1.0), 1e-6);
      }
    }
  }
  EXPECT_EQ(triangles, triangle_count(s));
  // The box is 0.556 m wide and 0.5488 m high, Y up (float: within 1e-7 m).
  EXPECT_NEAR(lo[0], 0, 1e-7);
  EXPECT_NEAR(hi[0], 0.556, 1e-7);
  EXPECT_NEAR(lo[1], 0, 1e-7);
  EXPECT_NEAR(hi[1], 0.5488, 1e-7);
  EXPECT_NEAR(lo[2], 0, 1e-7);
  EXPECT_NEAR(hi[2], 0.556, 1e-7);

  const Gltf g = load_gltf(dir / "box.glb");
  check_structure(g);
  EXPECT_EQ(g.doc["asset"]["extras"]["exposure_mode"], "ev");
  EXPECT_EQ(g.doc["asset"]["extras"]["exposure_scale"].get<double>(), scale);
  EXPECT_EQ(g.doc["asset"]["extras"]["unit"], "m");
  ASSERT_EQ(g.doc["meshes"].size(), 2u);
  EXPECT_EQ(g.doc["meshes"][0]["name"], "floor");
  EXPECT_EQ(g.doc["nodes"][1]["name"], "back wall");
  // NORMAL: the floor faces +y, the back wall -z.
  const auto n0 = accessor_floats(g, g.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]);
  const auto n1 = accessor_floats(g, g.doc["meshes"][1]["primitives"][0]["attributes"]["NORMAL"]);
  for (std::size_t i = 0; i < n0.size(); i += 3) EXPECT_EQ(n0[i + 1], 1.0f);
  for (std::size_t i = 0; i < n1.size(); i += 3) EXPECT_EQ(n1[i + 2], -1.0f);
}

TEST(ViewerExport, GltfHasItsBinBesideAndTheSameContentAsGlb) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  export_mesh(s, dir / "box.gltf", {});
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"box.bin", "box.gltf"}));
  const Gltf g = load_gltf(dir / "box.gltf");
  check_structure(g);
  export_mesh(s, dir / "box.glb", {});
  const Gltf b = load_gltf(dir / "box.glb");
  EXPECT_EQ(g.doc["accessors"], b.doc["accessors"]);
  EXPECT_EQ(g.bin.substr(0, g.doc["buffers"][0]["byteLength"].get<std::size_t>()),
            b.bin.substr(0, b.doc["buffers"][0]["byteLength"].get<std::size_t>()));
  // _RADIOSITY of the back wall in the order VTK's reader also sees.
  const auto blocks = read_gltf_vtk(dir / "box.gltf");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[1]->GetNumberOfPolys(), 2);
}

TEST(ViewerExport, ZUpSceneComesOutYUp) {
  TempDir dir;
  const BakedSolution y_up = test::box_solution();
  BakedSolution z_up = y_up;
  for (Vec3& p : z_up.points) p = {p.x, -p.z, p.y};  // the same box, Z up
  ExportOptions o;
  export_mesh(y_up, dir / "y.glb", o);
  o.up = 'z';
  export_mesh(z_up, dir / "z.glb", o);
  const Gltf a = load_gltf(dir / "y.glb"), b = load_gltf(dir / "z.glb");
  for (int m = 0; m < 2; ++m) {
    const int pa = a.doc["meshes"][m]["primitives"][0]["attributes"]["POSITION"];
    const int pb = b.doc["meshes"][m]["primitives"][0]["attributes"]["POSITION"];
    const auto va = accessor_floats(a, pa), vb = accessor_floats(b, pb);
    ASSERT_EQ(va.size(), vb.size());
    for (std::size_t i = 0; i < va.size(); ++i) EXPECT_NEAR(va[i], vb[i], 1e-7) << i;  // float rounding
  }
}

TEST(ViewerExport, DispatchUnitsAndErrors) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  export_mesh(s, dir / "BOX.GLB", {});  // case-insensitive
  try {
    export_mesh(s, dir / "box.stl", {});
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(".ply, .obj, .gltf or .glb"), std::string::npos) << e.what();
  }
  ExportOptions mm;
  mm.to_unit = "mm";
  try {
    export_mesh(s, dir / "box.gltf", mm);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("metres"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_export(dir / "x.glb", mm), std::runtime_error);
  ExportOptions furlong;
  furlong.to_unit = "furlong";
  EXPECT_THROW(export_mesh(s, dir / "box.ply", furlong), std::runtime_error);
  ExportOptions axis;
  axis.up = 'x';
  EXPECT_THROW(export_mesh(s, dir / "box.ply", axis), std::runtime_error);
  // Onto the input mesh of a solution without one: refused, nothing written.
  BakedSolution old = s;
  old.input_polygons.clear();
  ExportOptions onto;
  onto.onto = ExportOptions::Onto::input;
  EXPECT_THROW(export_mesh(old, dir / "old.glb", onto), std::runtime_error);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"BOX.GLB"});
  BakedSolution bad = s;
  bad.cell_input_polygon[0] = 5;  // there are 2 input polygons
  EXPECT_THROW(export_mesh(bad, dir / "bad.glb", onto), std::runtime_error);
  // A failed export over an existing file leaves it as it was.
  const std::string before = test::slurp(dir / "BOX.GLB");
  EXPECT_THROW(export_mesh(old, dir / "BOX.GLB", onto), std::runtime_error);
  EXPECT_EQ(test::slurp(dir / "BOX.GLB"), before);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"BOX.GLB"});
}

TEST(ViewerExport, TriangulatedPlyInMetresWithRequestedZUp) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  ExportOptions o;
  o.triangulate = true;
  o.to_unit = "m";
  o.output_up = 'z';
  o.exposure = {Exposure::Mode::white, 12};
  export_mesh(s, dir / "box.ply", o);
  const auto pd = read_ply_vtk(dir / "box.ply");
  EXPECT_TRUE(all_triangles(pd));
  EXPECT_EQ(static_cast<std::size_t>(pd->GetNumberOfPolys()), triangle_count(s));
  ASSERT_EQ(static_cast<std::size_t>(pd->GetNumberOfPoints()), s.points.size());
  double bb[6];
  pd->GetBounds(bb);
  // Y-up -> Z-up: (x, y, z) -> (x, -z, y); metres.
  EXPECT_NEAR(bb[0], 0, 1e-7);
  EXPECT_NEAR(bb[1], 0.556, 1e-7);
  EXPECT_NEAR(bb[2], -0.556, 1e-7);
  EXPECT_NEAR(bb[3], 0, 1e-7);
  EXPECT_NEAR(bb[4], 0, 1e-7);
  EXPECT_NEAR(bb[5], 0.5488, 1e-7);
  vtkDataArray* rgb = point_array(pd, "RGB");
  ASSERT_NE(rgb, nullptr);
  const double scale = kPi / 12;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto want = to_srgb8(s.point_radiosity[i] / kPi, scale, 0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb->GetComponent(static_cast<vtkIdType>(i), k), want[static_cast<std::size_t>(k)]);
  }
  const std::string text = test::slurp(dir / "box.ply");
  EXPECT_NE(text.find("comment exposure mode=white value=12 scale=0.26179938779914941\n"), std::string::npos);
  EXPECT_NE(text.find("comment unit m (scene unit mm, x 0.001)\n"), std::string::npos);
  EXPECT_NE(text.find("comment up z (scene up y)\n"), std::string::npos);
}

TEST(ViewerExport, ObjWithVertexColoursAndMtl) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  ExportOptions o;
  o.exposure = {Exposure::Mode::scale, 0.3};
  export_mesh(s, dir / "box.obj", o);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"box.mtl", "box.obj"}));
  const auto pd = read_obj_vtk(dir / "box.obj");
  EXPECT_TRUE(all_triangles(pd));
  EXPECT_EQ(static_cast<std::size_t>(pd->GetNumberOfPolys()), triangle_count(s));
  ASSERT_NE(point_array(pd, "Normals"), nullptr);
  double bb[6];
  pd->GetBounds(bb);
  EXPECT_NEAR(bb[1], 556, 1e-4);  // the scene's unit (mm) by default; float precision
  // VTK's OBJ reader skips vertex colours: read the `v` lines as text.
  std::istringstream in(test::slurp(dir / "box.obj"));
  int colours = 0;
  int surface = -1;  // the floor and the wall have points at the same place: match per `o`
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("o ", 0) == 0) {
      const auto it = std::find(s.surface_names.begin(), s.surface_names.end(), line.substr(2));
      ASSERT_NE(it, s.surface_names.end()) << line;
      surface = static_cast<int>(it - s.surface_names.begin());
    }
    if (line.rfind("v ", 0) != 0) continue;
    ASSERT_GE(surface, 0);
    std::istringstream v(line.substr(2));
    double x, y, z, r, g, b;
    ASSERT_TRUE(v >> x >> y >> z >> r >> g >> b) << line;
    const Rgb& want = s.point_radiosity[point_at(s, {x, y, z}, 1, surface_points(s, surface))];
    // %.6f: within 5e-7 of the sRGB value.
    EXPECT_NEAR(r, srgb_encode(want.r / kPi * 0.3), 6e-7);
    EXPECT_NEAR(g, srgb_encode(want.g / kPi * 0.3), 6e-7);
    EXPECT_NEAR(b, srgb_encode(want.b / kPi * 0.3), 6e-7);
    ++colours;
  }
  EXPECT_EQ(colours, pd->GetNumberOfPoints());
  const std::string obj = test::slurp(dir / "box.obj");
  EXPECT_NE(obj.find("mtllib box.mtl\n"), std::string::npos);
  EXPECT_NE(obj.find("o floor\n"), std::string::npos);
  EXPECT_NE(obj.find("# exposure mode=scale value=0.29999999999999999 scale=0.29999999999999999\n"), std::string::npos);
  EXPECT_NE(test::slurp(dir / "box.mtl").find("Kd 1 1 1\n"), std::string::npos);
}

TEST(ViewerExport, OntoInputNonConvexPolygonCornersShowThePicture) {
  TempDir dir;
  // An L of three unit squares (cells) in z = 0; the input polygon is the L's outline.
  BakedSolution s;
  s.surface_names = {"L"};
  auto f = [](double x, double y) { return Rgb{x, y, 1}; };  // linear: the picture is exact
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      s.points.push_back({double(i), double(j), 0});
      s.point_radiosity.push_back(f(i, j));
    }
  auto p = [](int i, int j) { return j * 3 + i; };
  for (auto [i, j] : std::vector<std::pair<int, int>>{{0, 0}, {1, 0}, {0, 1}}) {
    s.cells.push_back({p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)});
    s.cell_surface.push_back(0);
    s.cell_input_polygon.push_back(0);
    s.cell_radiosity.push_back({1, 1, 1});
    s.cell_reflectance.push_back({0.5, 0.5, 0.5});
    s.cell_emission.push_back({0, 0, 0});
  }
  s.input_points = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  s.input_polygons = {{0, 1, 2, 3, 4, 5}};
  s.input_polygon_surface = {0};
  s.input_polygon_material = {0};
  ExportOptions o;
  o.onto = ExportOptions::Onto::input;
  o.exposure = {Exposure::Mode::ev, -2};
  export_mesh(s, dir / "l.ply", o);
  const auto pd = read_ply_vtk(dir / "l.ply");
  ASSERT_EQ(pd->GetNumberOfPoints(), 6);
  ASSERT_EQ(pd->GetNumberOfPolys(), 4);  // n - 2 triangles, no new vertices
  EXPECT_TRUE(all_triangles(pd));
  // The triangles cover the L (area 3), not its convex hull (3.5).
  double area = 0;
  vtkNew<vtkIdList> ids;
  pd->GetPolys()->InitTraversal();
  while (pd->GetPolys()->GetNextCell(ids)) {
    double a[3], b[3], c[3];
    pd->GetPoint(ids->GetId(0), a);
    pd->GetPoint(ids->GetId(1), b);
    pd->GetPoint(ids->GetId(2), c);
    area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));  // CCW: positive
  }
  EXPECT_NEAR(area, 3, 1e-12);
  vtkDataArray* rgb = point_array(pd, "RGB");
  ASSERT_NE(rgb, nullptr);
  for (vtkIdType i = 0; i < 6; ++i) {
    double q[3];
    pd->GetPoint(i, q);
    const auto want = to_srgb8(f(q[0], q[1]) / kPi, 0.25, 0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb->GetComponent(i, k), want[static_cast<std::size_t>(k)]) << i;
  }
}

TEST(ViewerExport, OntoInputWeldsSharedCornersPerSurfaceAndMaterial) {
  // Two coplanar input polygons side by side sharing the edge x = 1, each with its own
  // cell and its own points there (B = 1 on the left, 3 on the right).
  auto make = [](int material_b) {
    BakedSolution s;
    s.surface_names = {"floor"};
    s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
    s.point_radiosity = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {3, 3, 3}, {3, 3, 3}, {3, 3, 3}, {3, 3, 3}};
    s.cells = {{0, 1, 2, 3}, {4, 5, 6, 7}};
    s.cell_surface = {0, 0};
    s.cell_input_polygon = {0, 1};
    s.cell_radiosity = {{1, 1, 1}, {3, 3, 3}};
    s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}};
    s.input_points = s.points;
    s.input_polygons = {{0, 1, 2, 3}, {4, 5, 6, 7}};
    s.input_polygon_surface = {0, 0};
    s.input_polygon_material = {0, material_b};
    return s;
  };
  TempDir dir;
  ExportOptions o;
  o.onto = ExportOptions::Onto::input;
  o.exposure = {Exposure::Mode::scale, 1};
  export_mesh(make(0), dir / "same.glb", o);
  export_mesh(make(1), dir / "other.glb", o);
  auto radiosity_at_x1 = [](vtkPolyData* pd) {
    std::vector<double> out;
    vtkDataArray* r = pd->GetPointData()->GetArray("_RADIOSITY");
    for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
      double q[3];
      pd->GetPoint(i, q);
      if (q[0] == 1) out.push_back(r->GetComponent(i, 0));
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto same = read_gltf_vtk(dir / "same.glb");
  ASSERT_EQ(same.size(), 1u);
  EXPECT_EQ(same[0]->GetNumberOfPoints(), 6);  // welded: 8 corners, 2 shared
  EXPECT_EQ(radiosity_at_x1(same[0]), (std::vector<double>{2, 2}));  // the mean of 1 and 3
  const auto other = read_gltf_vtk(dir / "other.glb");
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other[0]->GetNumberOfPoints(), 8);  // another material stays sharp
  EXPECT_EQ(radiosity_at_x1(other[0]), (std::vector<double>{1, 1, 3, 3}));
}

namespace {

// A hand-built lightmap for the box: the floor's chart on the left half of a 4 x 2 atlas,
// the back wall's on the right (u = x / 1112 (+ 0.5), v = z / 556 or y / 548.8).
Lightmap box_lightmap() {
  Lightmap lm;
  lm.image.width = 4;
  lm.image.height = 2;
  for (int i = 0; i < 8; ++i) {
    lm.image.rgb.insert(lm.image.rgb.end(), {0.1f * static_cast<float>(i), 0.05f, 0.2f});
    lm.image.coverage.push_back(1);
  }
  lm.polygon_uv = {{{0, 0}, {0, 1}, {0.5, 1}, {0.5, 0}}, {{0.5, 0}, {0.5, 1}, {1, 1}, {1, 0}}};
  lm.texel_size = 139;
  return lm;
}

}  // namespace

TEST(ViewerExport, GlbWithLightmapEmbedsThePngAndHasUvs) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  const Lightmap lm = box_lightmap();
  ExportOptions o;
  o.lightmap = &lm;
  o.lightmap_exr = "box_lightmap.exr";
  o.exposure = {Exposure::Mode::ev, 0};
  export_mesh(s, dir / "box.glb", o);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"box.glb"});
  const Gltf g = load_gltf(dir / "box.glb");
  check_structure(g);
  EXPECT_EQ(g.doc["asset"]["extras"]["lightmap_exr"], "box_lightmap.exr");
  const json& image = g.doc["images"][0];
  EXPECT_EQ(image["mimeType"], "image/png");
  const json& view = g.doc["bufferViews"][image["bufferView"].get<std::size_t>()];
  EXPECT_EQ(g.bin.substr(view.value("byteOffset", 0u), 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  const json& attributes = g.doc["meshes"][0]["primitives"][0]["attributes"];
  EXPECT_FALSE(attributes.contains("COLOR_0"));  // the light is in the texture
  // Floor UVs: u = x / 1112, v = z / 556 (x, z in mm; float: 1e-7).
  const auto pos = accessor_floats(g, attributes["POSITION"]);
  const auto uv = accessor_floats(g, attributes["TEXCOORD_0"]);
  ASSERT_EQ(uv.size() / 2, pos.size() / 3);
  for (std::size_t i = 0; i < uv.size() / 2; ++i) {
    EXPECT_NEAR(uv[2 * i], pos[3 * i] * 1000 / 1112, 1e-6);
    EXPECT_NEAR(uv[2 * i + 1], pos[3 * i + 2] * 1000 / 556, 1e-6);
  }
  // VTK's reader sees the texture coordinates too.
  const auto blocks = read_gltf_vtk(dir / "box.glb");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_NE(point_array(blocks[0], "TEXCOORD_0"), nullptr);
}

TEST(ViewerExport, GltfAndObjWithLightmapWriteThePngBeside) {
  TempDir dir;
  const BakedSolution s = test::box_solution();
  const Lightmap lm = box_lightmap();
  ExportOptions o;
  o.lightmap = &lm;
  o.onto = ExportOptions::Onto::input;
  export_mesh(s, dir / "box.gltf", o);
  export_mesh(s, dir / "box.obj", o);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"box.bin", "box.gltf", "box.mtl", "box.obj",
                                                     "box_lightmap.png"}));
  const Gltf g = load_gltf(dir / "box.gltf");
  check_structure(g);
  EXPECT_EQ(g.doc["images"][0]["uri"], "box_lightmap.png");
  // Onto the input mesh the UVs are the lightmap's polygon_uv, corner by corner.
  const json& attributes = g.doc["meshes"][1]["primitives"][0]["attributes"];
  const auto uv = accessor_floats(g, attributes["TEXCOORD_0"]);
  const auto pos = accessor_floats(g, attributes["POSITION"]);
  ASSERT_EQ(uv.size(), 8u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(uv[2 * i], 0.5 + pos[3 * i] * 1000 / 1112, 1e-6);
    EXPECT_NEAR(uv[2 * i + 1], pos[3 * i + 1] * 1000 / 548.8, 1e-6);
  }
  EXPECT_NE(test::slurp(dir / "box.mtl").find("map_Kd box_lightmap.png\n"), std::string::npos);
  const std::string obj = test::slurp(dir / "box.obj");
  std::size_t vt = 0;
  for (std::size_t at = 0; (at = obj.find("\nvt ", at)) != std::string::npos; ++at) ++vt;
  EXPECT_EQ(vt, 8u);
  const std::string png = test::slurp(dir / "box_lightmap.png");
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(ViewerExport, PngRecordsTheExposureScale) {
  TempDir dir;
  Image img;
  img.width = 2;
  img.height = 1;
  img.rgb = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
  img.coverage = {1, 1};
  const Exposure e{Exposure::Mode::white, 2};
  write_image(img, dir / "a.png", kPi / 2, 0, exposure_record(e, kPi / 2));
  write_image(img, dir / "b.png", 0.5, 1);  // the old form: the scale x 2^ev
  auto description = [](const std::filesystem::path& p) {
    auto in = OIIO::ImageInput::open(p.string());
    EXPECT_TRUE(in);
    if (!in) return std::string();
    return std::string(in->spec().get_string_attribute("ImageDescription"));
  };
  EXPECT_EQ(description(dir / "a.png"), "exposure mode=white value=2 scale=1.5707963267948966");
  EXPECT_EQ(description(dir / "b.png"), "exposure scale=1");
}

TEST(ViewerExport, OntoInputOfARealBakeThroughTheVtp) {
  // A non-convex L floor lit by an emitting square above it: meshed, solved, baked,
  // written to and read from a .vtp, then exported onto the input mesh.
  meshing::Scene scene;
  scene.surfaces = {{"floor"}, {"lamp"}};
  scene.materials = {{"white", {0.5, 0.5, 0.5}, {}}, {"lamp", {0, 0, 0}, {10, 10, 10}}};
  meshing::Polygon floor;
  floor.vertices = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  meshing::Polygon lamp;
  lamp.vertices = {{0, 0, 1}, {0, 2, 1}, {2, 2, 1}, {2, 0, 1}};  // facing -z
  lamp.material = 1;
  lamp.surface = 1;
  scene.polygons = {floor, lamp};
  meshing::MeshingOptions mo;
  mo.patch_size = 0.5;
  mo.element_size = 0.25;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, mo);
  const solver::Solution sol = solver::solve(scene, h, solver::SolverSettings{});
  TempDir dir;
  write_solution(make_baked_solution(scene, h, sol, {}), dir / "l.vtp");
  const BakedSolution s = read_solution(dir / "l.vtp");
  ASSERT_EQ(s.input_polygons.size(), 2u);

  ExportOptions o;
  o.onto = ExportOptions::Onto::input;
  export_mesh(s, dir / "l.glb", o);
  const auto blocks = read_gltf_vtk(dir / "l.glb");
  ASSERT_EQ(blocks.size(), 2u);
  EXPECT_EQ(blocks[0]->GetNumberOfPolys(), 4);  // the L: 6 corners, 4 triangles
  EXPECT_EQ(blocks[0]->GetNumberOfPoints(), 6);
  EXPECT_EQ(blocks[1]->GetNumberOfPolys(), 2);
  // The L's corners are element corners: what the picture shows there is the floor's
  // point radiosity at that place.
  const std::vector<std::size_t> among = surface_points(s, 0);
  vtkDataArray* r = point_array(blocks[0], "_RADIOSITY");
  ASSERT_NE(r, nullptr);
  for (vtkIdType i = 0; i < blocks[0]->GetNumberOfPoints(); ++i) {
    double q[3];
    blocks[0]->GetPoint(i, q);
    // glTF is Y-up, metres: the scene's (x, y, z) (Y-up assumed, unit m) is unchanged.
    const Rgb& want = s.point_radiosity[point_at(s, {q[0], q[1], q[2]}, 1, among)];
    EXPECT_GT(want.r, 0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r->GetComponent(i, k), want[k], 1e-6 * want[k]);
  }
}
