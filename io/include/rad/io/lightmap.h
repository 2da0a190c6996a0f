#pragma once
// Lightmaps: the baked radiosity rasterised into a texture atlas over the user's own mesh.
// Each input polygon is one chart, laid flat in its own plane (no distortion), the charts
// packed into one atlas with a gutter of `padding` texels around each, filled from the
// chart's own texels only (no bleeding across charts). docs/conventions.md, "Lightmaps".
#include <array>
#include <filesystem>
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

/// One input polygon's chart: the affine map from its plane to the atlas, and the texels
/// it owns (its rectangle with the gutter).
struct LightmapChart {
  /// uv of a point p of the polygon's plane: (dot(p - origin, u_axis), dot(p - origin, v_axis)).
  /// u_axis and v_axis are orthogonal, in the plane, of length 1 / (texel_size * width) and
  /// 1 / (texel_size * height); seen from the front (the Newell normal towards the viewer)
  /// u runs right and v down, so the chart is not mirrored.
  Vec3 origin{}, u_axis{}, v_axis{};
  /// The chart's texels, gutter included: columns [x, x + width), rows [y, y + height);
  /// the polygon lies inside the inner rectangle, `padding` texels in from each side.
  /// width = height = 0 for a polygon without a chart.
  int x = 0, y = 0, width = 0, height = 0;
};

struct Lightmap {
  /// Linear radiance L = B/pi (W/m^2/sr) per texel, row 0 at the top (as Image);
  /// coverage is 1 for texels whose centre lies inside a chart on one of its cells (the
  /// value is exactly what the picture shows there), 0 for the gutter, for texels of a
  /// chart on a hidden part (no cell there; filled from the chart's texels like the
  /// gutter) and for unused texels.
  Image image;
  /// Per input polygon (BakedSolution::input_polygons order), the UV of each of its corners,
  /// glTF convention: u to the right, v down, (0,0) the top-left corner of the image.
  /// Empty for a polygon without a chart (nothing of it was meshed: wholly hidden).
  std::vector<std::vector<std::array<double, 2>>> polygon_uv;
  double texel_size = 0;  ///< scene units per texel actually used
  std::vector<LightmapChart> charts;  ///< per input polygon, as polygon_uv
};

/// Builds the atlas. Throws std::runtime_error when the solution has no input mesh
/// (BakedSolution::input_polygons empty: a .vtp from before it was recorded) or the
/// options are out of range.
Lightmap build_lightmap(const BakedSolution& solution, const LightmapOptions& options);

/// UV of point `p` (scene units, on input polygon `polygon`'s plane) in `lightmap`, the
/// same mapping as polygon_uv: for cell vertices of the radiosity mesh.
/// Throws std::out_of_range for a polygon index outside the solution's input polygons,
/// std::runtime_error for a polygon without a chart.
std::array<double, 2> lightmap_uv(const BakedSolution& solution, const Lightmap& lightmap,
                                  int polygon, const Vec3& p);

/// write_image(lightmap.image, path, scale, ev): .exr linear float radiance, .png 8-bit sRGB
/// of L * scale * 2^ev (scale: solution_exposure_scale(solution) matches render's PNG).
void write_lightmap(const Lightmap& lightmap, const std::filesystem::path& path, double scale,
                    double ev = 0);

}  // namespace rad::io
