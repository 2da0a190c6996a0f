#pragma once
// Input polygons -> patches (shooters) -> elements (receivers), a two-level hierarchy.
#include <cstdint>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::meshing {

struct MeshingOptions {
  double patch_size = 0;    ///< max patch edge, scene units; <= 0: derive from the scene
  double element_size = 0;  ///< max element edge, scene units; <= 0: derive (see resolve_options)
  /// Cut patches and elements at the lines where other polygons touch or cross a polygon,
  /// and drop the hidden parts (see build_hierarchy). Off only for code that needs the
  /// input triangulation alone, and for comparisons.
  bool split_at_contacts = true;
};

/// A planar convex element (triangle or quad): the unit that receives light and
/// carries one radiosity value.
struct Element {
  std::vector<int> vertices;  ///< indices into Hierarchy::vertices, CCW about `normal`
  Vec3 centroid;
  Vec3 normal;                ///< unit; its polygon's (Newell) normal, see build_hierarchy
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
  /// Per surface: the area (scene units^2) of the pieces of its polygons that are hidden
  /// -- facing into a solid (a floor under a block, a wall's foot inside another wall,
  /// docs/conventions.md): they have no patches or elements
  /// (they receive and shoot nothing) but are counted in the surface reports with
  /// radiosity 0. And how many such pieces there are.
  std::vector<double> hidden_area;
  int hidden_pieces = 0;
  MeshingOptions options;  ///< the sizes actually used
};

/// The sizes build_hierarchy will use. A size that is <= 0 (or not finite) is derived:
/// patch_size from scene.settings.patch_size if set, else 1/10 of the bounding-box
/// diagonal of all polygons; element_size from scene.settings.element_size if set, else
/// patch_size / 4. element_size is then clamped to at most patch_size.
MeshingOptions resolve_options(const Scene& scene, MeshingOptions options);

/// Subdivides every input polygon. A planar strictly convex quad stays one quad; a
/// triangle stays one triangle; anything else (non-convex, more than 4 vertices,
/// non-planar) is triangulated first (constrained Delaunay, no new vertices). Each quad
/// is then split uniformly on a bilinear lattice: M = ceil(len / patch_size) patches
/// along each side direction (len = the longer of the two opposite edges), each of
/// ceil((len / M) / element_size) elements. Triangles are split barycentrically into M^2
/// patches of k^2 elements, with M and k from the longest edge over all the triangles of
/// the polygon, so the polygon's element mesh has no cracks. Element normals are the
/// polygon's Newell normal (for a polygon that is not planar, each triangle's own).
/// Zero-area polygons produce no elements. With options.split_at_contacts (the default)
/// every polygon's patches and elements are then cut at the lines where other polygons
/// touch or cross it, and the parts that face into a solid are dropped (hidden_area;
/// docs/conventions.md, "Contacts and hidden parts"): a cut patch or element is a convex
/// polygon of up to 16 corners. Patches and elements come out in polygon order. Throws InputError for a self-intersecting polygon, out-of-range
/// material/surface indices, non-finite coordinates, or sizes that would make more than
/// 1e8 elements.
Hierarchy build_hierarchy(const Scene& scene, const MeshingOptions& options);

/// The input triangulation (triangle_vertices, triangle_polygon) for code that needs the
/// scene's surfaces but no mesh, e.g. the reference path tracer: build_hierarchy with
/// unbounded sizes, so the patches and elements are one per convex piece and cost nothing.
Hierarchy build_input_triangulation(const Scene& scene);

}  // namespace rad::meshing
