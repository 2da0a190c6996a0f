#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"
#include "viewer_test_util.h"
#include "view_controls.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;

TEST(ViewerCamera, FindCameraByNameOrListTheNames) {
  BakedSolution s;
  meshing::Camera a, b;
  a.name = "front";
  b.name = "top";
  b.fov_deg = 60;
  s.cameras = {a, b};
  EXPECT_EQ(find_camera(s, "top").fov_deg, 60);
  try {
    find_camera(s, "side");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "no camera named 'side' (cameras: 'front', 'top')");
  }
  EXPECT_THROW(find_camera(BakedSolution{}, "x"), std::runtime_error);
}

TEST(ViewerCamera, DefaultCameraLooksAlongPlusZAtTheCentre) {
  BakedSolution s;
  s.points = {{0, 0, 0}, {2, 4, 6}};
  const meshing::Camera c = default_camera(s, 1.5);
  EXPECT_EQ(c.look_at, (Vec3{1, 2, 3}));
  EXPECT_EQ(c.eye.x, 1);
  EXPECT_EQ(c.eye.y, 2);
  EXPECT_LT(c.eye.z, 0);  // in front of the box's -z side, looking along +z
  // The bounding sphere (radius |(1,2,3)|) fits the vertical view angle.
  const double r = std::sqrt(14.0), d = 3 - c.eye.z;
  EXPECT_LE(r / d, std::sin(0.5 * c.fov_deg * M_PI / 180) + 1e-12);
  EXPECT_EQ(default_camera(BakedSolution{}, 1).look_at, (Vec3{0, 0, 0}));
}

TEST(ViewerCamera, SolutionExposureUsesCellRadiance) {
  BakedSolution s;
  s.cell_radiosity = {{M_PI, M_PI, M_PI}, {0, 0, 0}};
  EXPECT_NEAR(solution_exposure_scale(s), 0.9, 1e-12);  // L = 1, zeros ignored
}

TEST(ViewerCamera, RenderOfNothingIsBlackWithoutADisplay) {
  BakedSolution s;
  RenderOptions o;
  o.width = 4;
  o.height = 2;
  const Image im = render(s, o);
  EXPECT_EQ(im.rgb, std::vector<float>(24, 0.0f));
  EXPECT_EQ(im.coverage, std::vector<unsigned char>(8, 0));
  o.width = 0;
  EXPECT_THROW(render(s, o), std::runtime_error);
}

TEST(ViewerViewControls, WalkMovesEyeAndTargetTogether) {
  meshing::Camera c;
  c.eye = {0, 0, 0};
  c.look_at = {0, 0, -10};
  c.up = {0, 1, 0.3};  // not orthogonal to the view: up/down must still be
  using detail::Walk;
  auto moved = detail::walk(c, Walk::forward, 2);
  EXPECT_EQ(moved.eye, (Vec3{0, 0, -2}));
  EXPECT_EQ(moved.look_at, (Vec3{0, 0, -12}));
  moved = detail::walk(c, Walk::right, 1);
  EXPECT_NEAR(moved.eye.x, 1, 1e-12);
  moved = detail::walk(c, Walk::left, 1);
  EXPECT_NEAR(moved.eye.x, -1, 1e-12);
  moved = detail::walk(c, Walk::up, 1);
  EXPECT_NEAR(moved.eye.y, 1, 1e-12);
  EXPECT_NEAR(moved.eye.z, 0, 1e-12);
  moved = detail::walk(c, Walk::back, 1);
  EXPECT_NEAR(moved.eye.z, 1, 1e-12);
  moved = detail::walk(c, Walk::down, 1);
  EXPECT_NEAR(moved.eye.y, -1, 1e-12);
  EXPECT_EQ(moved.fov_deg, c.fov_deg);
}

TEST(ViewerViewControls, StepIsTwoPercentOfTheDiagonal) {
  BakedSolution s;
  s.points = {{0, 0, 0}, {3, 4, 0}};
  EXPECT_DOUBLE_EQ(detail::walk_step(s), 0.1);
  EXPECT_EQ(detail::walk_step(BakedSolution{}), 1.0);
}

TEST(ViewerViewControls, ScreenshotNamesNeverOverwrite) {
  TempDir dir;
  EXPECT_EQ(detail::next_screenshot_path(dir.path()), dir / "radiosity_screenshot_1.png");
  test::spit(dir / "radiosity_screenshot_1.png", "x");
  test::spit(dir / "radiosity_screenshot_3.png", "x");
  EXPECT_EQ(detail::next_screenshot_path(dir.path()), dir / "radiosity_screenshot_2.png");
}

TEST(ViewerViewControls, PointColorsMatchTheImageToneMap) {
  BakedSolution s;
  s.point_radiosity = {{M_PI, 0, 2 * M_PI}};
  const auto rgb = detail::point_colors(s, 0.5, 1);
  const auto want = to_srgb8({1, 0, 2}, 0.5, 1);
  EXPECT_EQ(rgb, (std::vector<std::uint8_t>{want[0], want[1], want[2]}));
  EXPECT_NE(detail::view_help().find("radiosity_screenshot_"), std::string::npos);
}

TEST(ViewerCamera, RenderWithoutADisplayExplainsWhat) {
  // VTK 9.1 (X11 build) would abort the process; render() must refuse cleanly instead.
  // Meaningful only before this process opened its X connection (x_display.cpp keeps
  // it): true under CTest (one process per test) and in file order (this suite runs
  // before ViewerRender).
  const char* saved = std::getenv("DISPLAY");
  const std::string keep = saved ? saved : "";
  ::unsetenv("DISPLAY");
  const Rgb B{1, 1, 1};
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  RenderOptions o;
  o.camera = default_camera(s, 1);
  try {
    render(s, o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("xvfb-run"), std::string::npos) << e.what();
  }
  EXPECT_THROW(render_view_frame(s, std::nullopt, ViewOptions{}), std::runtime_error);
  if (saved) ::setenv("DISPLAY", keep.c_str(), 1);
}

// Key 'c' in the window prints the camera as `radiosity render` flags, so a view found
// by walking can be rendered: the flags must give the camera back.
TEST(ViewerCamera, CameraFlagsAreRenderFlagsThatGiveTheCameraBack) {
  meshing::Camera c;
  c.eye = {278, 273.5, -800.25};
  c.look_at = {278, 273, 0};
  c.up = {0, 1, 0};
  c.fov_deg = 39.3077;
  EXPECT_EQ(detail::camera_flags(c), "--eye 278,273.5,-800.25 --look-at 278,273,0 --up 0,1,0 --fov 39.3077");
  c.eye = {1.0 / 3, 2e-7, -1e6};
  const std::string f = detail::camera_flags(c);
  EXPECT_NE(f.find("--eye 0.333333333,2e-07,-1000000 "), std::string::npos) << f;  // 9 digits
}
