// glTF 2.0 reading with tinygltf (private to meshing). Only geometry and material factors
// are used: images are never decoded (the image callback does nothing), cameras,
// animations, skins and morph targets are ignored.
#include <map>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>

#include <tiny_gltf.h>

#include "loader_common.h"
#include "mesh_common.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/mesh_formats.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using detail::Affine;
using detail::format_number;

constexpr double kPi = 3.14159265358979323846;
/// Luminous efficacy used to turn a glTF point light's candela into watts (the
/// photometric definition at 555 nm; docs/conventions.md).
constexpr double kLumensPerWatt = 683.0;
/// Reflectance given to primitives without a material (glTF's default is 1, which the
/// solver cannot take).
constexpr double kDefaultReflectance = 0.8;
constexpr int kMaxNodeDepth = 1000;

bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;
}

// External buffers are read through these: regular files only (a uri naming a folder, a
// FIFO or /dev/zero would otherwise block or read forever), nothing is ever written.
bool file_exists(const std::string& path, void*) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}
std::string expand_path(const std::string& path, void*) { return path; }
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void*) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (err) *err += "'" + path + "' is not a regular file. ";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (err) *err += "cannot open '" + path + "'. ";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}
bool write_nothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the glTF reader writes no files. ";
  return false;
}

/// A GLB's container, checked before tinygltf sees it (tinygltf trusts the chunk
/// lengths): "glTF", version 2, total length = file size, a JSON chunk first, then an
/// optional BIN chunk, every chunk inside the file.
void check_glb_container(const std::string& file, const std::string& data) {
  auto fail = [&](size_t offset, const std::string& message) {
    throw InputError(file, 0, "byte " + std::to_string(offset) + ": " + message);
  };
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(data[at + i]);
    return v;
  };
  if (data.size() < 20) fail(0, "file too short for a GLB (12-byte header and a chunk header)");
  if (data.compare(0, 4, "glTF") != 0) fail(0, "not a GLB file (it does not start with 'glTF')");
  if (u32(4) != 2) fail(4, "GLB version " + std::to_string(u32(4)) + " (only 2 is read)");
  if (u32(8) != data.size()) {
    fail(8, "GLB header gives length " + std::to_string(u32(8)) + " but the file has " +
                std::to_string(data.size()) + " bytes");
  }
  size_t at = 12;
  int chunk = 0;
  while (at < data.size()) {
    if (data.size() - at < 8) fail(at, "truncated chunk header");
    const uint64_t length = u32(at);
    const uint32_t type = u32(at + 4);
    if (length > data.size() - at - 8) {
      fail(at, "chunk of " + std::to_string(length) + " bytes runs past the end of the file");
    }
    if (chunk == 0 && type != 0x4E4F534Au) fail(at + 4, "the first chunk is not JSON");
    if (chunk == 0 && length == 0) fail(at, "empty JSON chunk");
    if (length % 4 != 0) fail(at, "chunk length " + std::to_string(length) + " is not a multiple of 4");
    at += 8 + length;
    ++chunk;
  }
}

class GltfReader {
 public:
  GltfReader(const fs::path& path, Scene& scene, const double transform[12])
      : path_(path), file_(path.string()), scene_(scene), names_(scene, path.stem().string()) {
    const Affine user = Affine::from(transform);
    user.mirrors(file_);  // refuses a singular map (the nodes' mirrors are decided per node)
    // Metres -> scene units first, then the scene file's placement.
    Affine to_units;
    const double s = 1.0 / scene.meters_per_unit;
    to_units.m = {s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0};
    base_ = user.then_after(to_units);
  }

  void run() {
    load_model();
    if (model_.scenes.empty()) fail("the file has no scene (nothing to place)");
    const int scene_index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (scene_index >= static_cast<int>(model_.scenes.size())) {
      fail("default scene " + std::to_string(scene_index) + " is out of range (" +
           std::to_string(model_.scenes.size()) + " scenes)");
    }
    visited_.assign(model_.nodes.size(), false);
    for (int root : model_.scenes[scene_index].nodes) visit(root, base_, 0);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const { throw InputError(file_, 0, message); }

  void load_model() {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(ignore_image, nullptr);
    loader.SetFsCallbacks(
        tinygltf::FsCallbacks{file_exists, expand_path, read_whole_file, write_nothing, nullptr});
    std::string err, warn;
    bool ok = false;
    const std::string data = detail::read_text_file(path_, file_, 0, "file");
    const std::string base_dir = path_.parent_path().string();
    if (detail::lower_extension(path_) == ".glb") {
      check_glb_container(file_, data);
      ok = loader.LoadBinaryFromMemory(&model_, &err, &warn,
                                       reinterpret_cast<const unsigned char*>(data.data()),
                                       static_cast<unsigned int>(data.size()), base_dir);
    } else {
      ok = loader.LoadASCIIFromString(&model_, &err, &warn, data.data(),
                                      static_cast<unsigned int>(data.size()), base_dir);
    }
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      for (char& c : err)
        if (c == '\n') c = ' ';
      fail(err.empty() ? "glTF could not be read" : err);
    }
  }

  static Affine local_transform(const tinygltf::Node& node, const std::string& where,
                                const std::function<void(const std::string&)>& failf) {
    Affine a;
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) failf(where + "'matrix' must have 16 numbers");
      const std::vector<double>& c = node.matrix;  // column-major
      a.m = {c[0], c[4], c[8], c[12], c[1], c[5], c[9], c[13], c[2], c[6], c[10], c[14]};
      return a;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) failf(where + "'translation' must have 3 numbers");
      for (int i = 0; i < 3; ++i) t[i] = node.translation[i];
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) failf(where + "'rotation' must have 4 numbers (a quaternion)");
      for (int i = 0; i < 4; ++i) q[i] = node.rotation[i];
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!(n > 0) || !std::isfinite(n)) failf(where + "'rotation' is not a unit quaternion");
      for (double& v : q) v /= n;
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) failf(where + "'scale' must have 3 numbers");
      for (int i = 0; i < 3; ++i) s[i] = node.scale[i];
    }
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a.m[4 * i + j] = r[i][j] * s[j];
      a.m[4 * i + 3] = t[i];
    }
    return a;
  }

  void visit(int index, const Affine& parent, int depth) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size())) {
      fail("node index " + std::to_string(index) + " is out of range (" +
           std::to_string(model_.nodes.size()) + " nodes)");
    }
    if (visited_[index]) {
      fail("node " + std::to_string(index) +
           " is reached twice (the node hierarchy must be a tree)");
    }
    visited_[index] = true;
    const tinygltf::Node& node = model_.nodes[index];
    const std::string where = "node " + std::to_string(index) + ": ";
    // A chain of nodes this deep is no model an artist made, and recursing along a much
    // longer one would overflow the stack.
    if (depth >= kMaxNodeDepth) {
      fail(where + "the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    }
    const Affine world =
        parent.then_after(local_transform(node, where, [this](const std::string& m) { fail(m); }));
    for (double v : world.m)
      if (!std::isfinite(v)) fail(where + "its transform is not finite");
    if (node.mesh >= 0) add_mesh(index, node, world);
    if (node.mesh < -1) fail(where + "mesh index " + std::to_string(node.mesh) + " is out of range");
    if (const auto it = node.extensions.find("KHR_lights_punctual"); it != node.extensions.end()) {
      add_light(index, it->second, world);
    }
    for (int child : node.children) visit(child, world, depth + 1);
  }

  // --- accessors -------------------------------------------------------------------

  struct View {
    const unsigned char* data = nullptr;
    size_t count = 0, stride = 0;
  };

  /// Checks accessor `index` (type and component types given) lies inside its buffer.
  View accessor_view(int index, int type, std::initializer_list<int> component_types,
                     const std::string& where, const char* what) const {
    const std::string a = "accessor " + std::to_string(index);
    if (index < 0 || index >= static_cast<int>(model_.accessors.size())) {
      fail(where + what + " " + a + " is out of range (" +
           std::to_string(model_.accessors.size()) + " accessors)");
    }
    const tinygltf::Accessor& acc = model_.accessors[index];
    if (acc.sparse.isSparse) fail(where + a + ": sparse accessors are not supported");
    if (acc.type != type) fail(where + a + ": wrong type for " + what);
    bool type_ok = false;
    for (int c : component_types) type_ok = type_ok || acc.componentType == c;
    if (!type_ok) {
      fail(where + a + ": wrong component type " + std::to_string(acc.componentType) + " for " +
           what);
    }
    if (acc.normalized) fail(where + a + ": normalized integers are not read for " + what);
    if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(model_.bufferViews.size())) {
      fail(where + a + ": buffer view " + std::to_string(acc.bufferView) + " is out of range");
    }
    const tinygltf::BufferView& bv = model_.bufferViews[acc.bufferView];
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model_.buffers.size())) {
      fail(where + a + ": buffer " + std::to_string(bv.buffer) + " is out of range");
    }
    const std::vector<unsigned char>& buffer = model_.buffers[bv.buffer].data;
    if (bv.byteOffset > buffer.size() || bv.byteLength > buffer.size() - bv.byteOffset) {
      fail(where + a + ": buffer view " + std::to_string(acc.bufferView) +
           " runs past the end of buffer " + std::to_string(bv.buffer));
    }
    const size_t component = static_cast<size_t>(
        tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(acc.componentType)));
    const size_t element = component * static_cast<size_t>(type == TINYGLTF_TYPE_VEC3 ? 3 : 1);
    const size_t stride = bv.byteStride != 0 ? bv.byteStride : element;
    if (stride < element) fail(where + a + ": byte stride is smaller than an element");
    if (acc.count == 0) fail(where + a + ": count is 0");
    if (acc.byteOffset > bv.byteLength || acc.count - 1 > (bv.byteLength - acc.byteOffset) / stride ||
        (acc.count - 1) * stride + element > bv.byteLength - acc.byteOffset) {
      fail(where + a + ": " + std::to_string(acc.count) +
           " elements run past the end of buffer view " + std::to_string(acc.bufferView));
    }
    return {buffer.data() + bv.byteOffset + acc.byteOffset, acc.count, stride};
  }

  // --- meshes ----------------------------------------------------------------------

  int material_index(int gltf_material, const std::string& where) {
    if (gltf_material < 0) {
      if (default_material_ < 0) {
        default_material_ = detail::add_material(
            scene_,
            Material{"gltf_default",
                     {kDefaultReflectance, kDefaultReflectance, kDefaultReflectance},
                     {}},
            path_.stem().string());
        scene_.warnings.push_back(file_ + ": " + where +
                                  "no material: glTF's default (base colour 1) would reflect all "
                                  "light; reflectance " +
                                  format_number(kDefaultReflectance) + " used");
      }
      return default_material_;
    }
    if (gltf_material >= static_cast<int>(model_.materials.size())) {
      fail(where + "material " + std::to_string(gltf_material) + " is out of range (" +
           std::to_string(model_.materials.size()) + " materials)");
    }
    if (const auto it = materials_.find(gltf_material); it != materials_.end()) return it->second;
    const tinygltf::Material& gm = model_.materials[gltf_material];
    const std::string name =
        gm.name.empty() ? "material_" + std::to_string(gltf_material) : gm.name;
    const std::string mw = "material " + std::to_string(gltf_material) + " '" + name + "': ";
    Material m;
    m.name = name;
    const std::vector<double>& base = gm.pbrMetallicRoughness.baseColorFactor;
    if (base.size() != 4) fail(mw + "baseColorFactor must have 4 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!(base[c] >= 0 && base[c] < 1)) {
        fail(mw + "baseColorFactor component " + format_number(base[c]) +
             " is outside [0,1): a surface cannot reflect all the light it receives");
      }
      m.rho[c] = base[c];
    }
    if (gm.pbrMetallicRoughness.baseColorTexture.index >= 0) {
      scene_.warnings.push_back(file_ + ": " + mw +
                                "base colour texture ignored (only baseColorFactor is used)");
    }
    double strength = 1;
    if (const auto it = gm.extensions.find("KHR_materials_emissive_strength");
        it != gm.extensions.end() && it->second.IsObject() && it->second.Has("emissiveStrength")) {
      const tinygltf::Value& v = it->second.Get("emissiveStrength");
      if (!v.IsNumber()) fail(mw + "emissiveStrength must be a number");
      strength = v.GetNumberAsDouble();
      if (!(strength >= 0 && std::isfinite(strength))) {
        fail(mw + "emissiveStrength " + format_number(strength) + " must be finite and >= 0");
      }
    }
    const std::vector<double>& e = gm.emissiveFactor;
    if (e.size() != 3) fail(mw + "emissiveFactor must have 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!(e[c] >= 0 && std::isfinite(e[c]))) {
        fail(mw + "emissiveFactor component " + format_number(e[c]) + " must be finite and >= 0");
      }
      // emissiveFactor x strength is radiance (W/m^2/sr); a diffuse emitter's exitance is pi L.
      m.emission[c] = kPi * e[c] * strength;
    }
    const int index = detail::add_material(scene_, std::move(m), path_.stem().string());
    materials_[gltf_material] = index;
    return index;
  }

  void add_mesh(int node_index, const tinygltf::Node& node, const Affine& world) {
    if (node.mesh >= static_cast<int>(model_.meshes.size())) {
      fail("node " + std::to_string(node_index) + ": mesh " + std::to_string(node.mesh) +
           " is out of range (" + std::to_string(model_.meshes.size()) + " meshes)");
    }
    const tinygltf::Mesh& mesh = model_.meshes[node.mesh];
    const std::string surface_name = !node.name.empty()   ? node.name
                                     : !mesh.name.empty() ? mesh.name
                                                          : "node_" + std::to_string(node_index);
    int surface = -1;
    const double det = world.determinant();
    if (!(std::isfinite(det) && det != 0)) {
      fail("node " + std::to_string(node_index) + ": its transform is singular");
    }
    const bool mirrored = det < 0;
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string where = "mesh " + std::to_string(node.mesh) +
                                (mesh.name.empty() ? "" : " '" + mesh.name + "'") +
                                " primitive " + std::to_string(p) + ": ";
      if (prim.mode == TINYGLTF_MODE_POINTS || prim.mode == TINYGLTF_MODE_LINE ||
          prim.mode == TINYGLTF_MODE_LINE_LOOP || prim.mode == TINYGLTF_MODE_LINE_STRIP) {
        fail(where + "points and lines carry no area (mode " + std::to_string(prim.mode) +
             "); only triangles, strips and fans are read");
      }
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        fail(where + "unknown mode " + std::to_string(prim.mode));
      }
      const auto pos = prim.attributes.find("POSITION");
      if (pos == prim.attributes.end()) fail(where + "no POSITION attribute");
      const View pv = accessor_view(pos->second, TINYGLTF_TYPE_VEC3,
                                    {TINYGLTF_COMPONENT_TYPE_FLOAT}, where, "POSITION");
      std::vector<Vec3> positions(pv.count);
      for (size_t i = 0; i < pv.count; ++i) {
        float c[3];
        std::memcpy(c, pv.data + i * pv.stride, sizeof c);
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
          fail(where + "accessor " + std::to_string(pos->second) + ": position " +
               std::to_string(i) + " is not finite");
        }
        positions[i] = world.apply(Vec3{c[0], c[1], c[2]});
        if (!is_finite(positions[i])) {
          fail(where + "position " + std::to_string(i) + " is not finite after the transforms");
        }
      }
      std::vector<uint32_t> indices;
      if (prim.indices >= 0) {
        const View iv = accessor_view(prim.indices, TINYGLTF_TYPE_SCALAR,
                                      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                                      where, "indices");
        const int ct = model_.accessors[prim.indices].componentType;
        indices.resize(iv.count);
        for (size_t i = 0; i < iv.count; ++i) {
          const unsigned char* d = iv.data + i * iv.stride;
          uint32_t v = 0;
          if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
            v = d[0];
          } else if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            uint16_t s;
            std::memcpy(&s, d, 2);
            v = s;
          } else {
            std::memcpy(&v, d, 4);
          }
          if (v >= positions.size()) {
            fail(where + "accessor " + std::to_string(prim.indices) + ": index " +
                 std::to_string(v) + " (element " + std::to_string(i) +
                 ") is out of range (" + std::to_string(positions.size()) + " positions)");
          }
          indices[i] = v;
        }
      } else {
        indices.resize(positions.size());
        for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<uint32_t>(i);
      }
      std::vector<std::array<uint32_t, 3>> triangles;
      const size_t n = indices.size();
      if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
        if (n % 3 != 0) {
          fail(where + std::to_string(n) + " vertices is not a multiple of 3 (mode TRIANGLES)");
        }
        for (size_t i = 0; i + 2 < n; i += 3)
          triangles.push_back({indices[i], indices[i + 1], indices[i + 2]});
      } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        // glTF 2.0, 3.7.2.1: triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}).
        for (size_t i = 0; i + 2 < n; ++i)
          triangles.push_back({indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]});
      } else {
        // Fans: (v_{i+1}, v_{i+2}, v_0).
        for (size_t i = 0; i + 2 < n; ++i)
          triangles.push_back({indices[i + 1], indices[i + 2], indices[0]});
      }
      if (triangles.empty()) fail(where + "fewer than 3 vertices: no triangle");
      const int material = material_index(prim.material, where);
      if (surface < 0) surface = names_.add(scene_, surface_name);
      // glTF holds triangles only: coplanar neighbours are joined back into the polygons
      // they were cut from (mesh_common.h), so a face meshes as it did in its source.
      std::vector<std::array<Vec3, 3>> corners(triangles.size());
      for (size_t t = 0; t < triangles.size(); ++t)
        corners[t] = {positions[triangles[t][0]], positions[triangles[t][1]], positions[triangles[t][2]]};
      for (detail::MergedFace& face : detail::merge_coplanar_triangles(corners)) {
        const size_t first = face.triangles.front();
        const std::string which = face.triangles.size() == 1
                                      ? "triangle " + std::to_string(first)
                                      : "triangles " + std::to_string(first) + " and " +
                                            std::to_string(face.triangles.size() - 1) + " more";
        detail::FaceSource src{file_, 0, where + which + ": "};
        detail::add_face(scene_, std::move(face.vertices), material, surface, src, mirrored);
      }
    }
  }

  void add_light(int node_index, const tinygltf::Value& ext, const Affine& world) {
    const std::string where = "node " + std::to_string(node_index) + ": ";
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsInt()) {
      fail(where + "KHR_lights_punctual needs an integer 'light'");
    }
    const int index = ext.Get("light").GetNumberAsInt();
    if (index < 0 || index >= static_cast<int>(model_.lights.size())) {
      fail(where + "light " + std::to_string(index) + " is out of range (" +
           std::to_string(model_.lights.size()) + " lights)");
    }
    const tinygltf::Light& gl = model_.lights[index];
    const std::string lw = "light " + std::to_string(index) +
                           (gl.name.empty() ? "" : " '" + gl.name + "'") + ": ";
    if (gl.type != "point" && gl.type != "spot") {
      fail(lw + "'" + gl.type +
           "' lights are not supported (only point and spot lights); replace it by a point "
           "light or an emissive surface");
    }
    if (!(gl.intensity >= 0 && std::isfinite(gl.intensity))) {
      fail(lw + "intensity " + format_number(gl.intensity) + " must be finite and >= 0");
    }
    PointLight light;
    light.position = world.apply(Vec3{0, 0, 0});
    // Candela -> watts at 683 lm/W; an isotropic source of intensity I emits 4 pi I.
    light.power_W = 4 * kPi * gl.intensity / kLumensPerWatt;
    if (gl.type == "spot") {
      // The cone points along the node's local -z.
      const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
      if (!(inner >= 0 && inner < outer && outer <= kPi / 2)) {
        fail(lw + "the spot cone needs 0 <= innerConeAngle < outerConeAngle <= pi/2, got " +
             format_number(inner) + " and " + format_number(outer));
      }
      const Vec3 tip = world.apply(Vec3{0, 0, -1}) - light.position;
      if (!(length(tip) > 0) || !is_finite(tip)) fail(lw + "the node's transform has no direction");
      light.spot_direction = normalized(tip);
      light.spot_inner_rad = inner;
      light.spot_outer_rad = outer;
    }
    if (!gl.color.empty()) {
      if (gl.color.size() != 3) fail(lw + "'color' must have 3 numbers");
      for (int c = 0; c < 3; ++c) {
        if (!(gl.color[c] >= 0 && std::isfinite(gl.color[c]))) {
          fail(lw + "color components must be finite and >= 0");
        }
        light.color[c] = gl.color[c];
      }
    }
    if (gl.range > 0) {
      scene_.warnings.push_back(file_ + ": " + lw + "'range' ignored (lights fall off as 1/r^2)");
    }
    scene_.lights.push_back(light);
  }

  fs::path path_;
  std::string file_;
  Scene& scene_;
  detail::SurfaceNamer names_;
  Affine base_;
  tinygltf::Model model_;
  std::vector<bool> visited_;
  std::map<int, int> materials_;
  int default_material_ = -1;
};

}  // namespace

void load_gltf(const std::filesystem::path& path, Scene& scene, const double transform[12]) {
  GltfReader(path, scene, transform).run();
}

std::optional<MeshFormat> mesh_format_of(const std::filesystem::path& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".gltf" || ext == ".glb") return MeshFormat::gltf;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".stl") return MeshFormat::stl;
  return std::nullopt;
}

}  // namespace rad::meshing
