// Lightmaps (lightmap.h): one chart per input polygon in its own plane, packed by
// stb_rect_pack (Debian's libstb-dev, the skyline bottom-left packer sorted by height),
// rasterised from the display mesh's triangles (what the picture shows), the gutter and
// the hidden parts filled from the chart's own texels. docs/conventions.md, "Lightmaps".
#include "rad/io/lightmap.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

#include <stb_rect_pack.h>

namespace rad::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxAtlasSide = 16384;  ///< no atlas side beyond this (GPUs' usual limit)
constexpr int kMaxPadding = 64;

using P2 = std::array<double, 2>;

Vec3 newell_normal(const std::vector<Vec3>& pts) {
  Vec3 n{};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3& a = pts[i];
    const Vec3& b = pts[(i + 1) % pts.size()];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

double cross2(const P2& o, const P2& a, const P2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// Andrew's monotone chain, CCW, collinear points dropped.
std::vector<P2> convex_hull(std::vector<P2> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<P2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// A polygon's plane frame: e1, e2 = n x e1 orthonormal (a rotation about n, never a
// mirror), e1 along the convex hull's edge whose bounding rectangle has the least area,
// turned by 90 degrees where that makes the chart wider than tall (`landscape`) or taller
// than wide (not).
struct PlaneFrame {
  bool ok = false;
  Vec3 o{}, e1{}, e2{}, n{};
  double umin = 0, umax = 0, vmin = 0, vmax = 0;  ///< the outline's extent along e1, e2
};

PlaneFrame plane_frame(const std::vector<Vec3>& outline, bool landscape) {
  PlaneFrame f;
  if (outline.size() < 3) return f;
  const Vec3 nn = newell_normal(outline);
  double longest = 0;
  Vec3 edge{};
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Vec3 d = outline[(i + 1) % outline.size()] - outline[i];
    if (dot(d, d) > longest) longest = dot(d, d), edge = d;
  }
  // A polygon of (numerically) no area has no chart.
  if (!(length(nn) > 1e-12 * longest) || !is_finite(nn)) return f;
  f.n = normalized(nn);
  f.o = outline[0];
  const Vec3 a = normalized(edge - f.n * dot(edge, f.n));
  const Vec3 b = cross(f.n, a);
  std::vector<P2> q;
  q.reserve(outline.size());
  for (const Vec3& p : outline) q.push_back({dot(p - f.o, a), dot(p - f.o, b)});
  const std::vector<P2> hull = convex_hull(q);
  P2 best_dir{1, 0};
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const P2& h0 = hull[i];
    const P2& h1 = hull[(i + 1) % hull.size()];
    const double len = std::hypot(h1[0] - h0[0], h1[1] - h0[1]);
    if (!(len > 0)) continue;
    const P2 d{(h1[0] - h0[0]) / len, (h1[1] - h0[1]) / len};
    double s0 = 1e300, s1 = -1e300, t0 = 1e300, t1 = -1e300;
    for (const P2& p : hull) {
      const double s = p[0] * d[0] + p[1] * d[1], t = -p[0] * d[1] + p[1] * d[0];
      s0 = std::min(s0, s), s1 = std::max(s1, s), t0 = std::min(t0, t), t1 = std::max(t1, t);
    }
    const double area = (s1 - s0) * (t1 - t0);
    if (area < best_area * (1 - 1e-12)) best_area = area, best_dir = d;
  }
  f.e1 = normalized(a * best_dir[0] + b * best_dir[1]);
  f.e2 = cross(f.n, f.e1);
  auto extent = [&] {
    f.umin = f.vmin = 1e300, f.umax = f.vmax = -1e300;
    for (const Vec3& p : outline) {
      const double u = dot(p - f.o, f.e1), v = dot(p - f.o, f.e2);
      f.umin = std::min(f.umin, u), f.umax = std::max(f.umax, u);
      f.vmin = std::min(f.vmin, v), f.vmax = std::max(f.vmax, v);
    }
  };
  extent();
  if ((f.vmax - f.vmin > f.umax - f.umin) == landscape) {
    const Vec3 e1 = f.e2;
    f.e2 = -f.e1;  // n x e2 = -e1: still a rotation
    f.e1 = e1;
    extent();
  }
  f.ok = true;
  return f;
}

// Texels of one chart's inner rectangle (without gutter) at texel size t.
int texels_along(double extent, double t) {
  const double n = extent / t;
  if (!(n < kMaxAtlasSide)) return kMaxAtlasSide + 1;  // too large: refused by the caller
  return std::max(1, static_cast<int>(std::ceil(n - 1e-9)));
}

struct Packed {
  bool ok = false;
  int width = 0, height = 0;
  std::vector<std::array<int, 2>> pos;  ///< per chart (in `order`), rectangle corner
};

// Packs rectangles (gutters included) into `width` columns and at most `max_height` rows.
Packed pack(const std::vector<std::array<int, 2>>& sizes, int width, int max_height, int heuristic) {
  Packed out;
  std::vector<stbrp_rect> rects(sizes.size());
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    rects[i] = {};
    rects[i].id = static_cast<int>(i);
    rects[i].w = sizes[i][0];
    rects[i].h = sizes[i][1];
    if (sizes[i][0] > width || sizes[i][1] > max_height) return out;
  }
  std::vector<stbrp_node> nodes(static_cast<std::size_t>(width));
  stbrp_context ctx;
  stbrp_init_target(&ctx, width, max_height, nodes.data(), width);
  stbrp_setup_heuristic(&ctx, heuristic);
  if (!stbrp_pack_rects(&ctx, rects.data(), static_cast<int>(rects.size()))) return out;
  out.pos.resize(sizes.size());
  out.width = width;
  for (const stbrp_rect& r : rects) {
    out.pos[static_cast<std::size_t>(r.id)] = {r.x, r.y};
    out.height = std::max(out.height, r.y + r.h);
  }
  out.height = std::max(out.height, 1);
  out.ok = true;
  return out;
}

// A triangle of the display mesh in chart texel coordinates, with its barycentric map.
struct Tri {
  std::array<int, 3> v;       ///< indices into solution.points
  double x0, y0;              ///< corner 0
  double m00, m01, m10, m11;  ///< (w1, w2) = M (X - x0, Y - y0)
  double bx0, by0, bx1, by1;  ///< bounding box
};

}  // namespace

Lightmap build_lightmap(const BakedSolution& solution, const LightmapOptions& options) {
  const std::size_t n_poly = solution.input_polygons.size();
  if (n_poly == 0) {
    throw std::runtime_error(
        "build_lightmap: the solution has no input mesh (a .vtp written before it was "
        "recorded?): bake the scene again");
  }
  if (options.padding < 1 || options.padding > kMaxPadding) {
    throw std::runtime_error("build_lightmap: padding " + std::to_string(options.padding) +
                             " is out of range (1.." + std::to_string(kMaxPadding) + " texels)");
  }
  if (!std::isfinite(options.texel_size)) {
    throw std::runtime_error("build_lightmap: texel size is not a finite number");
  }
  if (options.resolution < 8 || options.resolution > kMaxAtlasSide) {
    throw std::runtime_error("build_lightmap: resolution " + std::to_string(options.resolution) +
                             " is out of range (8.." + std::to_string(kMaxAtlasSide) + ")");
  }
  if (solution.cell_input_polygon.size() != solution.cells.size()) {
    throw std::runtime_error("build_lightmap: " + std::to_string(solution.cell_input_polygon.size()) +
                             " cell input polygons for " + std::to_string(solution.cells.size()) +
                             " cells");
  }
  std::vector<std::vector<int>> cells_of(n_poly);
  for (std::size_t c = 0; c < solution.cells.size(); ++c) {
    const int k = solution.cell_input_polygon[c];
    if (k < 0 || static_cast<std::size_t>(k) >= n_poly) {
      throw std::runtime_error("build_lightmap: cell " + std::to_string(c) + " names input polygon " +
                               std::to_string(k) + " of " + std::to_string(n_poly));
    }
    cells_of[static_cast<std::size_t>(k)].push_back(static_cast<int>(c));
  }

  // Charts: frames of the polygons that have cells.
  const int pad = options.padding;
  std::vector<PlaneFrame> frames_wide(n_poly), frames_tall(n_poly);
  std::vector<std::vector<Vec3>> outlines(n_poly);
  std::vector<std::size_t> charted;  // polygons with a chart
  for (std::size_t k = 0; k < n_poly; ++k) {
    for (int i : solution.input_polygons[k]) {
      if (i < 0 || static_cast<std::size_t>(i) >= solution.input_points.size()) {
        throw std::runtime_error("build_lightmap: input polygon " + std::to_string(k) +
                                 " refers to point " + std::to_string(i) + " of " +
                                 std::to_string(solution.input_points.size()));
      }
      outlines[k].push_back(solution.input_points[static_cast<std::size_t>(i)]);
    }
    if (cells_of[k].empty()) continue;
    frames_wide[k] = plane_frame(outlines[k], true);
    frames_tall[k] = plane_frame(outlines[k], false);
    if (frames_wide[k].ok) charted.push_back(k);
  }
  if (charted.empty()) throw std::runtime_error("build_lightmap: no input polygon has a cell");

  auto sizes_at = [&](const std::vector<PlaneFrame>& frames, double t) {
    std::vector<std::array<int, 2>> sizes;
    for (std::size_t k : charted) {
      const PlaneFrame& f = frames[k];
      sizes.push_back({texels_along(f.umax - f.umin, t) + 2 * pad,
                       texels_along(f.vmax - f.vmin, t) + 2 * pad});
    }
    return sizes;
  };
  struct Layout {
    double t = 0;
    std::vector<std::array<int, 2>> sizes;
    Packed packed;
  };
  // A given texel size: `resolution` wide (or the widest chart), as tall as needed.
  auto layout_fixed = [&](const std::vector<PlaneFrame>& frames, int heuristic) {
    Layout l;
    l.t = options.texel_size;
    l.sizes = sizes_at(frames, l.t);
    double texels = 0;
    int widest = 1;
    for (const auto& sz : l.sizes) texels += double(sz[0]) * sz[1], widest = std::max(widest, sz[0]);
    if (widest <= kMaxAtlasSide && texels <= double(kMaxAtlasSide) * kMaxAtlasSide)
      l.packed = pack(l.sizes, std::max(options.resolution, widest), kMaxAtlasSide, heuristic);
    return l;
  };
  // Texel size chosen: the charts' area in texels at s = 1/t texels per unit, with the
  // gutters and about one texel of rounding per side (g = 2 padding + 1), is
  // sum (a s + g)(b s + g) = R^2 at the root of that quadratic: the most an R x R atlas
  // could hold. s shrinks by 5% until the packer fits everything into R x R, then is
  // bisected between the last failure and the first fit (10 steps: to 0.005%), so that
  // the atlas comes out close to square.
  auto layout_auto = [&](const std::vector<PlaneFrame>& frames, int heuristic) {
    Layout l;
    const double R = options.resolution, g = 2.0 * pad + 1;
    double A = 0, P = 0;
    for (std::size_t k : charted) {
      const double a = frames[k].umax - frames[k].umin, b = frames[k].vmax - frames[k].vmin;
      A += a * b, P += a + b;
    }
    const double n = static_cast<double>(charted.size());
    if (!(n * g * g < R * R) || !(A > 0)) return l;
    double s = (-g * P + std::sqrt(g * g * P * P - 4 * A * (n * g * g - R * R))) / (2 * A);
    double s_fails = 0;  // a scale known not to fit (0: none yet)
    auto try_scale = [&](double scale) {
      std::vector<std::array<int, 2>> sz = sizes_at(frames, 1 / scale);
      Packed p = pack(sz, options.resolution, options.resolution, heuristic);
      if (p.ok) l.t = 1 / scale, l.sizes = std::move(sz), l.packed = std::move(p);
      return p.ok;
    };
    for (int attempt = 0; attempt < 400 && !try_scale(s); ++attempt) s_fails = s, s *= 0.95;
    if (l.packed.ok && s_fails > 0) {
      double lo = s, hi = s_fails;
      for (int i = 0; i < 10; ++i) {
        const double mid = 0.5 * (lo + hi);
        (try_scale(mid) ? lo : hi) = mid;
      }
    }
    return l;
  };
  // Four layouts -- every chart wider than tall or every one taller than wide, packed
  // bottom-left or best-fit (both skyline, sorted by height) -- and the best kept: the
  // largest texels, or for a given texel size the shortest atlas. The Cornell box's two
  // wide triangles left a tenth of its atlas empty in the first alone.
  const bool automatic = !(options.texel_size > 0);
  Layout best;
  const std::vector<PlaneFrame>* frames_used = &frames_wide;
  for (const std::vector<PlaneFrame>* fr : {&frames_wide, &frames_tall})
    for (int heuristic : {STBRP_HEURISTIC_Skyline_BL_sortHeight, STBRP_HEURISTIC_Skyline_BF_sortHeight}) {
      Layout l = automatic ? layout_auto(*fr, heuristic) : layout_fixed(*fr, heuristic);
      if (!l.packed.ok) continue;
      const bool better = !best.packed.ok ||
                          (automatic ? l.t < best.t * (1 - 1e-12) : l.packed.height < best.packed.height);
      if (better) best = std::move(l), frames_used = fr;
    }
  if (!best.packed.ok) {
    if (automatic) {
      throw std::runtime_error("build_lightmap: " + std::to_string(charted.size()) +
                               " charts with a gutter of " + std::to_string(pad) +
                               " texels do not fit an atlas " + std::to_string(options.resolution) +
                               " texels wide");
    }
    throw std::runtime_error("build_lightmap: texel size " + std::to_string(options.texel_size) +
                             " makes an atlas larger than " + std::to_string(kMaxAtlasSide) +
                             " texels a side");
  }
  const double t = best.t;
  const std::vector<std::array<int, 2>>& sizes = best.sizes;
  const Packed& packed = best.packed;
  const std::vector<PlaneFrame>& frames = *frames_used;

  Lightmap lm;
  lm.texel_size = t;
  Image& im = lm.image;
  im.width = packed.width;
  im.height = packed.height;
  const std::size_t n_texels = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
  im.rgb.assign(n_texels * 3, 0.0f);
  im.coverage.assign(n_texels, 0);
  lm.charts.assign(n_poly, {});
  lm.polygon_uv.assign(n_poly, {});

  std::vector<unsigned char> filled;  // per texel of the chart's rectangle
  std::vector<int> frontier, next;
  std::vector<Tri> tris;
  std::vector<std::vector<int>> buckets;
  std::vector<double> xs;
  for (std::size_t ci = 0; ci < charted.size(); ++ci) {
    const std::size_t k = charted[ci];
    const PlaneFrame& f = frames[k];
    LightmapChart& chart = lm.charts[k];
    chart.x = packed.pos[ci][0];
    chart.y = packed.pos[ci][1];
    chart.width = sizes[ci][0];
    chart.height = sizes[ci][1];
    const int iw = chart.width - 2 * pad, ih = chart.height - 2 * pad;  // inner rectangle
    // The outline centred in the inner rectangle; texel coordinates X = dot(p - origin, ax),
    // Y = dot(p - origin, ay) (texel (i, j) spans [i, i+1) x [j, j+1)).
    const double ox = chart.x + pad + 0.5 * (iw - (f.umax - f.umin) / t);
    const double oy = chart.y + pad + 0.5 * (ih - (f.vmax - f.vmin) / t);
    chart.origin = f.o + f.e1 * (f.umin - ox * t) + f.e2 * (f.vmax + oy * t);
    const Vec3 ax = f.e1 / t, ay = -f.e2 / t;
    chart.u_axis = ax / im.width;
    chart.v_axis = ay / im.height;
    auto to_texel = [&](const Vec3& p) { return P2{dot(p - chart.origin, ax), dot(p - chart.origin, ay)}; };
    for (const Vec3& p : outlines[k])  // as lightmap_uv(), to the last bit
      lm.polygon_uv[k].push_back({dot(p - chart.origin, chart.u_axis), dot(p - chart.origin, chart.v_axis)});

    // The chart's display triangles, bucketed on a grid over the rectangle.
    tris.clear();
    for (int c : cells_of[k]) {
      for (const auto& tv : cell_triangles(solution, static_cast<std::size_t>(c))) {
        const P2 a = to_texel(solution.points[static_cast<std::size_t>(tv[0])]);
        const P2 b = to_texel(solution.points[static_cast<std::size_t>(tv[1])]);
        const P2 d = to_texel(solution.points[static_cast<std::size_t>(tv[2])]);
        const double e00 = b[0] - a[0], e01 = d[0] - a[0], e10 = b[1] - a[1], e11 = d[1] - a[1];
        const double det = e00 * e11 - e01 * e10;
        if (!(std::abs(det) > 0)) continue;
        Tri tr;
        tr.v = tv;
        tr.x0 = a[0], tr.y0 = a[1];
        tr.m00 = e11 / det, tr.m01 = -e01 / det, tr.m10 = -e10 / det, tr.m11 = e00 / det;
        tr.bx0 = std::min({a[0], b[0], d[0]}), tr.bx1 = std::max({a[0], b[0], d[0]});
        tr.by0 = std::min({a[1], b[1], d[1]}), tr.by1 = std::max({a[1], b[1], d[1]});
        tris.push_back(tr);
      }
    }
    const double area = double(iw) * ih;
    const int side = std::clamp(static_cast<int>(std::sqrt(area / std::max<std::size_t>(tris.size(), 1))), 1, 64);
    const int gx = (iw + side - 1) / side, gy = (ih + side - 1) / side;
    buckets.assign(static_cast<std::size_t>(gx) * static_cast<std::size_t>(gy), {});
    const double bx = chart.x + pad, by = chart.y + pad;  // the grid's corner
    auto cell_of = [&](double v, double o, int n) {
      return std::clamp(static_cast<int>(std::floor((v - o) / side)), 0, n - 1);
    };
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const Tri& tr = tris[i];
      const double eps = 1e-6;
      for (int j = cell_of(tr.by0 - eps, by, gy); j <= cell_of(tr.by1 + eps, by, gy); ++j)
        for (int l = cell_of(tr.bx0 - eps, bx, gx); l <= cell_of(tr.bx1 + eps, bx, gx); ++l)
          buckets[static_cast<std::size_t>(j) * gx + l].push_back(static_cast<int>(i));
    }

    const int rw = chart.width, rh = chart.height;
    filled.assign(static_cast<std::size_t>(rw) * static_cast<std::size_t>(rh), 0);
    auto texel = [&](int col, int row) {
      return static_cast<std::size_t>(row) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(col);
    };
    auto put = [&](int col, int row, const Rgb& b) {
      const std::size_t p = texel(col, row);
      im.rgb[p * 3 + 0] = static_cast<float>(b.r);
      im.rgb[p * 3 + 1] = static_cast<float>(b.g);
      im.rgb[p * 3 + 2] = static_cast<float>(b.b);
    };
    // Scanlines through the texel centres; spans between the outline's crossings (even-odd:
    // any simple polygon, convex or not).
    const std::vector<Vec3>& outline = outlines[k];
    std::vector<P2> q2;
    for (const Vec3& p : outline) q2.push_back(to_texel(p));
    const auto& pr = solution.point_radiosity;
    for (int row = chart.y + pad; row < chart.y + pad + ih; ++row) {
      const double yc = row + 0.5;
      xs.clear();
      for (std::size_t i = 0; i < q2.size(); ++i) {
        const P2& a = q2[i];
        const P2& b = q2[(i + 1) % q2.size()];
        if ((a[1] <= yc) != (b[1] <= yc)) xs.push_back(a[0] + (yc - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
      }
      std::sort(xs.begin(), xs.end());
      for (std::size_t s = 0; s + 1 < xs.size(); s += 2) {
        const int c0 = std::max(chart.x + pad, static_cast<int>(std::ceil(xs[s] - 0.5)));
        const int c1 = std::min(chart.x + pad + iw, static_cast<int>(std::ceil(xs[s + 1] - 0.5)));
        for (int col = c0; col < c1; ++col) {
          const double xc = col + 0.5;
          const auto& bucket = buckets[static_cast<std::size_t>(cell_of(yc, by, gy)) * gx + cell_of(xc, bx, gx)];
          double nearest = -1e300;
          const Tri* hit = nullptr;
          double w1 = 0, w2 = 0;
          for (int ti : bucket) {
            const Tri& tr = tris[static_cast<std::size_t>(ti)];
            const double dx = xc - tr.x0, dy = yc - tr.y0;
            const double b1 = tr.m00 * dx + tr.m01 * dy, b2 = tr.m10 * dx + tr.m11 * dy;
            const double lowest = std::min({1 - b1 - b2, b1, b2});
            if (lowest > nearest) nearest = lowest, hit = &tr, w1 = b1, w2 = b2;
            if (lowest >= 0) break;
          }
          // On a cell (to rounding: 1e-9 of a triangle): the picture's value there, as
          // displayed_radiosity interpolates it. Elsewhere a hidden part: filled below.
          if (hit == nullptr || nearest < -1e-9) continue;
          w1 = std::max(w1, 0.0), w2 = std::max(w2, 0.0);
          double w0 = std::max(1 - w1 - w2, 0.0);
          const double sum = w0 + w1 + w2;
          const Rgb b = (pr[static_cast<std::size_t>(hit->v[0])] * w0 + pr[static_cast<std::size_t>(hit->v[1])] * w1 +
                         pr[static_cast<std::size_t>(hit->v[2])] * w2) /
                        (sum * kPi);
          put(col, row, b);
          im.coverage[texel(col, row)] = 1;
          filled[static_cast<std::size_t>(row - chart.y) * rw + (col - chart.x)] = 1;
        }
      }
    }

    // A chart too small for any texel centre to fall on a cell: one texel (nearest the
    // first triangle's centroid) takes the value there, coverage 0.
    if (std::find(filled.begin(), filled.end(), 1) == filled.end() && !tris.empty()) {
      const Tri& tr = tris.front();
      const int col = std::clamp(static_cast<int>(std::floor(tr.x0)), chart.x, chart.x + rw - 1);
      const int row = std::clamp(static_cast<int>(std::floor(tr.y0)), chart.y, chart.y + rh - 1);
      const Rgb b = (pr[static_cast<std::size_t>(tr.v[0])] + pr[static_cast<std::size_t>(tr.v[1])] +
                     pr[static_cast<std::size_t>(tr.v[2])]) /
                    (3 * kPi);
      put(col, row, b);
      filled[static_cast<std::size_t>(row - chart.y) * rw + (col - chart.x)] = 1;
    }

    // Dilation inside the chart's rectangle only: ring after ring, each empty texel takes
    // the mean of its 8 neighbours filled in earlier rings (the gutter, the texels along the
    // outline whose centres fall outside it, hidden parts). The rectangle is the chart's
    // alone, so nothing of another chart can come in.
    frontier.clear();
    auto is_filled = [&](int lx, int ly) {
      return lx >= 0 && ly >= 0 && lx < rw && ly < rh && filled[static_cast<std::size_t>(ly) * rw + lx] == 1;
    };
    auto enqueue_neighbours = [&](int lx, int ly, std::vector<int>& out) {
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = lx + dx, ny = ly + dy;
          if (nx < 0 || ny < 0 || nx >= rw || ny >= rh) continue;
          unsigned char& st = filled[static_cast<std::size_t>(ny) * rw + nx];
          if (st == 0) st = 2, out.push_back(ny * rw + nx);  // 2: queued
        }
    };
    for (int ly = 0; ly < rh; ++ly)
      for (int lx = 0; lx < rw; ++lx)
        if (filled[static_cast<std::size_t>(ly) * rw + lx] == 1) enqueue_neighbours(lx, ly, frontier);
    std::vector<float> ring;
    while (!frontier.empty()) {
      ring.assign(frontier.size() * 3, 0.0f);
      for (std::size_t i = 0; i < frontier.size(); ++i) {
        const int lx = frontier[i] % rw, ly = frontier[i] / rw;
        double acc[3] = {0, 0, 0};
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (!is_filled(lx + dx, ly + dy)) continue;
            const std::size_t p = texel(chart.x + lx + dx, chart.y + ly + dy);
            for (int ch = 0; ch < 3; ++ch) acc[ch] += im.rgb[p * 3 + static_cast<std::size_t>(ch)];
            ++count;
          }
        for (int ch = 0; ch < 3; ++ch) ring[i * 3 + static_cast<std::size_t>(ch)] = static_cast<float>(acc[ch] / count);
      }
      next.clear();
      for (std::size_t i = 0; i < frontier.size(); ++i) {
        const int lx = frontier[i] % rw, ly = frontier[i] / rw;
        const std::size_t p = texel(chart.x + lx, chart.y + ly);
        for (int ch = 0; ch < 3; ++ch) im.rgb[p * 3 + static_cast<std::size_t>(ch)] = ring[i * 3 + static_cast<std::size_t>(ch)];
        filled[static_cast<std::size_t>(frontier[i])] = 1;
      }
      for (int idx : frontier) enqueue_neighbours(idx % rw, idx / rw, next);
      frontier.swap(next);
    }
  }
  return lm;
}

std::array<double, 2> lightmap_uv(const BakedSolution& solution, const Lightmap& lightmap,
                                  int polygon, const Vec3& p) {
  if (polygon < 0 || static_cast<std::size_t>(polygon) >= solution.input_polygons.size() ||
      static_cast<std::size_t>(polygon) >= lightmap.charts.size()) {
    throw std::out_of_range("lightmap_uv: input polygon " + std::to_string(polygon) + " of " +
                            std::to_string(std::min(solution.input_polygons.size(), lightmap.charts.size())));
  }
  const LightmapChart& c = lightmap.charts[static_cast<std::size_t>(polygon)];
  if (c.width == 0) {
    throw std::runtime_error("lightmap_uv: input polygon " + std::to_string(polygon) +
                             " has no chart (nothing of it was meshed)");
  }
  return {dot(p - c.origin, c.u_axis), dot(p - c.origin, c.v_axis)};
}

void write_lightmap(const Lightmap& lightmap, const std::filesystem::path& path, double scale, double ev) {
  write_image(lightmap.image, path, scale, ev);
}

}  // namespace rad::io
