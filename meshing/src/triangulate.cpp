#include "triangulate.h"

#include <deque>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "polygon_geometry.h"

namespace rad::meshing::detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// -1 marks "not reached yet" while the faces are classified.
struct FaceDepth {
  int crossings = -1;
};

using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceInfoBase = CGAL::Triangulation_face_base_with_info_2<FaceDepth, Kernel>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Kernel, FaceInfoBase>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
// This tag makes CGAL throw rather than construct an intersection point: a crossing
// means the input is not a simple polygon, and an invented vertex would have no
// position in 3D anyway. Touching (a vertex on another edge, overlapping edges) needs
// no construction and is accepted.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<
    Kernel, Tds, CGAL::No_constraint_intersection_requiring_constructions_tag>;

// Labels every face with the number of constrained edges crossed on the way from the
// unbounded face. A breadth-first flood through unconstrained edges labels a whole
// region before any constrained edge is crossed, so each region gets its smallest count.
void count_crossings(Cdt& cdt) {
  std::deque<Cdt::Face_handle> frontier{cdt.infinite_face()};
  cdt.infinite_face()->info().crossings = 0;
  std::deque<Cdt::Face_handle> next_level;
  int level = 0;
  while (!frontier.empty()) {
    // Flood the current level; constrained neighbours wait for the next one.
    while (!frontier.empty()) {
      const Cdt::Face_handle f = frontier.front();
      frontier.pop_front();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle g = f->neighbor(i);
        if (g->info().crossings != -1) continue;
        if (cdt.is_constrained(Cdt::Edge(f, i))) {
          next_level.push_back(g);
        } else {
          g->info().crossings = level;
          frontier.push_back(g);
        }
      }
    }
    ++level;
    for (const Cdt::Face_handle& g : next_level) {
      if (g->info().crossings == -1) {
        g->info().crossings = level;
        frontier.push_back(g);
      }
    }
    next_level.clear();
  }
}

}  // namespace

std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Vec3>& vertices,
                                                    const Vec3& unit_normal) {
  std::vector<std::array<int, 3>> triangles;
  const int n = static_cast<int>(vertices.size());
  if (n < 3) return triangles;

  const PlaneFrame frame = plane_frame(vertices, unit_normal);
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles(n);
  for (int i = 0; i < n; ++i)
    handles[i] = cdt.insert(Cdt::Point(frame.x(vertices[i]), frame.y(vertices[i])));
  // A position seen twice (the outline touches itself) maps back to its first index.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
  for (int i = 0; i < n; ++i)
    if (handles[i]->info() == -1) handles[i]->info() = i;

  try {
    for (int i = 0; i < n; ++i) {
      const Cdt::Vertex_handle a = handles[i], b = handles[(i + 1) % n];
      if (a != b) cdt.insert_constraint(a, b);
    }
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    throw TriangulationError("the polygon's edges cross each other (it is self-intersecting)");
  }
  if (cdt.dimension() < 2) return triangles;  // all vertices collinear: no area

  count_crossings(cdt);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().crossings % 2 == 1) {
      // CGAL's faces are counter-clockwise in 2D, and the frame keeps 2D CCW = CCW about n.
      triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    }
  }
  return triangles;
}

}  // namespace rad::meshing::detail
