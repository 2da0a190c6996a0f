// build_hierarchy: exact subdivision counts, areas, orientation, welding, and the
// patch/element containment the solver relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "meshing_test_util.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;

using test::data_dir;

Vec3 newell(const std::vector<Vec3>& v) {
  Vec3 n;
  for (size_t i = 0; i < v.size(); ++i) n += cross(v[i], v[(i + 1) % v.size()]);
  return n;
}

/// A scene of hand-made polygons; polygon i goes to surface surfaces[i] (default: 0).
Scene scene_of(const std::vector<std::vector<Vec3>>& polygons, std::vector<int> surfaces = {}) {
  Scene s;
  s.source = "hand";
  s.materials.push_back({"m", {0.5, 0.5, 0.5}, {}});
  surfaces.resize(polygons.size(), 0);
  const int n_surfaces =
      polygons.empty() ? 0 : *std::max_element(surfaces.begin(), surfaces.end()) + 1;
  for (int i = 0; i < n_surfaces; ++i) s.surfaces.push_back({"s" + std::to_string(i)});
  for (size_t i = 0; i < polygons.size(); ++i) {
    Polygon p;
    p.vertices = polygons[i];
    p.surface = surfaces[i];
    s.polygons.push_back(p);
  }
  return s;
}

std::vector<Vec3> element_points(const Hierarchy& h, const Element& e) {
  std::vector<Vec3> v;
  for (int i : e.vertices) v.push_back(h.vertices[i]);
  return v;
}

/// The invariants every hierarchy must satisfy, whatever the scene.
void check_invariants(const Scene& s, const Hierarchy& h) {
  ASSERT_EQ(h.vertices.size(), h.vertex_surface.size());
  ASSERT_EQ(h.triangle_vertices.size(), 3 * h.triangle_polygon.size());
  int next_element = 0;
  for (size_t pi = 0; pi < h.patches.size(); ++pi) {
    const Patch& p = h.patches[pi];
    // Patches tile the element array in order, each its own contiguous run.
    ASSERT_EQ(p.first_element, next_element);
    ASSERT_GT(p.element_count, 0);
    next_element += p.element_count;
    double area = 0;
    for (int ei = p.first_element; ei < p.first_element + p.element_count; ++ei) {
      const Element& e = h.elements[ei];
      EXPECT_EQ(e.patch, static_cast<int>(pi));
      EXPECT_EQ(e.polygon, p.polygon);
      EXPECT_EQ(e.surface, p.surface);
      EXPECT_EQ(e.material, p.material);
      area += e.area;
      // Every element vertex lies inside the (convex) patch outline.
      for (const Vec3& v : element_points(h, e)) {
        for (size_t c = 0; c < p.corners.size(); ++c) {
          const Vec3& a = p.corners[c];
          const Vec3& b = p.corners[(c + 1) % p.corners.size()];
          EXPECT_GE(dot(cross(b - a, v - a), p.normal), -1e-12 * length(b - a))
              << "element " << ei << " sticks out of patch " << pi;
        }
      }
    }
    EXPECT_NEAR(p.area, area, 1e-12 * area);
    // Convex, counter-clockwise corners; their outline has the patch's area.
    for (size_t c = 0; c < p.corners.size(); ++c) {
      const Vec3& a = p.corners[c];
      const Vec3& b = p.corners[(c + 1) % p.corners.size()];
      const Vec3& d = p.corners[(c + 2) % p.corners.size()];
      EXPECT_GT(dot(cross(b - a, d - b), p.normal), 0) << "patch " << pi;
    }
    EXPECT_NEAR(0.5 * length(newell(p.corners)), p.area, 1e-9 * p.area);
  }
  EXPECT_EQ(next_element, static_cast<int>(h.elements.size()));

  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const Element& e = h.elements[ei];
    const std::vector<Vec3> v = element_points(h, e);
    ASSERT_GE(v.size(), 3u);
    EXPECT_NEAR(length(e.normal), 1.0, 1e-12);
    // Counter-clockwise about the normal, with the area and centroid it claims.
    EXPECT_NEAR(0.5 * dot(newell(v), e.normal), e.area, 1e-9 * e.area) << "element " << ei;
    EXPECT_GT(e.area, 0);
    for (int vi : e.vertices) EXPECT_EQ(h.vertex_surface[vi], e.surface);
    EXPECT_EQ(e.surface, s.polygons[e.polygon].surface);
    EXPECT_EQ(e.material, s.polygons[e.polygon].material);
  }
}

double total_area(const Hierarchy& h) {
  double a = 0;
  for (const Element& e : h.elements) a += e.area;
  return a;
}

// --- counts -------------------------------------------------------------------------

TEST(MeshingHierarchy, RectangleSubdividesIntoExactCounts) {
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}}});
  const Hierarchy h = build_hierarchy(s, {0.5, 0.25});
  EXPECT_DOUBLE_EQ(h.options.patch_size, 0.5);
  EXPECT_DOUBLE_EQ(h.options.element_size, 0.25);
  EXPECT_EQ(h.patches.size(), 2u * 4u);
  EXPECT_EQ(h.elements.size(), 32u);
  EXPECT_EQ(h.vertices.size(), (4u + 1) * (8u + 1));  // welded: one lattice of points
  EXPECT_NEAR(total_area(h), 2.0, 1e-12 * 2.0);
  for (const Element& e : h.elements) {
    EXPECT_EQ(e.vertices.size(), 4u);
    EXPECT_NEAR(e.area, 0.0625, 1e-15);
    EXPECT_NEAR(e.normal.z, 1.0, 1e-15);
  }
  for (const Patch& p : h.patches) {
    EXPECT_EQ(p.corners.size(), 4u);
    EXPECT_EQ(p.element_count, 4);
    EXPECT_NEAR(p.area, 0.25, 1e-15);
  }
  // The first element sits in the first patch's corner, and centroids are centres.
  EXPECT_NEAR(h.elements[0].centroid.x, 0.125, 1e-15);
  EXPECT_NEAR(h.elements[0].centroid.y, 0.125, 1e-15);
  EXPECT_NEAR(h.patches[0].centroid.x, 0.25, 1e-15);
  EXPECT_NEAR(h.patches[0].centroid.y, 0.25, 1e-15);
  // The BVH sees the input polygon as two triangles.
  EXPECT_EQ(h.triangle_polygon, (std::vector<int>{0, 0}));
  check_invariants(s, h);
}

TEST(MeshingHierarchy, TriangleSubdividesBarycentrically) {
  // Longest edge sqrt(2): M = ceil(1.414/0.5) = 3 patches per edge, each edge 0.471 long,
  // so k = ceil(0.471/0.25) = 2 elements per patch edge: 9 patches of 4 elements.
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {0.5, 0.25});
  EXPECT_EQ(h.patches.size(), 9u);
  EXPECT_EQ(h.elements.size(), 36u);
  EXPECT_EQ(h.vertices.size(), 28u);  // (n+1)(n+2)/2 with n = M k = 6
  for (const Patch& p : h.patches) {
    EXPECT_EQ(p.corners.size(), 3u);
    EXPECT_EQ(p.element_count, 4);
    EXPECT_NEAR(p.area, 0.5 / 9, 1e-15);
  }
  for (const Element& e : h.elements) EXPECT_NEAR(e.area, 0.5 / 36, 1e-15);
  EXPECT_NEAR(total_area(h), 0.5, 1e-14);
  check_invariants(s, h);
}

TEST(MeshingHierarchy, ExactMultiplesDoNotRoundUp) {
  // 2.1 / 0.7 is 3.0000000000000004 in doubles: still 3 patches, not 4.
  const Scene s = scene_of({{{0, 0, 0}, {2.1, 0, 0}, {2.1, 0.7, 0}, {0, 0.7, 0}}});
  const Hierarchy h = build_hierarchy(s, {0.7, 0.7});
  EXPECT_EQ(h.patches.size(), 3u);
  EXPECT_EQ(h.elements.size(), 3u);
}

TEST(MeshingHierarchy, TrapezoidUsesTheLongerOfOppositeEdges) {
  // Bottom edge 2, top edge 1, sides 1.118: 4 x 3 patches of 0.5 along u and v.
  const Scene s = scene_of({{{0, 0, 0}, {2, 0, 0}, {1.5, 1, 0}, {0.5, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {0.5, 0.5});
  EXPECT_EQ(h.patches.size(), 4u * 3u);
  EXPECT_EQ(h.elements.size(), 12u);
  EXPECT_NEAR(total_area(h), 1.5, 1e-14);
  check_invariants(s, h);
}

// --- welding --------------------------------------------------------------------------

TEST(MeshingHierarchy, SurfacesNeverShareVertices) {
  const std::vector<std::vector<Vec3>> squares = {
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}};
  const Scene two = scene_of(squares, {0, 1});
  const Hierarchy h2 = build_hierarchy(two, {1, 0.5});
  EXPECT_EQ(h2.elements.size(), 8u);
  EXPECT_EQ(h2.vertices.size(), 18u);  // 9 + 9: the shared edge is doubled
  std::set<int> used_by[2];
  for (const Element& e : h2.elements)
    for (int v : e.vertices) used_by[e.surface].insert(v);
  for (int v : used_by[0]) EXPECT_EQ(used_by[1].count(v), 0u);
  check_invariants(two, h2);

  // The same two squares in one surface weld along the shared edge: 15 = 18 - 3.
  const Scene one = scene_of(squares, {0, 0});
  const Hierarchy h1 = build_hierarchy(one, {1, 0.5});
  EXPECT_EQ(h1.vertices.size(), 15u);
  check_invariants(one, h1);
}

TEST(MeshingHierarchy, WeldingAcrossPolygonsDoesNotDependOnEdgeDirection) {
  // Two triangles of a square, described from different corners: their shared diagonal
  // is walked in opposite directions and must still give identical points.
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{1, 1, 0}, {0, 1, 0}, {0, 0, 0}}});
  const Hierarchy h = build_hierarchy(s, {0.35, 0.35});
  // Each triangle: longest edge sqrt2 -> M = 5, k = 1 -> n = 5 per edge; the square's
  // lattice of 6 x 6 points is shared.
  EXPECT_EQ(h.elements.size(), 50u);
  EXPECT_EQ(h.vertices.size(), 36u);
  check_invariants(s, h);
}

TEST(MeshingHierarchy, NonManifoldSurfaceKeepsEveryElement) {
  // Three quads of one surface on one edge (a fin): the third cannot join the welded
  // mesh, and must keep its elements with vertices of its own.
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                            {{0, 0, 0}, {0, 1, 0}, {-1, 1, 0}, {-1, 0, 0}},
                            {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {1, 1});
  EXPECT_EQ(h.elements.size(), 3u);
  EXPECT_NEAR(total_area(h), 3.0, 1e-14);
  check_invariants(s, h);
}

// --- loaded shapes: triangulated polygons -------------------------------------------

/// Directed element edges of polygon p that have no reverse edge: these must all lie on
/// the polygon's outline, otherwise its element mesh has a crack (a T-junction).
void expect_crack_free(const Scene& s, const Hierarchy& h, int p) {
  std::set<std::pair<int, int>> edges;
  for (const Element& e : h.elements) {
    if (e.polygon != p) continue;
    for (size_t i = 0; i < e.vertices.size(); ++i)
      edges.insert({e.vertices[i], e.vertices[(i + 1) % e.vertices.size()]});
  }
  const std::vector<Vec3>& outline = s.polygons[p].vertices;
  auto on_outline = [&](const Vec3& q) {
    for (size_t i = 0; i < outline.size(); ++i) {
      const Vec3 a = outline[i], b = outline[(i + 1) % outline.size()];
      const double t = dot(q - a, b - a) / dot(b - a, b - a);
      if (t >= -1e-12 && t <= 1 + 1e-12 && length(a + (b - a) * t - q) < 1e-12) return true;
    }
    return false;
  };
  for (const auto& [a, b] : edges) {
    if (edges.count({b, a})) continue;
    const Vec3 mid = (h.vertices[a] + h.vertices[b]) * 0.5;
    EXPECT_TRUE(on_outline(mid)) << "polygon " << p << ": crack at (" << mid.x << ", " << mid.y
                                 << ", " << mid.z << ")";
  }
}

TEST(MeshingHierarchy, LoadedShapesHaveExactAreasNormalsAndNoCracks) {
  Scene s;
  s.source = "shapes";
  load_obj(data_dir() / "shapes.obj", s, nullptr);
  const Hierarchy h = build_hierarchy(s, {0.5, 0.25});
  check_invariants(s, h);
  std::vector<double> area(s.polygons.size(), 0.0);
  for (const Element& e : h.elements) {
    const Vec3 n = normalized(newell(s.polygons[e.polygon].vertices));
    // Every element's normal is its polygon's.
    EXPECT_NEAR(e.normal.x, n.x, 1e-12);
    EXPECT_NEAR(e.normal.y, n.y, 1e-12);
    EXPECT_NEAR(e.normal.z, n.z, 1e-12);
    // And it lies in its polygon's plane.
    for (const Vec3& v : element_points(h, e))
      EXPECT_NEAR(dot(v - s.polygons[e.polygon].vertices[0], n), 0, 1e-12);
    area[e.polygon] += e.area;
  }
  for (size_t p = 0; p < s.polygons.size(); ++p) {
    const double expected = 0.5 * length(newell(s.polygons[p].vertices));
    EXPECT_NEAR(area[p], expected, 1e-12 * expected) << "polygon " << p;
    expect_crack_free(s, h, static_cast<int>(p));
  }
  // The quad is made of quads, the others of triangles.
  for (const Element& e : h.elements) EXPECT_EQ(e.vertices.size(), e.polygon == 0 ? 4u : 3u);
}

TEST(MeshingHierarchy, NonConvexQuadIsTriangulated) {
  // A dart (arrowhead): four vertices, one reflex corner.
  const Scene s = scene_of({{{0, 0, 0}, {2, 1, 0}, {0, 2, 0}, {0.5, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {10, 10});
  EXPECT_EQ(h.triangle_polygon.size(), 2u);
  ASSERT_EQ(h.elements.size(), 2u);
  for (const Element& e : h.elements) EXPECT_EQ(e.vertices.size(), 3u);
  EXPECT_NEAR(total_area(h), 0.5 * length(newell(s.polygons[0].vertices)), 1e-14);
  check_invariants(s, h);
}

TEST(MeshingHierarchy, CollinearVerticesAreHandled) {
  // A square with an extra vertex in the middle of its bottom edge.
  const Scene s = scene_of({{{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {10, 10});
  EXPECT_EQ(h.triangle_polygon.size(), 3u);
  EXPECT_NEAR(total_area(h), 1.0, 1e-14);
  check_invariants(s, h);
}

TEST(MeshingHierarchy, NonPlanarPolygonUsesEachTrianglesPlane) {
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0.5}, {0, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {10, 10});
  ASSERT_EQ(h.elements.size(), 2u);
  for (const Element& e : h.elements) EXPECT_GT(e.normal.z, 0.5);
  EXPECT_GT(length(h.elements[0].normal - h.elements[1].normal), 0.1);
  check_invariants(s, h);
}

// --- options and bad input --------------------------------------------------------------

TEST(MeshingHierarchy, ResolveOptions) {
  Scene s = scene_of({{{0, 0, 0}, {3, 0, 0}, {3, 4, 0}, {0, 4, 0}}});  // diagonal 5
  MeshingOptions o = resolve_options(s, {});
  EXPECT_DOUBLE_EQ(o.patch_size, 0.5);
  EXPECT_DOUBLE_EQ(o.element_size, 0.125);

  o = resolve_options(s, {2, 0});
  EXPECT_DOUBLE_EQ(o.patch_size, 2);
  EXPECT_DOUBLE_EQ(o.element_size, 0.5);

  o = resolve_options(s, {1, 3});  // an element cannot outgrow its patch
  EXPECT_DOUBLE_EQ(o.element_size, 1);

  s.settings.patch_size = 0.8;
  s.settings.element_size = 0.1;
  o = resolve_options(s, {});
  EXPECT_DOUBLE_EQ(o.patch_size, 0.8);
  EXPECT_DOUBLE_EQ(o.element_size, 0.1);
  o = resolve_options(s, {1.5, 0.3});  // explicit options win over the scene's
  EXPECT_DOUBLE_EQ(o.patch_size, 1.5);
  EXPECT_DOUBLE_EQ(o.element_size, 0.3);
  o = resolve_options(s, {std::nan(""), -1});
  EXPECT_DOUBLE_EQ(o.patch_size, 0.8);

  EXPECT_DOUBLE_EQ(build_hierarchy(s, {}).options.patch_size, 0.8);
}

TEST(MeshingHierarchy, TooManyElementsIsAnError) {
  const Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0}}});
  test::expect_input_error([&] { build_hierarchy(s, {1e-5, 1e-5}); }, "hand", 0,
                           "use a larger element_size");
}

TEST(MeshingHierarchy, SelfIntersectingPolygonIsAnError) {
  Scene s = scene_of({{{0, 0, 0}, {2, 2, 0}, {2, 0, 0}, {0, 1, 0}}});
  test::expect_input_error([&] { build_hierarchy(s, {1, 1}); }, "hand", 0,
                           "polygon 0: the polygon's edges cross");
  s.polygons[0].file = "x.obj";
  s.polygons[0].line = 12;
  test::expect_input_error([&] { build_hierarchy(s, {1, 1}); }, "x.obj", 12, "self-intersecting");
}

TEST(MeshingHierarchy, BadIndicesAreErrorsAndDegeneratePolygonsAreSkipped) {
  Scene s = scene_of({{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}});
  const Hierarchy h = build_hierarchy(s, {2, 2});
  ASSERT_EQ(h.elements.size(), 1u);
  EXPECT_EQ(h.elements[0].polygon, 1);
  EXPECT_EQ(h.triangle_polygon, (std::vector<int>{1}));
  s.polygons[1].surface = 4;
  test::expect_input_error([&] { build_hierarchy(s, {1, 1}); }, "hand", 0,
                           "polygon 1: surface index 4 is out of range");
}

TEST(MeshingHierarchy, EmptySceneGivesAnEmptyHierarchy) {
  const Hierarchy h = build_hierarchy(Scene{}, {});
  EXPECT_TRUE(h.elements.empty());
  EXPECT_TRUE(h.patches.empty());
  EXPECT_GT(h.options.patch_size, 0);
}

}  // namespace
}  // namespace rad::meshing
