#pragma once
// CSV as RFC 4180 wants it, for every CSV the project writes.
#include <string>

namespace rad::core {

/// A CSV field: quoted (quotes doubled) when it holds a comma, a quote, a CR or a newline,
/// else as it is.
inline std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

}  // namespace rad::core
