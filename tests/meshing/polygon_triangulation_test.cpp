// meshing::triangulate_outline: the input polygons' triangulation, public for exports.
#include <gtest/gtest.h>

#include <stdexcept>

#include "rad/meshing/polygon_triangulation.h"

using namespace rad::meshing;

namespace {

// Signed area of the triangles about +z (CCW positive).
double area_about_z(const std::vector<Vec3>& v, const std::vector<std::array<int, 3>>& tris) {
  double a = 0;
  for (const auto& t : tris) {
    const Vec3 n = cross(v[static_cast<std::size_t>(t[1])] - v[static_cast<std::size_t>(t[0])],
                         v[static_cast<std::size_t>(t[2])] - v[static_cast<std::size_t>(t[0])]);
    a += 0.5 * n.z;
  }
  return a;
}

}  // namespace

TEST(PolygonTriangulation, NonConvexOutlineIsCoveredExactlyCcw) {
  // An L (area 3): its convex hull (3.5) would be wrong.
  const std::vector<Vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const auto tris = triangulate_outline(l);
  ASSERT_EQ(tris.size(), 4u);  // n - 2, no new vertices
  // Every triangle CCW about the outline's normal (+z): each positive, total exact.
  for (const auto& t : tris) EXPECT_GT(area_about_z(l, {t}), 0);
  EXPECT_NEAR(area_about_z(l, tris), 3, 1e-12);
}

TEST(PolygonTriangulation, TriangleQuadDegenerateAndCrossing) {
  EXPECT_EQ(triangulate_outline({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}),
            (std::vector<std::array<int, 3>>{{0, 1, 2}}));
  const std::vector<Vec3> quad = {{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}};
  const auto q = triangulate_outline(quad);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_NEAR(area_about_z(quad, q), 6, 1e-12);
  EXPECT_TRUE(triangulate_outline({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}).empty());  // zero area
  EXPECT_TRUE(triangulate_outline({{0, 0, 0}, {1, 0, 0}}).empty());
  // A bow tie whose edges cross is refused.
  EXPECT_THROW(triangulate_outline({{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {2, 1, 0}, {1, 3, 0}}),
               std::runtime_error);
}
