#pragma once
// Shared by the ray-traced rendering tests (test_trace.cpp headless, test_trace_vs_vtk.cpp
// under X): hand scenes, the coarse Cornell bake, and pixel masks.
#include <cmath>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/render/trace.h"
#include "rad/solver/solve.h"
#include "rad/viewer/render.h"
#include "viewer_test_util.h"

namespace rad::viewer::test {

/// Registers test `name` in the ViewerRender suite (test_render.cpp's fixture: skipped
/// without an X display), where a display exists; returns whether it did.
bool register_viewer_render_test(const char* name, void (*body)(), const char* file, int line);

/// Looking down -z at the origin from z = distance, 30 degree vertical view, y up.
inline meshing::Camera head_on_camera(double distance = 5, double fov = 30, Vec3 at = {0, 0, 0}) {
  meshing::Camera c;
  c.name = "head-on";
  c.eye = at + Vec3{0, 0, distance};
  c.look_at = at;
  c.up = {0, 1, 0};
  c.fov_deg = fov;
  return c;
}

/// The bundled Cornell box baked coarsely (160 mm patches, 40 mm elements, tolerance 1e-2):
/// the same geometry and display mesh as a real bake, in about a second.
inline const BakedSolution& coarse_cornell() {
  static const BakedSolution s = [] {
    const meshing::Scene scene =
        meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
    meshing::MeshingOptions opt;
    opt.patch_size = 160;
    opt.element_size = 40;
    const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
    solver::SolverSettings settings;
    settings.tolerance = 1e-2;
    return make_baked_solution(scene, h, solver::solve(scene, h, settings), {});
  }();
  return s;
}

/// A hand scene with depth, obliquity, many cells and several values per cell: an n x n
/// grid of cells on the plane z = 0 ([-1, 1]^2, one point per corner and cell so that
/// neighbouring cells keep their own values) with L_r = 1 + x + 0.5 y, L_g = 2 + sin(3x),
/// L_b = cell index / n^2, and a tilted square in front of it (nearer the camera) with
/// L = (4, 0.5, 1). The per-point values are B = pi L.
inline BakedSolution hand_scene(int n = 8) {
  BakedSolution s;
  auto add_cell = [&](std::vector<Vec3> corners, auto value, int surface) {
    std::vector<int> cell;
    for (const Vec3& p : corners) {
      cell.push_back(static_cast<int>(s.points.size()));
      s.points.push_back(p);
      s.point_radiosity.push_back(value(p) * kPi);
    }
    s.cells.push_back(cell);
    s.cell_radiosity.push_back(value(corners[0]) * kPi);
    s.cell_reflectance.push_back({0.5, 0.5, 0.5});
    s.cell_emission.push_back({0, 0, 0});
    s.cell_surface.push_back(surface);
  };
  const double step = 2.0 / n;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x0 = -1 + i * step, y0 = -1 + j * step;
      const double blue = static_cast<double>(j * n + i) / (n * n);
      add_cell({{x0, y0, 0}, {x0 + step, y0, 0}, {x0 + step, y0 + step, 0}, {x0, y0 + step, 0}},
               [blue](const Vec3& p) { return Rgb{1 + p.x + 0.5 * p.y, 2 + std::sin(3 * p.x), blue}; },
               0);
    }
  // Tilted about the y axis (z = 0.75 + x / 2), in front of the grid.
  add_cell({{-0.3, -0.3, 0.6}, {0.3, -0.3, 0.9}, {0.3, 0.3, 0.9}, {-0.3, 0.3, 0.6}},
           [](const Vec3&) { return Rgb{4, 0.5, 1}; }, 1);
  s.surface_names = {"grid", "tilted"};
  return s;
}

/// An oblique view of hand_scene().
inline meshing::Camera hand_scene_camera() {
  meshing::Camera c;
  c.name = "oblique";
  c.eye = {0.8, -1.6, 3.2};
  c.look_at = {0, 0, 0.2};
  c.up = {0, 1, 0.3};
  c.fov_deg = 50;
  return c;
}

inline std::size_t pixel(int width, int col, int row) {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(col);
}

/// Pixels away from every edge: covered (in `a` and, when given, `b`), and so are their 8
/// neighbours, which all see the same cell (trace_cell_ids) as the pixel itself.
inline std::vector<unsigned char> interior_pixels(const Image& a, const Image* b,
                                                  const std::vector<int>& cells) {
  const int w = a.width, h = a.height;
  std::vector<unsigned char> mask(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  for (int row = 1; row + 1 < h; ++row)
    for (int col = 1; col + 1 < w; ++col) {
      const int cell = cells[pixel(w, col, row)];
      bool ok = cell >= 0;
      for (int dr = -1; dr <= 1 && ok; ++dr)
        for (int dc = -1; dc <= 1 && ok; ++dc) {
          const std::size_t q = pixel(w, col + dc, row + dr);
          ok = cells[q] == cell && a.coverage[q] && (!b || b->coverage[q]);
        }
      mask[pixel(w, col, row)] = ok ? 1 : 0;
    }
  return mask;
}

/// Per-pixel relative differences |a - b| / |b| of the channel sum r + g + b over `mask`
/// (pixels where b's sum is 0 are skipped), sorted ascending.
inline std::vector<double> relative_differences(const Image& a, const Image& b,
                                                const std::vector<unsigned char>& mask) {
  std::vector<double> d;
  for (std::size_t p = 0; p < mask.size(); ++p) {
    if (!mask[p]) continue;
    const double sa = double(a.rgb[p * 3]) + a.rgb[p * 3 + 1] + a.rgb[p * 3 + 2];
    const double sb = double(b.rgb[p * 3]) + b.rgb[p * 3 + 1] + b.rgb[p * 3 + 2];
    if (sb == 0) continue;
    d.push_back(std::abs(sa - sb) / std::abs(sb));
  }
  std::sort(d.begin(), d.end());
  return d;
}

inline double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  return sorted[std::min(k, sorted.size() - 1)];
}

}  // namespace rad::viewer::test
