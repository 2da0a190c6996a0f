#pragma once
// The 8-bit pictures `radiosity render` writes, in one place for one frame and for a
// camera path: the normal picture (exposed radiance through a tone curve) or a false-colour
// picture of a quantity with its legend; and picking.
#include <optional>
#include <string>

#include "rad/io/tone_map.h"
#include "rad/render/trace.h"

namespace rad::render {

struct PictureSettings {
  TraceOptions trace;
  /// The normal picture: 8-bit sRGB of curve(L x exposure_scale x 2^ev).
  double exposure_scale = 1, ev = 0;
  io::ToneCurve tone = io::ToneCurve::clamp;
  /// Set: a false-colour picture instead (trace_false_colour), with the legend panel on
  /// its right when `legend` (io::with_legend: the picture is then wider than asked).
  std::optional<FalseColourOptions> false_colour;
  bool legend = true;
};

/// The picture of `solution` through options.camera.
io::Picture8 render_picture(const io::BakedSolution& solution, const io::RenderOptions& options,
                            const PictureSettings& settings);

/// The scale a false-colour picture of `quantity` gets when no range is given:
/// io::auto_false_colour_scale over every cell's value (io::cell_quantity), titled
/// io::quantity_title.
io::FalseColourScale auto_scale(const io::BakedSolution& solution, io::Quantity quantity, bool log, int bands);

/// What pixel (x, y)'s centre shows (x, y from 0 at the top-left): trace_point +
/// io::point_report; cell -1 for a miss. Throws std::invalid_argument for a pixel outside
/// the picture.
io::PointReport pick_pixel(const io::BakedSolution& solution, const io::RenderOptions& options, int x, int y);

}  // namespace rad::render
