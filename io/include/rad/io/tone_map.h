#pragma once
// Linear radiance -> 8-bit sRGB, shared by PNG output, PLY vertex colours and the viewer
// window so that all three show the same colours.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::io {

/// Rec. 709 luminance of a linear RGB value.
double luminance(const core::Rgb& c);

/// Exposure scale for EV 0: maps the 95th percentile of `luminances` (ignoring zeros)
/// to 0.9 so that a scene in relative units is neither black nor blown out. 1 if empty.
double auto_exposure_scale(std::vector<double> luminances);

/// sRGB (IEC 61966-2-1) encoding of one linear value in [0,1], clamped.
double srgb_encode(double linear);

/// 8-bit sRGB of `linear * scale * 2^ev`.
std::array<std::uint8_t, 3> to_srgb8(const core::Rgb& linear, double scale, double ev);

/// How exposed linear values become display values before the sRGB encoding: `clamp` cuts
/// at 1 (to_srgb8 above), `filmic` rolls highlights off with filmic_curve.
enum class ToneCurve { clamp, filmic };

/// "clamp" or "filmic"; throws std::invalid_argument naming the text and the choices.
ToneCurve parse_tone_curve(const std::string& name);
std::string tone_curve_name(ToneCurve curve);

/// Narkowicz's fit of the ACES filmic curve (2015), on exposed linear x >= 0:
/// f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1]; 0 for x <= 0
/// or NaN (docs/conventions.md, "Tone curves").
double filmic_curve(double x);

/// 8-bit sRGB of curve(linear * scale * 2^ev) per channel (the exposure applied first).
std::array<std::uint8_t, 3> to_srgb8(const core::Rgb& linear, double scale, double ev, ToneCurve curve);

/// 8-bit sRGB of a linear float RGB buffer (width*height*3, io::Image::rgb) with `curve`.
std::vector<std::uint8_t> tone_map_pixels(const std::vector<float>& rgb, double scale, double ev,
                                          ToneCurve curve);

}  // namespace rad::io
