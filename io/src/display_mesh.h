#pragma once
// The display mesh: the element mesh made conforming across surfaces (private to viewer).
//
// The hierarchy meshes every surface on its own lattice, so two surfaces meet along an
// edge through different vertices (T-junctions): a renderer leaves pixel cracks there,
// and the interpolated radiosity steps across the edge. This pass
//   1. welds points that coincide (within 1e-7 of the scene's size) onto one position;
//   2. resolves T-junctions: a point lying inside a cell's edge is inserted into that
//      cell's outline, so both sides of every edge run through the same points;
//   3. gives every point one value per *shading class*: the cells round it of one
//      material whose planes agree (normals within 1e-9 across surfaces, within the
//      crease angle inside one surface) share an average weighted by the angle each
//      cell spans at the point, so coplanar
//      surfaces of one material (the Cornell ceiling's four groups) meet without a seam,
//      while creases and colour boundaries stay sharp. A class made only of inserted
//      corners (a wall's lattice point on the floor's edge) takes the value its cell has
//      there already (linear along the edge): the insertion changes no colour.
#include <array>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::io::detail {

using core::Rgb;
using core::Vec3;

struct DisplayCell {
  std::vector<int> vertices;  ///< indices into the points, CCW about `normal`
  Rgb value;                  ///< the cell's radiosity
  Vec3 normal;                ///< unit
  int surface = 0;
  int material = 0;
};

struct DisplayMesh {
  /// The input points (in their order, moved by at most the weld tolerance onto their
  /// cluster's position), then the points the pass added (a vertex split between
  /// shading classes, an inserted corner with a value of its own).
  std::vector<Vec3> points;
  std::vector<std::vector<int>> cells;  ///< per input cell, in order, with inserted corners
  std::vector<Rgb> point_value;         ///< per point; unreferenced points hold 0
  int inserted_corners = 0;             ///< T-junctions resolved
};

/// Surfaces smooth across an angle below this (degrees) inside one surface; above, a crease.
constexpr double kCreaseAngleDeg = 30;

/// `vertex_surface` (one per point, or empty) says which surface owns a point: when cells
/// of several classes share one point index, the owner's class keeps the index and the
/// others get copies.
DisplayMesh conforming_display_mesh(const std::vector<Vec3>& points, const std::vector<int>& vertex_surface,
                                    const std::vector<DisplayCell>& cells);

/// Triangles (indices into `points`) that draw the convex cell `cell` with every one of
/// its corners: the fan from its first corner when no fan triangle is degenerate (the
/// plain cells: what a renderer would draw anyway), else ears clipped at strictly convex
/// corners only, so that a corner inserted on an edge (collinear with its neighbours)
/// still shapes the interpolation next to that edge. A fan through it would give it a
/// zero-area triangle, and the edge would be drawn from its ends' values alone: the seam
/// again.
std::vector<std::array<int, 3>> display_triangles(const std::vector<Vec3>& points, const std::vector<int>& cell);

}  // namespace rad::io::detail
