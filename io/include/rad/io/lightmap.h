#pragma once
// Lightmaps: the baked radiosity rasterised into a texture atlas over the user's own mesh.
// Each input polygon is one chart, laid flat in its own plane (no distortion), the charts
// packed into one atlas with a gutter of `padding` texels around each, filled from the
// chart's own texels only (no bleeding across charts). docs/conventions.md, "Lightmaps".
#include <array>
#include <vector>

#include "rad/io/baked_solution.h"
#include "rad/io/image.h"

namespace rad::io {

struct LightmapOptions {
  /// Scene units per texel. <= 0: chosen so that the atlas is about `resolution` texels wide.
  double texel_size = 0;
  int resolution = 1024;  ///< target atlas width when texel_size <= 0
  int padding = 2;        ///< gutter texels on every side of a chart, >= 1
};

struct Lightmap {
  /// Linear radiance L = B/pi (W/m^2/sr) per texel, row 0 at the top (as Image);
  /// coverage is 1 for texels whose centre lies inside a chart, 0 for gutter and unused.
  Image image;
  /// Per input polygon (BakedSolution::input_polygons order), the UV of each of its corners,
  /// glTF convention: u to the right, v down, (0,0) the top-left corner of the image.
  /// Empty for a polygon without a chart (nothing of it was meshed: wholly hidden).
  std::vector<std::vector<std::array<double, 2>>> polygon_uv;
  double texel_size = 0;  ///< scene units per texel actually used
};

/// Builds the atlas. Throws std::runtime_error when the solution has no input mesh
/// (BakedSolution::input_polygons empty: a .vtp from before it was recorded) or the
/// options are out of range.
Lightmap build_lightmap(const BakedSolution& solution, const LightmapOptions& options);

/// UV of point `p` (scene units, on input polygon `polygon`'s plane) in `lightmap`, the
/// same mapping as polygon_uv: for cell vertices of the radiosity mesh.
std::array<double, 2> lightmap_uv(const BakedSolution& solution, const Lightmap& lightmap,
                                  int polygon, const Vec3& p);

}  // namespace rad::io
