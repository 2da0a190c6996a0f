// Wavefront OBJ with vertex colours (`v x y z r g b`, sRGB-encoded display values in
// [0,1]: the extension MeshLab, trimesh, open3d and Blender read), per-vertex flat
// normals, one `o`/`g` per surface and an .mtl beside it (docs/conventions.md, "Exports").
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "export_support.h"
#include "rad/io/export.h"
#include "rad/io/lightmap.h"
#include "rad/io/tone_map.h"

namespace rad::io::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

void append(std::string& out, const char* fmt, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  out += buf;
}

// OBJ names and comments end at the line's end; a newline would start a new statement.
std::string one_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

}  // namespace

void write_obj(const BakedSolution& solution, const std::filesystem::path& path,
               const ExportOptions& options) {
  const ExportFrame frame = export_frame(solution, options, ExportFormat::obj);
  const std::vector<ExportPart> parts = export_parts(solution, options, frame);
  const double scale = exposure_scale(solution, options.exposure);

  std::filesystem::path mtl = path;
  mtl.replace_extension(".mtl");
  const std::filesystem::path png = lightmap_png_path(path);
  const bool textured = options.lightmap != nullptr;

  std::string text = "# radiosity export: v x y z r g b, r g b = sRGB-encoded display colour of B/pi x scale\n";
  for (const std::string& line : export_comments(solution, options, frame, scale))
    text += "# " + one_line(line) + "\n";
  text += "mtllib " + mtl.filename().string() + "\n";

  std::size_t base = 1;  // OBJ indices are 1-based and global
  for (const ExportPart& part : parts) {
    const std::string name = one_line(part.name);
    text += "o " + name + "\ng " + name + "\nusemtl radiosity\n";
    for (std::size_t i = 0; i < part.position.size(); ++i) {
      const Vec3& p = part.position[i];
      const Rgb l = part.radiosity[i] / kPi * scale;
      append(text, "v %.9g %.9g %.9g", p.x, p.y, p.z);
      append(text, " %.6f %.6f %.6f\n", srgb_encode(l.r), srgb_encode(l.g), srgb_encode(l.b));
    }
    for (const Vec3& n : part.normal) append(text, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z);
    // OBJ's v runs up from the bottom of the image; the lightmap's (glTF's) runs down.
    for (const auto& uv : part.uv) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", uv[0], 1.0 - uv[1]);
      text += buf;
    }
    for (const auto& t : part.triangles) {
      text += "f";
      for (std::uint32_t v : t) {
        const std::string i = std::to_string(base + v);
        text += " " + i + (textured ? "/" + i + "/" : "//") + i;
      }
      text += "\n";
    }
    base += part.position.size();
  }

  std::string material =
      "# radiosity export: the colours are in the vertex colours" +
      std::string(textured ? " and the lightmap" : "") +
      "; unlit (illum 0)\nnewmtl radiosity\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 0\n";
  if (textured) material += "map_Kd " + png.filename().string() + "\n";

  // Everything the .obj refers to first, the .obj last.
  if (textured) {
    const std::vector<std::uint8_t> bytes = lightmap_png(*options.lightmap, scale);
    write_bytes_atomically(png, std::string(bytes.begin(), bytes.end()));
  }
  write_bytes_atomically(mtl, material);
  write_bytes_atomically(path, text);
}

}  // namespace rad::io::detail
