// Binary little-endian PLY with per-vertex radiosity and display colour: the layout
// MeshLab and Blender import directly (colours as uchar red/green/blue).
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/core/atomic_file.h"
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

void export_ply(const BakedSolution& solution, const std::filesystem::path& path,
                double exposure_ev) {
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

  // Same scale as the PNG and the window, so the three agree on one solution.
  const double scale = solution_exposure_scale(solution);

  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment radiosity solution: radiosity_r/g/b = B (W/m^2), red/green/blue = sRGB of B/pi\n"
      "comment unit " + single_line(solution.unit) + "\n"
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
      "element face " + std::to_string(solution.cells.size()) + "\n"
      "property list uchar int vertex_indices\n"
      "end_header\n";

  std::vector<char> body;
  body.reserve(n_points * 27 + solution.cells.size() * 17);
  for (std::size_t i = 0; i < n_points; ++i) {
    const Vec3& p = solution.points[i];
    const Rgb& b = solution.point_radiosity[i];
    put_f32(body, p.x);
    put_f32(body, p.y);
    put_f32(body, p.z);
    put_f32(body, b.r);
    put_f32(body, b.g);
    put_f32(body, b.b);
    for (std::uint8_t c : to_srgb8(b / kPi, scale, exposure_ev)) body.push_back(static_cast<char>(c));
  }
  for (const auto& cell : solution.cells) {
    body.push_back(static_cast<char>(static_cast<std::uint8_t>(cell.size())));
    for (int v : cell) put_i32(body, v);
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

}  // namespace rad::io
