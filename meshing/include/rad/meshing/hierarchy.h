#pragma once
// Input polygons -> patches (shooters) -> elements (receivers), a two-level hierarchy.
#include <cstdint>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::meshing {

struct MeshingOptions {
  double patch_size = 0;    ///< max patch edge, scene units; <= 0: derive from the scene
  double element_size = 0;  ///< max element edge, scene units; <= 0: patch_size / 4
};

/// A planar convex element (triangle or quad): the unit that receives light and
/// carries one radiosity value.
struct Element {
  std::vector<int> vertices;  ///< indices into Hierarchy::vertices, CCW about `normal`
  Vec3 centroid;
  Vec3 normal;                ///< unit
  double area = 0;            ///< scene units^2
  int patch = 0;
  int polygon = 0;            ///< index into Scene::polygons
  int surface = 0;
  int material = 0;
};

/// A patch: a convex planar piece of an input polygon made of whole elements.
/// Patches shoot light; their outline (`corners`) is what form factors integrate over.
struct Patch {
  std::vector<Vec3> corners;  ///< CCW about `normal`, convex
  Vec3 centroid;
  Vec3 normal;
  double area = 0;
  int first_element = 0;      ///< elements [first_element, first_element + element_count)
  int element_count = 0;
  int polygon = 0;
  int surface = 0;
  int material = 0;
};

struct Hierarchy {
  /// Element vertices. Welded within one surface, never across surfaces, so that
  /// per-vertex averages keep creases and colour boundaries sharp.
  std::vector<Vec3> vertices;
  std::vector<int> vertex_surface;  ///< surface of each vertex
  std::vector<Patch> patches;
  std::vector<Element> elements;
  /// Triangulation of the input polygons (for the visibility BVH):
  /// 3 vertex positions per triangle, and the input polygon of each triangle.
  std::vector<Vec3> triangle_vertices;
  std::vector<int> triangle_polygon;
  MeshingOptions options;  ///< the sizes actually used
};

/// Default patch size for a scene: about 1/6 of the bounding-box diagonal... see .cpp.
MeshingOptions resolve_options(const Scene& scene, MeshingOptions options);

/// Subdivides every input polygon: triangulated where needed (non-convex, n-gons,
/// non-planar), then split uniformly so that no patch edge exceeds patch_size and no
/// element edge exceeds element_size.
Hierarchy build_hierarchy(const Scene& scene, const MeshingOptions& options);

}  // namespace rad::meshing
