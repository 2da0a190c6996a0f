#pragma once
// Calculation grids (`[[grid]]` in a .toml scene, docs/scene-format.md): named sets of
// points at which the bake reports the irradiance / illuminance, as lighting software
// does on a work plane. A rectangle grid is laid out in rows and columns (points at the
// centres of equal cells); a point-file grid is a plain list.
#include <cstddef>
#include <string>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::meshing {

/// Most points one grid may have (a typo in `spacing` should not ask for 10^12).
constexpr std::size_t kMaxGridPoints = 1000000;

struct CalculationGrid {
  std::string name;  ///< [A-Za-z0-9_-]+, unique in the scene (it names output files)
  /// Points, scene units, and the unit normal of the side each measures (irradiance on
  /// the front of (position, normal)). Row-major for a rectangle: index = row * columns + column.
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  /// A rectangle: origin corner, edge vectors u (along a row) and v (across rows), scene
  /// units; columns x rows cells of size |u|/columns x |v|/rows, point i at the centre of
  /// its cell. A point file: columns = rows = 0.
  Vec3 origin, u, v;
  int columns = 0, rows = 0;
  double spacing = 0;  ///< what the file asked for (0 for a point file)
  std::string file;    ///< where it was defined, for messages
  int line = 0;
};

/// Points at the centres of the cells of the rectangle origin + s u + t v (s, t in
/// [0, 1]): columns = ceil(|u| / spacing), rows = ceil(|v| / spacing) (at least 1; a
/// relative 1e-9 of slack so 4 m at 0.5 m gives 8, not 9), every normal `normal`
/// (normalised). Throws std::invalid_argument for spacing <= 0 or not finite, a zero or
/// degenerate rectangle (|u x v| = 0), a zero normal, or more than kMaxGridPoints points.
CalculationGrid make_rectangle_grid(const std::string& name, const Vec3& origin, const Vec3& u, const Vec3& v,
                                    double spacing, const Vec3& normal);

}  // namespace rad::meshing
