#include "rad/render/picture.h"

#include <stdexcept>

namespace rad::render {

io::Picture8 render_picture(const io::BakedSolution& solution, const io::RenderOptions& options,
                            const PictureSettings& settings) {
  if (settings.false_colour) {
    const io::Picture8 p = trace_false_colour(solution, options, *settings.false_colour, settings.trace);
    return settings.legend ? io::with_legend(p, settings.false_colour->scale) : p;
  }
  const io::Image image = trace_render(solution, options, settings.trace);
  io::Picture8 p;
  p.width = image.width;
  p.height = image.height;
  p.rgb = io::tone_map_pixels(image.rgb, settings.exposure_scale, settings.ev, settings.tone);
  return p;
}

io::FalseColourScale auto_scale(const io::BakedSolution& solution, io::Quantity quantity, bool log, int bands) {
  return io::auto_false_colour_scale(io::cell_quantity(solution, quantity), log, bands,
                                     io::quantity_title(quantity));
}

io::PointReport pick_pixel(const io::BakedSolution& solution, const io::RenderOptions& options, int x, int y) {
  if (x < 0 || y < 0 || x >= options.width || y >= options.height)
    throw std::invalid_argument("pick " + std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                                std::to_string(options.width) + "x" + std::to_string(options.height) +
                                " picture");
  const SurfaceHit hit = trace_point(solution, options, x + 0.5, y + 0.5);
  if (hit.cell < 0) return {};
  return io::point_report(solution, static_cast<std::size_t>(hit.cell), hit.point, hit.radiosity);
}

}  // namespace rad::render
