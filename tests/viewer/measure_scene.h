#pragma once
// Hand-built solutions with known per-cell values for the measuring tests (false colour,
// picking): tests/viewer (test_measure.cpp, the window's ViewerRender tests) and tests/cli.
#include <vector>

#include "rad/io/baked_solution.h"

namespace rad::measure_test {

using io::Rgb;
using io::Vec3;

/// Two squares on z = 0 side by side, each its own 4 points: "left" x in [-1, 0] with
/// B = (1, 2, 0.5), "right" x in [0, 1] with B = (0.5, 0.5, 0.5), y in [-1, 1]; rho = 0.5,
/// E = 0, so H = B / rho = 2 B (stored). Uniform per cell: smooth equals flat.
///   left:  illuminance = 683 x (0.2126 x 2 + 0.7152 x 4 + 0.0722 x 1) = 683 x 3.3582
///          = 2293.6506 lx; luminance = 683 x (0.2126 + 1.4304 + 0.0361) / pi
///          = 683 x 1.6791 / pi cd/m^2
///   right: illuminance = 683 lx; luminance = 683 x 0.5 / pi cd/m^2
inline io::BakedSolution two_squares() {
  io::BakedSolution s;
  s.surface_names = {"left", "right"};
  auto add = [&](double x0, double x1, Rgb b, int surface) {
    std::vector<int> cell;
    for (const Vec3& p : {Vec3{x0, -1, 0}, Vec3{x1, -1, 0}, Vec3{x1, 1, 0}, Vec3{x0, 1, 0}}) {
      cell.push_back(static_cast<int>(s.points.size()));
      s.points.push_back(p);
      s.point_radiosity.push_back(b);
    }
    s.cells.push_back(cell);
    s.cell_radiosity.push_back(b);
    s.cell_reflectance.push_back({0.5, 0.5, 0.5});
    s.cell_emission.push_back({0, 0, 0});
    s.cell_irradiance.push_back(b * 2.0);
    s.cell_surface.push_back(surface);
  };
  add(-1, 0, {1, 2, 0.5}, 0);
  add(0, 1, {0.5, 0.5, 0.5}, 1);
  meshing::Camera c;
  c.name = "front";
  c.eye = {0, 0, 5};
  c.look_at = {0, 0, 0};
  c.fov_deg = 30;
  s.cameras.push_back(c);
  return s;
}

/// One square [-1, 1]^2 on z = 0 with a grey B = 1 + x at its corners (so the picture's
/// radiosity at a point is 1 + x there) and cell B = 1; rho 0.5, E 0, H = 2 B.
inline io::BakedSolution gradient_square() {
  io::BakedSolution s;
  s.surface_names = {"ramp"};
  std::vector<int> cell;
  for (const Vec3& p : {Vec3{-1, -1, 0}, Vec3{1, -1, 0}, Vec3{1, 1, 0}, Vec3{-1, 1, 0}}) {
    cell.push_back(static_cast<int>(s.points.size()));
    s.points.push_back(p);
    s.point_radiosity.push_back(Rgb{1, 1, 1} * (1 + p.x));
  }
  s.cells.push_back(cell);
  s.cell_radiosity.push_back({1, 1, 1});
  s.cell_reflectance.push_back({0.5, 0.5, 0.5});
  s.cell_emission.push_back({0, 0, 0});
  s.cell_irradiance.push_back({2, 2, 2});
  s.cell_surface.push_back(0);
  return s;
}

inline meshing::Camera front_camera() { return two_squares().cameras.front(); }

}  // namespace rad::measure_test
