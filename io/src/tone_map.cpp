#include "rad/io/tone_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rad::io {

double luminance(const core::Rgb& c) {
  // Rec. 709 / sRGB primaries: the linear RGB of the whole pipeline.
  return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

double auto_exposure_scale(std::vector<double> luminances) {
  // Zeros are unlit or unseen surfaces; counting them would drag the percentile down
  // in scenes that are mostly dark and blow out the lit part.
  luminances.erase(std::remove_if(luminances.begin(), luminances.end(),
                                  [](double l) { return !(l > 0) || !std::isfinite(l); }),
                   luminances.end());
  if (luminances.empty()) return 1.0;
  // Nearest-rank 95th percentile: the brightest 5% (light sources, hot spots) may clip,
  // everything else keeps its gradation.
  const std::size_t n = luminances.size();
  std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n)));
  rank = std::clamp<std::size_t>(rank, 1, n) - 1;
  std::nth_element(luminances.begin(), luminances.begin() + static_cast<std::ptrdiff_t>(rank),
                   luminances.end());
  return 0.9 / luminances[rank];
}

double srgb_encode(double linear) {
  if (!(linear > 0)) return 0.0;  // also maps NaN to black
  if (linear >= 1) return 1.0;
  // IEC 61966-2-1: linear toe below 0.0031308, then the 1/2.4 power segment.
  if (linear <= 0.0031308) return 12.92 * linear;
  return 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

std::array<std::uint8_t, 3> to_srgb8(const core::Rgb& linear, double scale, double ev) {
  const double k = scale * std::exp2(ev);
  std::array<std::uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c) {
    // Round to nearest so that 8-bit values are unbiased (truncation would darken).
    out[static_cast<std::size_t>(c)] =
        static_cast<std::uint8_t>(std::lround(srgb_encode(linear[c] * k) * 255.0));
  }
  return out;
}

ToneCurve parse_tone_curve(const std::string& name) {
  if (name == "clamp") return ToneCurve::clamp;
  if (name == "filmic") return ToneCurve::filmic;
  throw std::invalid_argument("unknown tone curve '" + name + "' (use clamp or filmic)");
}

std::string tone_curve_name(ToneCurve curve) { return curve == ToneCurve::filmic ? "filmic" : "clamp"; }

double filmic_curve(double x) {
  if (!(x > 0)) return 0.0;  // also NaN
  if (std::isinf(x)) return 1.0;
  const double f = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
  return std::clamp(f, 0.0, 1.0);
}

std::array<std::uint8_t, 3> to_srgb8(const core::Rgb& linear, double scale, double ev, ToneCurve curve) {
  if (curve == ToneCurve::clamp) return to_srgb8(linear, scale, ev);
  const double k = scale * std::exp2(ev);
  std::array<std::uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c)
    out[static_cast<std::size_t>(c)] =
        static_cast<std::uint8_t>(std::lround(srgb_encode(filmic_curve(linear[c] * k)) * 255.0));
  return out;
}

std::vector<std::uint8_t> tone_map_pixels(const std::vector<float>& rgb, double scale, double ev,
                                          ToneCurve curve) {
  std::vector<std::uint8_t> out(rgb.size() / 3 * 3);
  for (std::size_t p = 0; p + 2 < rgb.size(); p += 3) {
    const auto c = to_srgb8({rgb[p], rgb[p + 1], rgb[p + 2]}, scale, ev, curve);
    std::copy(c.begin(), c.end(), out.begin() + static_cast<std::ptrdiff_t>(p));
  }
  return out;
}

}  // namespace rad::io
