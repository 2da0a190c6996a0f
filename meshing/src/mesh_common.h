#pragma once
// What the glTF, PLY and STL readers share (private to meshing): the affine transform a
// scene file places a mesh with, adding one face the way load_obj does (repeated corners
// merged, degenerate faces dropped with a warning, a warped polygon split into triangles,
// a self-crossing one refused), and unique surface / shared material names.
#include <array>
#include <cstddef>
#include <string>
#include <unordered_set>
#include <vector>

#include "rad/core/path.h"
#include "rad/meshing/scene.h"

namespace rad::meshing::detail {

/// Row-major 3x4 affine map, as load_obj takes it.
struct Affine {
  std::array<double, 12> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  static Affine from(const double transform[12]);
  Vec3 apply(const Vec3& p) const;
  double determinant() const;
  /// Whether the map mirrors (negative determinant: faces' windings must be reversed);
  /// throws InputError(file, 0, ...) for a singular or non-finite map, which no mesh
  /// can be placed with.
  bool mirrors(const std::string& file) const;
  /// this * other (other applied first).
  Affine then_after(const Affine& other) const;
};

/// Where a face came from, for warnings and errors: `file` and `line` (0 for binary
/// formats), and `where` ("byte 812: ", "mesh 0 primitive 1 triangle 4: ", or "").
struct FaceSource {
  std::string file;
  int line = 0;
  std::string where;
};

/// Adds `vertices` (already in scene units) as one polygon or, when it is not planar,
/// its triangles, exactly as load_obj treats an OBJ face; `reverse` flips the winding (a
/// mirroring transform). Throws InputError(file, line, where + ...) for a face that
/// crosses or overlaps itself. Returns the number of polygons added.
int add_face(Scene& scene, std::vector<Vec3> vertices, int material, int surface,
             const FaceSource& source, bool reverse);

/// One face of a triangle mesh after merge_coplanar_triangles: its outline, and which of
/// the input triangles it is (the first, and how many; in input order when one).
struct MergedFace {
  std::vector<Vec3> vertices;
  std::vector<std::size_t> triangles;
};

/// Rebuilds the polygons a triangle mesh was cut from (glTF and STL hold triangles only):
/// triangles that share an edge (in opposite directions, so facing the same way), lie in
/// one plane by add_face's rule (kPlanarityTolerance) and whose union's outline is one
/// loop visiting each corner once are joined into that polygon -- a quad exported as two
/// triangles, or an OBJ face as its fan, reads back as the quad or the face, meshed the
/// same. The loop starts at the group's first triangle's first corner and keeps every
/// corner (collinear ones too, as the source had them). Anything else -- degenerate
/// triangles, a group with a hole or a pinched corner -- stays as its triangles.
/// Corners are the same when their coordinates are equal.
std::vector<MergedFace> merge_coplanar_triangles(const std::vector<std::array<Vec3, 3>>& triangles);

/// Makes surface names unique the way load_obj does: a name an earlier mesh took is
/// prefixed with `stem` ("box/floor"), one this file uses twice gets "#2", "#3".
class SurfaceNamer {
 public:
  SurfaceNamer(const Scene& scene, std::string stem);
  /// Appends a new surface for `name` to `scene` and returns its index.
  int add(Scene& scene, const std::string& name);

 private:
  std::string stem_;
  std::unordered_set<std::string> earlier_, taken_;
};

/// Index of `m` in scene.materials: an identical one (same name and values) is shared,
/// a different one with a taken name is renamed "stem/name" (then "#2", ...).
int add_material(Scene& scene, Material m, const std::string& stem);

using core::lower_extension;  // rad/core/path.h

}  // namespace rad::meshing::detail
