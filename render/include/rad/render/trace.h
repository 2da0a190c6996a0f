#pragma once
// Headless rendering: primary rays traced with Embree through the baked solution's display
// mesh (the triangles io::cell_triangles draws), so that pictures need no X server.
// The picture is the one viewer::render draws with VTK (same camera, both faces, unlit,
// the per-vertex radiosity interpolated linearly over each triangle as radiance L = B/pi),
// point-sampled on a regular sub-pixel grid instead of rasterised (docs/conventions.md,
// "Rendered pixels").
#include <vector>

#include "rad/io/baked_solution.h"
#include "rad/io/false_colour.h"
#include "rad/io/image.h"
#include "rad/io/quantity.h"

namespace rad::render {

using io::Rgb;
using io::Vec3;

struct TraceOptions {
  /// Sub-samples per pixel along each axis: n x n rays through the centres of an n x n
  /// regular grid over the pixel (n = 1: the pixel centre, as a rasteriser samples).
  int samples_per_axis = 3;
  /// Worker threads; 0: TBB's default (all cores). The picture does not depend on it.
  int threads = 0;
};

/// The picture of `solution` seen by options.camera at options.width x options.height:
/// each pixel the mean over its sub-samples of the radiance L = displayed_radiosity / pi
/// at the nearest surface hit (front or back face), a miss counting 0; coverage 1 where any
/// sub-sample hits. Row 0 at the top. Deterministic: bit-identical at any thread count.
/// Throws std::runtime_error for a size outside 1..16384, a degenerate camera (the
/// messages of the VTK render's check), samples_per_axis outside 1..16, threads < 0,
/// point_radiosity not matching points, or a cell referring to a point that does not exist.
io::Image trace_render(const io::BakedSolution& solution,
                           const io::RenderOptions& options, const TraceOptions& trace = {});

/// The cell seen through each pixel centre (row 0 at the top, width*height entries), -1
/// where the ray misses: which element a pixel shows (picking, and telling edge pixels from
/// interior ones). Same camera, checks and determinism as trace_render.
std::vector<int> trace_cell_ids(const io::BakedSolution& solution,
                                const io::RenderOptions& options, int threads = 0);

/// A false-colour picture: which quantity, on which scale, and how it is sampled.
struct FalseColourOptions {
  io::Quantity quantity = io::Quantity::illuminance;
  io::FalseColourScale scale;
  /// true: each hit shows its cell's value (io::cell_quantity); false (smooth): the value
  /// at the hit from the cell's own corners (io::quantity_at of the hit triangle's linear
  /// interpolation of point_radiosity, as trace_render's picture).
  bool flat = false;
  io::Colour8 background{0, 0, 0};  ///< pixels (sub-samples) that see no surface
};

/// The false-colour picture (no legend: io::with_legend adds one): every sub-sample's
/// value mapped to its colour (io::false_colour) first, then the n x n colours of a pixel
/// averaged per channel and rounded -- so no value is blended across a cell edge, and a
/// pixel whose sub-samples all see one flat cell has exactly that value's colour.
/// Same camera, sampling, checks and determinism as trace_render; also throws what
/// io::check_false_colour_scale and io::cell_quantity throw.
io::Picture8 trace_false_colour(const io::BakedSolution& solution, const io::RenderOptions& options,
                                const FalseColourOptions& colour, const TraceOptions& trace = {});

/// What one ray shows: the cell (-1: none), the world point hit (scene units) and the
/// radiosity B there as the picture shows it (the hit triangle's linear interpolation).
struct SurfaceHit {
  int cell = -1;
  Vec3 point{};
  Rgb radiosity{};
};

/// The surface seen through image position (px, py) in pixels of an options.width x
/// options.height picture ((0, 0) its top-left corner; pixel (x, y)'s centre is
/// (x + 0.5, y + 0.5)): picking. Same camera and checks as trace_cell_ids.
SurfaceHit trace_point(const io::BakedSolution& solution, const io::RenderOptions& options,
                       double px, double py);

}  // namespace rad::render
