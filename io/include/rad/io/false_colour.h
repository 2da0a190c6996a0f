#pragma once
// False colour for measuring pictures (render, window, calculation grids): a value -> an
// 8-bit sRGB colour on a fixed colour map over a stated range (linear or log, continuous
// or in bands -- isolines), and a legend (colour bar, tick values, title with the quantity
// and unit) drawn into an 8-bit picture with a built-in bitmap font (stb_easy_font).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace rad::io {

/// An 8-bit sRGB RGB picture, row 0 at the top (what write_png8 writes).
struct Picture8 {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width*height*3

  Picture8() = default;
  Picture8(int w, int h, std::array<std::uint8_t, 3> fill = {255, 255, 255});
  std::uint8_t* at(int x, int y) { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
  const std::uint8_t* at(int x, int y) const { return &rgb[(static_cast<size_t>(y) * width + x) * 3]; }
};

using Colour8 = std::array<std::uint8_t, 3>;

/// The range a false-colour picture maps: values <= min get the first colour, >= max the
/// last. `log`: positions by log10 (min must be > 0). `bands` > 0: the range cut into that
/// many equal steps (of the linear or log position), each one flat colour, so the edges
/// between bands are iso-lines (isolux for illuminance). `title` names the quantity and
/// unit ("illuminance (lx)").
struct FalseColourScale {
  double min = 0, max = 1;
  bool log = false;
  int bands = 0;
  std::string title;
};

/// A range for `values` (finite ones only; NaN and infinities skipped): min..max rounded
/// outwards to 1, 2 or 5 x 10^k (linear) or to powers of ten (log; values <= 0 skipped, a
/// decade at least). An empty or constant set gets a range around its value.
FalseColourScale auto_false_colour_scale(const std::vector<double>& values, bool log, int bands,
                                         const std::string& title);

/// Throws std::invalid_argument for a scale no picture can be made with (min >= max,
/// non-finite bounds, log with min <= 0, bands < 0 or > 64).
void check_false_colour_scale(const FalseColourScale& scale);

/// Position of `value` on the scale in [0, 1] (clamped; NaN stays NaN), banded when the
/// scale has bands (the band's centre).
double scale_position(double value, const FalseColourScale& scale);

/// The colour map at position t in [0, 1] (clamped): a Turbo-like ramp, dark blue -> cyan
/// -> green -> yellow -> red, piecewise linear through nine anchors.
Colour8 colour_map(double t);

/// The colour of `value`: colour_map(scale_position(value)); NaN -> mid grey.
Colour8 false_colour(double value, const FalseColourScale& scale);

/// Tick values for the legend: the band edges when banded (at most 11, thinned), else
/// round values (1, 2, 5 x 10^k steps; decades for log) inside [min, max], min and max
/// included.
std::vector<double> legend_ticks(const FalseColourScale& scale);

/// Text drawn with stb_easy_font at an integer pixel scale (1: glyphs ~7 px high).
void draw_text(Picture8& picture, int x, int y, const std::string& text, Colour8 colour, int pixel_scale = 1);
int text_width(const std::string& text, int pixel_scale = 1);
int text_height(int pixel_scale = 1);

/// A vertical legend in the box (x, y, width, height) of `picture`: the title on top,
/// the colour bar (max at the top) and the tick values beside it, on white.
void draw_legend(Picture8& picture, const FalseColourScale& scale, int x, int y, int width, int height);

/// `picture` with a legend panel added on its right (its height; width about 1/4 of the
/// height, at least 150 px). The picture's pixels are kept as they are.
Picture8 with_legend(const Picture8& picture, const FalseColourScale& scale);

}  // namespace rad::io
