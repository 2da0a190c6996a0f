// Contact lines and hidden pieces (see contacts.h).
//
// For polygon A, every other polygon B whose box meets A's contributes segments in A's
// plane: a coplanar B its outline, any other B the segments where its triangles meet the
// plane (an edge lying on it: a block's foot; a crossing: a wall through a floor). A's
// outline and these segments go into one constrained Delaunay triangulation of A's
// plane, with CGAL's exact intersections where segments cross; the triangles inside A,
// flooded across unconstrained edges only, are the pieces. A piece is hidden when every
// ray from just in front of it ends on the back of a surface (it faces into a solid).
#include "contacts.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>

#include "polygon_geometry.h"

namespace rad::meshing::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K::Point_2;

struct VertexInfo {
  int original = -1;  // index into A's vertices, -1 for a point made by a contact
};
struct FaceInfo {
  int region = -2;  // -2: not classified yet, -1: outside A
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_intersections_tag>;

using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

// Distances to a plane below this fraction of the polygon's size count as "on it".
constexpr double kOnPlane = 1e-6;
// Rays of the hidden test per point, and the points tried per piece.
constexpr int kHiddenRays = 32;
constexpr int kHiddenPoints = 3;

struct Box3 {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void grow(const Vec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  bool meets(const Box3& o, double pad) const {
    return lo.x <= o.hi.x + pad && o.lo.x <= hi.x + pad && lo.y <= o.hi.y + pad && o.lo.y <= hi.y + pad &&
           lo.z <= o.hi.z + pad && o.lo.z <= hi.z + pad;
  }
};

struct PolygonInfo {
  bool usable = false;  // non-degenerate, finite, triangulated
  bool planar = false;
  Vec3 normal;          // unit Newell normal
  double size = 0;      // bounding-box diagonal
  Box3 box;
  std::vector<std::array<Vec3, 3>> triangles;  // counter-clockwise about `normal`
};

}  // namespace

struct ContactSplitter::Impl {
  const Scene& scene;
  std::vector<PolygonInfo> info;
  Triangles triangles;      // every usable polygon's, for the hidden test's rays
  std::vector<Vec3> normals;  // of each, its polygon's unit normal
  Tree tree;
  double scene_size = 0;
  /// Per polygon, the others whose boxes (each padded by its own on-plane tolerance) meet
  /// its box, ascending: the only ones split() looks at. Found once for all polygons by
  /// CGAL's box intersection (O(n log^d n + pairs)) instead of every pair.
  std::vector<std::vector<int>> near;

  Impl(const Scene& s, const std::vector<PolygonShape>& shapes) : scene(s) {
    info.resize(scene.polygons.size());
    std::vector<Vec3> all;
    for (size_t i = 0; i < scene.polygons.size() && i < shapes.size(); ++i) {
      if (!shapes[i].usable) continue;
      const std::vector<Vec3>& v = scene.polygons[i].vertices;
      PolygonInfo& p = info[i];
      p.usable = true;
      p.normal = shapes[i].normal;
      p.planar = shapes[i].planar;
      p.triangles = shapes[i].triangles;
      p.size = bbox_diagonal(v);
      for (const Vec3& x : v) {
        p.box.grow(x);
        all.push_back(x);
      }
      for (const auto& t : p.triangles) {
        triangles.emplace_back(K::Point_3(t[0].x, t[0].y, t[0].z), K::Point_3(t[1].x, t[1].y, t[1].z),
                               K::Point_3(t[2].x, t[2].y, t[2].z));
        normals.push_back(p.normal);
      }
    }
    scene_size = bbox_diagonal(all);
    tree.insert(triangles.begin(), triangles.end());
    tree.build();

    using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int, CGAL::Box_intersection_d::ID_EXPLICIT>;
    std::vector<Box> boxes;
    for (size_t i = 0; i < info.size(); ++i) {
      if (!info[i].usable) continue;
      const double pad = kOnPlane * info[i].size;
      double lo[3] = {info[i].box.lo.x - pad, info[i].box.lo.y - pad, info[i].box.lo.z - pad};
      double hi[3] = {info[i].box.hi.x + pad, info[i].box.hi.y + pad, info[i].box.hi.z + pad};
      boxes.emplace_back(lo, hi, static_cast<int>(i));
    }
    near.resize(info.size());
    CGAL::box_self_intersection_d(
        boxes.begin(), boxes.end(),
        [&](const Box& a, const Box& b) {
          near[static_cast<size_t>(a.info())].push_back(b.info());
          near[static_cast<size_t>(b.info())].push_back(a.info());
        },
        std::ptrdiff_t(10), CGAL::Box_intersection_d::CLOSED);
    for (auto& n : near) std::sort(n.begin(), n.end());
  }

  // Whether every ray from just in front of `p` (the polygon's unit normal n) ends on the
  // back of a surface: nothing it could receive light from. A ray that escapes, meets a
  // front side, or grazes a triangle (no single point) says no.
  bool sees_only_backs(const Vec3& p, const Vec3& n) const {
    std::vector<Tree::Intersection_and_primitive_id<K::Ray_3>::Type> hits;
    const double offset = 1e-6 * scene_size;
    const Vec3 start = p + n * offset;
    Vec3 a = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 u = normalized(cross(n, a)), v = cross(n, u);
    for (int i = 0; i < kHiddenRays; ++i) {
      // Stratified over the hemisphere, cosine-weighted: the directions that carry light.
      const double r = std::sqrt((i + 0.5) / kHiddenRays);
      const double phi = 2 * 3.14159265358979323846 * std::fmod(i * 0.6180339887498949, 1.0);
      const Vec3 d = u * (r * std::cos(phi)) + v * (r * std::sin(phi)) + n * std::sqrt(std::max(0.0, 1 - r * r));
      const K::Ray_3 ray(K::Point_3(start.x, start.y, start.z), K::Vector_3(d.x, d.y, d.z));
      // The nearest hits: a back side there means the start is inside a solid, even where
      // a front side coincides with it (a wall's top against a ceiling).
      hits.clear();
      tree.all_intersections(ray, std::back_inserter(hits));
      double nearest = 1e300;
      for (const auto& h : hits) {
        const K::Point_3* x = boost::get<K::Point_3>(&h.first);
        if (!x) return false;  // edge-on: no single point
        nearest = std::min(nearest, length(Vec3{x->x(), x->y(), x->z()} - start));
      }
      if (hits.empty()) return false;
      bool back = false;
      for (const auto& h : hits) {
        const K::Point_3* x = boost::get<K::Point_3>(&h.first);
        if (length(Vec3{x->x(), x->y(), x->z()} - start) > nearest + offset) continue;
        const size_t t = static_cast<size_t>(h.second - triangles.begin());
        back = back || dot(normals[t], d) > 0;
      }
      if (!back) return false;
    }
    return true;
  }
};

ContactSplitter::ContactSplitter(const Scene& scene, const std::vector<PolygonShape>& shapes)
    : impl_(shapes.empty() ? nullptr : std::make_unique<Impl>(scene, shapes)) {}
ContactSplitter::~ContactSplitter() = default;

ContactSplitter::Contacts ContactSplitter::split(int index) const {
  if (!impl_) return {};
  const Impl& I = *impl_;
  const PolygonInfo& A = I.info[static_cast<size_t>(index)];
  if (!A.usable || !A.planar) return {};
  const std::vector<Vec3>& av = I.scene.polygons[static_cast<size_t>(index)].vertices;
  const PlaneFrame frame = plane_frame(av, A.normal);
  const double tol = kOnPlane * A.size;
  auto to2 = [&](const Vec3& p) { return P2(frame.x(p), frame.y(p)); };
  auto side = [&](const Vec3& p) { return dot(A.normal, p - frame.origin); };

  // The segments other polygons leave in A's plane.
  std::vector<std::pair<P2, P2>> cuts;
  for (const int bi : I.near[static_cast<size_t>(index)]) {
    const size_t b = static_cast<size_t>(bi);
    const PolygonInfo& B = I.info[b];
    if (bi == index || !B.usable || !A.box.meets(B.box, tol)) continue;
    const std::vector<Vec3>& bv = I.scene.polygons[b].vertices;
    bool coplanar = true;
    for (const Vec3& x : bv) coplanar = coplanar && std::abs(side(x)) <= tol;
    if (coplanar) {
      std::vector<P2> outline;
      for (const Vec3& x : bv) outline.push_back(to2(x));
      for (size_t k = 0; k < outline.size(); ++k) cuts.emplace_back(outline[k], outline[(k + 1) % outline.size()]);
      continue;
    }
    for (const auto& t : B.triangles) {
      // The points of the triangle on A's plane: its vertices on it, and the crossings of
      // its edges whose ends are strictly on opposite sides.
      double s[3];
      for (int k = 0; k < 3; ++k) s[k] = side(t[k]);
      std::vector<Vec3> on;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(s[k]) <= tol) on.push_back(t[k]);
        const int l = (k + 1) % 3;
        if ((s[k] > tol && s[l] < -tol) || (s[k] < -tol && s[l] > tol))
          on.push_back(t[k] + (t[l] - t[k]) * (s[k] / (s[k] - s[l])));
      }
      if (on.size() < 2) continue;
      const P2 p = to2(on[0]), q = to2(on[1]);
      if (p != q) cuts.emplace_back(p, q);
    }
  }
  if (cuts.empty()) return {};

  // A's outline and the cuts, triangulated; the faces inside A flooded into regions.
  Cdt cdt;
  std::vector<P2> outline;
  std::vector<Cdt::Vertex_handle> handles;
  for (size_t k = 0; k < av.size(); ++k) {
    outline.push_back(to2(av[k]));
    handles.push_back(cdt.insert(outline.back()));
    handles.back()->info().original = static_cast<int>(k);
  }
  for (size_t k = 0; k < handles.size(); ++k) {
    const auto& a = handles[k];
    const auto& b = handles[(k + 1) % handles.size()];
    if (a != b) cdt.insert_constraint(a, b);
  }
  for (const auto& c : cuts) cdt.insert_constraint(c.first, c.second);

  int regions = 0;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().region != -2) continue;
    const P2 c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    if (CGAL::bounded_side_2(outline.begin(), outline.end(), c, K()) != CGAL::ON_BOUNDED_SIDE) {
      f->info().region = -1;
      continue;
    }
    // A new region: flood across unconstrained edges (faces met there are inside A too).
    std::deque<Cdt::Face_handle> todo{f};
    f->info().region = regions;
    while (!todo.empty()) {
      const Cdt::Face_handle g = todo.front();
      todo.pop_front();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle h = g->neighbor(i);
        if (cdt.is_infinite(h) || h->info().region != -2 || cdt.is_constrained(Cdt::Edge(g, i))) continue;
        h->info().region = regions;
        todo.push_back(h);
      }
    }
    ++regions;
  }
  if (regions == 0) return {};

  // Each region: its triangles in 3D (A's own vertices exactly as given), its area, its
  // and whether it is hidden.
  auto lift = [&](const Cdt::Vertex_handle& v) {
    if (v->info().original >= 0) return av[static_cast<size_t>(v->info().original)];
    return frame.origin + frame.u * v->point().x() + frame.v * v->point().y();
  };
  std::vector<Piece> pieces(static_cast<size_t>(regions));
  std::vector<std::vector<std::pair<double, P2>>> samples(static_cast<size_t>(regions));
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const int r = f->info().region;
    if (r < 0) continue;
    Piece& piece = pieces[static_cast<size_t>(r)];
    const std::array<Vec3, 3> t{lift(f->vertex(0)), lift(f->vertex(1)), lift(f->vertex(2))};
    const double area = 0.5 * length(cross(t[1] - t[0], t[2] - t[0]));
    piece.triangles.push_back(t);
    piece.area += area;
    samples[static_cast<size_t>(r)].emplace_back(
        area, CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point()));
  }
  for (int r = 0; r < regions; ++r) {
    Piece& piece = pieces[static_cast<size_t>(r)];
    // Hidden: facing nothing but backs from its largest triangles' centroids. (A coplanar
    // polygon facing the other way is not enough: a two-sided plate is two such
    // polygons, both seen.)
    auto& s = samples[static_cast<size_t>(r)];
    std::sort(s.begin(), s.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    {
      bool backs = true;
      for (size_t k = 0; k < s.size() && k < static_cast<size_t>(kHiddenPoints) && backs; ++k) {
        const Vec3 p = frame.origin + frame.u * s[k].second.x() + frame.v * s[k].second.y();
        backs = I.sees_only_backs(p, A.normal);
      }
      piece.hidden = backs;
    }
  }
  // Slivers at rounding level (a wall a few ulps inside a floor's edge) carry nothing.
  const double total = polygon_area(av);
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                              [&](const Piece& p) { return !(p.area > 1e-9 * total); }),
               pieces.end());
  // A cut inside A that divides nothing (a thin wall ending in the room) still cuts the
  // patches and elements it meets: an edge of the triangulation with A on both sides.
  bool inner_cut = false;
  for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end() && !inner_cut; ++e) {
    if (!cdt.is_constrained(*e)) continue;
    const Cdt::Face_handle f = e->first, g = f->neighbor(e->second);
    inner_cut = !cdt.is_infinite(f) && !cdt.is_infinite(g) && f->info().region >= 0 && g->info().region >= 0;
  }
  if (pieces.size() <= 1 && !inner_cut && (pieces.empty() || !pieces.front().hidden)) return {};
  Contacts out;
  for (const auto& c : cuts)
    out.cuts.push_back({frame.origin + frame.u * c.first.x() + frame.v * c.first.y(),
                        frame.origin + frame.u * c.second.x() + frame.v * c.second.y()});
  out.pieces = std::move(pieces);
  return out;
}

}  // namespace rad::meshing::detail
