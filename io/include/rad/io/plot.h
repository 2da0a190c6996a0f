#pragma once
// Line charts for reports such as `radiosity bench`'s speed-against-error plot: as SVG
// (headless, here) or as PNG through VTK's 2-D charts (rad/viewer/plot.h, needs X).
#include <filesystem>
#include <string>
#include <vector>

namespace rad::io {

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

/// Draws the series as an SVG line chart with axes, ticks (decades on log axes), a legend
/// and the title, written atomically. Non-finite points (and, on log axes, non-positive
/// ones) are dropped; a series left empty is not drawn. Needs no display. Throws
/// std::runtime_error when nothing is left to draw or the file cannot be written.
void write_line_plot_svg(const std::vector<PlotSeries>& series, const PlotOptions& options,
                         const std::filesystem::path& path);

}  // namespace rad::io
