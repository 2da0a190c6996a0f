#include "rad/meshing/polygon_triangulation.h"

#include "polygon_geometry.h"
#include "triangulate.h"

namespace rad::meshing {

std::vector<std::array<int, 3>> triangulate_outline(const std::vector<Vec3>& outline) {
  if (outline.size() < 3) return {};
  const Vec3 newell = detail::newell_vector(outline);
  if (!(length(newell) > 0)) return {};
  if (outline.size() == 3) return {{0, 1, 2}};
  return detail::triangulate_polygon(outline, normalized(newell));
}

}  // namespace rad::meshing
