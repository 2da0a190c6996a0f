// Triangle meshes (glTF) joined back into their polygons: detail::merge_coplanar_triangles
// (meshing/src/mesh_common.h, white-box).
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "mesh_common.h"

using namespace rad::meshing;
using detail::merge_coplanar_triangles;
using Tri = std::array<Vec3, 3>;

namespace {

std::vector<Tri> fan(const std::vector<Vec3>& p) {
  std::vector<Tri> t;
  for (size_t i = 1; i + 1 < p.size(); ++i) t.push_back({p[0], p[i], p[i + 1]});
  return t;
}

}  // namespace

TEST(MergeCoplanar, AFanComesBackAsItsPolygonInItsOrder) {
  // A convex pentagon and a non-convex L (6 corners, fan from a convex corner).
  for (const std::vector<Vec3>& poly :
       {std::vector<Vec3>{{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 2, 0}, {-1, 1, 0}},
        std::vector<Vec3>{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}}) {
    const auto faces = merge_coplanar_triangles(fan(poly));
    ASSERT_EQ(faces.size(), 1u);
    EXPECT_EQ(faces[0].vertices, poly);  // same corners, same start, same order
    EXPECT_EQ(faces[0].triangles.size(), poly.size() - 2);
  }
}

TEST(MergeCoplanar, KeepsTrianglesThatAreNotOnePlanarLoop) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{1, 1, 0}, d{0, 1, 0};
  // Folded along the diagonal (d lifted by 0.1: far beyond the 1e-5 planarity tolerance).
  EXPECT_EQ(merge_coplanar_triangles({{a, b, c}, {a, c, Vec3{0, 1, 0.1}}}).size(), 2u);
  // Facing opposite ways (the second triangle's winding reversed): not one face.
  EXPECT_EQ(merge_coplanar_triangles({{a, b, c}, {a, d, c}}).size(), 2u);
  // Touching at a corner only.
  EXPECT_EQ(merge_coplanar_triangles({{a, b, c}, {c, Vec3{2, 1, 0}, Vec3{2, 2, 0}}}).size(), 2u);
  // A square frame (a hole in the middle): two outline loops, so it stays triangles.
  const Vec3 o[4] = {{0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {0, 3, 0}};
  const Vec3 i[4] = {{1, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
  std::vector<Tri> frame;
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4;
    frame.push_back({o[k], o[n], i[n]});
    frame.push_back({o[k], i[n], i[k]});
  }
  EXPECT_EQ(merge_coplanar_triangles(frame).size(), 8u);
  // A degenerate triangle is left alone (add_face drops it with a warning), the rest joined.
  const auto faces = merge_coplanar_triangles({{a, b, c}, {a, c, d}, {a, b, Vec3{2, 0, 0}}});
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_EQ(faces[0].vertices.size(), 4u);
  EXPECT_EQ(faces[1].triangles, std::vector<size_t>{2});
}

TEST(MergeCoplanar, NearlyPlanarWithinTheObjReadersToleranceIsJoined) {
  // float32 rounding of a quad's corners (~6e-8 relative) must not split it.
  const Vec3 a{0, 0, 0}, b{0.556f, 0, 0}, c{0.556f, 0.5488f, 1e-8}, d{0, 0.5488f, 0};
  const auto faces = merge_coplanar_triangles({{a, b, c}, {a, c, d}});
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_EQ(faces[0].vertices.size(), 4u);
}
