#pragma once
// Line charts to PNG through VTK's 2-D charts (offscreen, needs X). The series and options
// are io's (rad/io/plot.h), which also writes the same chart as SVG without a display.
#include "rad/io/plot.h"

namespace rad::viewer {

using io::PlotOptions;
using io::PlotSeries;

/// Draws the series as a line chart with a legend and writes it as an 8-bit PNG
/// (atomically). Non-finite points (and, on log axes, non-positive ones) are dropped; a
/// series left empty is not drawn. Needs an X display (Xvfb is fine), like render().
/// Throws std::runtime_error when there is no display or VTK cannot render.
void write_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options,
                     const std::filesystem::path& path);

}  // namespace rad::viewer
