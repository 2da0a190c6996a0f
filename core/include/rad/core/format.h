#pragma once
// Number formatting and parsing: one of each, for every flag, report and file.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace rad::core {

/// printf's %.<digits>g: 17 digits round-trip a double, fewer keep a report readable.
inline std::string format_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// %.17g: round-trips every double exactly (metadata, CSV values read back by programs).
inline std::string format_exact(double v) { return format_g(v, 17); }

/// The whole of `text` as a finite number; nullopt for anything else ("", "1e", "nan", "2x").
inline std::optional<double> parse_finite(const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (...) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace rad::core
