#include "rad/io/false_colour.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rad/core/format.h"

// stb_easy_font: static functions only (no implementation macro), Debian's libstb-dev.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wcast-qual"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <stb/stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace rad::io {

Picture8::Picture8(int w, int h, Colour8 fill) : width(w), height(h) {
  if (w < 0 || h < 0) throw std::invalid_argument("picture size must not be negative");
  rgb.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill[0];
    rgb[i + 1] = fill[1];
    rgb[i + 2] = fill[2];
  }
}

namespace {

// 1, 2 or 5 x 10^k at or above x (x > 0).
double nice_step(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= x * (1 - 1e-12)) return m * p;
  return 10 * p;
}

}  // namespace

void check_false_colour_scale(const FalseColourScale& s) {
  if (!std::isfinite(s.min) || !std::isfinite(s.max))
    throw std::invalid_argument("false-colour range must be finite (got " + core::format_g(s.min, 6) + " .. " +
                                core::format_g(s.max, 6) + ")");
  if (!(s.min < s.max))
    throw std::invalid_argument("false-colour range needs min < max (got " + core::format_g(s.min, 6) + " .. " +
                                core::format_g(s.max, 6) + ")");
  if (s.log && !(s.min > 0))
    throw std::invalid_argument("a log false-colour range needs min > 0 (got " + core::format_g(s.min, 6) + ")");
  if (s.bands < 0 || s.bands > 64)
    throw std::invalid_argument("false-colour bands must be in 0..64 (got " + std::to_string(s.bands) + ")");
}

FalseColourScale auto_false_colour_scale(const std::vector<double>& values, bool log, int bands,
                                         const std::string& title) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : values) {
    if (!std::isfinite(v) || (log && !(v > 0))) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  FalseColourScale s;
  s.log = log;
  s.bands = bands;
  s.title = title;
  if (!(lo <= hi)) {  // nothing usable
    s.min = log ? 1 : 0;
    s.max = log ? 10 : 1;
    return s;
  }
  if (log) {
    s.min = std::pow(10.0, std::floor(std::log10(lo)));
    s.max = std::pow(10.0, std::ceil(std::log10(hi)));
    if (!(s.max > s.min)) s.max = s.min * 10;
    return s;
  }
  if (hi == lo) {
    const double m = std::abs(lo) > 0 ? std::abs(lo) : 1;
    lo -= 0.5 * m;
    hi += 0.5 * m;
  }
  // A linear range that starts at 0 when the values are all >= 0 (a lighting plot's
  // habit: the colour says how much, not how much above the darkest point).
  if (lo >= 0) lo = 0;
  const double step = nice_step((hi - lo) / 10);
  s.min = std::floor(lo / step) * step;
  s.max = std::ceil(hi / step) * step;
  if (!(s.max > s.min)) s.max = s.min + step;
  return s;
}

double scale_position(double value, const FalseColourScale& s) {
  if (std::isnan(value)) return value;
  double t;
  if (s.log) {
    const double v = std::max(value, s.min);
    t = (std::log10(v) - std::log10(s.min)) / (std::log10(s.max) - std::log10(s.min));
  } else {
    t = (value - s.min) / (s.max - s.min);
  }
  t = std::clamp(t, 0.0, 1.0);
  if (s.bands > 0) {
    const double b = std::min(std::floor(t * s.bands), double(s.bands - 1));
    t = s.bands == 1 ? 0.5 : b / (s.bands - 1);
  }
  return t;
}

Colour8 colour_map(double t) {
  // A Turbo-like ramp (Mikhailov 2019): nine anchors, piecewise linear in sRGB, dark blue
  // -> blue -> cyan -> green -> yellow -> orange -> dark red.
  static const double anchors[9][3] = {{48, 18, 59},   {65, 105, 225}, {40, 187, 236},
                                       {42, 239, 160}, {164, 252, 60}, {240, 203, 58},
                                       {251, 128, 34}, {214, 55, 6},   {122, 4, 3}};
  t = std::clamp(std::isnan(t) ? 0.0 : t, 0.0, 1.0) * 8;
  const int i = std::min(7, static_cast<int>(t));
  const double f = t - i;
  Colour8 c{};
  for (int k = 0; k < 3; ++k)
    c[static_cast<size_t>(k)] = static_cast<std::uint8_t>(std::lround(anchors[i][k] + f * (anchors[i + 1][k] - anchors[i][k])));
  return c;
}

Colour8 false_colour(double value, const FalseColourScale& s) {
  if (std::isnan(value)) return {128, 128, 128};
  return colour_map(scale_position(value, s));
}

std::vector<double> legend_ticks(const FalseColourScale& s) {
  std::vector<double> ticks;
  if (s.bands > 0) {
    const int every = (s.bands + 9) / 10;  // at most 11 edges
    for (int i = 0; i <= s.bands; ++i) {
      if (i % every != 0 && i != s.bands) continue;
      const double t = double(i) / s.bands;
      ticks.push_back(s.log ? std::pow(10.0, std::log10(s.min) + t * (std::log10(s.max) - std::log10(s.min)))
                            : s.min + t * (s.max - s.min));
    }
    return ticks;
  }
  if (s.log) {
    for (double e = std::ceil(std::log10(s.min) - 1e-9); e <= std::log10(s.max) + 1e-9; e += 1)
      ticks.push_back(std::pow(10.0, e));
    if (ticks.empty() || ticks.front() > s.min * (1 + 1e-9)) ticks.insert(ticks.begin(), s.min);
    if (ticks.back() < s.max * (1 - 1e-9)) ticks.push_back(s.max);
    return ticks;
  }
  const double step = nice_step((s.max - s.min) / 8);
  ticks.push_back(s.min);
  for (double v = std::ceil(s.min / step + 1e-9) * step; v < s.max - 1e-9 * step; v += step)
    if (v > s.min + 1e-9 * step) ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  ticks.push_back(s.max);
  return ticks;
}

void draw_text(Picture8& p, int x, int y, const std::string& text, Colour8 colour, int scale) {
  if (text.empty() || scale < 1) return;
  std::string buf = text;  // stb_easy_font wants a mutable char*
  // 64 bytes a quad; a glyph has at most ~20 strokes: room for 32 a character.
  std::vector<char> quads(64 * 32 * (text.size() + 1));
  const int n = stb_easy_font_print(0, 0, buf.data(), nullptr, quads.data(), static_cast<int>(quads.size()));
  for (int q = 0; q < n; ++q) {
    // 4 vertices of 16 bytes (x, y, z floats and a colour); the quads are axis-aligned.
    const float* v0 = reinterpret_cast<const float*>(quads.data() + q * 64);
    const float* v2 = reinterpret_cast<const float*>(quads.data() + q * 64 + 32);
    const int x0 = x + static_cast<int>(std::lround(v0[0] * scale)), y0 = y + static_cast<int>(std::lround(v0[1] * scale));
    const int x1 = x + static_cast<int>(std::lround(v2[0] * scale)), y1 = y + static_cast<int>(std::lround(v2[1] * scale));
    for (int yy = std::max(0, y0); yy < std::min(p.height, y1); ++yy)
      for (int xx = std::max(0, x0); xx < std::min(p.width, x1); ++xx) {
        std::uint8_t* px = p.at(xx, yy);
        px[0] = colour[0];
        px[1] = colour[1];
        px[2] = colour[2];
      }
  }
}

int text_width(const std::string& text, int scale) {
  std::string buf = text;
  return stb_easy_font_width(buf.data()) * scale;
}

int text_height(int scale) { return 7 * scale; }

namespace {

void fill_rect(Picture8& p, int x0, int y0, int x1, int y1, Colour8 c) {
  for (int y = std::max(0, y0); y < std::min(p.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(p.width, x1); ++x) {
      std::uint8_t* px = p.at(x, y);
      px[0] = c[0];
      px[1] = c[1];
      px[2] = c[2];
    }
}

// Plain digits where they read better than an exponent (35000, 0.0125), 4 significant.
std::string tick_label(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (!(a >= 1e-3 && a < 1e7)) return core::format_g(v, 3);
  const int e = static_cast<int>(std::floor(std::log10(a)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, 3 - e), v);
  std::string t = buf;
  if (t.find('.') != std::string::npos) {
    while (t.back() == '0') t.pop_back();
    if (t.back() == '.') t.pop_back();
  }
  return t;
}

int text_scale_for(int height) { return std::max(1, std::min(3, height / 160)); }

}  // namespace

void draw_legend(Picture8& p, const FalseColourScale& s, int x, int y, int width, int height) {
  check_false_colour_scale(s);
  const Colour8 white{255, 255, 255}, black{0, 0, 0};
  fill_rect(p, x, y, x + width, y + height, white);
  const int ts = text_scale_for(height);
  const int pad = 6 * ts;
  int top = y + pad;
  if (!s.title.empty()) {
    draw_text(p, x + pad, top, s.title, black, ts);
    top += text_height(ts) + 2 * pad;
  }
  if (s.log) {
    draw_text(p, x + pad, top, "log scale", black, ts);
    top += text_height(ts) + pad;
  }
  const int bar_x0 = x + pad, bar_x1 = bar_x0 + 10 * ts + 8;
  const int bar_y0 = top + text_height(ts) / 2, bar_y1 = y + height - pad - text_height(ts) / 2;
  if (bar_y1 <= bar_y0) return;
  for (int yy = bar_y0; yy < bar_y1; ++yy) {
    // Top = max. The value at this row's centre, so bands show as bands.
    const double t = 1 - (yy + 0.5 - bar_y0) / double(bar_y1 - bar_y0);
    const double v = s.log ? std::pow(10.0, std::log10(s.min) + t * (std::log10(s.max) - std::log10(s.min)))
                           : s.min + t * (s.max - s.min);
    fill_rect(p, bar_x0, yy, bar_x1, yy + 1, false_colour(v, s));
  }
  for (double v : legend_ticks(s)) {
    const double t = s.log ? (std::log10(v) - std::log10(s.min)) / (std::log10(s.max) - std::log10(s.min))
                           : (v - s.min) / (s.max - s.min);
    const int yy = bar_y1 - static_cast<int>(std::lround(t * (bar_y1 - bar_y0)));
    fill_rect(p, bar_x1, yy, bar_x1 + 4 * ts, yy + ts, black);
    draw_text(p, bar_x1 + 6 * ts, yy - text_height(ts) / 2, tick_label(v), black, ts);
  }
}

Picture8 with_legend(const Picture8& picture, const FalseColourScale& s) {
  check_false_colour_scale(s);
  const int h = std::max(picture.height, 120);
  const int ts = text_scale_for(h);
  int labels = 0;
  for (double v : legend_ticks(s)) labels = std::max(labels, text_width(tick_label(v), ts));
  // pad, bar, tick mark and gap, the widest label, pad (draw_legend's layout)
  int w = std::max(150, h / 4);
  w = std::max(w, 6 * ts + (10 * ts + 8) + 6 * ts + labels + 6 * ts);
  w = std::max(w, text_width(s.title, ts) + 12 * ts);
  Picture8 out(picture.width + w, h);
  for (int y = 0; y < picture.height; ++y)
    std::copy(picture.at(0, y), picture.at(0, y) + 3 * picture.width, out.at(0, y));
  draw_legend(out, s, picture.width, 0, w, h);
  return out;
}

}  // namespace rad::io
