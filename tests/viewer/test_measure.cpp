// Render and window as measuring tools (issue 15), headless: io::Quantity, false-colour
// pictures, picking, the filmic tone curve and camera paths.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <unistd.h>

#include "measure_scene.h"
#include "rad/core/input_error.h"
#include "rad/io/camera_path.h"
#include "rad/io/false_colour.h"
#include "rad/io/quantity.h"
#include "rad/io/tone_map.h"
#include "rad/render/picture.h"
#include "rad/render/trace.h"

using namespace rad;
using namespace rad::measure_test;

namespace {

constexpr double kPi = 3.14159265358979323846;
// The hand values of two_squares() (measure_scene.h).
constexpr double kLeftLux = 683 * 3.3582, kRightLux = 683.0;
constexpr double kLeftLuminance = 683 * 1.6791 / kPi;

io::RenderOptions front(int w = 64, int h = 64) {
  io::RenderOptions o;
  o.camera = front_camera();
  o.width = w;
  o.height = h;
  return o;
}

io::FalseColourScale scale(double lo, double hi, bool log = false, int bands = 0) {
  io::FalseColourScale s;
  s.min = lo;
  s.max = hi;
  s.log = log;
  s.bands = bands;
  s.title = "t";
  return s;
}

// Pixels whose centre and 8 neighbours all see `cell`: no sub-sample of theirs can see
// anything else (a sub-sample is within half a pixel of the centre).
std::vector<std::pair<int, int>> interior_pixels(const std::vector<int>& ids, int w, int h, int cell) {
  std::vector<std::pair<int, int>> out;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) all = all && ids[static_cast<size_t>((y + dy) * w + x + dx)] == cell;
      if (all) out.emplace_back(x, y);
    }
  return out;
}

}  // namespace

TEST(Quantity, CellValuesAgainstHandComputation) {
  const io::BakedSolution s = two_squares();
  // 1e-9 relative: the hand products are exact decimals, the code sums three doubles.
  const auto lux = io::cell_quantity(s, io::Quantity::illuminance);
  EXPECT_NEAR(lux[0], kLeftLux, 1e-9 * kLeftLux);
  EXPECT_NEAR(lux[1], kRightLux, 1e-9 * kRightLux);
  const auto lum = io::cell_quantity(s, io::Quantity::luminance);
  EXPECT_NEAR(lum[0], kLeftLuminance, 1e-9 * kLeftLuminance);
  EXPECT_NEAR(lum[1], 683 * 0.5 / kPi, 1e-9);
  const auto b = io::cell_quantity(s, io::Quantity::radiosity);
  EXPECT_NEAR(b[0], 1.6791, 1e-12);  // Y of (1, 2, 0.5) W/m^2
  const auto h = io::cell_quantity(s, io::Quantity::irradiance);
  EXPECT_NEAR(h[0], 3.3582, 1e-12);
  const auto rho = io::cell_quantity(s, io::Quantity::reflectance);
  EXPECT_NEAR(rho[1], 0.5, 1e-12);
  EXPECT_EQ(io::quantity_title(io::Quantity::illuminance), "illuminance (lx)");
  EXPECT_EQ(io::quantity_unit(io::Quantity::luminance), "cd/m^2");
  EXPECT_EQ(io::parse_quantity("luminance"), io::Quantity::luminance);
  EXPECT_THROW(io::parse_quantity("lux"), std::invalid_argument);
  // At a point, H comes from the point's B and the cell's own rho: (B - E) / rho.
  EXPECT_NEAR(io::quantity_at(s, io::Quantity::illuminance, 1, {1, 1, 1}), 683 * 2.0, 1e-9);
  io::BakedSolution old = s;
  old.cell_irradiance.clear();  // a .vtp written before irradiance was stored
  EXPECT_THROW(io::cell_quantity(old, io::Quantity::illuminance), std::runtime_error);
  EXPECT_EQ(io::point_report(old, 0, {}, {1, 1, 1}).values.size(), 3u);  // B, L, rho only
}

TEST(FalseColourRender, PixelsInsideACellHaveExactlyTheColourOfItsValue) {
  const io::BakedSolution s = two_squares();
  const io::RenderOptions o = front();
  const std::vector<int> ids = render::trace_cell_ids(s, o);
  for (bool flat : {true, false}) {
    render::FalseColourOptions fc;
    fc.quantity = io::Quantity::illuminance;
    fc.scale = scale(0, 2500);
    fc.flat = flat;
    render::TraceOptions t;
    t.samples_per_axis = 4;
    const io::Picture8 p = render::trace_false_colour(s, o, fc, t);
    ASSERT_EQ(p.width, 64);
    for (int cell : {0, 1}) {
      const io::Colour8 want = io::colour_map((cell == 0 ? kLeftLux : kRightLux) / 2500);
      const auto pixels = interior_pixels(ids, 64, 64, cell);
      ASSERT_GT(pixels.size(), 200u) << "the squares cover most of the picture";
      for (auto [x, y] : pixels)
        for (int c = 0; c < 3; ++c) ASSERT_EQ(p.at(x, y)[c], want[static_cast<size_t>(c)]) << x << "," << y;
    }
    EXPECT_EQ(p.at(0, 0)[0], 0);  // background: nothing at the corner
  }
}

// An edge pixel is the mean of its sub-samples' colours, each the colour of one cell:
// k of 16 from one side -- never the colour of a value in between (red and blue at the two
// ends of the map average to a purple, an interpolated value would be green).
TEST(FalseColourRender, EdgePixelsAverageColoursNotValues) {
  const io::BakedSolution s = two_squares();
  const io::RenderOptions o = front(61, 64);  // odd width: the edge x = 0 crosses a pixel
  render::FalseColourOptions fc;
  fc.quantity = io::Quantity::illuminance;
  fc.scale = scale(kRightLux, kLeftLux);  // right = first colour, left = last
  fc.flat = true;
  render::TraceOptions t;
  t.samples_per_axis = 4;
  const io::Picture8 p = render::trace_false_colour(s, o, fc, t);
  const io::Colour8 a = io::colour_map(1), b = io::colour_map(0);
  const int y = 32, x = 30;  // the middle column straddles x = 0
  bool mixed = false;
  for (int k = 1; k < 16 && !mixed; ++k) {
    bool match = true;
    for (int c = 0; c < 3; ++c)
      match = match && p.at(x, y)[c] == static_cast<int>(std::lround((k * a[static_cast<size_t>(c)] +
                                                                      (16 - k) * b[static_cast<size_t>(c)]) / 16.0));
    mixed = match;
  }
  EXPECT_TRUE(mixed) << int(p.at(x, y)[0]) << " " << int(p.at(x, y)[1]) << " " << int(p.at(x, y)[2]);
}

// Smooth: the value at each pixel centre is the interpolated B there (1 + x for the
// gradient square), not the cell's mean; flat shows the cell's B = 1 everywhere.
TEST(FalseColourRender, SmoothFollowsTheCellsOwnCornersFlatDoesNot) {
  const io::BakedSolution s = gradient_square();
  const io::RenderOptions o = front(32, 32);
  render::FalseColourOptions fc;
  fc.quantity = io::Quantity::radiosity;
  fc.scale = scale(0, 2);
  render::TraceOptions t;
  t.samples_per_axis = 1;
  const io::Picture8 smooth = render::trace_false_colour(s, o, fc, t);
  fc.flat = true;
  const io::Picture8 flat = render::trace_false_colour(s, o, fc, t);
  int checked = 0;
  for (int x = 6; x < 26; x += 3) {
    const render::SurfaceHit hit = render::trace_point(s, o, x + 0.5, 16.5);
    ASSERT_EQ(hit.cell, 0);
    const io::Colour8 want = io::colour_map((1 + hit.point.x) / 2);
    // +-1: the hit point is float (Embree), the value's colour rounds to 8 bits.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(smooth.at(x, 16)[c], want[static_cast<size_t>(c)], 1) << x;
    const io::Colour8 mid = io::colour_map(0.5);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(flat.at(x, 16)[c], mid[static_cast<size_t>(c)]);
    ++checked;
  }
  EXPECT_EQ(checked, 7);
}

TEST(FalseColourRender, BandsAndLogScale) {
  const io::BakedSolution s = two_squares();
  const io::RenderOptions o = front();
  const std::vector<int> ids = render::trace_cell_ids(s, o);
  render::FalseColourOptions fc;
  fc.quantity = io::Quantity::illuminance;
  fc.flat = true;
  // 4 bands over 0..3000, band k (of 0..3) coloured colour_map(k / 3) (false_colour.h):
  // 2293.65 lx is in band 3 (2250..3000) -> the last colour, 683 lx in band 0 -> the first;
  // 1500 lx would be band 2 -> colour_map(2/3) (checked through a third cell value below).
  fc.scale = scale(0, 3000, false, 4);
  io::Picture8 p = render::trace_false_colour(s, o, fc);
  auto [lx, ly] = interior_pixels(ids, 64, 64, 0).front();
  auto [rx, ry] = interior_pixels(ids, 64, 64, 1).front();
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(p.at(lx, ly)[c], io::colour_map(1)[static_cast<size_t>(c)]);
    EXPECT_EQ(p.at(rx, ry)[c], io::colour_map(0)[static_cast<size_t>(c)]);
  }
  // Range 0..1000: 683 lx is in band floor(0.683 x 4) = 2 -> colour_map(2/3).
  fc.scale = scale(0, 1000, false, 4);
  p = render::trace_false_colour(s, o, fc);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(p.at(rx, ry)[c], io::colour_map(2.0 / 3)[static_cast<size_t>(c)]);
  // Log over 100..10000 lx: 683 lx at log10(6.83) / 2 = 0.41723, 2293.65 at log10(22.9365) / 2.
  fc.scale = scale(100, 10000, true, 0);
  p = render::trace_false_colour(s, o, fc);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(p.at(rx, ry)[c], io::colour_map(std::log10(6.83) / 2)[static_cast<size_t>(c)]);
    EXPECT_EQ(p.at(lx, ly)[c], io::colour_map(std::log10(22.93650600) / 2)[static_cast<size_t>(c)]);
  }
}

// The legend panel: render_picture puts io::with_legend's panel of the scale it was given
// beside the picture; its bar's top is the map's last colour, its bottom the first.
TEST(FalseColourRender, LegendShowsTheRangeAndTheMapsEnds) {
  const io::BakedSolution s = two_squares();
  render::PictureSettings ps;
  render::FalseColourOptions fc;
  fc.quantity = io::Quantity::illuminance;
  fc.scale = render::auto_scale(s, fc.quantity, false, 0);
  EXPECT_LE(fc.scale.min, kRightLux);
  EXPECT_GE(fc.scale.max, kLeftLux);
  EXPECT_EQ(fc.scale.title, "illuminance (lx)");
  ps.false_colour = fc;
  const io::Picture8 p = render::render_picture(s, front(200, 200), ps);
  ASSERT_GT(p.width, 200);
  // The panel against with_legend of the same scale over a blank picture: equal.
  const io::Picture8 expect = io::with_legend(io::Picture8(200, 200), fc.scale);
  ASSERT_EQ(expect.width, p.width);
  int differ = 0, top = 0, bottom = 0;
  const io::Colour8 hi = io::colour_map(1), lo = io::colour_map(0);
  // The bar's rows show the value at their centre: the end rows are half a row (of a bar
  // over 150 rows: t within 1/300) from the ends, and the map moves a channel by at most
  // 125 per 1/8 of t -- 4 levels at most; 6 allowed.
  auto near = [](const std::uint8_t* px, const io::Colour8& c) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(int(px[k]) - int(c[static_cast<size_t>(k)])) > 6) return false;
    return true;
  };
  int top_row = 1 << 30, bottom_row = -1;
  for (int y = 0; y < 200; ++y)
    for (int x = 200; x < p.width; ++x) {
      differ += !std::equal(p.at(x, y), p.at(x, y) + 3, expect.at(x, y));
      if (near(p.at(x, y), hi)) {
        ++top;
        top_row = std::min(top_row, y);
      }
      if (near(p.at(x, y), lo)) {
        ++bottom;
        bottom_row = std::max(bottom_row, y);
      }
    }
  EXPECT_LT(top_row, bottom_row);  // max at the top
  EXPECT_EQ(differ, 0);
  EXPECT_GT(top, 10);
  EXPECT_GT(bottom, 10);
  // A different range draws a different panel (the range text and ticks): the comparison
  // above can fail.
  io::FalseColourScale other = fc.scale;
  other.max *= 2;
  const io::Picture8 wrong = io::with_legend(io::Picture8(200, 200), other);
  EXPECT_NE(wrong.rgb, p.rgb);
}

TEST(Pick, KnownPixelGivesTheKnownValuesAndSurface) {
  const io::BakedSolution s = two_squares();
  const io::RenderOptions o = front();
  // Pixel (16, 32): its centre ray meets z = 0 at x = (2 x 16.5 / 64 - 1) x 5 tan 15 deg
  // = -0.6488, y = (1 - 2 x 32.5 / 64) x 1.3397 = -0.0209: the left square.
  const io::PointReport r = render::pick_pixel(s, o, 16, 32);
  ASSERT_EQ(r.cell, 0);
  EXPECT_EQ(r.surface, "left");
  const double half = 5 * std::tan(15 * kPi / 180);
  // 1e-5: Embree's hit point is float.
  EXPECT_NEAR(r.point.x, (2 * 16.5 / 64 - 1) * half, 1e-5);
  EXPECT_NEAR(r.point.y, (1 - 2 * 32.5 / 64) * half, 1e-5);
  EXPECT_NEAR(r.point.z, 0, 1e-6);
  bool saw_lux = false;
  for (const io::QuantityValue& v : r.values)
    if (v.quantity == io::Quantity::illuminance) {
      saw_lux = true;
      EXPECT_NEAR(v.at_point, kLeftLux, 1e-9 * kLeftLux);
      EXPECT_NEAR(v.cell, kLeftLux, 1e-9 * kLeftLux);
    }
  EXPECT_TRUE(saw_lux);
  const std::string text = io::point_report_text(r, "m");
  EXPECT_NE(text.find("surface 'left', cell 0"), std::string::npos) << text;
  EXPECT_NE(text.find("illuminance  2293.65 lx"), std::string::npos) << text;
  EXPECT_EQ(render::pick_pixel(s, o, 0, 0).cell, -1);  // the corner sees nothing
  EXPECT_THROW(render::pick_pixel(s, o, 64, 0), std::invalid_argument);
}

TEST(ToneCurve, FilmicAgainstTheFormula) {
  // f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), by hand:
  EXPECT_EQ(io::filmic_curve(0), 0.0);
  EXPECT_NEAR(io::filmic_curve(1), 2.54 / 3.16, 1e-15);
  EXPECT_NEAR(io::filmic_curve(0.18), 0.086724 / 0.324932, 1e-15);
  EXPECT_EQ(io::filmic_curve(10), 1.0);  // 251.3 / 249.04 > 1: clamped
  EXPECT_EQ(io::filmic_curve(-1), 0.0);
  EXPECT_EQ(io::filmic_curve(std::nan("")), 0.0);
  // Exposure first: 0.5 x 2^1 = 1 -> f(1) = 0.8038, sRGB 0.9086 -> 232.
  const auto c = io::to_srgb8({0.5, 0.5, 0.5}, 1, 1, io::ToneCurve::filmic);
  EXPECT_EQ(c[0], std::lround(io::srgb_encode(2.54 / 3.16) * 255));
  EXPECT_EQ(c[0], 232);
  EXPECT_EQ(io::to_srgb8({0.5, 0.5, 0.5}, 1, 1, io::ToneCurve::clamp)[0], 255);
  EXPECT_EQ(io::parse_tone_curve("filmic"), io::ToneCurve::filmic);
  EXPECT_THROW(io::parse_tone_curve("aces"), std::invalid_argument);
}

namespace {
const char* kPath = R"(interpolation = "linear"
[[camera]]
eye = [0, 0, 10]
look_at = [0, 0, 0]
frame = 0
[[camera]]
eye = [10, 0, 10]
look_at = [0, 1, 0]
fov_deg = 60
frame = 10
[[camera]]
eye = [10, 0, 0]
look_at = [0, 0, 0]
frame = 30
)";
}  // namespace

TEST(CameraPath, KeyframesExactlyAtTheirFramesLinearBetween) {
  io::CameraPath path = io::parse_camera_path(kPath, "cams.toml");
  ASSERT_EQ(path.keys.size(), 3u);
  const meshing::Camera k1 = io::camera_at(path, 10);
  EXPECT_EQ(k1.eye.x, 10);
  EXPECT_EQ(k1.look_at.y, 1);
  EXPECT_EQ(k1.fov_deg, 60);
  const meshing::Camera mid = io::camera_at(path, 5);  // halfway from key 0 to key 1
  EXPECT_DOUBLE_EQ(mid.eye.x, 5);
  EXPECT_DOUBLE_EQ(mid.look_at.y, 0.5);
  EXPECT_DOUBLE_EQ(mid.fov_deg, 52.5);
  const meshing::Camera q = io::camera_at(path, 25);  // 3/4 from key 1 to key 2
  EXPECT_DOUBLE_EQ(q.eye.z, 2.5);
  EXPECT_EQ(io::camera_at(path, 30).eye.x, 10);
  EXPECT_EQ(io::camera_at(path, 99).eye.z, 0);  // clamped to the last
  path.interpolation = io::PathInterpolation::catmull_rom;
  EXPECT_EQ(io::camera_at(path, 10).eye.x, 10);  // also through its keyframes
  EXPECT_DOUBLE_EQ(io::camera_at(path, 10).fov_deg, 60);
  // Catmull-Rom of p0 = p1 = 0, p2 = 10, p3 = 10 at t = 1/2: 0.5 (2 x 0 + 10 x 0.5 +
  // (0 - 0 + 40 - 10) 0.25 + (0 - 0 - 30 + 10) 0.125) = 5.
  EXPECT_NEAR(io::camera_at(path, 5).eye.x, 5, 1e-12);
  // time + fps instead of frame.
  const io::CameraPath timed = io::parse_camera_path(
      "fps = 24\n[[camera]]\neye = [0,0,1]\nlook_at = [0,0,0]\ntime = 0\n[[camera]]\neye = [0,0,2]\n"
      "look_at = [0,0,0]\ntime = 1.5\n",
      "t.toml");
  EXPECT_EQ(timed.keys[1].frame, 36);
  EXPECT_EQ(io::frame_file("out/seq.png", 7).string(), "out/seq_0007.png");
  EXPECT_EQ(io::frame_file("f_###.png", 12345).string(), "f_12345.png");
  EXPECT_EQ(io::frame_file("f_###.png", 5).string(), "f_005.png");
}

TEST(CameraPath, MalformedFilesRefusedWithFileAndLine) {
  struct Case {
    const char* text;
    const char* want;
  };
  const Case cases[] = {
      {"[[camera]]\neye = [0,0,1]\nlook_at = [0,0,0]\nframe = 5\n[[camera]]\neye = [0,0,2]\nlook_at = [0,0,0]\nframe = 5\n",
       "p.toml:5: keyframe at frame 5 does not come after"},
      {"[[camera]]\neye = [0,0,1]\nlookat = [0,0,0]\n", "p.toml:3: unknown key 'lookat'"},
      {"[[camera]]\neye = [0,0,1]\n", "p.toml:1: [[camera]] needs 'look_at'"},
      {"[[camera]]\neye = [0,0,1]\nlook_at = [0,0,1]\n", "p.toml:1: "},
      {"[[camera]]\neye = [0,0,1]\nlook_at = [0,0,0]\ntime = 2\n", "p.toml:4: 'time' needs 'fps'"},
      {"[[camera]]\neye = [0,0]\nlook_at = [0,0,0]\n", "p.toml:2: 'eye' must be an array of 3"},
      {"[[camera]]\neye = [0,0,1]\nlook_at = [0,0,0]\nframe = -1\n", "p.toml:4: 'frame' must be >= 0"},
      {"[[camera]]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[camera]]\neye = [0,0,2]\nlook_at = [0,0,0]\n",
       "p.toml:1: [[camera]] needs 'frame' or 'time'"},
      {"speed = 3\n", "p.toml:1: unknown key 'speed'"},
      {"fps = 24\n", "p.toml: no [[camera]]"},
      {"[[camera]\n", "p.toml:1: TOML syntax error"},
  };
  for (const Case& c : cases) {
    try {
      io::parse_camera_path(c.text, "p.toml");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.want, 0), 0u) << e.what() << "\n  wanted " << c.want;
    }
  }
}

TEST(CameraPath, SavedCameraFileReadsBackAsAOneFramePath) {
  meshing::Camera c;
  c.name = "my \"view\"";
  c.eye = {1.25, -2, 3.0000000000000004};
  c.look_at = {0, 0.1, 0};
  c.up = {0, 0, 1};
  c.fov_deg = 39.3077;
  const auto file = std::filesystem::temp_directory_path() / ("rad_measure_cam_" + std::to_string(::getpid()) + ".toml");
  io::write_camera_file(c, file);
  const io::CameraPath p = io::read_camera_path(file);
  std::filesystem::remove(file);
  ASSERT_EQ(p.keys.size(), 1u);
  EXPECT_EQ(p.keys[0].camera.name, c.name);
  EXPECT_EQ(p.keys[0].camera.eye.z, c.eye.z);  // %.17g: exact
  EXPECT_EQ(p.keys[0].camera.look_at.y, 0.1);
  EXPECT_EQ(p.keys[0].camera.up.z, 1);
  EXPECT_EQ(p.keys[0].camera.fov_deg, 39.3077);
}
