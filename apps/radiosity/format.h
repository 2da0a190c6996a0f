#pragma once
// Number formatting shared by the CLI's reports and files.
#include <cstdio>
#include <string>

namespace rad::app {

/// printf's %.<digits>g: 17 digits round-trip a double, fewer keep a report readable.
inline std::string format_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace rad::app
