// Binary little-endian PLY with per-vertex radiosity and display colour: the layout
// MeshLab and Blender import directly (colours as uchar red/green/blue); polygons, or
// triangles only (`triangulate`, for trimesh), on the radiosity or the input mesh.
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "export_support.h"
#include "rad/core/atomic_file.h"
#include "rad/io/export.h"
#include "rad/io/image.h"
#include "rad/io/tone_map.h"

namespace rad::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Byte-order independent: assemble little-endian bytes from the value's bits rather
// than dumping host memory.
void put_u32(std::vector<char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void put_f32(std::vector<char>& out, double v) {
  const float f = static_cast<float>(v);
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  put_u32(out, bits);
}
void put_i32(std::vector<char>& out, int v) { put_u32(out, static_cast<std::uint32_t>(v)); }

// A newline inside a comment would end the header line and corrupt the file.
std::string single_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

}  // namespace

namespace detail {

void write_ply(const BakedSolution& solution, const std::filesystem::path& path,
               const ExportOptions& options) {
  const ExportFrame frame = export_frame(solution, options, ExportFormat::ply);
  // One vertex list and one face list: the solution's points and cells (or their
  // triangles), or the parts' triangles on the input mesh.
  std::vector<Vec3> positions;
  std::vector<Rgb> radiosity;
  std::vector<std::vector<int>> faces;
  if (options.onto == ExportOptions::Onto::input) {
    for (const ExportPart& part : export_parts(solution, options, frame)) {
      const int base = static_cast<int>(positions.size());
      positions.insert(positions.end(), part.position.begin(), part.position.end());
      radiosity.insert(radiosity.end(), part.radiosity.begin(), part.radiosity.end());
      for (const auto& t : part.triangles)
        faces.push_back({base + static_cast<int>(t[0]), base + static_cast<int>(t[1]),
                         base + static_cast<int>(t[2])});
    }
  } else {
    const std::size_t n_points = solution.points.size();
    if (solution.point_radiosity.size() != n_points)
      throw std::runtime_error(path.string() + ": cannot export: point_radiosity does not match points");
    for (std::size_t c = 0; c < solution.cells.size(); ++c) {
      const auto& cell = solution.cells[c];
      // The face list count is a uchar; elements are triangles and quads, so this only
      // trips on corrupt input.
      if (cell.size() < 3 || cell.size() > 255)
        throw std::runtime_error(path.string() + ": cannot export: cell " + std::to_string(c) +
                                 " has " + std::to_string(cell.size()) + " vertices (3..255)");
      for (int v : cell)
        if (v < 0 || static_cast<std::size_t>(v) >= n_points)
          throw std::runtime_error(path.string() + ": cannot export: cell " + std::to_string(c) +
                                   " refers to point " + std::to_string(v));
    }
    for (const Vec3& p : solution.points) positions.push_back(frame.apply(p));
    radiosity = solution.point_radiosity;
    if (options.triangulate) {
      for (std::size_t c = 0; c < solution.cells.size(); ++c)
        for (const auto& t : cell_triangles(solution, c)) faces.push_back({t[0], t[1], t[2]});
    } else {
      faces = solution.cells;
    }
  }
  const std::size_t n_points = positions.size();

  // Same scale as the PNG and the window for the automatic exposure, so the three agree
  // on one solution.
  const double scale = exposure_scale(solution, options.exposure);

  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment radiosity solution: radiosity_r/g/b = B (W/m^2), red/green/blue = sRGB of B/pi x scale\n";
  for (const std::string& line : export_comments(solution, options, frame, scale))
    header += "comment " + single_line(line) + "\n";
  header +=
      "element vertex " + std::to_string(n_points) + "\n"
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property float radiosity_r\n"
      "property float radiosity_g\n"
      "property float radiosity_b\n"
      "property uchar red\n"
      "property uchar green\n"
      "property uchar blue\n"
      "element face " + std::to_string(faces.size()) + "\n"
      "property list uchar int vertex_indices\n"
      "end_header\n";

  std::vector<char> body;
  body.reserve(n_points * 27 + faces.size() * 17);
  for (std::size_t i = 0; i < n_points; ++i) {
    const Vec3& p = positions[i];
    const Rgb& b = radiosity[i];
    put_f32(body, p.x);
    put_f32(body, p.y);
    put_f32(body, p.z);
    put_f32(body, b.r);
    put_f32(body, b.g);
    put_f32(body, b.b);
    for (std::uint8_t c : to_srgb8(b / kPi, scale, 0)) body.push_back(static_cast<char>(c));
  }
  for (const auto& face : faces) {
    body.push_back(static_cast<char>(static_cast<std::uint8_t>(face.size())));
    for (int v : face) put_i32(body, v);
  }

  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed (disk full?)");
  });
}

}  // namespace detail

void export_ply(const BakedSolution& solution, const std::filesystem::path& path,
                double exposure_ev) {
  ExportOptions options;
  options.exposure = {Exposure::Mode::automatic, exposure_ev};
  detail::write_ply(solution, path, options);
}

}  // namespace rad::io
