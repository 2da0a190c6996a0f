// SVG line charts: text and vectors, so no font rasteriser and no display are needed.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/io/plot.h"

namespace rad::io {
namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  double value(double v) const { return log ? std::log10(v) : v; }
  std::vector<double> ticks() const {
    std::vector<double> t;
    if (log) {
      for (double e = std::floor(lo); e <= std::ceil(hi) + 1e-9; e += 1)
        if (e >= lo - 1e-9 && e <= hi + 1e-9) t.push_back(std::pow(10.0, e));
      return t;
    }
    const double span = hi - lo;
    const double step = std::pow(10.0, std::floor(std::log10(span / 5)));
    const double nice = span / step > 20 ? step * 5 : span / step > 10 ? step * 2 : step;
    for (double v = std::ceil(lo / nice) * nice; v <= hi + 1e-9 * span; v += nice) t.push_back(v);
    return t;
  }
};

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

}  // namespace

void write_line_plot_svg(const std::vector<PlotSeries>& series, const PlotOptions& o,
                         const std::filesystem::path& path) {
  auto keep = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!o.log_x || x > 0) && (!o.log_y || y > 0);
  };
  Axis ax{1e300, -1e300, o.log_x}, ay{1e300, -1e300, o.log_y};
  std::size_t n = 0;
  for (const PlotSeries& s : series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (keep(s.x[i], s.y[i])) {
        ax.lo = std::min(ax.lo, ax.value(s.x[i])), ax.hi = std::max(ax.hi, ax.value(s.x[i]));
        ay.lo = std::min(ay.lo, ay.value(s.y[i])), ay.hi = std::max(ay.hi, ay.value(s.y[i]));
        ++n;
      }
  if (n == 0) throw std::runtime_error(path.string() + ": no finite points to plot");
  for (Axis* a : {&ax, &ay}) {
    if (a->log) a->lo = std::floor(a->lo), a->hi = std::ceil(a->hi);
    if (!(a->hi > a->lo)) a->lo -= 0.5, a->hi += 0.5;
  }
  const double W = o.width, H = o.height, left = 80, right = 230, top = 40, bottom = 60;
  const double pw = W - left - right, ph = H - top - bottom;
  auto px = [&](double x) { return left + (ax.value(x) - ax.lo) / (ax.hi - ax.lo) * pw; };
  auto py = [&](double y) { return top + ph - (ay.value(y) - ay.lo) / (ay.hi - ay.lo) * ph; };
  auto f = [](double v) { return core::format_g(v, 6); };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << esc(o.title) << "</text>\n";
  svg << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double t : ax.ticks()) {
    const double x = px(t);
    svg << "<line x1=\"" << f(x) << "\" y1=\"" << top << "\" x2=\"" << f(x) << "\" y2=\"" << top + ph
        << "\" stroke=\"#ddd\"/><text x=\"" << f(x) << "\" y=\"" << top + ph + 16 << "\" text-anchor=\"middle\">"
        << core::format_g(t, 3) << "</text>\n";
  }
  for (double t : ay.ticks()) {
    const double y = py(t);
    svg << "<line x1=\"" << left << "\" y1=\"" << f(y) << "\" x2=\"" << left + pw << "\" y2=\"" << f(y)
        << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\"" << f(y + 4) << "\" text-anchor=\"end\">"
        << core::format_g(t, 3) << "</text>\n";
  }
  svg << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 18 << "\" text-anchor=\"middle\">" << esc(o.x_label)
      << "</text>\n<text transform=\"translate(18," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << esc(o.y_label) << "</text>\n";
  int drawn = 0;
  for (const PlotSeries& s : series) {
    std::ostringstream pts;
    int k = 0;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
      if (keep(s.x[i], s.y[i])) pts << (k++ ? " " : "") << f(px(s.x[i])) << "," << f(py(s.y[i]));
    if (k == 0) continue;
    const char* c = kColours[drawn % 8];
    svg << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"" << pts.str() << "\"/>\n";
    std::istringstream in(pts.str());
    std::string p;
    while (in >> p) {
      const auto comma = p.find(',');
      svg << "<circle cx=\"" << p.substr(0, comma) << "\" cy=\"" << p.substr(comma + 1) << "\" r=\"3\" fill=\"" << c
          << "\"/>";
    }
    const double ly = top + 10 + 18 * drawn;
    svg << "\n<line x1=\"" << left + pw + 12 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 36 << "\" y2=\"" << ly
        << "\" stroke=\"" << c << "\" stroke-width=\"2\"/><text x=\"" << left + pw + 42 << "\" y=\"" << ly + 4
        << "\">" << esc(s.name) << "</text>\n";
    ++drawn;
  }
  svg << "</svg>\n";
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    out << svg.str();
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

}  // namespace rad::io
