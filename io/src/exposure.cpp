// Exposure: the factor on radiance L = B/pi before display encoding, shared by every
// export and render's PNG (docs/conventions.md, "Exports").
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "rad/io/export.h"
#include "rad/io/image.h"

namespace rad::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string exposure_mode_name(Exposure::Mode mode) {
  switch (mode) {
    case Exposure::Mode::automatic: return "automatic";
    case Exposure::Mode::ev: return "ev";
    case Exposure::Mode::white: return "white";
    case Exposure::Mode::scale: return "scale";
  }
  return "unknown";
}

double exposure_scale(const BakedSolution& solution, const Exposure& exposure) {
  const double v = exposure.value;
  if (!std::isfinite(v))
    throw std::invalid_argument("exposure: the " + exposure_mode_name(exposure.mode) +
                                " value must be finite");
  switch (exposure.mode) {
    case Exposure::Mode::automatic: return solution_exposure_scale(solution) * std::exp2(v);
    case Exposure::Mode::ev: return std::exp2(v);
    case Exposure::Mode::white:
      if (!(v > 0))
        throw std::invalid_argument("exposure: white must be a radiosity > 0 (W/m^2), not " + g17(v));
      // B = white shows as 1.0: (white / pi) * scale = 1.
      return kPi / v;
    case Exposure::Mode::scale:
      if (!(v >= 0)) throw std::invalid_argument("exposure: scale must be >= 0, not " + g17(v));
      return v;
  }
  throw std::invalid_argument("exposure: unknown mode");
}

std::string exposure_record(const Exposure& exposure, double scale) {
  return "exposure mode=" + exposure_mode_name(exposure.mode) + " value=" + g17(exposure.value) +
         " scale=" + g17(scale);
}

}  // namespace rad::io
