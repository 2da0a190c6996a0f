// glTF 2.0 export through tinygltf (the only file that sees it): one mesh and node per
// surface, triangles with POSITION (metres, Y-up, min/max), NORMAL (flat), COLOR_0
// (linear display colour) and _RADIOSITY (B, W/m^2), an unlit material
// (KHR_materials_unlit); with a lightmap TEXCOORD_0 and the lightmap PNG as the base
// colour texture. docs/conventions.md, "Exports".
#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "export_support.h"
#include "rad/io/export.h"
#include "rad/io/lightmap.h"

namespace rad::io::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Appends `bytes` to buffer 0 as a new bufferView (4-byte aligned); returns its index.
int add_view(tinygltf::Model& m, const void* bytes, std::size_t size, int target) {
  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4 != 0) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  m.bufferViews.push_back(view);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

int add_floats(tinygltf::Model& m, const std::vector<float>& values, int components, int type,
               bool min_max) {
  tinygltf::Accessor a;
  a.bufferView = add_view(m, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = values.size() / static_cast<std::size_t>(components);
  a.type = type;
  if (min_max) {
    a.minValues.assign(static_cast<std::size_t>(components), std::numeric_limits<double>::infinity());
    a.maxValues.assign(static_cast<std::size_t>(components), -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < values.size(); ++i) {
      const std::size_t k = i % static_cast<std::size_t>(components);
      a.minValues[k] = std::min(a.minValues[k], static_cast<double>(values[i]));
      a.maxValues[k] = std::max(a.maxValues[k], static_cast<double>(values[i]));
    }
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

tinygltf::Value text(const std::string& s) { return tinygltf::Value(s); }

}  // namespace

void write_gltf(const BakedSolution& solution, const std::filesystem::path& path,
                const ExportOptions& options, bool binary) {
  const ExportFrame frame = export_frame(solution, options, binary ? ExportFormat::glb : ExportFormat::gltf);
  const std::vector<ExportPart> parts = export_parts(solution, options, frame);
  const double scale = exposure_scale(solution, options.exposure);
  const bool textured = options.lightmap != nullptr;
  if (parts.empty()) throw std::runtime_error(path.string() + ": cannot export: the solution has no triangles");

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "radiosity";
  m.buffers.emplace_back();
  m.extensionsUsed.push_back("KHR_materials_unlit");

  tinygltf::Value::Object extras;
  extras["exposure_mode"] = text(exposure_mode_name(options.exposure.mode));
  extras["exposure_value"] = tinygltf::Value(options.exposure.value);
  extras["exposure_scale"] = tinygltf::Value(scale);
  extras["exposure"] = text(exposure_record(options.exposure, scale));
  extras["colors"] = text("COLOR_0 = clamp(B / pi x exposure_scale), linear; _RADIOSITY = B (W/m^2)");
  extras["unit"] = text(frame.unit);
  extras["scene_unit"] = text(solution.unit);
  extras["scene_up"] = text(std::string(1, frame.scene_up));
  extras["onto"] = text(options.onto == ExportOptions::Onto::input ? "input" : "solution");
  if (textured && !options.lightmap_exr.empty()) extras["lightmap_exr"] = text(options.lightmap_exr.string());
  if (textured) extras["lightmap_texel_size"] = tinygltf::Value(options.lightmap->texel_size);
  m.asset.extras = tinygltf::Value(extras);

  tinygltf::Material material;
  material.name = "radiosity (unlit)";
  material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
  material.pbrMetallicRoughness.metallicFactor = 0;
  material.pbrMetallicRoughness.roughnessFactor = 1;
  material.doubleSided = false;
  material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());

  std::string png_bytes;
  const std::filesystem::path png_path = lightmap_png_path(path);
  if (textured) {
    const std::vector<std::uint8_t> bytes = lightmap_png(*options.lightmap, scale);
    png_bytes.assign(bytes.begin(), bytes.end());
    tinygltf::Image image;
    image.name = "lightmap";
    image.mimeType = "image/png";
    if (binary)
      image.bufferView = add_view(m, png_bytes.data(), png_bytes.size(), 0);
    else
      image.uri = png_path.filename().string();
    m.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    m.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0;
    texture.sampler = 0;
    m.textures.push_back(texture);
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
    material.pbrMetallicRoughness.baseColorTexture.texCoord = 0;
  }
  m.materials.push_back(material);

  tinygltf::Scene scene;
  scene.name = "radiosity";
  for (const ExportPart& part : parts) {
    std::vector<float> pos, nrm, col, rad, uv;
    for (std::size_t i = 0; i < part.position.size(); ++i) {
      const Vec3& p = part.position[i];
      const Vec3& n = part.normal[i];
      const Rgb& b = part.radiosity[i];
      const Rgb l = b / kPi * scale;
      pos.insert(pos.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
      nrm.insert(nrm.end(), {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)});
      col.insert(col.end(), {static_cast<float>(std::clamp(l.r, 0.0, 1.0)),
                             static_cast<float>(std::clamp(l.g, 0.0, 1.0)),
                             static_cast<float>(std::clamp(l.b, 0.0, 1.0))});
      rad.insert(rad.end(), {static_cast<float>(b.r), static_cast<float>(b.g), static_cast<float>(b.b)});
      if (textured)
        uv.insert(uv.end(), {static_cast<float>(part.uv[i][0]), static_cast<float>(part.uv[i][1])});
    }
    std::vector<std::uint32_t> indices;
    for (const auto& t : part.triangles) indices.insert(indices.end(), t.begin(), t.end());

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = 0;
    prim.attributes["POSITION"] = add_floats(m, pos, 3, TINYGLTF_TYPE_VEC3, true);
    prim.attributes["NORMAL"] = add_floats(m, nrm, 3, TINYGLTF_TYPE_VEC3, false);
    // COLOR_0 multiplies the base colour: with the lightmap as the base colour texture it
    // would count the light twice, so a textured export carries the light in the texture.
    if (!textured) prim.attributes["COLOR_0"] = add_floats(m, col, 3, TINYGLTF_TYPE_VEC3, false);
    prim.attributes["_RADIOSITY"] = add_floats(m, rad, 3, TINYGLTF_TYPE_VEC3, false);
    if (textured) prim.attributes["TEXCOORD_0"] = add_floats(m, uv, 2, TINYGLTF_TYPE_VEC2, false);
    tinygltf::Accessor ia;
    ia.bufferView = add_view(m, indices.data(), indices.size() * sizeof(std::uint32_t),
                             TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.count = indices.size();
    ia.type = TINYGLTF_TYPE_SCALAR;
    m.accessors.push_back(ia);
    prim.indices = static_cast<int>(m.accessors.size()) - 1;

    tinygltf::Mesh mesh;
    mesh.name = part.name;
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = part.name;
    node.mesh = static_cast<int>(m.meshes.size()) - 1;
    m.nodes.push_back(node);
    scene.nodes.push_back(static_cast<int>(m.nodes.size()) - 1);
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4 != 0) data.push_back(0);

  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(nullptr, nullptr);  // images are already encoded (bufferView or uri)
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
    throw std::runtime_error(path.string() + ": cannot write glTF (tinygltf failed)");

  if (binary) {
    write_bytes_atomically(path, out.str());
    return;
  }
  // A .gltf with its buffer beside it as <stem>.bin: tinygltf's stream writer embeds the
  // buffer as base64, so the JSON's buffer entry is pointed at the file instead.
  std::filesystem::path bin = path;
  bin.replace_extension(".bin");
  nlohmann::json json = nlohmann::json::parse(out.str());
  json["buffers"][0] = {{"byteLength", data.size()}, {"uri", bin.filename().string()}};
  write_bytes_atomically(bin, std::string(data.begin(), data.end()));
  if (textured) write_bytes_atomically(png_path, png_bytes);
  write_bytes_atomically(path, json.dump(2) + "\n");
}

}  // namespace rad::io::detail
