#pragma once
// Writing small glTF/GLB, PLY and STL files in tests (the reader tests and the fuzz set).
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rad::meshing::test {

inline std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

template <typename T>
std::string bytes_of(const std::vector<T>& v) {
  std::string s(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(&s[0], v.data(), s.size());
  return s;
}

/// A .glb from a JSON text (its "buffers" must have one entry without uri) and the BIN data.
inline std::string make_glb(std::string json, std::string bin) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = 12 + 8 + uint32_t(json.size()) + (bin.empty() ? 0 : 8 + uint32_t(bin.size()));
  std::string out = "glTF" + u32(2) + u32(total) + u32(uint32_t(json.size())) + u32(0x4E4F534Au) + json;
  if (!bin.empty()) out += u32(uint32_t(bin.size())) + u32(0x004E4942u) + bin;
  return out;
}

/// A unit square in the y = 0 plane facing +y (two triangles, indexed, uint16), then a
/// triangle facing +z; `materials`, `extra` (top-level JSON members, each ending in ',')
/// and the nodes are given. `uri`: the buffer's uri member ("" for a GLB).
struct GltfParts {
  std::string nodes = R"([{"name":"floor","mesh":0}])";
  std::string scenes = R"([{"nodes":[0]}])";
  std::string materials = R"([{"name":"paint","pbrMetallicRoughness":{"baseColorFactor":[0.5,0.25,0.125,1]}}])";
  std::string mode = "4";
  std::string extra;
  std::string index_component = "5123";
};

inline std::string gltf_bin() {
  const std::vector<float> p = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0};  // 48 bytes
  const std::vector<uint16_t> idx = {0, 1, 2, 0, 2, 3};                 // 12 bytes
  return bytes_of(p) + bytes_of(idx);
}

inline std::string gltf_json(const GltfParts& g, const std::string& buffer_uri) {
  const std::string buffer = buffer_uri.empty()
                                 ? R"({"byteLength":60})"
                                 : R"({"byteLength":60,"uri":")" + buffer_uri + R"("})";
  return R"({"asset":{"version":"2.0"},)" + g.extra + R"("scene":0,"scenes":)" + g.scenes +
         R"(,"nodes":)" + g.nodes +
         R"(,"meshes":[{"name":"square","primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":)" +
         g.mode + R"(,"material":0}]}],"materials":)" + g.materials +
         R"(,"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,0,1]},)"
         R"({"bufferView":1,"componentType":)" + g.index_component + R"(,"count":6,"type":"SCALAR"}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],)"
         R"("buffers":[)" + buffer + "]}";
}

inline std::string gltf_embedded(const GltfParts& g = {}) {
  return gltf_json(g, "data:application/octet-stream;base64," + base64(gltf_bin()));
}
inline std::string glb_file(const GltfParts& g = {}) { return make_glb(gltf_json(g, ""), gltf_bin()); }

/// Binary STL of the given triangles (9 floats each), header `header` (padded to 80).
inline std::string binary_stl(const std::vector<std::vector<float>>& tris, std::string header = "binary") {
  header.resize(80, ' ');
  const uint32_t n = uint32_t(tris.size());
  std::string out = header + std::string(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    std::vector<float> rec(12, 0.f);
    for (int i = 0; i < 9; ++i) rec[3 + i] = t[i];
    out += bytes_of(rec) + std::string(2, '\0');
  }
  return out;
}

}  // namespace rad::meshing::test
