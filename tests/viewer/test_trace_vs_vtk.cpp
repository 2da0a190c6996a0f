// The ray-traced picture (rad/render/trace.h) against the VTK render it replaces for
// `render` and `bench`: the same picture within a stated tolerance. Needs an X display, so
// registered as ViewerRender.* (run by CTest under xvfb-run) only where one exists.
#include <gtest/gtest.h>

#include <cstdio>

#include "trace_test_util.h"

using namespace rad;
using namespace rad::viewer;

namespace {

#define TRACE_VS_VTK_TEST(name)                                                              \
  void name();                                                                               \
  [[maybe_unused]] const bool name##_registered = test::register_viewer_render_test(#name, &name, __FILE__, __LINE__); \
  void name()

struct Comparison {
  std::size_t interior = 0;        // pixels compared
  double median = 0, p99 = 0, max = 0;
  std::size_t coverage_differs = 0;  // pixels covered in one picture only
  std::size_t coverage_differs_inside = 0;  // ... of them, not next to a silhouette of the trace
};

// Renders both ways (the trace at pixel centres, as a rasteriser samples) and compares
// them over the pixels covered in both and not within one pixel of a silhouette or cell
// edge in either.
Comparison compare(const BakedSolution& s, const RenderOptions& o, const char* what) {
  const Image vtk = viewer::render(s, o);
  rad::render::TraceOptions t;
  t.samples_per_axis = 1;
  const Image traced = rad::render::trace_render(s, o, t);
  const std::vector<int> cells = rad::render::trace_cell_ids(s, o);
  Comparison c;
  const std::vector<unsigned char> mask = test::interior_pixels(traced, &vtk, cells);
  const std::vector<double> d = test::relative_differences(traced, vtk, mask);
  c.interior = d.size();
  c.median = test::quantile(d, 0.5);
  c.p99 = test::quantile(d, 0.99);
  c.max = d.empty() ? 0 : d.back();
  const int w = o.width, h = o.height;
  {  // For the record (not asserted): every pixel covered in both, edges included.
    std::vector<unsigned char> both(vtk.coverage.size());
    for (std::size_t p = 0; p < both.size(); ++p) both[p] = vtk.coverage[p] && traced.coverage[p];
    const std::vector<double> all = test::relative_differences(traced, vtk, both);
    std::size_t off = 0;
    for (double x : all) off += x > 1e-3;
    std::printf("%s %dx%d, all %zu pixels covered in both: p99 %.3g, %zu differ by more than 1e-3\n",
                what, w, h, all.size(), test::quantile(all, 0.99), off);
  }
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const std::size_t p = test::pixel(w, col, row);
      if (vtk.coverage[p] == traced.coverage[p]) continue;
      ++c.coverage_differs;
      bool near_silhouette = false;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int r = row + dr, q = col + dc;
          if (r < 0 || q < 0 || r >= h || q >= w) continue;
          near_silhouette |= traced.coverage[test::pixel(w, q, r)] != traced.coverage[p];
        }
      c.coverage_differs_inside += !near_silhouette;
    }
  std::printf("%s %dx%d: %zu interior pixels, relative difference median %.3g, p99 %.3g, max %.3g;"
              " coverage differs at %zu pixels (%zu not at a silhouette)\n",
              what, w, h, c.interior, c.median, c.p99, c.max, c.coverage_differs,
              c.coverage_differs_inside);
  return c;
}

void expect_same_picture(const Comparison& c, int w, int h) {
  EXPECT_LT(c.median, 1e-6);
  EXPECT_LT(c.p99, 2e-5);
  EXPECT_LT(c.max, 2e-4);
  EXPECT_EQ(c.coverage_differs_inside, 0u);
  EXPECT_LE(c.coverage_differs, std::size_t(w) * h / 1000);
}

}  // namespace

// The tolerance: VTK rasterises in float with perspective-correct interpolation of the
// vertex values, which is the same linear interpolation over each triangle that the trace
// evaluates at Embree's (float) barycentrics; both see the same triangles through the
// same camera. Interior pixels therefore differ by float rounding alone (2^-24 = 6e-8 per
// operation, some tens of operations between the vertex values and the pixel).
// Measured (Mesa llvmpipe under Xvfb): Cornell box 256 x 256 median 7.8e-8, p99 1.2e-6,
// max 1.1e-5; 320 x 200 7.6e-8, 8.8e-7, 5.2e-6; hand scene 240 x 180 6.3e-8, 3.8e-7,
// 6.5e-7; coverage identical at every pixel, silhouettes included. Allowed: median 1e-6
// (16 float ulps), p99 2e-5, max 2e-4 (a point sampled 1/512 pixel apart -- Mesa's
// sub-pixel snapping -- on the steepest gradient of the box, near the lamp, moves the
// value by about that); a pixel covered in one picture only must lie next to a silhouette
// of the trace (fill rules may differ on a pixel centre exactly on an edge), at most one
// pixel in a thousand.
TRACE_VS_VTK_TEST(TraceMatchesVtkOnTheCoarseCornellBox) {
  const BakedSolution& s = test::coarse_cornell();
  ASSERT_FALSE(s.cameras.empty());
  for (auto [w, h] : {std::pair{256, 256}, {320, 200}}) {
    RenderOptions o;
    o.camera = s.cameras.front();
    o.width = w;
    o.height = h;
    const Comparison c = compare(s, o, "Cornell box (coarse)");
    EXPECT_GT(c.interior, std::size_t(w) * h / 8);  // measured 36% and 17%
    expect_same_picture(c, w, h);
  }
}

TRACE_VS_VTK_TEST(TraceMatchesVtkOnAHandScene) {
  const BakedSolution s = test::hand_scene(8);
  RenderOptions o;
  o.camera = test::hand_scene_camera();
  o.width = 240;
  o.height = 180;
  const Comparison c = compare(s, o, "hand scene");
  EXPECT_GT(c.interior, std::size_t(o.width) * o.height / 8);  // measured 16%
  expect_same_picture(c, o.width, o.height);
}
