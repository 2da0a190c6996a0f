#pragma once
// Linear radiance -> 8-bit sRGB, shared by PNG output, PLY vertex colours and the viewer
// window so that all three show the same colours.
#include <array>
#include <cstdint>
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

}  // namespace rad::io
