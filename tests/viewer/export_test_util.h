#pragma once
// A hand-built Cornell-box-like solution for the export tests: millimetres, Y-up, a floor
// of 2 x 2 quads (556 x 556 mm) and a back wall (556 x 548.8 mm), with its input mesh.
#include "rad/viewer/baked_solution.h"

namespace rad::viewer::test {

inline BakedSolution box_solution() {
  BakedSolution s;
  s.unit = "mm";
  s.meters_per_unit = 0.001;
  s.surface_names = {"floor", "back wall"};
  // Floor: 3 x 3 grid at y = 0, cells CCW seen from +y.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double x = 278.0 * i, z = 278.0 * j;
      s.points.push_back({x, 0, z});
      s.point_radiosity.push_back({1 + x / 556, 2 + z / 556, 0.5});
    }
  auto p = [](int i, int j) { return i * 3 + j; };
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      s.cells.push_back({p(i, j), p(i, j + 1), p(i + 1, j + 1), p(i + 1, j)});
      s.cell_surface.push_back(0);
      s.cell_input_polygon.push_back(0);
    }
  // Back wall at z = 556 facing -z, one cell.
  const int w = static_cast<int>(s.points.size());
  s.points.insert(s.points.end(), {{0, 0, 556}, {0, 548.8, 556}, {556, 548.8, 556}, {556, 0, 556}});
  s.point_radiosity.insert(s.point_radiosity.end(), {{3, 0, 0}, {6, 0, 0}, {9, 1, 0}, {12, 2, 1}});
  s.cells.push_back({w, w + 1, w + 2, w + 3});
  s.cell_surface.push_back(1);
  s.cell_input_polygon.push_back(1);
  for (std::size_t c = 0; c < s.cells.size(); ++c) {
    s.cell_radiosity.push_back({1.0 + static_cast<double>(c), 1, 1});
    s.cell_reflectance.push_back({0.5, 0.5, 0.5});
    s.cell_emission.push_back({0, 0, 0});
  }
  s.input_points = {{0, 0, 0}, {0, 0, 556}, {556, 0, 556}, {556, 0, 0},
                    {0, 0, 556}, {0, 548.8, 556}, {556, 548.8, 556}, {556, 0, 556}};
  s.input_polygons = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  s.input_polygon_surface = {0, 1};
  s.input_polygon_material = {0, 1};
  return s;
}

}  // namespace rad::viewer::test
