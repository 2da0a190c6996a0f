#pragma once
// What every mesh export writes, built once (export_mesh.cpp): triangles per surface in
// the output's unit and axes, with normals, radiosity and optional lightmap UVs.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rad/io/baked_solution.h"
#include "rad/io/export.h"

namespace rad::io::detail {

/// One surface's triangles. Vertices are split where the normal (flat, per cell or
/// input polygon) or, with a lightmap, the chart differs.
struct ExportPart {
  std::string name;  ///< the surface's name
  std::vector<Vec3> position;  ///< output unit and axes
  std::vector<Vec3> normal;    ///< unit length, output axes
  std::vector<Rgb> radiosity;  ///< B (W/m^2)
  std::vector<std::array<double, 2>> uv;  ///< lightmap UV (glTF convention); empty without one
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// Units and axes of one export.
struct ExportFrame {
  std::string unit;          ///< output unit name
  double length_scale = 1;   ///< output units per scene unit
  char scene_up = 'y';
  char output_up = 'y';
  Vec3 apply(const Vec3& p) const;         ///< a scene point in output units and axes
  Vec3 rotate(const Vec3& v) const;        ///< a direction in output axes
};

enum class ExportFormat { ply, obj, gltf, glb };

/// The format `path`'s extension names (case-insensitive); throws std::runtime_error
/// naming the supported ones.
ExportFormat export_format(const std::filesystem::path& path);

/// The frame for a format; throws std::runtime_error for an unknown unit, a bad axis or
/// a unit other than metres for glTF.
ExportFrame export_frame(const BakedSolution& solution, const ExportOptions& options,
                         ExportFormat format);

/// The parts (surfaces with at least one triangle, in surface order).
std::vector<ExportPart> export_parts(const BakedSolution& solution, const ExportOptions& options,
                                     const ExportFrame& frame);

/// The lightmap texture written beside `path`: `<stem>_lightmap.png`.
std::filesystem::path lightmap_png_path(const std::filesystem::path& path);

/// 8-bit sRGB PNG of the lightmap's radiance times `scale` (in memory).
std::vector<std::uint8_t> lightmap_png(const Lightmap& lightmap, double scale);

/// The lines written as comments (PLY, OBJ) / extras (glTF): exposure, unit, axes, mesh.
std::vector<std::string> export_comments(const BakedSolution& solution, const ExportOptions& options,
                                         const ExportFrame& frame, double scale);

std::string format_g17(double v);

void write_gltf(const BakedSolution& solution, const std::filesystem::path& path,
                const ExportOptions& options, bool binary);
void write_obj(const BakedSolution& solution, const std::filesystem::path& path,
               const ExportOptions& options);
void write_ply(const BakedSolution& solution, const std::filesystem::path& path,
               const ExportOptions& options);

/// Writes `bytes` to `path` atomically.
void write_bytes_atomically(const std::filesystem::path& path, const std::string& bytes);

}  // namespace rad::io::detail
