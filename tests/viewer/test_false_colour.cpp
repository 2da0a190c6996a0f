// False colour and legends (io/false_colour.h): the map's ends, positions on linear, log
// and banded scales, round ticks, automatic ranges, and a legend drawn where it should be.
#include <gtest/gtest.h>

#include <cmath>

#include "rad/core/photometry.h"
#include "rad/io/false_colour.h"

using namespace rad::io;

TEST(FalseColour, MapRunsFromDarkBlueToDarkRed) {
  const Colour8 lo = colour_map(0), mid = colour_map(0.5), hi = colour_map(1);
  EXPECT_GT(lo[2], lo[0]);          // blue end
  EXPECT_GT(hi[0], 3 * hi[2] + 1);  // red end
  EXPECT_GT(mid[1], 180);           // green-ish middle
  // Clamped outside [0, 1].
  EXPECT_EQ(colour_map(-1), lo);
  EXPECT_EQ(colour_map(2), hi);
}

TEST(FalseColour, PositionsOnLinearLogAndBandedScales) {
  FalseColourScale s{0, 200, false, 0, "E (lx)"};
  EXPECT_DOUBLE_EQ(scale_position(50, s), 0.25);
  EXPECT_DOUBLE_EQ(scale_position(-5, s), 0.0);
  EXPECT_DOUBLE_EQ(scale_position(500, s), 1.0);
  EXPECT_TRUE(std::isnan(scale_position(NAN, s)));
  s.log = true;
  s.min = 1;
  s.max = 1000;
  EXPECT_NEAR(scale_position(10, s), 1.0 / 3, 1e-12);
  EXPECT_NEAR(scale_position(0.5, s), 0.0, 1e-12);  // below min (and <= 0) clamps
  s.log = false;
  s.min = 0;
  s.max = 100;
  s.bands = 5;  // 0-20-40-60-80-100: flat within a band
  EXPECT_EQ(false_colour(21, s), false_colour(39, s));
  EXPECT_NE(false_colour(19, s), false_colour(21, s));
  EXPECT_DOUBLE_EQ(scale_position(99, s), 1.0);
  EXPECT_DOUBLE_EQ(scale_position(1, s), 0.0);
}

TEST(FalseColour, TicksAreRoundAndIncludeTheEnds) {
  const std::vector<double> t = legend_ticks({0, 500, false, 0, ""});
  ASSERT_GE(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_DOUBLE_EQ(t.back(), 500);
  for (size_t i = 1; i + 1 < t.size(); ++i) EXPECT_NEAR(std::fmod(t[i], 50.0), 0.0, 1e-9) << t[i];
  const std::vector<double> l = legend_ticks({1, 1000, true, 0, ""});
  ASSERT_EQ(l.size(), 4u);
  EXPECT_DOUBLE_EQ(l[2], 100);
  const std::vector<double> b = legend_ticks({0, 100, false, 4, ""});
  ASSERT_EQ(b.size(), 5u);
  EXPECT_DOUBLE_EQ(b[1], 25);
}

TEST(FalseColour, AutomaticRangeCoversTheValuesWithRoundEnds) {
  const FalseColourScale s = auto_false_colour_scale({123, 456, NAN, 789}, false, 0, "x");
  EXPECT_DOUBLE_EQ(s.min, 0);  // non-negative values: from 0
  EXPECT_DOUBLE_EQ(s.max, 800);
  const FalseColourScale g = auto_false_colour_scale({0.03, 0, 40}, true, 0, "x");
  EXPECT_DOUBLE_EQ(g.min, 0.01);  // 0 skipped on a log scale
  EXPECT_DOUBLE_EQ(g.max, 100);
  EXPECT_NO_THROW(check_false_colour_scale(s));
  EXPECT_THROW(check_false_colour_scale({5, 5, false, 0, ""}), std::invalid_argument);
  EXPECT_THROW(check_false_colour_scale({0, 5, true, 0, ""}), std::invalid_argument);
  EXPECT_THROW(check_false_colour_scale({0, NAN, false, 0, ""}), std::invalid_argument);
}

TEST(FalseColour, LegendShowsTheRangeTopToBottomWithText) {
  Picture8 pic(100, 320, {0, 0, 0});
  const FalseColourScale s{0, 300, false, 0, "illuminance (lx)"};
  const Picture8 out = with_legend(pic, s);
  ASSERT_EQ(out.height, 320);
  ASSERT_GE(out.width, 250);
  EXPECT_EQ(out.at(50, 100)[0], 0);  // the picture kept
  // The bar: find its column (the first column right of the picture holding a
  // non-white, non-black pixel at mid height) and check its ends' colours.
  int bx = -1;
  for (int x = 100; x < out.width && bx < 0; ++x) {
    const std::uint8_t* p = out.at(x, 200);
    const bool white = p[0] == 255 && p[1] == 255 && p[2] == 255, black = p[0] == 0 && p[1] == 0 && p[2] == 0;
    if (!white && !black) bx = x;
  }
  ASSERT_GE(bx, 0);
  int top = -1, bottom = -1;
  for (int y = 0; y < out.height; ++y) {
    const std::uint8_t* p = out.at(bx + 2, y);
    if (!(p[0] == 255 && p[1] == 255 && p[2] == 255)) {
      if (top < 0) top = y;
      bottom = y;
    }
  }
  ASSERT_GT(bottom - top, 200);
  const Colour8 hi = false_colour(300, s), lo = false_colour(0, s);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(out.at(bx + 2, top)[c], hi[c], 10);  // the end rows: within a row's step (1/250 of the ramp)
    EXPECT_NEAR(out.at(bx + 2, bottom)[c], lo[c], 10);
  }
  // Text (title, tick labels) is black pixels in the panel.
  int black = 0;
  for (int y = 0; y < out.height; ++y)
    for (int x = 100; x < out.width; ++x)
      if (out.at(x, y)[0] == 0 && out.at(x, y)[1] == 0 && out.at(x, y)[2] == 0) ++black;
  EXPECT_GT(black, 200);
  EXPECT_GT(text_width("illuminance (lx)"), 50);
}

TEST(Photometry, WhiteLightOfOneWattPerChannelIs683Lumens) {
  EXPECT_DOUBLE_EQ(rad::core::photometric({1, 1, 1}), 683.0);
  EXPECT_NEAR(rad::core::photometric({0, 1, 0}), 683 * 0.7152, 1e-9);
}

TEST(FalseColour, LongLabelsAreDrawnWhole) {
  // stb_easy_font's quads for "88888888" (every stroke of every glyph) must all be drawn:
  // the ink reaches the text's measured width (a too-small vertex buffer cut it short).
  for (int scale : {1, 2, 3}) {
    const std::string text = "88888888";
    Picture8 pic(text_width(text, scale) + 10, text_height(scale) + 10);
    draw_text(pic, 0, 0, text, {0, 0, 0}, scale);
    int right = -1;
    for (int y = 0; y < pic.height; ++y)
      for (int x = 0; x < pic.width; ++x)
        if (pic.at(x, y)[0] == 0) right = std::max(right, x);
    EXPECT_GE(right, text_width(text, scale) - 3 * scale) << "scale " << scale;
  }
}
