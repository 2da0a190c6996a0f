// Rendering tests. They need an X display, so they are registered only where one
// exists: CTest runs them in the `ViewerRender` entry under xvfb-run (see
// CMakeLists.txt); a plain `test_viewer` without DISPLAY simply does not list them.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::kPi;
using rad::viewer::test::TempDir;

namespace {

class RenderCase : public ::testing::Test {
 public:
  explicit RenderCase(void (*body)()) : body_(body) {}
  void TestBody() override {
    if (!test::has_display()) GTEST_SKIP() << "no X display (run under xvfb-run -a)";
    body_();
  }

 private:
  void (*body_)();
};

bool register_render_test(const char* name, void (*body)(), const char* file, int line) {
  if (!test::has_display()) return false;
  // Before any GL: see io::preload_image_module.
  [[maybe_unused]] static const bool preloaded = (io::preload_image_module(), true);
  ::testing::RegisterTest("ViewerRender", name, nullptr, nullptr, file, line,
                          [body]() -> RenderCase* { return new RenderCase(body); });
  return true;
}

#define VIEWER_RENDER_TEST(name)                                                          \
  void name();                                                                            \
  [[maybe_unused]] const bool name##_registered = register_render_test(#name, &name, __FILE__, __LINE__); \
  void name()

// Looking down -z at the square [-1,1]^2 from distance 5 with a 30 degree view: the
// square covers the middle 75% of the picture, the corners see nothing.
constexpr double kDistance = 5, kFov = 30;
meshing::Camera front_camera() {
  meshing::Camera c;
  c.name = "test";
  c.eye = {0, 0, kDistance};
  c.look_at = {0, 0, 0};
  c.up = {0, 1, 0};
  c.fov_deg = kFov;
  return c;
}

// Where the ray through the centre of pixel (i, j) (row 0 at the top) meets z = 0.
void pixel_to_plane(int i, int j, int w, int h, double* x, double* y) {
  const double half = kDistance * std::tan(0.5 * kFov * kPi / 180);
  const double aspect = static_cast<double>(w) / h;
  *x = (2.0 * (i + 0.5) / w - 1.0) * half * aspect;
  *y = (1.0 - 2.0 * (j + 0.5) / h) * half;
}

std::size_t at(const Image& im, int i, int j) {
  return static_cast<std::size_t>(j) * static_cast<std::size_t>(im.width) + static_cast<std::size_t>(i);
}

}  // namespace

// For ViewerRender tests in other files (test_trace_vs_vtk.cpp): gtest wants one fixture
// class per suite, and RenderCase is this file's.
namespace rad::viewer::test {
bool register_viewer_render_test(const char* name, void (*body)(), const char* file, int line) {
  return register_render_test(name, body, file, line);
}
}  // namespace rad::viewer::test

VIEWER_RENDER_TEST(UniformSquareIsExactAndCornersAreEmpty) {
  const Rgb B = Rgb{2, 1, 0.5} * kPi;  // L = B / pi = (2, 1, 0.5)
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  RenderOptions o;
  o.camera = front_camera();
  o.width = o.height = 65;  // odd: the centre pixel's centre is on the optical axis
  const Image im = render(s, o);
  ASSERT_EQ(im.width, 65);
  ASSERT_EQ(im.rgb.size(), 65u * 65 * 3);

  const std::size_t c = at(im, 32, 32);
  EXPECT_EQ(im.coverage[c], 1);
  EXPECT_NEAR(im.rgb[c * 3 + 0], 2.0, 1e-3);
  EXPECT_NEAR(im.rgb[c * 3 + 1], 1.0, 1e-3);
  EXPECT_NEAR(im.rgb[c * 3 + 2], 0.5, 1e-3);
  for (auto [i, j] : {std::pair{0, 0}, {64, 0}, {0, 64}, {64, 64}}) {
    const std::size_t p = at(im, i, j);
    EXPECT_EQ(im.coverage[p], 0) << i << "," << j;
    EXPECT_EQ(im.rgb[p * 3], 0.0f) << i << "," << j;
  }
  // Every covered pixel has the one value (no shading, no lighting), and the covered
  // area matches the square's projection up to its one-pixel outline.
  std::size_t covered = 0;
  for (int j = 0; j < 65; ++j)
    for (int i = 0; i < 65; ++i) {
      const std::size_t p = at(im, i, j);
      if (!im.coverage[p]) continue;
      ++covered;
      EXPECT_NEAR(im.rgb[p * 3], 2.0, 1e-5) << i << "," << j;
    }
  const double side_px = 65 / std::tan(0.5 * kFov * kPi / 180) / kDistance;  // square side in pixels
  EXPECT_NEAR(static_cast<double>(covered), side_px * side_px, 4 * side_px + 4);

  // And through the EXR file, as a user would get it.
  TempDir dir;
  write_image(im, dir / "u.exr", 1, 0);
  auto in = OIIO::ImageInput::open((dir / "u.exr").string());
  ASSERT_TRUE(in) << OIIO::geterror();
  std::vector<float> px(65 * 65 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
  EXPECT_NEAR(px[c * 3], 2.0, 1e-3);
  EXPECT_EQ(px[at(im, 0, 0) * 3], 0.0f);
}

VIEWER_RENDER_TEST(HighDynamicRangeSurvives) {
  // An 8-bit or clamped path would lose both of these.
  for (double L : {12345.678, 1.0e-4}) {
    const Rgb B = Rgb{L, L, L} * kPi;
    const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
    RenderOptions o;
    o.camera = front_camera();
    o.width = o.height = 33;
    const Image im = render(s, o);
    EXPECT_NEAR(im.rgb[at(im, 16, 16) * 3 + 1], L, L * 1e-6);
  }
}

VIEWER_RENDER_TEST(LinearGradientIsInterpolatedLinearly) {
  // L_r = 1 + x over [-1, 1] (mean 1), L_g = 1 + y/2 (tells top from bottom), L_b = 3.
  auto field = [](double x, double y) { return Rgb{1 + x, 1 + 0.5 * y, 3} * kPi; };
  const BakedSolution s = test::square_solution(1.0, field, Rgb{1, 1, 3} * kPi);
  RenderOptions o;
  o.camera = front_camera();
  o.width = 81;
  o.height = 61;  // not square: checks the aspect handling too
  const Image im = render(s, o);

  // The centre pixel's centre lies on the optical axis (odd sizes), i.e. at the square's
  // centre, where a linear field equals its mean over the square. Rasterisation
  // interpolates perspective-correctly, which is exact for a planar linear field, so the
  // only error is float32 arithmetic: one ulp at 2 is 2.4e-7 and llvmpipe stays within
  // 1 ulp. kTol = 1e-5 (~40 ulps) leaves room for other drivers yet is 100x tighter than
  // a half-float buffer (ulp 1e-3 at 2) and 400x tighter than the 8-bit colour-map
  // fallback (2/255/2 = 4e-3), so either would fail here.
  constexpr double kTol = 1e-5;
  const std::size_t c = at(im, 40, 30);
  EXPECT_NEAR(im.rgb[c * 3 + 0], 1.0, kTol);
  EXPECT_NEAR(im.rgb[c * 3 + 1], 1.0, kTol);
  EXPECT_NEAR(im.rgb[c * 3 + 2], 3.0, kTol);

  // Everywhere inside, the value is the field at the pixel centre: linear, no steps.
  const double pixel = 2 * kDistance * std::tan(0.5 * kFov * kPi / 180) / o.height;
  double worst = 0;
  int checked = 0;
  for (int j = 0; j < o.height; ++j)
    for (int i = 0; i < o.width; ++i) {
      double x, y;
      pixel_to_plane(i, j, o.width, o.height, &x, &y);
      if (std::abs(x) > 1 - 2 * pixel || std::abs(y) > 1 - 2 * pixel) continue;
      const std::size_t p = at(im, i, j);
      ASSERT_EQ(im.coverage[p], 1) << i << "," << j;
      const Rgb want = field(x, y) / kPi;
      worst = std::max({worst, std::abs(im.rgb[p * 3] - want.r), std::abs(im.rgb[p * 3 + 1] - want.g)});
      ++checked;
    }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, kTol) << "largest deviation from the linear field";
  // Top rows show larger y: row 0 is the top of the image.
  EXPECT_GT(im.rgb[at(im, 40, 10) * 3 + 1], im.rgb[at(im, 40, 50) * 3 + 1]);
}

VIEWER_RENDER_TEST(ViewFrameUsesTheSameToneMapAsThePng) {
  const Rgb B = Rgb{2, 1, 0.5} * kPi;
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  for (double ev : {0.0, -1.5}) {
    ViewOptions vo;
    vo.width = 65;
    vo.height = 65;
    vo.exposure_ev = ev;
    const Srgb8Image frame = render_view_frame(s, front_camera(), vo);
    ASSERT_EQ(frame.width, 65);
    ASSERT_EQ(frame.height, 65);
    const auto want = to_srgb8(B / kPi, solution_exposure_scale(s), ev);
    const std::size_t c = (32 * 65 + 32) * 3;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(frame.rgb[c + static_cast<std::size_t>(k)], want[static_cast<std::size_t>(k)], 1) << k;
    EXPECT_EQ(frame.rgb[0], 0);  // background black
  }
}

VIEWER_RENDER_TEST(DefaultCameraSeesTheWholeScene) {
  const Rgb B{1, 1, 1};
  BakedSolution s = test::square_solution(3.0, [&](double, double) { return B; }, B);
  for (Vec3& p : s.points) p = {p.x + 10, p.y, p.z + 4};  // off the origin
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.camera = default_camera(s, 64.0 / 48.0);
  const Image im = render(s, o);
  std::size_t covered = 0;
  for (int j = 0; j < o.height; ++j)
    for (int i = 0; i < o.width; ++i) covered += im.coverage[at(im, i, j)];
  EXPECT_GT(covered, 64u * 48u / 5);       // the square is in view and not tiny
  for (int i = 0; i < o.width; ++i) {       // and not cut off at the top or bottom
    EXPECT_EQ(im.coverage[at(im, i, 0)], 0);
    EXPECT_EQ(im.coverage[at(im, i, o.height - 1)], 0);
  }
}

VIEWER_RENDER_TEST(DegenerateCameraIsRefused) {
  const Rgb B{1, 1, 1};
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  RenderOptions o;
  o.camera.eye = o.camera.look_at = {1, 1, 1};
  EXPECT_THROW(render(s, o), std::runtime_error);
  o.camera = front_camera();
  o.camera.up = {0, 0, 1};  // parallel to the view direction
  EXPECT_THROW(render(s, o), std::runtime_error);
}

namespace {

struct FrameStats {
  std::size_t lit = 0;
  int min_x = 1 << 30, min_y = 1 << 30;
};
FrameStats stats(const Srgb8Image& f) {
  FrameStats st;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::size_t p = (static_cast<std::size_t>(y) * f.width + x) * 3;
      if (f.rgb[p] + f.rgb[p + 1] + f.rgb[p + 2] == 0) continue;
      ++st.lit;
      st.min_x = std::min(st.min_x, x);
      st.min_y = std::min(st.min_y, y);
    }
  return st;
}

}  // namespace

VIEWER_RENDER_TEST(ViewKeysWalkExposeResetAndScreenshot) {
  const Rgb B = Rgb{2, 1, 0.5} * kPi;
  const BakedSolution s = test::square_solution(1.0, [&](double, double) { return B; }, B);
  ViewOptions vo;
  vo.width = vo.height = 65;
  const double scale = solution_exposure_scale(s);
  const std::size_t centre = (32 * 65 + 32) * 3;
  auto frame = [&](const std::string& keys) { return render_view_frame(s, front_camera(), vo, keys); };

  const Srgb8Image base = frame("");
  const FrameStats b = stats(base);
  ASSERT_GT(b.lit, 1000u);
  // Walking forward (w) brings the square closer; s walks back.
  EXPECT_GT(stats(frame("wwwww")).lit, b.lit + 100);
  EXPECT_LT(stats(frame("sssss")).lit, b.lit - 100);
  // Strafing left (a) moves the camera to -x: the square slides right in the picture;
  // moving up (e) slides it down.
  EXPECT_GT(stats(frame("aaa")).min_x, b.min_x);
  EXPECT_GT(stats(frame("eee")).min_y, b.min_y);
  EXPECT_LT(stats(frame("qqq")).min_y, b.min_y);
  // r returns to the starting camera exactly.
  EXPECT_EQ(frame("wwaaeer").rgb, base.rgb);
  // +/- change the exposure in 0.5 EV steps, with the PNG's tone map.
  for (auto [keys, ev] : {std::pair<const char*, double>{"+", 0.5}, {"--", -1.0}, {"+-+", 0.5}}) {
    const Srgb8Image f = frame(keys);
    const auto want = to_srgb8(B / kPi, scale, ev);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.rgb[centre + k], want[k], 1) << keys << " channel " << k;
  }
  // k saves radiosity_screenshot_<N>.png in the current folder.
  TempDir dir;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  const Srgb8Image shot = frame("kk");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"radiosity_screenshot_1.png", "radiosity_screenshot_2.png"}));
  auto in = OIIO::ImageInput::open((dir / "radiosity_screenshot_1.png").string());
  ASSERT_TRUE(in) << OIIO::geterror();
  EXPECT_EQ(in->spec().width, 65);
  EXPECT_EQ(in->spec().height, 65);
  std::vector<unsigned char> px(65 * 65 * 3);
  ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
  EXPECT_EQ(px, shot.rgb);  // what was on screen, top row first
}

VIEWER_RENDER_TEST(NearerSurfaceHidesFartherInEveryChannel) {
  // Two squares facing the camera, the nearer one listed (so drawn) first: without a
  // working depth test the farther one, drawn last, would show through.
  BakedSolution s;
  const Rgb near_b = Rgb{1, 2, 3} * kPi, far_b = Rgb{7, 8, 9} * kPi;
  s.points = {{-0.5, -0.5, 1}, {0.5, -0.5, 1}, {0.5, 0.5, 1}, {-0.5, 0.5, 1},
              {-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}};
  s.cells = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  s.point_radiosity = {near_b, near_b, near_b, near_b, far_b, far_b, far_b, far_b};
  s.cell_radiosity = {near_b, far_b};
  s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}};
  s.cell_surface = {0, 1};
  s.surface_names = {"near", "far"};
  RenderOptions o;
  o.camera = front_camera();
  o.width = o.height = 33;
  const Image im = render(s, o);
  const std::size_t c = at(im, 16, 16);
  EXPECT_NEAR(im.rgb[c * 3 + 0], 1.0, 1e-5);
  EXPECT_NEAR(im.rgb[c * 3 + 1], 2.0, 1e-5);
  EXPECT_NEAR(im.rgb[c * 3 + 2], 3.0, 1e-5);
  const std::size_t edge = at(im, 2, 16);  // outside the near square, on the far one
  EXPECT_NEAR(im.rgb[edge * 3 + 0], 7.0, 1e-5);
}

namespace {

// The bundled Cornell box baked at its own settings (80 mm patches, 20 mm elements).
const BakedSolution& cornell_bake() {
  static const BakedSolution s = [] {
    const meshing::Scene scene =
        meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
    meshing::MeshingOptions opt;
    opt.patch_size = scene.settings.patch_size.value_or(80);
    opt.element_size = scene.settings.element_size.value_or(20);
    const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
    solver::SolverSettings settings;
    settings.tolerance = 1e-4;
    return make_baked_solution(scene, h, solver::solve(scene, h, settings), {});
  }();
  return s;
}

double luminance(const Image& im, int row, int col) {
  const std::size_t p = at(im, col, row);
  return im.rgb[p * 3] + im.rgb[p * 3 + 1] + im.rgb[p * 3 + 2];
}

}  // namespace

// Issue 12: the Cornell ceiling is four OBJ groups round the lamp, meshed each on its own
// lattice; the render showed a 4-7% brightness step along z = 227 and z = 332 where they
// meet. Looking straight up at the ceiling (x to the right, z up the picture), the step
// across each seam (between the two pixel rows either side of it) is no larger than the
// steepest pixel-to-pixel change a few rows away on either side: the brightness is
// continuous there.
VIEWER_RENDER_TEST(CornellCeilingHasNoSeamWhereItsGroupsMeet) {
  const BakedSolution& s = cornell_bake();
  RenderOptions o;
  o.camera.eye = {278, 400, 279.6};  // above the tall block (330 mm)
  o.camera.look_at = {278, 548.8, 279.6};
  o.camera.up = {0, 0, 1};
  o.camera.fov_deg = 120;
  o.width = o.height = 512;
  const Image im = render(s, o);
  const double d = (548.8 - 400) * std::sqrt(3.0);  // tan(60 deg): the picture spans x, z = 278/279.6 +- d
  auto row_of_z = [&](double z) { return (1 - (z - 279.6) / d) * o.height / 2 - 0.5; };
  auto x_of_col = [&](int j) { return 278 + d * (2 * (j + 0.5) / o.width - 1); };
  double worst_excess = -1, worst_step = 0;
  int columns = 0;
  for (double z : {227.0, 332.0}) {
    const int i0 = static_cast<int>(std::floor(row_of_z(z)));  // rows i0 and i0 + 1 straddle the seam
    for (int j = 0; j < o.width; ++j) {
      const double x = x_of_col(j);
      // Along the seams, away from the walls and the lamp's edges by 10 mm.
      if (!((x > 10 && x < 203) || (x > 353 && x < 546))) continue;
      const double mid = luminance(im, i0, j);
      ASSERT_GT(mid, 0);
      const double step = std::abs(luminance(im, i0 + 1, j) - mid) / mid;
      double nearby = 0;
      for (int k : {-6, -5, -4, -3, 2, 3, 4, 5})
        nearby = std::max(nearby, std::abs(luminance(im, i0 + k + 1, j) - luminance(im, i0 + k, j)) / mid);
      worst_excess = std::max(worst_excess, step - nearby);
      worst_step = std::max(worst_step, step);
      ++columns;
    }
  }
  EXPECT_GT(columns, 400);  // 4 stretches of ~110 pixels
  // Measured: the steepest step across a seam 0.4%, at most 0.03% above the steepest change
  // nearby; without the conforming display mesh 6.8% (6.7% above). Allowed: 0.1%.
  EXPECT_LT(worst_excess, 1e-3) << "largest step across a seam " << worst_step;
}

// Issue 12: where surfaces meet in T-junctions (the red wall and the back wall, the floor)
// single background pixels showed through at 1024 x 1024. With the conforming display mesh
// no pixel inside the picture of the box sees the background: every pixel that sees
// nothing is connected to the picture's border through other such pixels.
VIEWER_RENDER_TEST(CornellBoxShowsNoBackgroundThroughAnyJunction) {
  const BakedSolution& s = cornell_bake();
  RenderOptions o;
  o.camera = find_camera(s, s.cameras.front().name);
  o.width = o.height = 2048;
  const Image im = render(s, o);
  const int w = o.width, h = o.height;
  std::vector<unsigned char> outside(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  std::deque<std::pair<int, int>> todo;
  auto visit = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= h || j >= w) return;
    const std::size_t p = at(im, j, i);
    if (im.coverage[p] || outside[p]) return;
    outside[p] = 1;
    todo.emplace_back(i, j);
  };
  for (int k = 0; k < w; ++k) {
    visit(0, k);
    visit(h - 1, k);
    visit(k, 0);
    visit(k, w - 1);
  }
  while (!todo.empty()) {
    const auto [i, j] = todo.front();
    todo.pop_front();
    visit(i - 1, j);
    visit(i + 1, j);
    visit(i, j - 1);
    visit(i, j + 1);
  }
  long covered = 0, holes = 0;
  for (std::size_t p = 0; p < outside.size(); ++p) {
    covered += im.coverage[p];
    holes += !im.coverage[p] && !outside[p];
  }
  EXPECT_GT(covered, static_cast<long>(outside.size()) / 2);  // the box fills most of the picture
  EXPECT_EQ(holes, 0);
}

namespace {

// The Cornell box meshed with patches of 160 mm (each the root of a tree over 8 x 8
// elements), solved by `kind` (the hierarchical solver at a tolerance loose enough that
// many links stay on the patches and the nodes above the elements, so that neighbouring
// elements gather at different levels), baked; and, with `flat`, the same solution with
// every element given its patch's mean (what a solution that stopped at the patches
// would look like), to check that the measure sees steps.
BakedSolution cornell_160(solver::SolverKind kind, BakedSolution* flat = nullptr) {
  const meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
  meshing::MeshingOptions opt;
  opt.patch_size = 160;
  opt.element_size = scene.settings.element_size.value_or(20);
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  solver::SolverSettings settings;
  settings.solver = kind;
  settings.tolerance = kind == solver::SolverKind::hierarchical ? 1.5e-3 : 1e-4;  // hierarchical: a link bound of 3e-2 (kLinkBoundScale 20)
  solver::Solution sol = solver::solve(scene, h, settings);
  if (kind == solver::SolverKind::hierarchical) {
    EXPECT_GT(sol.report.links_coarse + sol.report.links_fine, sol.report.links_element);
  }
  if (flat) {
    solver::Solution means = sol;
    for (const meshing::Patch& p : h.patches) {
      meshing::Rgb m{};
      for (int j = p.first_element; j < p.first_element + p.element_count; ++j)
        m += means.radiosity[static_cast<size_t>(j)] * (h.elements[static_cast<size_t>(j)].area / p.area);
      for (int j = p.first_element; j < p.first_element + p.element_count; ++j)
        means.radiosity[static_cast<size_t>(j)] = m;
    }
    *flat = make_baked_solution(scene, h, std::move(means), {});
  }
  return make_baked_solution(scene, h, std::move(sol), {});
}

// Over the pixels of `window` (rows, columns: top, bottom, left, right), the largest
// change between neighbouring pixels relative to their mean: a step in the picture.
double largest_step(const Image& im, int top, int bottom, int left, int right) {
  double worst = 0;
  for (int row = top; row < bottom; ++row)
    for (int col = left; col < right; ++col)
      for (auto [r2, c2] : {std::pair<int, int>{row, col + 1}, {row + 1, col}}) {
        const std::size_t p = at(im, col, row), q = at(im, c2, r2);
        if (!im.coverage[p] || !im.coverage[q]) continue;
        const double l1 = luminance(im, row, col), l2 = luminance(im, r2, c2);
        if (l1 + l2 > 0) worst = std::max(worst, 2 * std::abs(l2 - l1) / (l1 + l2));
      }
  return worst;
}

}  // namespace

// Issue 13: a hierarchical solution pushes a coarse link's irradiance uniformly to every
// element under its receiving node, so neighbouring elements under different nodes gather
// at different levels. Rendered from the front camera at 512 x 512, the ceiling either
// side of the lamp (the steepest smooth light in the box; links there at every level from
// the 160 mm patches down) has no step between neighbouring pixels much steeper than the
// two-level bake's on the same mesh (every element its own receiver): measured 2.4% and
// 2.2% against 2.0% and 1.6%, allowed 1.5x. The same measure on the patch means (a step
// at every patch edge: 6.2%, 5.2%) must see them: at least 2.5x.
VIEWER_RENDER_TEST(HierarchicalBakeShowsNoStepsWhereLinksChangeLevel) {
  const BakedSolution ref = cornell_160(solver::SolverKind::gauss_seidel);
  RenderOptions o;
  o.camera = find_camera(ref, ref.cameras.front().name);
  o.width = o.height = 512;
  BakedSolution means;
  const BakedSolution hier = cornell_160(solver::SolverKind::hierarchical, &means);
  const Image r = render(ref, o), h = render(hier, o), f = render(means, o);
  // The ceiling strips left and right of the lamp (pixel windows of the 'front' camera:
  // no silhouette, crease or shadow inside).
  const int windows[2][4] = {{20, 60, 130, 200}, {20, 60, 310, 380}};
  for (const auto& w : windows) {
    const double sr = largest_step(r, w[0], w[1], w[2], w[3]), sh = largest_step(h, w[0], w[1], w[2], w[3]),
                 sf = largest_step(f, w[0], w[1], w[2], w[3]);
    std::printf("largest step in rows %d-%d, columns %d-%d: two-level %g, hierarchical %g, patch means %g\n", w[0],
                w[1], w[2], w[3], sr, sh, sf);
    EXPECT_LT(sh, 1.5 * sr);
    EXPECT_GT(sf, 2.5 * sr);
  }
}
