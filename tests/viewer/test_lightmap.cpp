// Lightmaps (viewer/include/rad/viewer/lightmap.h): values, gutters, UVs, packing, errors,
// and the bundled Cornell box.
#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/lightmap.h"
#include "rad/viewer/render.h"
#include "viewer_test_util.h"

namespace rad::viewer {
namespace {

using test::kPi;

// A plane through `o` spanned by the orthonormal a, b (normal a x b): 2-D -> 3-D.
struct Plane {
  Vec3 o, a, b;
  Vec3 at(double u, double v) const { return o + a * u + b * v; }
};

Plane tilted_plane() {
  const Vec3 a = normalized(Vec3{1, 2, 0.5});
  const Vec3 b = normalized(cross(normalized(Vec3{0.3, -0.2, 1}), a));
  return {{3, -1, 2}, a, b};
}

// Adds an input polygon (outline in plane coordinates, CCW) and its cells, each a square
// [u0,u0+1]x[v0,v0+1] in plane coordinates with its own four points and the point values
// b(u, v).
template <class B>
void add_polygon(BakedSolution& s, const Plane& pl, const std::vector<std::array<double, 2>>& outline,
                 const std::vector<std::array<double, 2>>& cell_corners, B b, int surface) {
  const int k = static_cast<int>(s.input_polygons.size());
  std::vector<int>& poly = s.input_polygons.emplace_back();
  for (const auto& q : outline) {
    poly.push_back(static_cast<int>(s.input_points.size()));
    s.input_points.push_back(pl.at(q[0], q[1]));
  }
  s.input_polygon_surface.push_back(surface);
  s.input_polygon_material.push_back(0);
  for (const auto& c : cell_corners) {
    std::vector<int>& cell = s.cells.emplace_back();
    const double uv[4][2] = {{c[0], c[1]}, {c[0] + 1, c[1]}, {c[0] + 1, c[1] + 1}, {c[0], c[1] + 1}};
    Rgb sum{};
    for (const auto& q : uv) {
      cell.push_back(static_cast<int>(s.points.size()));
      s.points.push_back(pl.at(q[0], q[1]));
      s.point_radiosity.push_back(b(q[0], q[1]));
      sum = sum + b(q[0], q[1]);
    }
    s.cell_radiosity.push_back(sum / 4);
    s.cell_reflectance.push_back({0.5, 0.5, 0.5});
    s.cell_emission.push_back({0, 0, 0});
    s.cell_surface.push_back(surface);
    s.cell_input_polygon.push_back(k);
  }
  while (s.surface_names.size() <= static_cast<std::size_t>(surface))
    s.surface_names.push_back("s" + std::to_string(s.surface_names.size()));
}

// Polygon 0: an L of three unit cells on a tilted plane, values varying per corner;
// polygon 1: a unit square elsewhere on the same plane; polygon 2: wholly hidden (no cells).
BakedSolution l_shape_solution() {
  BakedSolution s;
  const Plane pl = tilted_plane();
  auto vary = [](double u, double v) { return Rgb{1 + u + 3 * v, 2 + u * v, 0.5 + 0.25 * u}; };
  add_polygon(s, pl, {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {{0, 0}, {1, 0}, {0, 1}}, vary, 0);
  add_polygon(s, pl, {{5, 0}, {6, 0}, {6, 1}, {5, 1}}, {{5, 0}}, [](double u, double v) { return Rgb{u, v, 7}; }, 1);
  add_polygon(s, pl, {{8, 0}, {9, 0}, {9, 1}}, {}, vary, 1);
  return s;
}

// The 3-D point of texel-space position (X, Y) on chart `c`'s plane (inverse of uv).
Vec3 chart_point(const Lightmap& lm, const LightmapChart& c, double X, double Y) {
  const double u = X / lm.image.width, v = Y / lm.image.height;
  return c.origin + c.u_axis * (u / dot(c.u_axis, c.u_axis)) + c.v_axis * (v / dot(c.v_axis, c.v_axis));
}

bool in_rect(const LightmapChart& c, int col, int row) {
  return col >= c.x && col < c.x + c.width && row >= c.y && row < c.y + c.height;
}

Rgb texel_value(const Image& im, int col, int row) {
  const std::size_t p = static_cast<std::size_t>(row) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(col);
  return {im.rgb[p * 3], im.rgb[p * 3 + 1], im.rgb[p * 3 + 2]};
}

// (a) Every texel whose centre lies on a cell holds displayed_radiosity / pi there, and
// has coverage 1; every other texel coverage 0.
TEST(Lightmap, InsideTexelsHoldWhatThePictureShows) {
  const BakedSolution s = l_shape_solution();
  const Plane pl = tilted_plane();
  LightmapOptions o;
  o.texel_size = 0.05;  // 20 texels per unit cell
  const Lightmap lm = build_lightmap(s, o);
  int checked = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    const LightmapChart& c = lm.charts[k];
    for (int row = c.y; row < c.y + c.height; ++row)
      for (int col = c.x; col < c.x + c.width; ++col) {
        const Vec3 p = chart_point(lm, c, col + 0.5, row + 0.5);
        const double u = dot(p - pl.o, pl.a), v = dot(p - pl.o, pl.b);
        ASSERT_NEAR(dot(p - pl.o, cross(pl.a, pl.b)), 0, 1e-9);  // on the plane
        // The cell whose square holds the centre (away from its edges by 1e-6: there the
        // texel may belong to either cell, with the same value on the shared edge).
        int cell = -1;
        bool edge = false;
        for (std::size_t ci = 0; ci < s.cells.size(); ++ci) {
          if (s.cell_input_polygon[ci] != static_cast<int>(k)) continue;
          const Vec3 q0 = s.points[static_cast<std::size_t>(s.cells[ci][0])];
          const double u0 = dot(q0 - pl.o, pl.a), v0 = dot(q0 - pl.o, pl.b);
          const double du = u - u0, dv = v - v0;
          if (du > 1e-6 && du < 1 - 1e-6 && dv > 1e-6 && dv < 1 - 1e-6) cell = static_cast<int>(ci);
          else if (du > -1e-6 && du < 1 + 1e-6 && dv > -1e-6 && dv < 1 + 1e-6) edge = true;
        }
        const std::size_t t = static_cast<std::size_t>(row) * static_cast<std::size_t>(lm.image.width) + static_cast<std::size_t>(col);
        if (edge && cell < 0) continue;
        ASSERT_EQ(lm.image.coverage[t], cell >= 0 ? 1 : 0) << k << " " << col << "," << row;
        if (cell < 0) continue;
        const Rgb want = displayed_radiosity(s, static_cast<std::size_t>(cell), p) / kPi;
        const Rgb got = texel_value(lm.image, col, row);
        // Float storage: half an ulp of float, 6e-8 relative; 2e-7 leaves room for the
        // different rounding of the two barycentric computations.
        EXPECT_NEAR(got.r, want.r, 2e-7 * std::abs(want.r) + 1e-12);
        EXPECT_NEAR(got.g, want.g, 2e-7 * std::abs(want.g) + 1e-12);
        EXPECT_NEAR(got.b, want.b, 2e-7 * std::abs(want.b) + 1e-12);
        ++checked;
      }
  }
  // 4 cells of 20 x 20 texels; the centres 1e-6 from an edge are few.
  EXPECT_GT(checked, 4 * 20 * 20 * 9 / 10);
  // Outside every chart's rectangle nothing is written.
  for (int row = 0; row < lm.image.height; ++row)
    for (int col = 0; col < lm.image.width; ++col) {
      bool any = false;
      for (const LightmapChart& c : lm.charts) any = any || (c.width > 0 && in_rect(c, col, row));
      if (!any) {
        const Rgb v = texel_value(lm.image, col, row);
        ASSERT_EQ(v.r + v.g + v.b, 0.0) << col << "," << row;
      }
    }
}

// Six adjacent squares of one plane, alternately at 1 and 1000: no chart's rectangle (with
// its gutter) holds anything of another, and a box downsample (a mip level) of every block
// that holds a texel of a chart is that chart's value alone, as far as the gutter reaches.
TEST(Lightmap, NoBleedingAcrossChartsAlsoAfterADownsample) {
  for (int padding : {1, 2, 3, 7}) {
    BakedSolution s;
    const Plane pl{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (int i = 0; i < 6; ++i) {
      const double val = i % 2 == 0 ? 1 : 1000;
      const double u0 = i;
      add_polygon(s, pl, {{u0, 0}, {u0 + 1, 0}, {u0 + 1, 1}, {u0, 1}}, {{u0, 0}},
                  [val](double, double) { return Rgb{val, val, val}; }, i % 2);
    }
    LightmapOptions o;
    o.padding = padding;
    o.resolution = 64;
    const Lightmap lm = build_lightmap(s, o);
    const Image& im = lm.image;
    for (std::size_t k = 0; k < 6; ++k) {
      const float want = static_cast<float>((k % 2 == 0 ? 1 : 1000) / kPi);
      const LightmapChart& c = lm.charts[k];
      for (int row = c.y; row < c.y + c.height; ++row)
        for (int col = c.x; col < c.x + c.width; ++col)
          ASSERT_EQ(static_cast<float>(texel_value(im, col, row).r), want) << padding << " " << k;
    }
    // Mip level L, a box of 2^L x 2^L texels (what repeated 2x2 averaging gives): a box
    // holding a coverage-1 texel reaches at most 2^L - 1 texels beyond it, so it stays
    // inside the chart's gutter for every L with 2^L - 1 <= padding.
    for (int level = 1; (1 << level) - 1 <= padding; ++level) {
      const int n = 1 << level;
      int boxes = 0;
      for (int row = 0; row + n <= im.height; row += n)
        for (int col = 0; col + n <= im.width; col += n) {
          int owner = -1;
          double sum = 0;
          for (int dy = 0; dy < n; ++dy)
            for (int dx = 0; dx < n; ++dx) {
              const std::size_t t = static_cast<std::size_t>(row + dy) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(col + dx);
              sum += im.rgb[t * 3];
              if (!im.coverage[t]) continue;
              for (std::size_t k = 0; k < 6; ++k)
                if (in_rect(lm.charts[k], col + dx, row + dy)) owner = static_cast<int>(k);
            }
          if (owner < 0) continue;
          ++boxes;
          const double want = (owner % 2 == 0 ? 1 : 1000) / kPi;
          EXPECT_NEAR(sum / (n * n), want, 1e-6 * want) << padding << " level " << level << " " << col << "," << row;
        }
      EXPECT_GT(boxes, 0);
    }
  }
}

// (c) Each corner's UV lands inside its chart's inner rectangle and the atlas, maps back to
// the corner, and the chart is the polygon undistorted and unmirrored: its UV outline (v
// down, seen with v up) has the polygon's area over texel_size^2, counter-clockwise.
TEST(Lightmap, CornerUvsLandOnTheirChartAndMapBack) {
  const BakedSolution s = l_shape_solution();
  for (double texel : {0.0, 0.037}) {
    LightmapOptions o;
    o.texel_size = texel;
    o.padding = 2;
    const Lightmap lm = build_lightmap(s, o);
    const double t = lm.texel_size;
    ASSERT_GT(t, 0);
    if (texel > 0) {
      EXPECT_EQ(t, texel);
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const LightmapChart& c = lm.charts[k];
      const auto& uvs = lm.polygon_uv[k];
      ASSERT_EQ(uvs.size(), s.input_polygons[k].size());
      double area2 = 0;
      for (std::size_t i = 0; i < uvs.size(); ++i) {
        const double X = uvs[i][0] * lm.image.width, Y = uvs[i][1] * lm.image.height;
        EXPECT_GE(uvs[i][0], 0);
        EXPECT_LE(uvs[i][0], 1);
        EXPECT_GE(uvs[i][1], 0);
        EXPECT_LE(uvs[i][1], 1);
        // Inside the inner rectangle (1e-9 texels for rounding).
        EXPECT_GE(X, c.x + o.padding - 1e-9);
        EXPECT_LE(X, c.x + c.width - o.padding + 1e-9);
        EXPECT_GE(Y, c.y + o.padding - 1e-9);
        EXPECT_LE(Y, c.y + c.height - o.padding + 1e-9);
        const Vec3 corner = s.input_points[static_cast<std::size_t>(s.input_polygons[k][i])];
        EXPECT_LT(length(chart_point(lm, c, X, Y) - corner), 0.5 * t);
        const auto uv = lightmap_uv(s, lm, static_cast<int>(k), corner);
        EXPECT_DOUBLE_EQ(uv[0], uvs[i][0]);
        EXPECT_DOUBLE_EQ(uv[1], uvs[i][1]);
        const auto& n = uvs[(i + 1) % uvs.size()];
        area2 += X * (-n[1] * lm.image.height) - n[0] * lm.image.width * (-Y);
      }
      const double want = k == 0 ? 3.0 : 1.0;  // the L's three cells, the square
      EXPECT_NEAR(area2 / 2 * t * t, want, 1e-9 * want) << k;
    }
    // The hidden polygon: no chart.
    EXPECT_TRUE(lm.polygon_uv[2].empty());
    EXPECT_EQ(lm.charts[2].width, 0);
    EXPECT_THROW(lightmap_uv(s, lm, 2, s.input_points.back()), std::runtime_error);
    EXPECT_THROW(lightmap_uv(s, lm, 3, s.input_points.back()), std::out_of_range);
  }
}

// (d) No two charts' rectangles (gutters included) overlap, and all lie in the atlas; the
// atlas is `resolution` wide and at most that tall when texel_size is chosen.
TEST(Lightmap, ChartRectanglesDoNotOverlap) {
  BakedSolution s;
  const Plane pl{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  // Squares of many sizes (1 cell each, scaled by placing them far apart on one plane).
  for (int i = 0; i < 40; ++i) {
    const double u0 = 3.0 * i;
    add_polygon(s, pl, {{u0, 0}, {u0 + 1, 0}, {u0 + 1, 1}, {u0, 1}}, {{u0, 0}},
                [](double, double) { return Rgb{1, 1, 1}; }, 0);
    // Stretch every other one: long thin charts.
    if (i % 2) s.input_points[s.input_points.size() - 2].x += 4, s.input_points[s.input_points.size() - 3].x += 4;
  }
  for (int res : {64, 256}) {
    LightmapOptions o;
    o.resolution = res;
    o.padding = 2;
    const Lightmap lm = build_lightmap(s, o);
    EXPECT_EQ(lm.image.width, res);
    EXPECT_LE(lm.image.height, res);
    for (std::size_t a = 0; a < lm.charts.size(); ++a) {
      const LightmapChart& A = lm.charts[a];
      ASSERT_GT(A.width, 2 * o.padding);
      EXPECT_GE(A.x, 0);
      EXPECT_GE(A.y, 0);
      EXPECT_LE(A.x + A.width, lm.image.width);
      EXPECT_LE(A.y + A.height, lm.image.height);
      for (std::size_t b = a + 1; b < lm.charts.size(); ++b) {
        const LightmapChart& B = lm.charts[b];
        const bool apart = A.x + A.width <= B.x || B.x + B.width <= A.x || A.y + A.height <= B.y ||
                           B.y + B.height <= A.y;
        EXPECT_TRUE(apart) << a << " " << b;
      }
    }
  }
}

// (e) Errors.
TEST(Lightmap, RefusesBadInputAndOptions) {
  const BakedSolution good = l_shape_solution();
  BakedSolution none = good;
  none.input_polygons.clear();
  none.input_points.clear();
  none.cell_input_polygon.clear();
  EXPECT_THROW(build_lightmap(none, {}), std::runtime_error);
  LightmapOptions o;
  o.padding = 0;
  EXPECT_THROW(build_lightmap(good, o), std::runtime_error);
  o = {};
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    o.texel_size = bad;
    EXPECT_THROW(build_lightmap(good, o), std::runtime_error) << bad;
  }
  o = {};
  o.texel_size = 1e-6;  // 10^12 texels
  EXPECT_THROW(build_lightmap(good, o), std::runtime_error);
  o = {};
  o.resolution = 0;
  EXPECT_THROW(build_lightmap(good, o), std::runtime_error);
  BakedSolution bad_index = good;
  bad_index.cell_input_polygon[0] = 7;
  EXPECT_THROW(build_lightmap(bad_index, {}), std::runtime_error);
  try {
    build_lightmap(none, {});
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no input mesh"), std::string::npos) << e.what();
  }
}

double polygon_area(const std::vector<Vec3>& p) {
  Vec3 n{};
  for (std::size_t i = 0; i < p.size(); ++i) n = n + cross(p[i], p[(i + 1) % p.size()]);
  return length(n) / 2;
}

// The bundled Cornell box, baked coarsely (140 mm patches, 35 mm elements).
const BakedSolution& cornell_bake() {
  static const BakedSolution s = [] {
    const meshing::Scene scene =
        meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
    meshing::MeshingOptions mo;
    mo.patch_size = 140;
    mo.element_size = 35;
    const meshing::Hierarchy h = meshing::build_hierarchy(scene, mo);
    return make_baked_solution(scene, h, solver::solve(scene, h, solver::SolverSettings{}), {});
  }();
  return s;
}

// Bilinear lookup at uv, texel centres at (i + 0.5) / width, clamped at the image's edge:
// what a GPU's linear filter returns.
Rgb bilinear(const Image& im, const std::array<double, 2>& uv) {
  const double X = uv[0] * im.width - 0.5, Y = uv[1] * im.height - 0.5;
  const int x0 = static_cast<int>(std::floor(X)), y0 = static_cast<int>(std::floor(Y));
  const double fx = X - x0, fy = Y - y0;
  Rgb out{};
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int cx = std::clamp(x0 + dx, 0, im.width - 1), cy = std::clamp(y0 + dy, 0, im.height - 1);
      out = out + texel_value(im, cx, cy) * ((dx ? fx : 1 - fx) * (dy ? fy : 1 - fy));
    }
  return out;
}

// The steepest change of the displayed field (largest channel, per scene unit) over cell c's
// triangles and those of the cells of its polygon that share a point with it.
double local_gradient(const BakedSolution& s, std::size_t c) {
  double g = 0;
  auto tri_gradient = [&](const std::array<int, 3>& t) {
    const Vec3 a = s.points[static_cast<std::size_t>(t[0])], b = s.points[static_cast<std::size_t>(t[1])],
               d = s.points[static_cast<std::size_t>(t[2])];
    const Vec3 e1 = normalized(b - a), n = normalized(cross(b - a, d - a)), e2 = cross(n, e1);
    const double x1 = dot(b - a, e1), x2 = dot(d - a, e1), y2 = dot(d - a, e2);  // y1 = 0
    const Rgb va = s.point_radiosity[static_cast<std::size_t>(t[0])], vb = s.point_radiosity[static_cast<std::size_t>(t[1])],
              vd = s.point_radiosity[static_cast<std::size_t>(t[2])];
    double worst = 0;
    const double dv[3][2] = {{vb.r - va.r, vd.r - va.r}, {vb.g - va.g, vd.g - va.g}, {vb.b - va.b, vd.b - va.b}};
    for (const auto& v : dv) {
      const double gx = v[0] / x1, gy = (v[1] - gx * x2) / y2;
      worst = std::max(worst, std::hypot(gx, gy) / kPi);
    }
    return worst;
  };
  std::set<int> mine(s.cells[c].begin(), s.cells[c].end());
  for (std::size_t o = 0; o < s.cells.size(); ++o) {
    if (s.cell_input_polygon[o] != s.cell_input_polygon[c]) continue;
    bool touches = o == c;
    for (int v : s.cells[o]) touches = touches || mine.count(v) > 0;
    if (!touches) continue;
    for (const auto& t : cell_triangles(s, o)) g = std::max(g, tri_gradient(t));
  }
  return g;
}

// What a textured render shows: the lightmap sampled bilinearly at points of every cell,
// its corners and edges included (the outline and the contacts with the blocks, where
// texels are partly covered), against displayed_radiosity / pi there. Bilinear filtering
// of a linear field from its samples is exact; it errs where the four texels straddle a
// cell boundary (the gradient changes) or reach into the gutter or a hidden part, whose
// texels repeat their neighbours about a texel further in. Either way about the field's
// change over a texel or two: the bound is 3 texels x the steepest gradient of the cell
// and its neighbours (measured worst: 0.0095 where the floor's field falls 0.01 a mm at a
// block's foot, 0.77 mm texels, bound 0.023). With the gutter left black the outline's
// lookups would be off by a quarter to a half of the value.
TEST(Lightmap, BilinearLookupsShowThePictureUpToTheEdges) {
  const BakedSolution& s = cornell_bake();
  LightmapOptions o;
  o.resolution = 2048;
  const Lightmap lm = build_lightmap(s, o);
  int checked = 0;
  for (std::size_t c = 0; c < s.cells.size(); ++c) {
    const int k = s.cell_input_polygon[c];
    const auto& cell = s.cells[c];
    const double bound = 3 * lm.texel_size * local_gradient(s, c);
    for (std::size_t i = 0; i < cell.size(); ++i) {
      const Vec3 a = s.points[static_cast<std::size_t>(cell[i])];
      const Vec3 b = s.points[static_cast<std::size_t>(cell[(i + 1) % cell.size()])];
      const Vec3 m = s.points[static_cast<std::size_t>(cell[(i + 2) % cell.size()])];
      for (double f : {0.0, 0.25, 0.5, 0.75}) {
        for (double g : {0.0, 0.3}) {  // on the edge, and towards the next corner
          const Vec3 p = (a * (1 - f) + b * f) * (1 - g) + m * g;
          const Rgb want = displayed_radiosity(s, c, p) / kPi;
          const Rgb got = bilinear(lm.image, lightmap_uv(s, lm, k, p));
          const double tol = bound + 1e-6 * std::max({want.r, want.g, want.b});  // + float storage
          ASSERT_NEAR(got.r, want.r, tol) << s.surface_names[static_cast<std::size_t>(s.cell_surface[c])] << " cell " << c;
          ASSERT_NEAR(got.g, want.g, tol) << s.surface_names[static_cast<std::size_t>(s.cell_surface[c])] << " cell " << c;
          ASSERT_NEAR(got.b, want.b, tol) << s.surface_names[static_cast<std::size_t>(s.cell_surface[c])] << " cell " << c;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

// Per surface, the mean of the texels on cells equals the area-weighted mean cell
// radiosity / pi.
TEST(Lightmap, CornellBoxSurfaceMeansMatchTheCells) {
  const BakedSolution& s = cornell_bake();
  for (int res : {1024, 2048}) {
    LightmapOptions o;
    o.resolution = res;
    const auto t0 = std::chrono::steady_clock::now();
    const Lightmap lm = build_lightmap(s, o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double chart_area = 0, rect_texels = 0;
    for (std::size_t k = 0; k < s.input_polygons.size(); ++k) {
      if (lm.charts[k].width == 0) continue;
      std::vector<Vec3> pts;
      for (int i : s.input_polygons[k]) pts.push_back(s.input_points[static_cast<std::size_t>(i)]);
      chart_area += polygon_area(pts);
      rect_texels += double(lm.charts[k].width) * lm.charts[k].height;
    }
    const double atlas = double(lm.image.width) * lm.image.height;
    std::printf("cornell_box at %d: %dx%d, texel %.4g mm, %.3f s, fill %.3f (charts), %.3f (rectangles)\n",
                res, lm.image.width, lm.image.height, lm.texel_size, seconds,
                chart_area / (lm.texel_size * lm.texel_size) / atlas, rect_texels / atlas);
    EXPECT_EQ(lm.image.width, res);
    EXPECT_LE(lm.image.height, res);
    // The packer should not waste half the atlas (measured 0.75..0.76 of it on charts).
    EXPECT_GT(chart_area / (lm.texel_size * lm.texel_size) / atlas, 0.6);

    // Texel means per surface (texels on cells only) against the cells' area-weighted mean.
    std::map<int, std::array<double, 4>> texel_sum, cell_sum, shown_sum;  // r, g, b, weight
    std::map<int, std::array<double, 2>> outline;  // perimeter, area of a surface's polygons
    for (std::size_t k = 0; k < s.input_polygons.size(); ++k) {
      if (lm.charts[k].width == 0) continue;
      std::vector<Vec3> pts;
      for (int i : s.input_polygons[k]) pts.push_back(s.input_points[static_cast<std::size_t>(i)]);
      auto& ol = outline[s.input_polygon_surface[k]];
      for (std::size_t i = 0; i < pts.size(); ++i) ol[0] += length(pts[(i + 1) % pts.size()] - pts[i]);
      ol[1] += polygon_area(pts);
    }
    for (std::size_t k = 0; k < s.input_polygons.size(); ++k) {
      const LightmapChart& c = lm.charts[k];
      const int surface = s.input_polygon_surface[k];
      for (int row = c.y; row < c.y + c.height; ++row)
        for (int col = c.x; col < c.x + c.width; ++col) {
          const std::size_t t = static_cast<std::size_t>(row) * static_cast<std::size_t>(lm.image.width) + static_cast<std::size_t>(col);
          if (!lm.image.coverage[t]) continue;
          auto& a = texel_sum[surface];
          for (int ch = 0; ch < 3; ++ch) a[static_cast<std::size_t>(ch)] += lm.image.rgb[t * 3 + static_cast<std::size_t>(ch)];
          a[3] += 1;
        }
    }
    for (std::size_t ci = 0; ci < s.cells.size(); ++ci) {
      std::vector<Vec3> pts;
      for (int i : s.cells[ci]) pts.push_back(s.points[static_cast<std::size_t>(i)]);
      const double a = polygon_area(pts);
      auto& acc = cell_sum[s.cell_surface[ci]];
      const Rgb& b = s.cell_radiosity[ci];
      acc[0] += a * b.r / kPi, acc[1] += a * b.g / kPi, acc[2] += a * b.b / kPi, acc[3] += a;
      // The displayed field's exact integral: linear on each triangle, so its mean there
      // is the mean of the corners' values.
      auto& shown = shown_sum[s.cell_surface[ci]];
      for (const auto& tr : cell_triangles(s, ci)) {
        const Vec3 &p0 = s.points[static_cast<std::size_t>(tr[0])], &p1 = s.points[static_cast<std::size_t>(tr[1])],
                   &p2 = s.points[static_cast<std::size_t>(tr[2])];
        const double ta = length(cross(p1 - p0, p2 - p0)) / 2;
        const Rgb m = (s.point_radiosity[static_cast<std::size_t>(tr[0])] + s.point_radiosity[static_cast<std::size_t>(tr[1])] +
                       s.point_radiosity[static_cast<std::size_t>(tr[2])]) /
                      (3 * kPi);
        shown[0] += ta * m.r, shown[1] += ta * m.g, shown[2] += ta * m.b, shown[3] += ta;
      }
    }
    ASSERT_EQ(texel_sum.size(), cell_sum.size());
    for (const auto& [surface, c] : cell_sum) {
      const auto& tx = texel_sum.at(surface);
      // Texel count against the seen area: the outline's texels, half in and half out,
      // are about perimeter / texel of them, so the counts agree within a few per cent.
      EXPECT_NEAR(tx[3] * lm.texel_size * lm.texel_size, c[3], 0.03 * c[3]) << s.surface_names[static_cast<std::size_t>(surface)];
      const auto& sh = shown_sum.at(surface);
      for (std::size_t ch = 0; ch < 3; ++ch) {
        const double want = c[ch] / c[3], got = tx[ch] / tx[3], shown = sh[ch] / sh[3];
        // Against the cells' values: the displayed field interpolates the display mesh's
        // vertex values, whose mean differs from the cells' by the reconstruction, not by
        // the texels (measured up to 0.69% on ceiling_3 beside the light at 1024 and
        // 0.68% at 2048): the 1% asked of a lightmap.
        EXPECT_NEAR(got, want, 0.01 * want) << s.surface_names[static_cast<std::size_t>(surface)] << " channel " << ch
                                            << " at " << res;
        // Against the displayed field's exact mean: only the sampling at texel centres is
        // left. Interior texels average it to second order; the band of texels along the
        // outline, half a texel wide in or out, carries the first-order error: at most
        // (texel / 2) x perimeter / area times the field's relative departure from its
        // mean there, taken as 1 (measured 0.15% on the walls at 1024 against a bound of
        // 0.56%, 0.086% at 2048).
        const double band = 0.5 * lm.texel_size * outline[surface][0] / outline[surface][1];
        EXPECT_NEAR(got, shown, band * shown) << s.surface_names[static_cast<std::size_t>(surface)] << " channel " << ch
                                              << " at " << res;
      }
    }

    if (res == 1024) {
      // Written and read back: the EXR holds the texels exactly.
      test::TempDir dir;
      const double scale = solution_exposure_scale(s);
      write_lightmap(lm, dir / "lm.exr", scale);
      write_lightmap(lm, dir / "lm.png", scale);
      EXPECT_EQ(dir.entries(), (std::vector<std::string>{"lm.exr", "lm.png"}));
      auto in = OIIO::ImageInput::open((dir / "lm.exr").string());
      ASSERT_TRUE(in);
      ASSERT_EQ(in->spec().width, lm.image.width);
      ASSERT_EQ(in->spec().height, lm.image.height);
      std::vector<float> px(lm.image.rgb.size());
      ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
      EXPECT_EQ(px, lm.image.rgb);
      // RAD_LIGHTMAP_PNG=/tmp/x.png keeps a copy to look at (charts, gutters, orientation).
      if (const char* out = std::getenv("RAD_LIGHTMAP_PNG")) write_lightmap(lm, out, scale);
    }
  }
}

// The bundled room (38 input polygons, some wholly hidden: table legs' feet), meshed
// coarsely with no solve (the atlas depends only on the geometry and on which polygons
// have cells): the charts fill most of the atlas, no two overlap, the hidden ones have none.
TEST(Lightmap, RoomAtlasIsFilledAndHiddenPolygonsHaveNoChart) {
  const meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/room/room.toml");
  meshing::MeshingOptions mo;
  mo.patch_size = 1.0;
  mo.element_size = 0.25;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, mo);
  solver::Solution sol;
  sol.radiosity.assign(h.elements.size(), Rgb{1, 1, 1});
  const BakedSolution s = make_baked_solution(scene, h, sol, {});
  std::vector<int> cells_per_polygon(s.input_polygons.size(), 0);
  for (int k : s.cell_input_polygon) ++cells_per_polygon[static_cast<std::size_t>(k)];
  for (int res : {1024, 2048}) {
    LightmapOptions o;
    o.resolution = res;
    const auto t0 = std::chrono::steady_clock::now();
    const Lightmap lm = build_lightmap(s, o);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double chart_area = 0, rect_texels = 0;
    int charts = 0;
    for (std::size_t k = 0; k < s.input_polygons.size(); ++k) {
      EXPECT_EQ(lm.charts[k].width > 0, cells_per_polygon[k] > 0) << k;
      EXPECT_EQ(lm.polygon_uv[k].empty(), cells_per_polygon[k] == 0) << k;
      if (lm.charts[k].width == 0) continue;
      ++charts;
      std::vector<Vec3> pts;
      for (int i : s.input_polygons[k]) pts.push_back(s.input_points[static_cast<std::size_t>(i)]);
      chart_area += polygon_area(pts);
      rect_texels += double(lm.charts[k].width) * lm.charts[k].height;
      for (std::size_t b = 0; b < k; ++b) {
        const LightmapChart &A = lm.charts[k], &B = lm.charts[b];
        if (B.width == 0) continue;
        EXPECT_TRUE(A.x + A.width <= B.x || B.x + B.width <= A.x || A.y + A.height <= B.y || B.y + B.height <= A.y);
      }
    }
    const double atlas = double(lm.image.width) * lm.image.height;
    const double fill = chart_area / (lm.texel_size * lm.texel_size) / atlas;
    std::printf("room at %d: %d charts of %zu, %dx%d, texel %.4g m, %.3f s, fill %.3f (charts), %.3f (rectangles)\n",
                res, charts, s.input_polygons.size(), lm.image.width, lm.image.height, lm.texel_size, seconds, fill,
                rect_texels / atlas);
    EXPECT_EQ(lm.image.width, res);
    EXPECT_LE(lm.image.height, res);
    EXPECT_GT(fill, 0.6);  // measured 0.8
  }
}

}  // namespace
}  // namespace rad::viewer
