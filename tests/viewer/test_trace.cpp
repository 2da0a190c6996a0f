// The ray-traced renderer (rad/render/trace.h) on its own: no X display needed.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "rad/io/image.h"  // io::check_camera, whose messages trace_render shares
#include "trace_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::render::trace_cell_ids;
using rad::render::trace_render;
using rad::render::TraceOptions;
using rad::viewer::test::kPi;
using rad::viewer::test::pixel;

namespace {

// Where the ray through image position (px, py) (pixels, (0, 0) the top-left corner)
// meets the plane z = 0, for head_on_camera(distance, fov) at the origin.
void image_to_plane(double px, double py, int w, int h, double distance, double fov, double* x,
                    double* y) {
  const double half = distance * std::tan(0.5 * fov * kPi / 180);
  *x = (2.0 * px / w - 1.0) * half * static_cast<double>(w) / h;
  *y = (1.0 - 2.0 * py / h) * half;
}

RenderOptions options(const meshing::Camera& camera, int w, int h) {
  RenderOptions o;
  o.camera = camera;
  o.width = w;
  o.height = h;
  return o;
}

}  // namespace

// One square [-1, 1]^2 of known radiosity seen head-on: every pixel is exactly the
// fraction of its n x n sub-samples whose rays meet the square, times L -- the footprint
// and every edge pixel predicted from the camera alone. Non-square (aspect 81/61) so that
// a swapped aspect would show.
TEST(TraceRender, UniformSquareHeadOnHasKnownValuesAndFootprint) {
  const Rgb L{2, 1, 0.5};
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return L * kPi; }, L * kPi);
  const int w = 81, h = 61;
  for (int n : {1, 3}) {
    TraceOptions t;
    t.samples_per_axis = n;
    const Image im = trace_render(s, options(test::head_on_camera(), w, h), t);
    ASSERT_EQ(im.width, w);
    ASSERT_EQ(im.height, h);
    ASSERT_EQ(im.rgb.size(), std::size_t(w) * h * 3);
    ASSERT_EQ(im.coverage.size(), std::size_t(w) * h);
    int covered_pixels = 0, edge_pixels = 0;
    for (int row = 0; row < h; ++row)
      for (int col = 0; col < w; ++col) {
        int inside = 0;
        double margin = 1e300;  // how near a sub-sample's ray passes to the square's outline
        for (int sy = 0; sy < n; ++sy)
          for (int sx = 0; sx < n; ++sx) {
            double x, y;
            image_to_plane(col + (sx + 0.5) / n, row + (sy + 0.5) / n, w, h, 5, 30, &x, &y);
            inside += std::abs(x) < 1 && std::abs(y) < 1;
            margin = std::min(margin, std::min(std::abs(std::abs(x) - 1), std::abs(std::abs(y) - 1)));
          }
        ASSERT_GT(margin, 1e-4) << "the test's camera puts a ray on the outline";
        const std::size_t p = pixel(w, col, row);
        EXPECT_EQ(im.coverage[p], inside > 0 ? 1 : 0) << col << "," << row;
        const double f = static_cast<double>(inside) / (n * n);
        // Float rays and barycentrics: a few ulps of L.
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(im.rgb[p * 3 + std::size_t(c)], f * L[c], 1e-6) << col << "," << row;
        covered_pixels += inside > 0;
        edge_pixels += inside > 0 && inside < n * n;
      }
    // The square spans 2 / (2 * 5 tan 15 deg) of the picture's height: 45.5 rows, 45.5 columns.
    const double side_px = h / (5 * std::tan(15 * kPi / 180));
    // n = 1: the pixels whose centre is inside, within a row and a column; n > 1: any
    // sub-sample inside, up to a row and a column more.
    EXPECT_NEAR(covered_pixels, side_px * side_px, 4 * side_px + 4) << "n = " << n;
    if (n == 1) {
      EXPECT_EQ(edge_pixels, 0);
    } else {
      EXPECT_GT(edge_pixels, 4 * 40);
    }
  }
}

// A linear field over the square: each pixel centre (n = 1) shows the field at the point
// its ray meets, to float precision; green tells top from bottom, red left from right.
TEST(TraceRender, LinearFieldAtPixelCentres) {
  auto field = [](double x, double y) { return Rgb{1 + x, 1 + 0.5 * y, 3} * kPi; };
  const BakedSolution s = test::square_solution(1.0, field, Rgb{1, 1, 3} * kPi);
  const int w = 64, h = 48;
  TraceOptions t;
  t.samples_per_axis = 1;
  const Image im = trace_render(s, options(test::head_on_camera(), w, h), t);
  int checked = 0;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      double x, y;
      image_to_plane(col + 0.5, row + 0.5, w, h, 5, 30, &x, &y);
      if (std::abs(x) > 0.99 || std::abs(y) > 0.99) continue;
      const std::size_t p = pixel(w, col, row);
      ASSERT_EQ(im.coverage[p], 1);
      // Float hit point (~1e-7 of the distance 5) and barycentrics: 1e-5 of L ~ 1.
      EXPECT_NEAR(im.rgb[p * 3], 1 + x, 1e-5);
      EXPECT_NEAR(im.rgb[p * 3 + 1], 1 + 0.5 * y, 1e-5);
      EXPECT_NEAR(im.rgb[p * 3 + 2], 3, 1e-5);
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

// VTK draws both faces unlit: the square seen from behind shows the same values.
TEST(TraceRender, BackFacesAreDrawnAsFrontFaces) {
  auto field = [](double x, double y) { return Rgb{1 + x, 1 + 0.5 * y, 3} * kPi; };
  const BakedSolution s = test::square_solution(1.0, field, Rgb{1, 1, 3} * kPi);
  meshing::Camera behind = test::head_on_camera();
  behind.eye = {0, 0, -5};
  TraceOptions t;
  t.samples_per_axis = 1;
  const Image im = trace_render(s, options(behind, 33, 33), t);
  const std::size_t c = pixel(33, 16, 16);
  EXPECT_EQ(im.coverage[c], 1);
  EXPECT_NEAR(im.rgb[c * 3], 1.0, 1e-5);
  // Seen from -z with y up, +x is on the left: the left-most covered column is the brightest.
  const std::size_t left = pixel(33, 6, 16), right = pixel(33, 26, 16);
  ASSERT_TRUE(im.coverage[left] && im.coverage[right]);
  EXPECT_GT(im.rgb[left * 3], 1.5);
  EXPECT_LT(im.rgb[right * 3], 0.5);
}

// A T-junction: the top cell's outline runs through (1, 0), a corner of the two cells
// below. The ray through the centre pixel passes exactly through that point: it is
// covered (no crack) and shows the point's value; so do the pixels around it, each the
// field where its ray lands.
TEST(TraceRender, PixelAtATJunction) {
  BakedSolution s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}, {0, -1, 0}, {1, -1, 0}, {2, -1, 0}};
  s.cells = {{0, 1, 2, 3, 4}, {5, 6, 1, 0}, {6, 7, 2, 1}};
  auto field = [](const Vec3& p) { return Rgb{1 + p.x, 2 + p.y, 3 - p.x * p.y}; };  // L
  for (const Vec3& p : s.points) s.point_radiosity.push_back(field(p) * kPi);
  s.cell_radiosity = {field({1, 0.5, 0}) * kPi, field({0.5, -0.5, 0}) * kPi, field({1.5, -0.5, 0}) * kPi};
  s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  s.cell_surface = {0, 1, 2};
  s.surface_names = {"top", "left", "right"};
  const int w = 31, h = 31;  // odd: the centre pixel's ray is the optical axis
  TraceOptions t;
  t.samples_per_axis = 1;
  const RenderOptions o = options(test::head_on_camera(5, 10, {1, 0, 0}), w, h);
  const Image im = trace_render(s, o, t);
  const std::vector<int> cells = trace_cell_ids(s, o);
  const std::size_t c = pixel(w, 15, 15);
  ASSERT_EQ(im.coverage[c], 1);
  EXPECT_GE(cells[c], 0);
  EXPECT_NEAR(im.rgb[c * 3 + 0], 2.0, 1e-5);
  EXPECT_NEAR(im.rgb[c * 3 + 1], 2.0, 1e-5);
  EXPECT_NEAR(im.rgb[c * 3 + 2], 3.0, 1e-5);
  const double half = 5 * std::tan(5 * kPi / 180);
  for (int row = 12; row <= 18; ++row)
    for (int col = 12; col <= 18; ++col) {
      const std::size_t p = pixel(w, col, row);
      const double x = 1 + (2.0 * (col + 0.5) / w - 1) * half, y = (1 - 2.0 * (row + 0.5) / h) * half;
      ASSERT_EQ(im.coverage[p], 1) << col << "," << row;
      // The field is bilinear (blue: xy), so each cell shows its own linear interpolation;
      // red and green are linear: exact everywhere.
      EXPECT_NEAR(im.rgb[p * 3 + 0], 1 + x, 1e-5);
      EXPECT_NEAR(im.rgb[p * 3 + 1], 2 + y, 1e-5);
      if (p != c) {  // the centre's ray meets all three cells: any of them
        EXPECT_EQ(cells[p], y > 0 ? 0 : (x < 1 ? 1 : 2)) << col << "," << row;
      }
      const Rgb shown = displayed_radiosity(s, static_cast<std::size_t>(cells[p]), {x, y, 0}) / kPi;
      EXPECT_NEAR(im.rgb[p * 3 + 2], shown.b, 1e-5);
    }
}

// An edge between two cells of different values that share no point (a colour boundary):
// each sub-sample takes its own cell's value, so an edge pixel is exactly the share of its
// sub-samples on each side times that side's value -- never a value interpolated across
// the edge -- and a pixel on the square's silhouette is the fraction of its sub-samples
// that hit times L, within 1 / (2n) of the pixel area the square covers.
TEST(TraceRender, AntialiasedEdgePixelIsTheCoveredFractionOfItsSubSamples) {
  BakedSolution s;
  const double e = 0.03;  // the colour boundary x = e: 0.448 of pixel 20's width, between sub-sample columns for n = 2, 3, 4
  s.points = {{-1, -1, 0}, {e, -1, 0}, {e, 1, 0}, {-1, 1, 0}, {e, -1, 0}, {1, -1, 0}, {1, 1, 0}, {e, 1, 0}};
  s.cells = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  const Rgb left{1, 2, 3}, right{5, 0.5, 0};
  s.point_radiosity = {left * kPi, left * kPi, left * kPi, left * kPi, right * kPi, right * kPi, right * kPi, right * kPi};
  s.cell_radiosity = {left * kPi, right * kPi};
  s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}};
  s.cell_surface = {0, 1};
  s.surface_names = {"left", "right"};
  const int w = 40, h = 40;
  for (int n : {2, 3, 4}) {
    TraceOptions t;
    t.samples_per_axis = n;
    const Image im = trace_render(s, options(test::head_on_camera(), w, h), t);
    int boundary_pixels = 0, silhouette_pixels = 0;
    for (int row = 0; row < h; ++row)
      for (int col = 0; col < w; ++col) {
        int n_left = 0, n_right = 0;
        for (int sy = 0; sy < n; ++sy)
          for (int sx = 0; sx < n; ++sx) {
            double x, y;
            image_to_plane(col + (sx + 0.5) / n, row + (sy + 0.5) / n, w, h, 5, 30, &x, &y);
            if (std::abs(x) >= 1 || std::abs(y) >= 1) continue;
            (x < e ? n_left : n_right) += 1;
          }
        const std::size_t p = pixel(w, col, row);
        const double nn = n * n;
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(im.rgb[p * 3 + std::size_t(c)], (n_left * left[c] + n_right * right[c]) / nn, 1e-5)
              << "n " << n << " pixel " << col << "," << row;
        EXPECT_EQ(im.coverage[p], n_left + n_right > 0 ? 1 : 0);
        boundary_pixels += n_left > 0 && n_right > 0;
        // On the square's left or right side (away from its corners): the area fraction.
        double x0, y0, x1, y1;
        image_to_plane(col, row, w, h, 5, 30, &x0, &y0);
        image_to_plane(col + 1, row + 1, w, h, 5, 30, &x1, &y1);
        if (x0 < -1 && x1 > -1 && y1 > -1 && y0 < 1) {
          const double area_fraction = (x1 + 1) / (x1 - x0);
          EXPECT_NEAR(im.rgb[p * 3] / left.r, area_fraction, 0.5 / n + 1e-9) << col << "," << row;
          EXPECT_NEAR(im.rgb[p * 3] / left.r, n_left / nn, 1e-6);
          ++silhouette_pixels;
        }
      }
    EXPECT_GT(boundary_pixels, 25) << "n = " << n;  // the boundary crosses ~28 rows
    EXPECT_GT(silhouette_pixels, 25) << "n = " << n;
  }
}

// Bit-identical pictures for any thread count (each pixel is written once, from its own
// rays summed in a fixed order).
TEST(TraceRender, DeterministicAcrossThreadCounts) {
  const BakedSolution s = test::hand_scene(16);
  const RenderOptions o = options(test::hand_scene_camera(), 97, 71);
  TraceOptions t;
  t.threads = 1;
  const Image one = trace_render(s, o, t);
  const std::vector<int> cells_one = trace_cell_ids(s, o, 1);
  std::size_t covered = 0;
  for (unsigned char c : one.coverage) covered += c;
  EXPECT_GT(covered, one.coverage.size() / 5);
  for (int threads : {2, 3, 0}) {
    t.threads = threads;
    const Image other = trace_render(s, o, t);
    EXPECT_EQ(other.rgb, one.rgb) << threads << " threads";
    EXPECT_EQ(other.coverage, one.coverage) << threads << " threads";
    EXPECT_EQ(trace_cell_ids(s, o, threads), cells_one) << threads << " threads";
  }
}

// Away from edges the 3 x 3 supersampled picture is the 1 x 1 one: over a pixel inside one
// triangle the field is linear on the surface, and the mean of the regular grid differs
// from the centre only by the perspective's curvature across a pixel (second order).
TEST(TraceRender, SupersampledMatchesPixelCentresAwayFromEdges) {
  const BakedSolution& s = test::coarse_cornell();
  ASSERT_FALSE(s.cameras.empty());
  const RenderOptions o = options(s.cameras.front(), 320, 320);
  TraceOptions t;
  t.samples_per_axis = 1;
  const Image centres = trace_render(s, o, t);
  t.samples_per_axis = 3;
  const Image super = trace_render(s, o, t);
  const std::vector<unsigned char> mask =
      test::interior_pixels(centres, &super, trace_cell_ids(s, o));
  const std::vector<double> d = test::relative_differences(super, centres, mask);
  ASSERT_GT(d.size(), 20000u);
  const double median = test::quantile(d, 0.5), p99 = test::quantile(d, 0.99), worst = d.back();
  std::printf("3x3 vs 1x1 over %zu interior pixels: median %.3g, p99 %.3g, max %.3g\n", d.size(),
              median, p99, worst);
  // Measured at 320 x 320: median 5.0e-8 (the perspective's second-order term: float
  // rounding level), p99 9.1e-4, max 3.4e-2. The tail is the pixels whose 3 x 3 grid
  // straddles the diagonal between a cell's two display triangles: their corner values are
  // not coplanar, so the field kinks there and the grid's mean leaves the centre's value
  // by up to the slope change times a third of a pixel (largest at the lamp's rim).
  // Allowed: median 1e-6, p99 2e-3, max 0.1.
  EXPECT_LT(median, 1e-6);
  EXPECT_LT(p99, 2e-3);
  EXPECT_LT(worst, 0.1);
}

TEST(TraceRender, RefusesBadInputWithClearErrors) {
  const Rgb B{1, 1, 1};
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  // A degenerate camera: the very message the VTK render's check gives.
  std::vector<meshing::Camera> bad(4, test::head_on_camera());
  bad[0].eye = bad[0].look_at;
  bad[1].up = {0, 0, 1};
  bad[2].fov_deg = 180;
  bad[3].eye.x = std::nan("");
  for (const meshing::Camera& c : bad) {
    std::string expected;
    try {
      io::check_camera(c);
    } catch (const std::runtime_error& e) {
      expected = e.what();
    }
    ASSERT_FALSE(expected.empty());
    try {
      trace_render(s, options(c, 8, 8));
      ADD_FAILURE() << "accepted " << expected;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), expected);
    }
  }
  auto message = [&](const BakedSolution& sol, const RenderOptions& o, const TraceOptions& t) {
    try {
      trace_render(sol, o, t);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const RenderOptions good = options(test::head_on_camera(), 8, 8);
  EXPECT_EQ(message(s, options(test::head_on_camera(), 0, 8), {}),
            "trace_render: image size 0x8 is outside 1..16384");
  TraceOptions t;
  t.samples_per_axis = 0;
  EXPECT_EQ(message(s, good, t), "trace_render: samples_per_axis 0 is outside 1..16");
  t = {};
  t.threads = -1;
  EXPECT_EQ(message(s, good, t), "trace_render: threads -1 must be 0 (all cores) or more");
  BakedSolution broken = s;
  broken.cells[0][2] = 9;
  EXPECT_EQ(message(broken, good, {}), "trace_render: cell 0 refers to point 9 of 4");
  broken = s;
  broken.point_radiosity.pop_back();
  EXPECT_EQ(message(broken, good, {}), "trace_render: point_radiosity does not match points");
  // Nothing to draw: an empty picture of the asked size.
  BakedSolution empty;
  const Image im = trace_render(empty, good);
  EXPECT_EQ(im.rgb, std::vector<float>(8 * 8 * 3, 0.0f));
  EXPECT_EQ(im.coverage, std::vector<unsigned char>(8 * 8, 0));
}

// Issue 12's check of the VTK render, headless: where surfaces meet in T-junctions no
// pixel inside the picture of the box sees the background -- every pixel that sees
// nothing is connected to the picture's border through other such pixels.
TEST(TraceRender, CornellBoxShowsNoBackgroundThroughAnyJunction) {
  const BakedSolution& s = test::coarse_cornell();
  TraceOptions t;
  t.samples_per_axis = 1;
  const int w = 1024, h = 1024;
  const Image im = trace_render(s, options(s.cameras.front(), w, h), t);
  std::vector<unsigned char> outside(std::size_t(w) * h, 0);
  std::deque<std::pair<int, int>> todo;
  auto visit = [&](int col, int row) {
    if (col < 0 || row < 0 || col >= w || row >= h) return;
    const std::size_t p = pixel(w, col, row);
    if (im.coverage[p] || outside[p]) return;
    outside[p] = 1;
    todo.emplace_back(col, row);
  };
  for (int k = 0; k < w; ++k) visit(k, 0), visit(k, h - 1);
  for (int k = 0; k < h; ++k) visit(0, k), visit(w - 1, k);
  while (!todo.empty()) {
    const auto [col, row] = todo.front();
    todo.pop_front();
    visit(col - 1, row), visit(col + 1, row), visit(col, row - 1), visit(col, row + 1);
  }
  long covered = 0, holes = 0;
  for (std::size_t p = 0; p < outside.size(); ++p) {
    covered += im.coverage[p];
    holes += !im.coverage[p] && !outside[p];
  }
  EXPECT_GT(covered, static_cast<long>(outside.size()) / 2);  // the box fills most of the picture
  EXPECT_EQ(holes, 0);
}

// Every interior pixel of the Cornell box (n = 1) is displayed_radiosity / pi of the cell
// it sees, at the point where the pixel centre's ray -- built here in double from the
// camera as VTK builds it -- meets that cell's plane: the camera, the BVH's cell mapping
// and the interpolation checked together, against the library's own definition.
TEST(TraceRender, CornellPixelsShowTheDisplayedRadiosityWhereTheirRaysLand) {
  const BakedSolution& s = test::coarse_cornell();
  const meshing::Camera cam = s.cameras.front();
  const int w = 200, h = 150;
  const RenderOptions o = options(cam, w, h);
  TraceOptions t;
  t.samples_per_axis = 1;
  const Image im = trace_render(s, o, t);
  const std::vector<int> cells = trace_cell_ids(s, o);
  const std::vector<unsigned char> mask = test::interior_pixels(im, nullptr, cells);
  const Vec3 d = normalized(cam.look_at - cam.eye);
  const Vec3 right = normalized(cross(d, cam.up));
  const Vec3 up = cross(right, d);
  const double half_h = std::tan(0.5 * cam.fov_deg * kPi / 180), half_w = half_h * w / h;
  int checked = 0;
  double worst = 0;
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const std::size_t p = pixel(w, col, row);
      if (!mask[p]) continue;
      const auto cell = static_cast<std::size_t>(cells[p]);
      const Vec3 dir = d + right * ((2.0 * (col + 0.5) / w - 1) * half_w) +
                       up * ((1 - 2.0 * (row + 0.5) / h) * half_h);
      // The cell's plane from its Newell normal.
      Vec3 nrm{};
      const std::vector<int>& c = s.cells[cell];
      for (std::size_t k = 0; k < c.size(); ++k) {
        const Vec3 a = s.points[std::size_t(c[k])], b = s.points[std::size_t(c[(k + 1) % c.size()])];
        nrm += Vec3{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
      }
      const double denom = dot(nrm, dir);
      ASSERT_NE(denom, 0);
      const Vec3 hit = cam.eye + dir * (dot(nrm, s.points[std::size_t(c[0])] - cam.eye) / denom);
      const Rgb expected = displayed_radiosity(s, cell, hit) / kPi;
      for (int ch = 0; ch < 3; ++ch) {
        const double scale = std::max(1e-3, expected[ch]);
        worst = std::max(worst, std::abs(im.rgb[p * 3 + std::size_t(ch)] - expected[ch]) / scale);
      }
      ++checked;
    }
  EXPECT_GT(checked, w * h / 10);  // measured 4,061 (13.5%)
  // Float rays and barycentrics (Embree) against double: measured worst 2.2e-6 relative
  // (values below 1e-3 W/m^2/sr compared absolutely); allowed 1e-4.
  EXPECT_LT(worst, 1e-4) << checked << " pixels";
  std::printf("%d interior pixels, worst relative difference %.3g\n", checked, worst);
}
