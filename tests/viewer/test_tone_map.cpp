#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rad/viewer/tone_map.h"

using namespace rad::viewer;
using rad::meshing::Rgb;

TEST(ViewerToneMap, LuminanceIsRec709) {
  EXPECT_DOUBLE_EQ(luminance({1, 0, 0}), 0.2126);
  EXPECT_DOUBLE_EQ(luminance({0, 1, 0}), 0.7152);
  EXPECT_DOUBLE_EQ(luminance({0, 0, 1}), 0.0722);
  EXPECT_NEAR(luminance({2, 2, 2}), 2.0, 1e-15);  // weights sum to one
}

TEST(ViewerToneMap, SrgbEncodeKnownValues) {
  EXPECT_EQ(srgb_encode(0.0), 0.0);
  EXPECT_EQ(srgb_encode(1.0), 1.0);
  EXPECT_NEAR(srgb_encode(0.5), 0.735357, 1e-6);
  EXPECT_NEAR(srgb_encode(0.18), 0.461356, 1e-6);  // mid grey
  // The two segments meet at 0.0031308 (-> 0.04045): linear below, power law above.
  EXPECT_NEAR(srgb_encode(0.0031308), 12.92 * 0.0031308, 1e-12);
  EXPECT_NEAR(srgb_encode(0.0031308), 0.04045, 1e-6);
  EXPECT_NEAR(srgb_encode(0.0031309), 1.055 * std::pow(0.0031309, 1 / 2.4) - 0.055, 1e-12);
  EXPECT_NEAR(srgb_encode(0.0031308 - 1e-9), srgb_encode(0.0031308 + 1e-9), 1e-7);  // continuous
  EXPECT_NEAR(srgb_encode(0.001), 0.01292, 1e-12);
}

TEST(ViewerToneMap, SrgbEncodeClampsAndMapsNanToBlack) {
  EXPECT_EQ(srgb_encode(-1.0), 0.0);
  EXPECT_EQ(srgb_encode(7.0), 1.0);
  EXPECT_EQ(srgb_encode(std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_EQ(srgb_encode(std::numeric_limits<double>::quiet_NaN()), 0.0);
}

TEST(ViewerToneMap, ToSrgb8RoundsAndAppliesScaleAndEv) {
  // 0.735357 * 255 = 187.52 -> 188 (truncation would give 187).
  const auto half = to_srgb8({0.5, 0.5, 0.5}, 1, 0);
  EXPECT_EQ(half[0], 188);
  EXPECT_EQ(to_srgb8({1, 0, 0.5}, 1, 0), (std::array<std::uint8_t, 3>{255, 0, 188}));
  EXPECT_EQ(to_srgb8({0.25, 0.25, 0.25}, 1, 1), half);    // +1 EV doubles
  EXPECT_EQ(to_srgb8({0.25, 0.25, 0.25}, 2, 0), half);    // scale multiplies
  EXPECT_EQ(to_srgb8({1.0, 1.0, 1.0}, 1, -1), half);      // -1 EV halves
  EXPECT_EQ(to_srgb8({100, 100, 100}, 1, 0)[1], 255);     // clipped, not wrapped
}

TEST(ViewerToneMap, AutoExposureMaps95thPercentileTo09) {
  EXPECT_EQ(auto_exposure_scale({}), 1.0);
  EXPECT_EQ(auto_exposure_scale({0, 0, 0}), 1.0);
  std::vector<double> l;
  for (int i = 100; i >= 1; --i) l.push_back(i);  // unsorted on purpose
  // Nearest rank: the 95th of 100 values is 95.
  EXPECT_DOUBLE_EQ(auto_exposure_scale(l), 0.9 / 95);
  // Zeros (unlit or unseen) are ignored: adding many leaves the scale unchanged.
  l.insert(l.end(), 1000, 0.0);
  EXPECT_DOUBLE_EQ(auto_exposure_scale(l), 0.9 / 95);
  EXPECT_DOUBLE_EQ(auto_exposure_scale({4.0}), 0.9 / 4);
}
