// glTF, PLY and STL readers: valid files with hand-checked values, malformed ones refused
// with the file and the position in the message, and their use from TOML scenes.
#include <gtest/gtest.h>

#include <cmath>

#include "gltf_test_util.h"
#include "meshing_test_util.h"
#include "rad/meshing/mesh_formats.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using test::GltfParts;
using test::ScratchDir;

constexpr double kPi = 3.14159265358979323846;

// Coordinates pass through float32 (glTF, binary STL/PLY) and one affine map: 1e-12 is
// far below float's 6e-8 relative step at these magnitudes, and the inputs are exact in
// float (0, 0.5, 1, 2, ...), so anything above 1e-12 is a real error.
void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

Material grey() { return Material{"grey", {0.5, 0.5, 0.5}, {}}; }

// --- glTF ------------------------------------------------------------------------------

TEST(MeshingGltf, ReadsNodesMaterialsAndLights) {
  ScratchDir dir;
  GltfParts g;
  // Node 0 moves its child up by 2 m; the child (node 1, unnamed, so the mesh's name) scales
  // by 2; node 2 carries a point light of 683/(4 pi) cd -> 1 W per unit colour.
  g.nodes = R"([{"name":"root","translation":[0,2,0],"children":[1,2]},{"mesh":0,"scale":[2,2,2]},)"
            R"({"name":"lamp","translation":[0.5,1,0.5],"extensions":{"KHR_lights_punctual":{"light":0}}}])";
  g.materials = R"([{"name":"lamp_shade","pbrMetallicRoughness":{"baseColorFactor":[0.5,0.25,0.125,1]},)"
                R"("emissiveFactor":[1,0.5,0],"extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":2}}}])";
  g.extra = R"("extensionsUsed":["KHR_lights_punctual","KHR_materials_emissive_strength"],)"
            R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"point","color":[1,0.5,0.25],"intensity":54.35141306588226}]}},)";
  const fs::path path = dir.write("lit.gltf", test::gltf_embedded(g));
  Scene s;
  s.unit = "mm";
  s.meters_per_unit = 0.001;
  load_gltf(path, s, nullptr);
  // The square's two triangles are joined back into the square (merge_coplanar_triangles).
  ASSERT_EQ(s.polygons.size(), 1u);
  ASSERT_EQ(s.polygons[0].vertices.size(), 4u);
  ASSERT_EQ(s.surfaces.size(), 1u);
  EXPECT_EQ(s.surfaces[0].name, "square");  // node 1 has no name: the mesh's
  // (0,0,1) m scaled by 2, raised by 2 m, in mm.
  expect_vec(s.polygons[0].vertices[1], {0, 2000, 2000}, 1e-9);
  expect_vec(s.polygons[0].vertices[2], {2000, 2000, 2000}, 1e-9);
  // Counter-clockwise seen from +y: the normal is +y (the winding is kept).
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "lamp_shade");
  EXPECT_DOUBLE_EQ(s.materials[0].rho.g, 0.25);
  // emissiveFactor x strength is radiance; E = pi L.
  EXPECT_NEAR(s.materials[0].emission.r, 2 * kPi, 1e-12);
  EXPECT_NEAR(s.materials[0].emission.g, kPi, 1e-12);
  EXPECT_EQ(s.materials[0].emission.b, 0);
  ASSERT_EQ(s.lights.size(), 1u);
  expect_vec(s.lights[0].position, {500, 3000, 500}, 1e-9);
  // 4 pi I / 683 with I = 683 / (4 pi) = 54.35141306588226 cd (as Python prints it): 1 W to 1e-12.
  EXPECT_NEAR(s.lights[0].power_W, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.lights[0].color.b, 0.25);
}

TEST(MeshingGltf, SpotLightTakesItsConeAndDirectionFromTheNode) {
  ScratchDir dir;
  GltfParts g;
  // Rotated by 90 degrees about x (quaternion (sin 45, 0, 0, cos 45)): local -z -> +y.
  g.nodes = R"([{"name":"floor","mesh":0},{"name":"spot","translation":[1,2,3],)"
            R"("rotation":[0.7071067811865476,0,0,0.7071067811865476],"extensions":{"KHR_lights_punctual":{"light":0}}}])";
  g.scenes = R"([{"nodes":[0,1]}])";
  g.extra = R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"spot","intensity":2,)"
            R"("spot":{"innerConeAngle":0.25,"outerConeAngle":0.5}}]}},)";
  const fs::path path = dir.write("spot.gltf", test::gltf_embedded(g));
  Scene s;
  load_gltf(path, s, nullptr);
  ASSERT_EQ(s.lights.size(), 1u);
  const PointLight& l = s.lights[0];
  expect_vec(l.position, {1, 2, 3});
  expect_vec(l.spot_direction, {0, 1, 0}, 1e-15);
  EXPECT_DOUBLE_EQ(l.spot_inner_rad, 0.25);
  EXPECT_DOUBLE_EQ(l.spot_outer_rad, 0.5);
  EXPECT_NEAR(l.power_W, 4 * kPi * 2 / 683, 1e-15);
  // The attenuation: 1 inside the inner cone, 0 outside the outer one, glTF's curve between.
  EXPECT_EQ(spot_attenuation(l, {0, 1, 0}), 1.0);
  EXPECT_EQ(spot_attenuation(l, normalized(Vec3{std::sin(0.6), std::cos(0.6), 0})), 0.0);
  const double a = std::cos(0.375), t = (a - std::cos(0.5)) / (std::cos(0.25) - std::cos(0.5));
  EXPECT_NEAR(spot_attenuation(l, {std::sin(0.375), std::cos(0.375), 0}), t * t, 1e-12);
  EXPECT_NO_THROW(validate_scene([&] { Scene v = s; v.source = "x"; return v; }()));
}

TEST(MeshingGltf, GlbMatrixMirrorAndDefaultMaterial) {
  ScratchDir dir;
  GltfParts g;
  // A column-major matrix mirroring x and moving by (5, 0, 0): the winding is reversed so
  // the face still lights +y.
  g.nodes = R"([{"name":"mirrored","mesh":0,"matrix":[-1,0,0,0, 0,1,0,0, 0,0,1,0, 5,0,0,1]}])";
  std::string json = test::gltf_json(g, "");
  // No material on the primitive: reflectance 0.8 with a warning.
  json.replace(json.find(R"(,"material":0)"), 13, "");
  const fs::path path = dir.write("m.GLB", test::make_glb(json, test::gltf_bin()));
  const Scene s = load_scene(path);  // a bare .glb (extension in capitals), metres
  ASSERT_EQ(s.polygons.size(), 1u);  // the square, its triangles joined
  ASSERT_EQ(s.polygons[0].vertices.size(), 4u);
  EXPECT_EQ(s.surfaces[0].name, "mirrored");
  EXPECT_EQ(s.materials[0].name, "gltf_default");
  EXPECT_DOUBLE_EQ(s.materials[0].rho.r, 0.8);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("no material"), std::string::npos) << s.warnings[0];
  // The square (0,0,0),(0,0,1),(1,0,1),(1,0,0) -> mirrored (5,0,0),(5,0,1),(4,0,1),(4,0,0),
  // its winding reversed.
  const auto& v = s.polygons[0].vertices;
  expect_vec(v[0], {4, 0, 0});
  expect_vec(v[1], {4, 0, 1});
  expect_vec(v[2], {5, 0, 1});
  expect_vec(v[3], {5, 0, 0});
  const Vec3 n = cross(v[1] - v[0], v[2] - v[0]);
  EXPECT_GT(n.y, 0);
}

TEST(MeshingGltf, ExternalBufferAndNonIndexedPrimitive) {
  ScratchDir dir;
  dir.write("sq.bin", test::gltf_bin());
  std::string json = test::gltf_json({}, "sq.bin");
  // Non-indexed: the first 3 positions are one triangle.
  json.replace(json.find(R"("indices":1,)"), 12, "");
  json.replace(json.find(R"("count":4)"), 9, R"("count":3)");
  const fs::path path = dir.write("ext.gltf", json);
  Scene s;
  load_gltf(path, s, nullptr);
  ASSERT_EQ(s.polygons.size(), 1u);
  expect_vec(s.polygons[0].vertices[2], {1, 0, 1});
  // A missing external buffer is an error naming the .gltf (tinygltf's message).
  const fs::path missing = dir.write("missing.gltf", test::gltf_json({}, "nowhere.bin"));
  const std::string what = expect_input_error([&] { Scene t; load_gltf(missing, t, nullptr); }, missing, 0, "");
  EXPECT_NE(what.find("nowhere.bin"), std::string::npos) << what;
  // A uri naming a folder is refused, not read.
  fs::create_directories(dir.path() / "folder.bin");
  const fs::path folder = dir.write("folder.gltf", test::gltf_json({}, "folder.bin"));
  expect_input_error([&] { Scene t; load_gltf(folder, t, nullptr); }, folder, 0, "folder.bin");
}

TEST(MeshingGltf, StripsAndFans) {
  ScratchDir dir;
  for (const char* mode : {"5", "6"}) {
    GltfParts g;
    g.mode = mode;  // 6 indices: strip -> 4 triangles, fan -> 4 triangles (some degenerate)
    const fs::path path = dir.write(std::string("m") + mode + ".gltf", test::gltf_embedded(g));
    Scene s;
    load_gltf(path, s, nullptr);
    // Index list 0 1 2 0 2 3: strip triangles (0,1,2) (2,1,0)->reversed pair... each
    // non-degenerate one has area 0.5; degenerate ones are dropped with a warning.
    // Coplanar neighbours facing the same way are joined, which keeps the area.
    double area = 0;
    for (const Polygon& p : s.polygons) {
      Vec3 newell{};
      for (size_t k = 0; k < p.vertices.size(); ++k)
        newell += cross(p.vertices[k], p.vertices[(k + 1) % p.vertices.size()]);
      area += 0.5 * length(newell);
    }
    EXPECT_GT(s.polygons.size(), 0u) << mode;
    EXPECT_LE(s.polygons.size() + s.warnings.size(), 4u) << mode;
    EXPECT_NEAR(area, 0.5 * double(4 - s.warnings.size()), 1e-12) << mode;  // each kept triangle: 0.5
  }
}

TEST(MeshingGltf, MalformedFilesNameFileAndPlace) {
  ScratchDir dir;
  auto load = [](const fs::path& p) { return [p] { Scene s; load_gltf(p, s, nullptr); }; };
  {
    const fs::path p = dir.write("trunc.gltf", test::gltf_embedded().substr(0, 50));
    expect_input_error(load(p), p, 0, "");  // tinygltf's JSON message follows "FILE: "
  }
  {
    GltfParts g;
    g.index_component = "5126";  // float indices
    const fs::path p = dir.write("ct.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "mesh 0 'square' primitive 0: accessor 1: wrong component type 5126");
  }
  {
    std::string bin = test::gltf_bin();
    bin[48] = 9;  // index 9 of 4 positions
    const fs::path p = dir.write("idx.glb", test::make_glb(test::gltf_json({}, ""), bin));
    expect_input_error(load(p), p, 0, "accessor 1: index 9 (element 0) is out of range (4 positions)");
  }
  {
    GltfParts g;
    g.materials = R"([{"name":"white","pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1]}}])";
    const fs::path p = dir.write("rho.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "material 0 'white': baseColorFactor component 1 is outside [0,1)");
  }
  {
    GltfParts g;
    g.mode = "1";
    const fs::path p = dir.write("lines.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "mesh 0 'square' primitive 0: points and lines carry no area");
  }
  {
    GltfParts g;
    g.nodes = R"([{"name":"floor","mesh":0,"extensions":{"KHR_lights_punctual":{"light":0}}}])";
    g.extra = R"("extensions":{"KHR_lights_punctual":{"lights":[{"name":"sun","type":"directional"}]}},)";
    const fs::path p = dir.write("sun.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "light 0 'sun': 'directional' lights are not supported");
  }
  {
    GltfParts g;
    g.nodes = R"([{"name":"floor","mesh":0,"extensions":{"KHR_lights_punctual":{"light":0}}}])";
    g.extra = R"("extensions":{"KHR_lights_punctual":{"lights":[{"name":"s","type":"spot","spot":{"innerConeAngle":0.5,"outerConeAngle":0.4}}]}},)";
    const fs::path p = dir.write("cone.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "light 0 's': the spot cone needs 0 <= innerConeAngle < outerConeAngle");
  }
  {
    std::string json = test::gltf_json({}, "");
    json.replace(json.find(R"("count":4)"), 9, R"("count":5)");
    const fs::path p = dir.write("acc.glb", test::make_glb(json, test::gltf_bin()));
    expect_input_error(load(p), p, 0, "accessor 0: 5 elements run past the end of buffer view 0");
  }
  {
    std::string glb = test::glb_file();
    glb[8] = char(glb[8] + 4);  // header length no longer the file's
    const fs::path p = dir.write("len.glb", glb);
    expect_input_error(load(p), p, 0, "byte 8: GLB header gives length");
  }
  {
    GltfParts g;
    g.nodes = R"([{"name":"a","mesh":0,"children":[0]}])";
    const fs::path p = dir.write("cycle.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "node 0 is reached twice");
  }
  {
    // A chain of 5000 nodes: refused at depth 1000 instead of recursing to the end.
    GltfParts g;
    g.nodes = "[";
    for (int i = 0; i < 5000; ++i)
      g.nodes += (i ? "," : "") + (i + 1 < 5000 ? R"({"children":[)" + std::to_string(i + 1) + "]}" : R"({"mesh":0})");
    g.nodes += "]";
    const fs::path p = dir.write("deep.gltf", test::gltf_embedded(g));
    expect_input_error(load(p), p, 0, "node 1000: the node hierarchy is deeper than 1000 levels");
  }
}

// --- PLY -------------------------------------------------------------------------------

const char* kPlyHeaderTail =
    "element vertex 5\n"
    "property float x\nproperty float y\nproperty double z\nproperty uchar red\n"
    "element face 2\n"
    "property list uchar int vertex_indices\nproperty float quality\n"
    "element edge 1\nproperty int v1\nproperty int v2\n"
    "end_header\n";

TEST(MeshingPly, AsciiAndBinaryGiveTheSamePolygons) {
  ScratchDir dir;
  const std::string ascii = std::string("ply\nformat ascii 1.0\ncomment a quad and a triangle\n") +
                            kPlyHeaderTail +
                            "0 0 0 255\n1 0 0 0\n1 0 1 0\n0 0 1 0\n0 1 0 7\n"
                            "4 0 3 2 1 0.5\n3 0 1 4 1\n"
                            "0 1\n";
  // The same in both binary byte orders.
  auto binary = [&](bool big) {
    std::string out = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\n" + kPlyHeaderTail;
    auto put = [&](const void* p, size_t n) {
      std::string b(static_cast<const char*>(p), n);
      if (big) std::reverse(b.begin(), b.end());
      out += b;
    };
    const float v[5][2] = {{0, 0}, {1, 0}, {1, 0}, {0, 0}, {0, 1}};
    const double z[5] = {0, 0, 1, 1, 0};
    for (int i = 0; i < 5; ++i) {
      put(&v[i][0], 4);
      put(&v[i][1], 4);
      put(&z[i], 8);
      out += char(0);
    }
    const std::vector<std::vector<int32_t>> faces = {{0, 3, 2, 1}, {0, 1, 4}};
    for (const auto& f : faces) {
      out += char(f.size());
      for (int32_t i : f) put(&i, 4);
      const float q = 1;
      put(&q, 4);
    }
    const int32_t e[2] = {0, 1};
    put(&e[0], 4);
    put(&e[1], 4);
    return out;
  };
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"a.ply", ascii}, {"le.ply", binary(false)}, {"be.PLY", binary(true)}}) {
    const fs::path path = dir.write(name, text);
    Scene s;
    load_ply(path, s, nullptr, grey(), "");
    ASSERT_EQ(s.polygons.size(), 2u) << name;
    EXPECT_EQ(s.polygons[0].vertices.size(), 4u) << name;  // the quad stays a quad
    EXPECT_EQ(s.polygons[1].vertices.size(), 3u) << name;
    expect_vec(s.polygons[0].vertices[1], {0, 0, 1});
    expect_vec(s.polygons[1].vertices[2], {0, 1, 0});
    ASSERT_EQ(s.surfaces.size(), 1u);
    EXPECT_EQ(s.surfaces[0].name, fs::path(name).stem().string());
    EXPECT_EQ(s.materials[0].name, "grey");
    if (name == "a.ply") {
      EXPECT_EQ(s.polygons[1].line, 22);  // its line in the file (15 header lines, 5 vertices)
    }
  }
}

TEST(MeshingPly, WarpedPolygonSplitDegenerateDroppedMirrorReversed) {
  ScratchDir dir;
  // A quad with one corner 0.1 off its plane, a zero-area triangle, a flat triangle.
  const fs::path path = dir.write("w.ply",
                                  "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\n"
                                  "property float y\nproperty float z\nelement face 3\n"
                                  "property list uchar uint vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n1 1 0.1\n0 1 0\n2 0 0\n3 0 0\n"
                                  "4 0 1 2 3\n3 0 4 5\n3 0 1 3\n");
  Scene s;
  load_ply(path, s, nullptr, grey(), "");
  ASSERT_EQ(s.polygons.size(), 3u);  // the warped quad's 2 triangles + the flat triangle
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find(path.string() + ":16: face 0: non-planar face"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[1].find(path.string() + ":17: face 1: degenerate (zero-area) face dropped"), std::string::npos)
      << s.warnings[1];
  // A mirroring transform (x -> -x) reverses the order: the flat triangle still faces +z.
  Scene m;
  const double mirror[12] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  load_ply(path, m, mirror, grey(), "");
  const auto& v = m.polygons.back().vertices;
  EXPECT_GT(cross(v[1] - v[0], v[2] - v[0]).z, 0);
  expect_vec(v[0], {0, 1, 0});
  expect_vec(v[2], {0, 0, 0});
}

TEST(MeshingPly, MalformedFilesNameFileAndPlace) {
  ScratchDir dir;
  auto load = [](const fs::path& p) { return [p] { Scene s; load_ply(p, s, nullptr, grey(), ""); }; };
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                           "property float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n";
  {
    const fs::path p = dir.write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 0\n");
    expect_input_error(load(p), p, 3, "the header has no 'end_header'");
  }
  {
    const fs::path p = dir.write("num.ply", head + "0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n");
    expect_input_error(load(p), p, 11, "malformed number 'x' for property 'z'");
  }
  {
    const fs::path p = dir.write("range.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
    expect_input_error(load(p), p, 13, "face 0: vertex index 5 is out of range (3 vertices)");
  }
  {
    const fs::path p = dir.write("short.ply", head + "0 0 0\n1 0 0\n");
    expect_input_error(load(p), p, 11, "the file ends in element 'vertex' (2 of 3 read)");
  }
  {
    const fs::path p = dir.write("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
    expect_input_error(load(p), p, 2, "unknown PLY format 'binary_middle_endian'");
  }
  {
    const fs::path p = dir.write("few.ply", head + "0 0 0\n1 0 0\n0 1\n3 0 1 2\n");
    expect_input_error(load(p), p, 12, "too few values (property 'z' missing)");
  }
  {
    const fs::path p = dir.write("nan.ply", head + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n");
    expect_input_error(load(p), p, 11, "vertex coordinate 'nan' is not finite");
  }
  {
    // Binary, cut inside the second vertex (header 159 bytes + 12 + 4).
    std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n";
    const size_t header = bin.size();
    bin += std::string(16, '\0');
    const fs::path p = dir.write("cut.ply", bin);
    expect_input_error(load(p), p, 0,
                       "byte " + std::to_string(header) + ": element 'vertex' declares 3 instances but only 16 bytes are left");
  }
}

// --- STL -------------------------------------------------------------------------------

TEST(MeshingStl, AsciiAndBinaryIncludingASolidHeader) {
  ScratchDir dir;
  const std::string ascii =
      "solid two\n"
      "  facet normal 0 0 0\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n      vertex 0 1 0\n"
      "    endloop\n  endfacet\n"
      "  facet normal 0 0 1\n    outer loop\n      vertex 1 0 0\n      vertex 1 1 0\n      vertex 0 1 0\n"
      "    endloop\n  endfacet\n"
      "endsolid two\n";
  const std::vector<std::vector<float>> tris = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"a.stl", ascii}, {"b.stl", test::binary_stl(tris)},
           // A binary file whose header starts with "solid": the size decides.
           {"c.STL", test::binary_stl(tris, "solid exported by a CAD tool")}}) {
    const fs::path path = dir.write(name, text);
    Scene s;
    const double shift[12] = {1, 0, 0, 10, 0, 1, 0, 0, 0, 0, 1, 0};
    load_stl(path, s, shift, grey(), "part");
    // The two facets are one square cut in two: joined back into it (merge_coplanar_triangles).
    ASSERT_EQ(s.polygons.size(), 1u) << name;
    ASSERT_EQ(s.polygons[0].vertices.size(), 4u) << name;
    expect_vec(s.polygons[0].vertices[0], {10, 0, 0});
    expect_vec(s.polygons[0].vertices[2], {11, 1, 0});
    // The winding is kept (the facet normal, 0 0 0 in the first, is ignored): +z.
    const auto& v = s.polygons[0].vertices;
    EXPECT_GT(cross(v[1] - v[0], v[2] - v[0]).z, 0) << name;
    EXPECT_EQ(s.surfaces[0].name, "part");
    if (name == "a.stl") {
      EXPECT_EQ(s.polygons[0].line, 2);  // the first facet's line
    }
  }
}

TEST(MeshingStl, MalformedFilesNameFileAndPlace) {
  ScratchDir dir;
  auto load = [](const fs::path& p) { return [p] { Scene s; load_stl(p, s, nullptr, grey(), ""); }; };
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n";
  {
    const fs::path p = dir.write("noloop.stl", "solid s\n" + facet + "endfacet\nendsolid s\n");
    expect_input_error(load(p), p, 7, "expected 'vertex' or 'endloop', found 'endfacet'");
  }
  {
    const fs::path p = dir.write("num.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n");
    expect_input_error(load(p), p, 4, "malformed number 'zero' in a vertex coordinate");
  }
  {
    const fs::path p = dir.write("four.stl", "solid s\n" + facet + "vertex 1 1 0\nendloop\nendfacet\nendsolid\n");
    expect_input_error(load(p), p, 2, "facet has 4 vertices; STL facets have 3");
  }
  {
    std::string bin = test::binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}});
    bin.pop_back();
    const fs::path p = dir.write("size.stl", bin);
    expect_input_error(load(p), p, 0, "byte 80: binary STL with 1 triangles must have 84 + 50 x 1 = 134 bytes, the file has 133");
  }
  {
    const float nan = std::nanf("");
    const fs::path p = dir.write("nan.stl", test::binary_stl({{0, 0, 0, 1, nan, 0, 0, 1, 0}}));
    expect_input_error(load(p), p, 0, "byte 108: triangle 0: vertex coordinate is not finite");
  }
  {
    const fs::path p = dir.write("tiny.stl", "abc");
    expect_input_error(load(p), p, 0, "3 bytes is too short for a binary STL");
  }
  {
    const fs::path p = dir.write("end.stl", "solid s\n" + facet + "endloop\nendfacet\n");
    expect_input_error(load(p), p, 9, "the file ends inside a solid (no 'endsolid')");
  }
}

// --- TOML scenes mixing the formats ----------------------------------------------------

TEST(MeshingMixed, TomlMixesFormatsWithUnitsMaterialsAndSurfaces) {
  ScratchDir dir;
  dir.write("box.OBJ", "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\ng floor\nf 1 4 3 2\n");
  dir.write("square.GLB", test::glb_file());
  dir.write("tri.stl", test::binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}}));
  dir.write("tri.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uchar int vertex_index\nend_header\n"
                       "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const fs::path scene = dir.write("s.toml",
                                   "unit = \"mm\"\n"
                                   "[[mesh]]\nfile = \"box.OBJ\"\nunit = \"cm\"\n"           // cm -> x10
                                   "[[mesh]]\nfile = \"square.GLB\"\ntranslate = [0, 5, 0]\n"  // metres -> x1000
                                   "[[mesh]]\nfile = \"tri.stl\"\nsurface = \"lamp\"\n"
                                   "material = { reflectance = [0.1, 0.2, 0.3], emission = [5, 5, 5] }\n"
                                   "[[mesh]]\nfile = \"tri.ply\"\nunit = \"m\"\nscale = 2\n"
                                   "material = { reflectance = [0.4, 0.4, 0.4] }\n");
  const Scene s = load_scene(scene);
  ASSERT_EQ(s.polygons.size(), 1u + 1u + 1u + 1u);  // the glTF square's two triangles joined
  ASSERT_EQ(s.surfaces.size(), 4u);
  EXPECT_EQ(s.surfaces[0].name, "floor");
  EXPECT_EQ(s.surfaces[1].name, "square/floor");  // the glTF node "floor" after the OBJ's: stem prefix
  EXPECT_EQ(s.surfaces[2].name, "lamp");
  EXPECT_EQ(s.surfaces[3].name, "tri");
  expect_vec(s.polygons[0].vertices[2], {10, 0, 10});
  expect_vec(s.polygons[1].vertices[2], {1000, 5, 1000}, 1e-9);  // unit before translate
  // STL material: emission is exitance as given (no pi).
  const Material& lamp = s.materials[s.polygons[2].material];
  EXPECT_EQ(lamp.name, "lamp");
  EXPECT_DOUBLE_EQ(lamp.rho.b, 0.3);
  EXPECT_DOUBLE_EQ(lamp.emission.g, 5);
  // PLY in metres, scaled by 2, in a mm scene: (1,0,0) m -> (2000,0,0) mm.
  expect_vec(s.polygons[3].vertices[1], {2000, 0, 0}, 1e-9);
  EXPECT_DOUBLE_EQ(s.materials[s.polygons[3].material].rho.r, 0.4);
}

// Regression: an OBJ whose mtllib names a device read it until memory ran out (/dev/zero)
// or blocked (a FIFO); every reader reads regular files only.
TEST(MeshingMixed, DevicesAreNotRead) {
  ScratchDir dir;
  const fs::path obj = dir.write("z.obj", "mtllib /dev/zero\nv 0 0 0\n");
  expect_input_error([&] { load_scene(obj); }, obj, 1, "cannot open file '/dev/zero': not a regular file");
  const fs::path ply = dir.write("s.toml", "[[mesh]]\nfile = \"/dev/null.ply\"\nmaterial = {}\n");
  expect_input_error([&] { load_scene(ply); }, ply, 2, "cannot open mesh file");
}

TEST(MeshingMixed, TomlSpotLight) {
  ScratchDir dir;
  dir.write("box.obj", "v 0 0 0\nv 1 0 0\nv 1 0 1\ng floor\nf 1 3 2\n");
  const std::string head = "[[mesh]]\nfile = \"box.obj\"\n[[light]]\nposition = [0, 2, 0]\npower_W = 5\n";
  const Scene s = load_scene(dir.write("s.toml", head + "spot_direction = [0, -2, 0]\nspot_inner_deg = 10\nspot_outer_deg = 30\n"));
  ASSERT_EQ(s.lights.size(), 1u);
  expect_vec(s.lights[0].spot_direction, {0, -1, 0});  // normalised
  EXPECT_NEAR(s.lights[0].spot_inner_rad, kPi / 18, 1e-15);
  EXPECT_NEAR(s.lights[0].spot_outer_rad, kPi / 6, 1e-15);
  {
    const fs::path p = dir.write("a.toml", head + "spot_direction = [0, -1, 0]\n");
    expect_input_error([&] { load_scene(p); }, p, 6, "a spot light needs both 'spot_direction' and 'spot_outer_deg'");
  }
  {
    const fs::path p = dir.write("b.toml", head + "spot_direction = [0, -1, 0]\nspot_inner_deg = 40\nspot_outer_deg = 30\n");
    expect_input_error([&] { load_scene(p); }, p, 7, "the spot cone needs 0 <= spot_inner_deg < spot_outer_deg <= 90, got 40 and 30");
  }
  {
    const fs::path p = dir.write("c.toml", head + "spot_direction = [0, 0, 0]\nspot_outer_deg = 30\n");
    expect_input_error([&] { load_scene(p); }, p, 6, "'spot_direction' must not be zero");
  }
}

TEST(MeshingMixed, TomlMeshErrors) {
  ScratchDir dir;
  dir.write("box.obj", "v 0 0 0\nv 1 0 0\nv 1 0 1\ng floor\nf 1 3 2\n");
  dir.write("t.stl", test::binary_stl({{0, 0, 0, 1, 0, 0, 0, 1, 0}}));
  auto scene = [&](const std::string& text) { return dir.write("s.toml", text); };
  {
    const fs::path p = scene("[[mesh]]\nfile = \"t.stl\"\n");
    expect_input_error([&] { load_scene(p); }, p, 1, "mesh carries no material: give one, e.g. material = {");
  }
  {
    const fs::path p = scene("[[mesh]]\nfile = \"box.obj\"\nmaterial = { reflectance = [0.1, 0.1, 0.1] }\n");
    expect_input_error([&] { load_scene(p); }, p, 3, "'material' is only for .ply and .stl meshes");
  }
  {
    const fs::path p = scene("[[mesh]]\nfile = \"t.stl\"\nmaterial = { reflectance = [1, 0.1, 0.1] }\n");
    expect_input_error([&] { load_scene(p); }, p, 3, "'reflectance' component 1 is outside [0,1)");
  }
  {
    const fs::path p = scene("[[mesh]]\nfile = \"t.stl\"\nmaterial = { rho = [0.1, 0.1, 0.1] }\n");
    expect_input_error([&] { load_scene(p); }, p, 3, "unknown key 'rho' in the mesh's material");
  }
  {
    const fs::path p = scene("[[mesh]]\nfile = \"box.obj\"\nunit = \"furlong\"\n");
    expect_input_error([&] { load_scene(p); }, p, 3, "unknown unit 'furlong'");
  }
  {
    const fs::path p = scene("[[mesh]]\nfile = \"box.3ds\"\n");
    expect_input_error([&] { load_scene(p); }, p, 2, "(expected .obj, .gltf, .glb, .ply or .stl)");
  }
  // A bare .stl on the command line: the message shows the TOML that gives a material.
  const std::string what = expect_input_error([&] { load_scene(dir.path() / "t.stl"); },
                                              dir.path() / "t.stl", 0, "carries no material");
  EXPECT_NE(what.find("[[mesh]]\n  file = \"t.stl\"\n  material = { reflectance"), std::string::npos) << what;
}

}  // namespace
}  // namespace rad::meshing
