// `radiosity render` as a measuring tool (issue 15): --false-colour with --range/--log/
// --bands/--flat/--no-legend, --pick (text and --json), --tone, --path; and the exit code 2
// with a message naming the flag for every bad value.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "../viewer/measure_scene.h"
#include "cli_support.h"
#include "rad/io/baked_solution.h"
#include "rad/io/false_colour.h"

namespace rad::test {
namespace {

constexpr double kLeftLux = 683 * 3.3582;  // measure_scene.h

struct Png {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> px;
  const unsigned char* at(int x, int y) const {
    return &px[(static_cast<size_t>(y) * width + x) * static_cast<size_t>(channels)];
  }
};

Png read_png(const fs::path& path) {
  Png p;
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return p;
  const OIIO::ImageSpec& spec = in->spec();
  p.width = spec.width;
  p.height = spec.height;
  p.channels = spec.nchannels;
  p.px.resize(static_cast<size_t>(p.width) * p.height * p.channels);
  in->read_image(0, 0, 0, p.channels, OIIO::TypeDesc::UINT8, p.px.data());
  return p;
}

class RenderMeasure : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    vtp_ = (dir_ / "two.vtp").string();
    io::write_solution(measure_test::two_squares(), vtp_);
  }
  // 64 x 64 from the solution's camera "front" (measure_scene.h).
  CliResult render(const std::string& flags) {
    return run("render '" + vtp_ + "' --width 64 --height 64 " + flags);
  }
  std::string vtp_;
};

TEST_F(RenderMeasure, FalseColourPngHasTheColourOfTheCellsValue) {
  const fs::path png = dir_ / "fc.png";
  CliResult r = render("--false-colour illuminance --flat --range 0:2500 --no-legend -o '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Png p = read_png(png);
  ASSERT_EQ(p.width, 64);
  // Pixel (16, 32) lies well inside the left square (test_measure.cpp, Pick).
  const io::Colour8 want = io::colour_map(kLeftLux / 2500);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(p.at(16, 32)[c], want[static_cast<size_t>(c)]);
  // With the legend (the default): a panel on the right, the picture's pixels unchanged.
  r = render("--false-colour illuminance --flat --range 0:2500 --legend -o '" + png.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["false_colour"]["quantity"], "illuminance");
  EXPECT_EQ(j["false_colour"]["unit"], "lx");
  EXPECT_EQ(j["false_colour"]["max"], 2500.0);
  p = read_png(png);
  EXPECT_GT(p.width, 64);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(p.at(16, 32)[c], want[static_cast<size_t>(c)]);
}

TEST_F(RenderMeasure, PickPrintsTheKnownValuesAndSurface) {
  CliResult r = render("--pick 16,32");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("surface 'left', cell 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("illuminance  2293.65 lx"), std::string::npos) << r.out;
  r = render("--pick 16,32 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)["pick"];
  EXPECT_EQ(j["surface"], "left");
  EXPECT_EQ(j["cell"], 0);
  EXPECT_NEAR(j["values"]["illuminance"]["value"].get<double>(), kLeftLux, 1e-9 * kLeftLux);
  EXPECT_EQ(j["values"]["luminance"]["unit"], "cd/m^2");
  r = render("--pick 0,0 --json");  // the corner sees nothing
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["pick"]["hit"], false);
}

TEST_F(RenderMeasure, FilmicToneOnTheNormalPicture) {
  const fs::path png = dir_ / "f.png";
  // --exposure-scale pi: the left square's L x scale = B = (1, 2, 0.5); the formula
  // f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), then sRGB.
  CliResult r = render("--tone filmic --exposure-scale 3.14159265358979 -o '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Png p = read_png(png);
  ASSERT_EQ(p.width, 64);
  const double x[3] = {1, 2, 0.5};
  for (int c = 0; c < 3; ++c) {
    const double f = x[c] * (2.51 * x[c] + 0.03) / (x[c] * (2.43 * x[c] + 0.59) + 0.14);
    const double srgb = f <= 0.0031308 ? 12.92 * f : 1.055 * std::pow(f, 1 / 2.4) - 0.055;
    EXPECT_EQ(p.at(16, 32)[c], std::lround(srgb * 255)) << c;  // 8-bit rounding of one value
  }
}

TEST_F(RenderMeasure, PathWritesANumberedSequence) {
  const fs::path cams = dir_ / "cams.toml";
  {
    std::ofstream out(cams);
    out << "[[camera]]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov_deg = 30\nframe = 0\n"
           "[[camera]]\neye = [0, 0, 6]\nlook_at = [0, 0, 0]\nfov_deg = 30\nframe = 2\n";
  }
  CliResult r = render("--path '" + cams.string() + "' -o '" + (dir_ / "seq" / "out.png").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"out_0000.png", "out_0001.png", "out_0002.png"})
    EXPECT_TRUE(fs::exists(dir_ / "seq" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "seq" / "out_0003.png"));
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"].size(), 3u);
  // Frame 0 is exactly the first keyframe: the same picture as that camera on the command line.
  r = render("--eye 0,0,5 --look-at 0,0,0 --fov 30 -o '" + (dir_ / "one.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_png(dir_ / "one.png").px, read_png(dir_ / "seq" / "out_0000.png").px);
  EXPECT_NE(read_png(dir_ / "seq" / "out_0002.png").px, read_png(dir_ / "seq" / "out_0000.png").px);
  // A malformed path file: exit 2, file:line.
  {
    std::ofstream out(cams);
    out << "[[camera]]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nframe = 3\n[[camera]]\neye = [0, 0, 6]\n"
           "look_at = [0, 0, 0]\nframe = 1\n";
  }
  r = render("--path '" + cams.string() + "' -o '" + (dir_ / "bad.png").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(cams.string() + ":5:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad_0001.png"));
}

TEST_F(RenderMeasure, BadValuesExitTwoNamingTheFlag) {
  const std::string o = " -o '" + (dir_ / "x.png").string() + "'";
  struct Case {
    std::string flags, want;
  };
  const std::vector<Case> cases = {
      {"--false-colour lux" + o, "unknown quantity 'lux'"},
      {"--false-colour illuminance --range 5" + o, "--range"},
      {"--false-colour illuminance --range 10:1" + o, "--range"},
      {"--false-colour illuminance --range 0:10 --log" + o, "--range"},
      {"--false-colour illuminance --bands 100" + o, "--bands"},
      {"--log" + o, "--log needs --false-colour"},
      {"--no-legend" + o, "--legend/--no-legend needs --false-colour"},
      {"--tone aces" + o, "unknown tone curve 'aces'"},
      {"--tone filmic -o '" + (dir_ / "x.exr").string() + "'", "--tone"},
      {"--false-colour luminance -o '" + (dir_ / "x.exr").string() + "'", ".png"},
      {"--pick 1" + o, "--pick"},
      {"--pick 1.5,2" + o, "--pick"},
      {"--pick 64,0", "outside the 64x64 picture"},
      {"", "-o"},
      {"--path '" + (dir_ / "none.toml").string() + "'" + o, "cannot open file"},
  };
  for (const Case& c : cases) {
    const CliResult r = render(c.flags);
    EXPECT_EQ(r.exit_code, 2) << c.flags << "\n" << r.err;
    EXPECT_NE(r.err.find(c.want), std::string::npos) << c.flags << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  // A solution without irradiance per cell cannot show irradiance or illuminance: bad input.
  io::BakedSolution old = measure_test::two_squares();
  old.cell_irradiance.clear();
  const std::string old_vtp = (dir_ / "old.vtp").string();
  io::write_solution(old, old_vtp);
  CliResult r = run("render '" + old_vtp + "' --false-colour illuminance" + o);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("has no irradiance per cell"), std::string::npos) << r.err;
  r = run("render '" + old_vtp + "' --false-colour luminance --width 64 --height 64" + o);  // B is enough
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace rad::test
