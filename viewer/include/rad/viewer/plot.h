#pragma once
// Line charts to PNG (VTK's 2-D charts, rendered offscreen), for reports such as
// `radiosity bench`'s speed-against-error plot. Plain types only: VTK stays inside.
#include <filesystem>
#include <string>
#include <vector>

namespace rad::viewer {

/// One curve: points (x[i], y[i]) joined in the order given, with markers.
struct PlotSeries {
  std::string name;  ///< legend entry
  std::vector<double> x, y;
};

struct PlotOptions {
  std::string title;
  std::string x_label, y_label;
  bool log_x = false;  ///< logarithmic axes; points with a value <= 0 on a log axis are left out
  bool log_y = false;
  int width = 900;
  int height = 600;
};

/// Draws the series as a line chart with a legend and writes it as an 8-bit PNG
/// (atomically). Non-finite points (and, on log axes, non-positive ones) are dropped; a
/// series left empty is not drawn. Needs an X display (Xvfb is fine), like render().
/// Throws std::runtime_error when there is no display or VTK cannot render.
void write_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options,
                     const std::filesystem::path& path);

}  // namespace rad::viewer
