#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;

namespace {

Image sample_image() {
  Image im;
  im.width = 5;
  im.height = 3;
  for (int i = 0; i < im.width * im.height * 3; ++i) {
    // Spans the dark toe, mid tones, values above 1 and tiny/huge floats.
    im.rgb.push_back(static_cast<float>(std::pow(1.7, i - 30)) + (i == 7 ? 1234.5f : 0.0f));
  }
  im.rgb[0] = 0;
  im.coverage.assign(static_cast<std::size_t>(im.width * im.height), 1);
  return im;
}

template <class T>
std::vector<T> read_back(const std::filesystem::path& p, OIIO::TypeDesc type, int* w, int* h, int* ch) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) {
    ADD_FAILURE() << OIIO::geterror();
    return {};
  }
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  *ch = spec.nchannels;
  std::vector<T> px(static_cast<std::size_t>(spec.width * spec.height * spec.nchannels));
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, type, px.data())) << in->geterror();
  in->close();
  return px;
}

}  // namespace

TEST(ViewerImage, ExrHoldsTheExactLinearFloats) {
  TempDir dir;
  const Image im = sample_image();
  write_image(im, dir / "a.exr", 123.0, 4.0);  // scale and EV must not touch the EXR
  int w, h, ch;
  const auto px = read_back<float>(dir / "a.exr", OIIO::TypeDesc::FLOAT, &w, &h, &ch);
  EXPECT_EQ(w, 5);
  EXPECT_EQ(h, 3);
  ASSERT_EQ(ch, 3);
  ASSERT_EQ(px.size(), im.rgb.size());
  for (std::size_t i = 0; i < px.size(); ++i) EXPECT_EQ(px[i], im.rgb[i]) << i;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.exr"});
}

TEST(ViewerImage, PngIsToneMappedSrgbWithinOneLevel) {
  TempDir dir;
  const Image im = sample_image();
  const double scale = 50.0, ev = -1.5;
  write_image(im, dir / "a.PNG", scale, ev);  // extension case does not matter
  int w, h, ch;
  const auto px = read_back<unsigned char>(dir / "a.PNG", OIIO::TypeDesc::UINT8, &w, &h, &ch);
  EXPECT_EQ(w, 5);
  EXPECT_EQ(h, 3);
  ASSERT_EQ(ch, 3);
  for (std::size_t i = 0; i < px.size(); ++i) {
    const double want = 255.0 * srgb_encode(im.rgb[i] * scale * std::exp2(ev));
    EXPECT_LE(std::abs(px[i] - want), 1.0) << i;
  }
  // Row 0 is the top of the file: pixel (0,0) is the black one.
  EXPECT_EQ(px[0], 0);
}

TEST(ViewerImage, UnsupportedExtensionLeavesNothingBehind) {
  TempDir dir;
  try {
    write_image(sample_image(), dir / "a.xyz", 1, 0);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "unsupported image format '.xyz' (use .png or .exr)");
  }
  EXPECT_THROW(write_image(sample_image(), dir / "noext", 1, 0), std::runtime_error);
  EXPECT_THROW(check_image_format(dir / "a.jpg"), std::runtime_error);
  EXPECT_NO_THROW(check_image_format(dir / "a.Exr"));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ViewerImage, BadBufferOrFolderThrows) {
  TempDir dir;
  Image im = sample_image();
  im.rgb.pop_back();
  EXPECT_THROW(write_image(im, dir / "a.exr", 1, 0), std::runtime_error);
  EXPECT_THROW(write_image(sample_image(), dir / "nope" / "a.png", 1, 0), std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}
