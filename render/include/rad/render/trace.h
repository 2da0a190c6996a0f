#pragma once
// Headless rendering: primary rays traced with Embree through the baked solution's display
// mesh (the triangles io::cell_triangles draws), so that pictures need no X server.
// The picture is the one viewer::render draws with VTK (same camera, both faces, unlit,
// the per-vertex radiosity interpolated linearly over each triangle as radiance L = B/pi),
// point-sampled on a regular sub-pixel grid instead of rasterised (docs/conventions.md,
// "Rendered pixels").
#include <vector>

#include "rad/io/baked_solution.h"
#include "rad/io/image.h"

namespace rad::render {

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

}  // namespace rad::render
