// The window as a measuring tool: its VTK-free controls (view_controls.h) headless, and
// its offscreen twin under X (ViewerRender.*, run by CTest under xvfb-run): the false-colour
// frame with its scalar bar, and a pick at a known screen point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "measure_scene.h"
#include "rad/io/tone_map.h"
#include "trace_test_util.h"
#include "view_controls.h"

using namespace rad;
using rad::measure_test::two_squares;

namespace {

constexpr double kLeftLux = 683 * 3.3582;  // measure_scene.h

#define VIEW_MEASURE_TEST(name)                                                              \
  void name();                                                                               \
  [[maybe_unused]] const bool name##_registered =                                            \
      viewer::test::register_viewer_render_test(#name, &name, __FILE__, __LINE__);          \
  void name()

bool near(const std::uint8_t* px, const io::Colour8& c, int tolerance) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(px[k]) - int(c[static_cast<std::size_t>(k)])) > tolerance) return false;
  return true;
}

}  // namespace

TEST(ViewControls, ShowKeysSwitchArraysLogAndShading) {
  const io::BakedSolution s = two_squares();
  viewer::ShowState st;
  EXPECT_FALSE(st.false_colour);
  EXPECT_TRUE(viewer::detail::apply_show_key(st, '3', s));
  EXPECT_TRUE(st.false_colour);
  EXPECT_EQ(st.quantity, io::Quantity::illuminance);
  EXPECT_TRUE(viewer::detail::apply_show_key(st, '5', s));
  EXPECT_EQ(st.quantity, io::Quantity::reflectance);
  EXPECT_TRUE(viewer::detail::apply_show_key(st, 'f', s));
  EXPECT_FALSE(st.false_colour);
  EXPECT_TRUE(viewer::detail::apply_show_key(st, 'l', s));
  EXPECT_TRUE(st.log);
  EXPECT_TRUE(viewer::detail::apply_show_key(st, 'i', s));
  EXPECT_TRUE(st.flat);
  EXPECT_FALSE(viewer::detail::apply_show_key(st, 'w', s));  // a walk key: not a display key
  io::BakedSolution old = s;
  old.cell_irradiance.clear();
  viewer::ShowState before = st;
  EXPECT_THROW(viewer::detail::apply_show_key(st, '2', old), std::runtime_error);
  EXPECT_EQ(st.quantity, before.quantity);
}

TEST(ViewControls, ScalePointValuesTrianglesAndLookupTable) {
  const io::BakedSolution s = two_squares();
  viewer::ShowState st;
  st.quantity = io::Quantity::illuminance;
  const io::FalseColourScale sc = viewer::detail::show_scale(s, st);
  EXPECT_EQ(sc.title, "illuminance (lx)");
  EXPECT_LE(sc.min, 683.0);
  EXPECT_GE(sc.max, kLeftLux);
  const std::vector<double> pv = viewer::detail::point_quantity(s, io::Quantity::illuminance);
  ASSERT_EQ(pv.size(), 8u);
  EXPECT_NEAR(pv[0], kLeftLux, 1e-9 * kLeftLux);  // points 0-3: the left square's
  EXPECT_NEAR(pv[7], 683.0, 1e-9);
  const std::vector<int> tc = viewer::detail::triangle_cells(s);
  EXPECT_EQ(tc, (std::vector<int>{0, 0, 1, 1}));  // two triangles a square
  const auto lut = viewer::detail::lookup_colours(4);
  ASSERT_EQ(lut.size(), 4u);
  EXPECT_EQ(lut[0], io::colour_map(0.125));
  EXPECT_EQ(lut[3], io::colour_map(0.875));
  EXPECT_EQ(viewer::detail::next_camera_path("/nonexistent-dir").filename(), "radiosity_camera_1.toml");
}

// The window's false-colour frame of illuminance (key 3), flat (i): inside each square the
// colour of its value on the legend's scale, a scalar bar on the right whose top is the
// map's last colour and bottom its first, over the auto range; a pick (p) at a known
// pixel of the left square reports its surface and illuminance.
VIEW_MEASURE_TEST(FalseColourFrameWithScalarBarAndPick) {
  const io::BakedSolution s = two_squares();
  viewer::ViewOptions vo;
  vo.width = 400;
  vo.height = 300;
  // Pixel (130, 150): the ray meets z = 0 at x = (2 x 130.5 / 400 - 1) x 1.3397 x 4/3
  // = -0.6163, y ~ 0: inside the left square, away from its edges.
  const viewer::ViewFrame f = viewer::render_view_frame_state(s, s.cameras.front(), vo, "3ip", 130, 150);
  const viewer::ViewState& st = f.state;
  ASSERT_TRUE(st.show.false_colour);
  EXPECT_TRUE(st.show.flat);
  EXPECT_EQ(st.show.quantity, io::Quantity::illuminance);
  ASSERT_TRUE(st.legend_visible);
  EXPECT_EQ(st.scale.title, "illuminance (lx)");
  // The legend's range: the one `render --false-colour illuminance` uses by default.
  const io::FalseColourScale want = io::auto_false_colour_scale({kLeftLux, 683.0}, false, 0, "");
  EXPECT_EQ(st.scale.min, want.min);
  EXPECT_EQ(st.scale.max, want.max);
  // Pick.
  ASSERT_EQ(st.pick.cell, 0);
  EXPECT_EQ(st.pick.surface, "left");
  EXPECT_NEAR(st.pick.point.z, 0, 1e-9);
  EXPECT_NEAR(st.pick.point.x, (2 * 130.5 / 400 - 1) * 5 * std::tan(15 * 3.14159265358979 / 180) * 4 / 3, 0.02);
  bool lux = false;
  for (const io::QuantityValue& v : st.pick.values)
    if (v.quantity == io::Quantity::illuminance) {
      lux = true;
      EXPECT_NEAR(v.at_point, kLeftLux, 1e-9 * kLeftLux);
    }
  EXPECT_TRUE(lux);
  EXPECT_NE(st.pick_text.find("illuminance  2293.65 lx"), std::string::npos) << st.pick_text;

  // The frame: the squares' colours from the 256-entry table. An entry's colour is the
  // map at its centre, at most 1/512 of the range from the value's own: the map moves a
  // channel by at most 125 per 1/8, so 2 levels; 3 allowed.
  const viewer::Srgb8Image& im = f.image;
  ASSERT_EQ(im.width, 400);
  auto px = [&](int x, int y) { return &im.rgb[(static_cast<std::size_t>(y) * 400 + x) * 3]; };
  const double t_left = (kLeftLux - want.min) / (want.max - want.min);
  const double t_right = (683.0 - want.min) / (want.max - want.min);
  EXPECT_TRUE(near(px(130, 150), io::colour_map(t_left), 3))
      << int(px(130, 150)[0]) << "," << int(px(130, 150)[1]) << "," << int(px(130, 150)[2]);
  EXPECT_TRUE(near(px(240, 100), io::colour_map(t_right), 3))
      << int(px(240, 100)[0]) << "," << int(px(240, 100)[1]) << "," << int(px(240, 100)[2]);
  // The scalar bar, right of x = 0.79 w (the right square ends at 0.78 w, in cyan): its topmost map-coloured row near the last colour
  // and its lowest near the first (256 swatches: 1/256 of t, 4 levels; 8 allowed for the
  // rasteriser's sampling of the swatches), the top above the bottom.
  int top_y = -1, bottom_y = -1;
  for (int y = 0; y < 300; ++y)
    for (int x = 316; x < 400; ++x) {
      if (near(px(x, y), io::colour_map(1), 8) && top_y < 0) top_y = y;
      if (near(px(x, y), io::colour_map(0), 8)) bottom_y = y;
    }
  ASSERT_GE(top_y, 0) << "no last colour in the bar";
  ASSERT_GE(bottom_y, 0) << "no first colour in the bar";
  EXPECT_LT(top_y, bottom_y);
  EXPECT_GT(bottom_y - top_y, 100);  // a bar over most of the height

  // 'f' turns false colour off: no legend, and the frame is the radiance picture again.
  const viewer::ViewFrame off = viewer::render_view_frame_state(s, s.cameras.front(), vo, "3f");
  EXPECT_FALSE(off.state.legend_visible);
  const viewer::Srgb8Image plain = viewer::render_view_frame(s, s.cameras.front(), vo);
  EXPECT_EQ(off.image.rgb, plain.rgb);
}

// Log (l): 683 and 2293.65 lx on the decade range the log scale rounds to.
VIEW_MEASURE_TEST(LogFalseColourUsesTheLogScale) {
  const io::BakedSolution s = two_squares();
  viewer::ViewOptions vo;
  vo.width = 400;
  vo.height = 300;
  const viewer::ViewFrame f = viewer::render_view_frame_state(s, s.cameras.front(), vo, "3il");
  ASSERT_TRUE(f.state.show.log);
  const io::FalseColourScale want = io::auto_false_colour_scale({kLeftLux, 683.0}, true, 0, "");
  EXPECT_EQ(f.state.scale.min, want.min);
  EXPECT_EQ(f.state.scale.max, want.max);
  const double t = std::log10(683.0 / want.min) / std::log10(want.max / want.min);
  const std::uint8_t* p = &f.image.rgb[(static_cast<std::size_t>(100) * 400 + 240) * 3];
  EXPECT_TRUE(near(p, io::colour_map(t), 3)) << int(p[0]) << "," << int(p[1]) << "," << int(p[2]);
}

// Flat (i) without false colour: every pixel of a cell the tone-mapped colour of the cell's
// own B (gradient_square: cell B = 1, corners 0..2), where smooth follows the corners.
VIEW_MEASURE_TEST(FlatShadingShowsTheCellValue) {
  const io::BakedSolution s = measure_test::gradient_square();
  viewer::ViewOptions vo;
  vo.width = 200;
  vo.height = 200;
  const meshing::Camera cam = measure_test::front_camera();
  const viewer::ViewFrame flat = viewer::render_view_frame_state(s, cam, vo, "i");
  const viewer::ViewFrame smooth = viewer::render_view_frame_state(s, cam, vo, "");
  ASSERT_TRUE(flat.state.show.flat);
  const auto want = io::to_srgb8(s.cell_radiosity[0] / 3.14159265358979323846, io::solution_exposure_scale(s), 0);
  auto px = [](const viewer::Srgb8Image& im, int x, int y) { return &im.rgb[(static_cast<std::size_t>(y) * im.width + x) * 3]; };
  for (int x : {50, 100, 150}) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(px(flat.image, x, 100)[c], want[static_cast<std::size_t>(c)]) << x;
  }
  EXPECT_LT(px(smooth.image, 50, 100)[0], px(smooth.image, 150, 100)[0]);  // smooth: brighter at +x
}
