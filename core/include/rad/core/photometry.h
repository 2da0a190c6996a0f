#pragma once
// Radiometric RGB -> photometric quantities. The three channels are linear Rec.709 / sRGB
// primaries (docs/conventions.md, "Photometry"); a photometric quantity is the luminous
// efficacy K_m = 683 lm/W times the CIE 1931 luminance Y of the per-channel radiometric
// values, with the Rec.709 weights (0.2126, 0.7152, 0.0722) -- they sum to 1, so a white
// (1,1,1) light of P W per channel carries exactly 683 P lm.
//
//   radiometric (per channel)        photometric
//   power / flux        W        ->  luminous flux   lm
//   intensity           W/sr     ->  luminous intensity  cd
//   irradiance H        W/m^2    ->  illuminance     lx (lm/m^2)
//   radiosity B         W/m^2    ->  luminous exitance lm/m^2
//   radiance L = B/pi   W/m^2/sr ->  luminance       cd/m^2
#include <string>

#include "rad/core/vec3.h"

namespace rad::core {

/// Lumens per watt at 555 nm, the number that defines the candela.
constexpr double kLuminousEfficacy = 683.0;
/// CIE Y of the linear Rec.709 primaries (ITU-R BT.709), summing to 1.
constexpr double kLumaR = 0.2126, kLumaG = 0.7152, kLumaB = 0.0722;

/// CIE Y of linear RGB values, in the unit of the values (W/m^2 -> W/m^2 of "Y").
inline double luminance_weight(const Rgb& c) { return kLumaR * c.r + kLumaG * c.g + kLumaB * c.b; }

/// The photometric value of per-channel radiometric values: 683 x Y (W -> lm, W/m^2 -> lx,
/// W/sr -> cd, W/m^2/sr -> cd/m^2).
inline double photometric(const Rgb& c) { return kLuminousEfficacy * luminance_weight(c); }

/// Which unit system a scene reports in (and gives its lights in): `[scene] quantities`.
enum class QuantitySystem { radiometric, photometric };

inline std::string to_string(QuantitySystem q) {
  return q == QuantitySystem::photometric ? "photometric" : "radiometric";
}

}  // namespace rad::core
