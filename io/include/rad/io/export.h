#pragma once
// Mesh exports of a baked solution: glTF 2.0 (.glb/.gltf), OBJ with vertex colours and
// PLY, with a fixed exposure, a chosen length unit and axes, onto the radiosity mesh or
// the user's own mesh, optionally with a lightmap. docs/conventions.md, "Exports".
// tinygltf stays behind this interface.
#include <filesystem>
#include <string>

#include "rad/io/baked_solution.h"

namespace rad::io {

struct Lightmap;

/// How radiance L = B/pi becomes display values (the factor applied before clamping to
/// [0,1] and, for 8-bit outputs, sRGB encoding).
struct Exposure {
  enum class Mode {
    automatic,  ///< solution_exposure_scale(solution) x 2^value (the bake's own, EV on top)
    ev,         ///< 2^value, absolute: independent of the bake (pieces baked apart match)
    white,      ///< value = the radiosity B (W/m^2) shown as display 1.0: pi / value
    scale,      ///< value itself
  };
  Mode mode = Mode::automatic;
  double value = 0;
};

/// The factor on L = B/pi before display encoding (see Exposure::Mode). Throws
/// std::invalid_argument for a non-finite value, white <= 0 or scale < 0.
double exposure_scale(const BakedSolution& solution, const Exposure& exposure);

/// "automatic", "ev", "white" or "scale".
std::string exposure_mode_name(Exposure::Mode mode);

/// One line recording an exposure in a file: "exposure mode=ev value=1 scale=2" (numbers
/// as %.17g so that the scale reads back exactly).
std::string exposure_record(const Exposure& exposure, double scale);

struct ExportOptions {
  Exposure exposure;
  /// Output length unit (meshing::meters_per_unit names: m, cm, mm, km, in, ft). Empty:
  /// metres for glTF (which requires them; anything else is refused), the scene's unit
  /// for PLY and OBJ.
  std::string to_unit;
  /// The scene's up axis, 'y' (the bundled scenes) or 'z'.
  char up = 'y';
  /// PLY/OBJ output up axis: 0 keeps the scene's axes, 'y' or 'z' converts (the same
  /// rotation as glTF's). glTF output is always Y-up.
  char output_up = 0;
  /// PLY: every cell as triangles (cell_triangles) instead of one polygon, for readers
  /// that take only triangles (trimesh). OBJ and glTF, and every export onto the input
  /// mesh, are always triangles.
  bool triangulate = false;
  enum class Onto {
    solution,  ///< the radiosity (display) mesh: per-vertex point_radiosity
    input,     ///< the user's input polygons: what the picture shows at each corner
  };
  Onto onto = Onto::solution;
  /// With a lightmap: texture coordinates and the lightmap as a texture (glTF, OBJ).
  const Lightmap* lightmap = nullptr;
  /// The lightmap's linear EXR, when one was written: recorded in glTF extras (as given).
  std::filesystem::path lightmap_exr;
};

/// Writes `path` in the format its extension names, case-insensitively: .ply, .obj (with
/// a .mtl beside it), .gltf (with a .bin beside it) or .glb (one file). With a lightmap,
/// the texture `<stem>_lightmap.png` beside it (.obj, .gltf) or inside (.glb). Every file
/// is written atomically, the main file last. Throws std::runtime_error naming the
/// supported extensions for another one, for a unit glTF cannot take, a bad axis, an
/// unknown unit, or `onto input` / a lightmap without an input mesh in the solution.
void export_mesh(const BakedSolution& solution, const std::filesystem::path& path,
                 const ExportOptions& options);

/// Throws what export_mesh would throw for `path`'s extension and the options alone,
/// before any work (like check_image_format).
void check_export(const std::filesystem::path& path, const ExportOptions& options);

/// Vertex-coloured PLY (binary little endian): x y z, float radiosity_r/g/b (W/m^2)
/// and uchar red/green/blue (sRGB after exposure). Atomic.
void export_ply(const BakedSolution& solution, const std::filesystem::path& path,
                double exposure_ev);

}  // namespace rad::io
