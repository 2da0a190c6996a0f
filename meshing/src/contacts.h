#pragma once
// Input polygons split at the lines where other polygons touch them or pass through them,
// and which of the pieces are hidden (private to meshing: CGAL stays in contacts.cpp).
#include <array>
#include <memory>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::meshing::detail {

/// One piece of an input polygon between its outline and the contact lines.
struct Piece {
  std::vector<std::array<Vec3, 3>> triangles;  ///< the piece, counter-clockwise
  double area = 0;
  /// Receives and shoots nothing: everything its front sees is the back of a surface
  /// (the floor under a block or inside a wall that stands on it, a partition's end inside
  /// another wall).
  bool hidden = false;
};

/// What the splitter needs of an input polygon, as the hierarchy planned it: usable (not
/// degenerate), its unit normal, whether it is planar, and its triangles
/// (counter-clockwise about the normal: the visibility's triangulation).
struct PolygonShape {
  bool usable = false;
  Vec3 normal;
  bool planar = false;
  std::vector<std::array<Vec3, 3>> triangles;
};

/// Finds, for every input polygon, the segments where another polygon meets it: the
/// outline of a coplanar polygon lying on it, an edge lying on it, or the line where a
/// polygon passes through it (exact predicates and intersections: CGAL's constrained
/// triangulation in the polygon's plane).
class ContactSplitter {
 public:
  /// `shapes`: one per polygon of the scene; none (empty): split() finds nothing, and
  /// nothing is set up.
  ContactSplitter(const Scene& scene, const std::vector<PolygonShape>& shapes);
  ~ContactSplitter();
  ContactSplitter(const ContactSplitter&) = delete;
  ContactSplitter& operator=(const ContactSplitter&) = delete;

  /// Polygon `index`'s contact segments (in its plane) and the pieces they divide it
  /// into; both empty when no contact divides it and no part of it is hidden (it is
  /// meshed as it is: most polygons). Non-planar polygons are never split.
  struct Contacts {
    std::vector<std::array<Vec3, 2>> cuts;
    std::vector<Piece> pieces;
  };
  Contacts split(int index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rad::meshing::detail
