#pragma once
// The baked solution as plain values: what a .vtp file holds. The contract between
// baking and viewing: render/export/view need nothing else.
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"

namespace rad::io {

using core::Rgb;
using core::Vec3;

struct BakedSolution {
  std::vector<Vec3> points;                 ///< scene units
  std::vector<std::vector<int>> cells;      ///< polygons (element outlines), CCW
  std::vector<Rgb> cell_radiosity;          ///< B per element, W/m^2
  std::vector<Rgb> cell_reflectance;
  std::vector<Rgb> cell_emission;           ///< E per element, W/m^2
  /// H per element (incident, W/m^2; E + rho H = B). Empty when the .vtp had none.
  std::vector<Rgb> cell_irradiance;
  std::vector<int> cell_surface;            ///< index into surface_names
  std::vector<Rgb> point_radiosity;         ///< B per vertex and shading class (make_baked_solution)
  std::vector<std::string> surface_names;
  std::vector<meshing::Camera> cameras;
  /// The user's own mesh (the scene's input polygons, before meshing), for exports onto
  /// it (`--onto input`, lightmaps): input_points[input_polygons[k]] is polygon k's outline,
  /// CCW about its normal as in the scene, points shared only within one polygon.
  /// cell_input_polygon[c] is the input polygon element c was cut from. Empty when the
  /// solution did not record it (a .vtp written before it did).
  std::vector<Vec3> input_points;
  std::vector<std::vector<int>> input_polygons;
  std::vector<int> input_polygon_surface;   ///< index into surface_names
  std::vector<int> input_polygon_material;  ///< index into the scene's materials
  std::vector<int> cell_input_polygon;
  std::string unit = "m";
  double meters_per_unit = 1;
  /// Everything else worth keeping: settings, the solve report, the source scene.
  /// Written as field data (strings); numbers formatted with full precision.
  std::map<std::string, std::string> metadata;
};

/// The settings part of a bake's metadata, assembled in one place for every caller (the
/// CLI, the bench): "scene" (the path as given), "unit", and "settings.<name>" for the
/// sizes and the solver settings the stages ran with (numbers %.17g). The quadrature
/// budget actually used is the report's ("report.quadrature_tolerance"), added by
/// make_baked_solution with every other report field.
std::map<std::string, std::string> bake_settings_metadata(const std::string& scene_path,
                                                          const meshing::Scene& scene,
                                                          const meshing::Hierarchy& hierarchy,
                                                          const solver::SolverSettings& settings);

/// Builds the baked solution from a bake: per-element values on
/// the conforming display mesh: points welded, T-junctions inserted into the cells'
/// outlines, one value per vertex and shading class (coplanar cells of one material
/// joined across surfaces, creases and colour boundaries sharp; docs/conventions.md,
/// "Display mesh"). Cells stay one per element, in order; the first
/// hierarchy.vertices.size() points are the hierarchy's (moved by at most the weld
/// tolerance), then the added ones.
/// metadata = `settings`, plus "scene.source" and every SolveReport field as
/// "report.<field>" (numbers as %.17g, bools as true/false).
/// Throws std::invalid_argument when solution/hierarchy/scene sizes or indices disagree.
BakedSolution make_baked_solution(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                                  const solver::Solution& solution,
                                  const std::map<std::string, std::string>& settings);

/// The triangles cell `cell` is drawn with (indices into solution.points): every corner
/// of the cell takes part, also one inserted on an edge at a T-junction. The renderer and
/// the window draw these; anything that samples "what the picture shows" should too.
std::vector<std::array<int, 3>> cell_triangles(const BakedSolution& solution, std::size_t cell);

/// What the picture shows at point p of cell `cell`: point_radiosity interpolated
/// linearly over the cell's triangle that contains p (else the nearest, p clamped into it).
Rgb displayed_radiosity(const BakedSolution& solution, std::size_t cell, const Vec3& p);

/// The .vtp layout this build writes (field data `format_version`, Int32[1]). 1: the files
/// before it was recorded; 2: input mesh, irradiance, units on every array, numeric
/// metadata as numbers. read_solution refuses a newer version, naming both.
constexpr int kSolutionFormatVersion = 2;

/// Writes VTK XML PolyData (.vtp, appended binary, zlib). Written to a temporary file in
/// the same folder and renamed, so an existing file is replaced only by a complete one.
/// Throws std::runtime_error (also for inconsistent array sizes).
///
/// File layout (ParaView shows all of it; the names are the format):
///   polys: one polygon per cell; point data `radiosity` (3 x Float64, the active scalars);
///   cell data `radiosity`, `reflectance`, `emission`, `irradiance` (3 x Float64),
///   `surface_id` (Int32); every array carries its unit in its information
///   (vtkDataArray::UNITS_LABEL: "W/m^2", "1", the scene unit for the points), also listed
///   in field data `array_units` ("cell:radiosity=W/m^2", ...);
///   field data `format_version` (Int32[1], kSolutionFormatVersion);
///   field data `surface_names` (string[]), `unit` (string[1]), `meters_per_unit`
///   (Float64[1]), `camera_names` (string[n]) with `cameras` (Float64, n x 10: eye,
///   look_at, up, fov_deg), and one array `meta:<key>` per metadata entry: Int64[1] or
///   Float64[1] when the value is a number that reads back to the same text (%.17g),
///   else string[1]; read back as the same text either way.
///   The input mesh, when the solution has one: field data `input_points` (Float64,
///   3 x n), `input_polygon_offsets` (Int64[polygons+1], polygon k's corners are
///   `input_polygon_connectivity` (Int32)[offsets[k]..offsets[k+1])),
///   `input_polygon_surface` and `input_polygon_material` (Int32[polygons]), and cell
///   data `input_polygon` (Int32). A .vtp without them reads with the input mesh empty.
void write_solution(const BakedSolution& solution, const std::filesystem::path& path);

/// Reads a .vtp written by write_solution. Throws core::InputError naming the file
/// and what is missing or damaged ("FILE: cannot open file", "FILE: missing cell data
/// array 'radiosity'", ...; an input mesh with an index out of range names the array
/// and the value). Only the two `radiosity` arrays are required: a .vtp trimmed
/// elsewhere reads with zero reflectance/emission, surface 0 and no cameras.
BakedSolution read_solution(const std::filesystem::path& path);

}  // namespace rad::io
