// Input polygons -> patches -> elements.
//
// Every polygon is cut into pieces the uniform subdivision can handle (one convex quad,
// or triangles), then each piece is split on a regular lattice: patches of k x k
// elements. All points come from integer lattice coordinates through one function per
// piece, and points on a piece's edges are computed from the edge's two end points in a
// canonical order, so a point shared by two elements, two patches, two triangles of one
// polygon, or two polygons of one surface that split a common edge alike, is the same
// double bit for bit, and welding can use exact equality.
#include "rad/meshing/hierarchy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

// OpenMesh's property arrays append default-constructed (deliberately uninitialised)
// points before setting them; GCC 12 flags that through inlining, inside OpenMesh.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#pragma GCC diagnostic pop

#include "contacts.h"
#include "polygon_geometry.h"
#include "rad/meshing/input_error.h"
#include "triangulate.h"

namespace rad::meshing {
namespace {

// Double points: the welded positions must survive the round trip through the mesh.
using SurfaceMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMesh::DefaultTraitsDouble>;

/// Far more than a radiosity solve can use, and small enough that every index fits an int.
constexpr double kMaxElements = 1e8;

/// Most corners of a patch or element cut at contact lines (a quad cut by 12 lines); a
/// piece that would have more is left uncut by the lines after that.
constexpr int kMaxPieceCorners = 16;

/// Number of equal segments so that none is longer than `max_size`. The slack lets an
/// edge that is an exact multiple of the size (1.0 / 0.25) give that multiple even when
/// the division rounds up by an ulp.
double segment_count(double length, double max_size) {
  return std::max(1.0, std::ceil(length / max_size - 1e-9));
}

bool lexicographic_less(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

/// The point i/n of the way from a to b, the same bits whichever way the edge is walked.
Vec3 edge_point(const Vec3& a, const Vec3& b, long i, long n) {
  if (i == 0) return a;
  if (i == n) return b;
  if (lexicographic_less(b, a)) return edge_point(b, a, n - i, n);
  return a + (b - a) * (static_cast<double>(i) / static_cast<double>(n));
}

struct PositionKey {
  std::uint64_t x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

PositionKey key_of(const Vec3& p) {
  // +0.0 and -0.0 are the same position.
  auto bits = [](double v) {
    if (v == 0) v = 0;
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  return {bits(p.x), bits(p.y), bits(p.z)};
}

std::uint64_t mix(std::uint64_t h) {  // splitmix64's finaliser
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

/// Exact position -> vertex id. Open addressing in one flat array: welding is the
/// hottest loop of the build, and std::unordered_map's node per entry costs a cache
/// miss per lookup.
class PositionIndex {
 public:
  /// The id stored for `p`, or `make()` stored as its id.
  template <typename Make>
  int find_or_insert(const Vec3& p, Make&& make) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    const PositionKey k = key_of(p);
    const size_t mask = slots_.size() - 1;
    for (size_t i = hash(k) & mask;; i = (i + 1) & mask) {
      Slot& s = slots_[i];
      if (s.id < 0) {
        s.key = k;
        s.id = make();
        ++used_;
        return s.id;
      }
      if (s.key == k) return s.id;
    }
  }

 private:
  struct Slot {
    PositionKey key{};
    int id = -1;
  };
  static size_t hash(const PositionKey& k) {
    return static_cast<size_t>(mix(k.x ^ mix(k.y ^ mix(k.z))));
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<size_t>(64, 2 * old.size()), Slot{});
    const size_t mask = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.id < 0) continue;
      size_t i = hash(s.key) & mask;
      while (slots_[i].id >= 0) i = (i + 1) & mask;
      slots_[i] = s;
    }
  }
  std::vector<Slot> slots_;
  size_t used_ = 0;
};

/// OpenMesh reports a face it cannot add (non-manifold input) on its error stream; that
/// case is handled here, so the message would only alarm the user. (The stream is
/// process-wide: meshing is the only OpenMesh user in this project.)
class QuietOpenMeshErrors {
 public:
  QuietOpenMeshErrors() : was_enabled_(::omerr().is_enabled()) { ::omerr().disable(); }
  ~QuietOpenMeshErrors() {
    if (was_enabled_) ::omerr().enable();
  }
  QuietOpenMeshErrors(const QuietOpenMeshErrors&) = delete;
  QuietOpenMeshErrors& operator=(const QuietOpenMeshErrors&) = delete;

 private:
  bool was_enabled_;
};

/// One surface's welded element mesh while it is being built.
struct SurfaceBuilder {
  SurfaceMesh mesh;
  // Only points on a piece's outline are looked up here: interior lattice points belong
  // to one piece alone, and skipping the hash for them is most of the build time saved.
  PositionIndex welded;

  int new_vertex(const Vec3& p) { return mesh.add_vertex(SurfaceMesh::Point(p.x, p.y, p.z)).idx(); }

  int weld(const Vec3& p) {
    return welded.find_or_insert(p, [&] { return new_vertex(p); });
  }

  /// Adds the face of an element whose corners are the mesh vertices `ids` (at
  /// `points`), and returns the vertices the element ends up with. Where the welded
  /// vertices cannot take the face (an edge already used twice, or used in the same
  /// direction by a neighbour of opposite orientation), the element gets vertices of its
  /// own: an element is never lost.
  std::vector<int> add_face(const int* ids, const Vec3* points, int count) {
    std::array<SurfaceMesh::VertexHandle, kMaxPieceCorners> handles;
    bool distinct = true;
    for (int i = 0; i < count; ++i) {
      handles[i] = SurfaceMesh::VertexHandle(ids[i]);
      for (int j = 0; j < i; ++j) distinct = distinct && ids[j] != ids[i];
    }
    // Coinciding corners (a sliver far below double resolution) would corrupt the
    // mesh's connectivity; such an element is kept without a face in the mesh.
    if (distinct && !mesh.add_face(handles.data(), count).is_valid()) {
      for (int i = 0; i < count; ++i) handles[i] = SurfaceMesh::VertexHandle(new_vertex(points[i]));
      mesh.add_face(handles.data(), count);  // fresh vertices always take a face
    }
    std::vector<int> local(count);
    for (int i = 0; i < count; ++i) local[i] = handles[i].idx();
    return local;
  }
};

/// How one polygon is cut: one convex quad, or triangles that share one subdivision.
struct PolygonPlan {
  int polygon = 0;
  Vec3 normal;
  bool planar = true;
  bool is_quad = false;
  std::array<Vec3, 4> quad{};
  double patches_u = 1, elements_u = 1, patches_v = 1, elements_v = 1;
  std::vector<std::array<Vec3, 3>> triangles;
  // Triangles of one polygon all use the same counts: each triangle's edges are then
  // split alike and the shared diagonals weld, so the polygon's mesh has no cracks.
  double patches = 1, elements = 1;

  double patch_count() const {
    return is_quad ? patches_u * patches_v
                   : static_cast<double>(triangles.size()) * patches * patches;
  }
  double element_count() const {
    return is_quad ? patches_u * elements_u * patches_v * elements_v
                   : static_cast<double>(triangles.size()) * patches * patches * elements *
                         elements;
  }
};

[[noreturn]] void polygon_error(const Scene& scene, int index, const std::string& message) {
  const Polygon& p = scene.polygons[index];
  if (p.file.empty()) {
    throw InputError(scene.source, 0, "polygon " + std::to_string(index) + ": " + message);
  }
  throw InputError(p.file, p.line, message);
}

/// The plan's polygon as triangles, counter-clockwise: a quad as two (0 1 2, 0 2 3), what
/// the visibility and the contact pre-pass see.
std::vector<std::array<Vec3, 3>> plan_triangles(const PolygonPlan& plan) {
  if (!plan.is_quad) return plan.triangles;
  return {{plan.quad[0], plan.quad[1], plan.quad[2]}, {plan.quad[0], plan.quad[2], plan.quad[3]}};
}

/// Sizes a plan that holds its quad or its triangles.
void size_plan(PolygonPlan& plan, const MeshingOptions& options) {
  if (plan.is_quad) {
    const auto& c = plan.quad;
    const double len_u = std::max(length(c[1] - c[0]), length(c[2] - c[3]));
    const double len_v = std::max(length(c[3] - c[0]), length(c[2] - c[1]));
    plan.patches_u = segment_count(len_u, options.patch_size);
    plan.patches_v = segment_count(len_v, options.patch_size);
    plan.elements_u = segment_count(len_u / plan.patches_u, options.element_size);
    plan.elements_v = segment_count(len_v / plan.patches_v, options.element_size);
    return;
  }
  double longest = 0;
  for (const auto& t : plan.triangles) {
    for (int e = 0; e < 3; ++e) longest = std::max(longest, length(t[(e + 1) % 3] - t[e]));
  }
  plan.patches = segment_count(longest, options.patch_size);
  plan.elements = segment_count(longest / plan.patches, options.element_size);
}

PolygonPlan plan_polygon(const Scene& scene, int index, const MeshingOptions& options) {
  const Polygon& polygon = scene.polygons[index];
  const std::vector<Vec3>& v = polygon.vertices;
  PolygonPlan plan;
  plan.polygon = index;
  plan.normal = normalized(detail::newell_vector(v));
  plan.planar = detail::is_planar(v, plan.normal);

  if (v.size() == 4 && plan.planar && detail::is_strictly_convex(v, plan.normal)) {
    plan.is_quad = true;
    std::copy(v.begin(), v.end(), plan.quad.begin());
  } else if (v.size() == 3) {
    plan.triangles.push_back({v[0], v[1], v[2]});
  } else {
    try {
      for (const auto& t : detail::triangulate_polygon(v, plan.normal))
        plan.triangles.push_back({v[t[0]], v[t[1]], v[t[2]]});
    } catch (const detail::TriangulationError& e) {
      polygon_error(scene, index, e.what());
    }
  }
  size_plan(plan, options);
  return plan;
}

class HierarchyBuilder {
 public:
  HierarchyBuilder(const Scene& scene, Hierarchy& h)
      : scene_(scene), h_(h), surfaces_(scene.surfaces.size()) {}

  /// The contact lines of the next polygon added, and its pieces (which are hidden):
  /// its patches and elements are then cut at the lines, and the hidden parts dropped
  /// (their area counted in Hierarchy::hidden_area). Empty: meshed as it is.
  void set_contacts(const detail::ContactSplitter::Contacts* contacts) { contacts_ = contacts; }

  void add(const PolygonPlan& plan) {
    const Polygon& polygon = scene_.polygons[plan.polygon];
    polygon_ = plan.polygon;
    surface_ = polygon.surface;
    material_ = polygon.material;
    lines_.clear();
    if (contacts_) {
      for (const auto& c : contacts_->cuts) {
        const Vec3 m = cross(plan.normal, c[1] - c[0]);
        const double len = length(m);
        if (len > 0) lines_.push_back({m / len, dot(m / len, c[0]), c[0], c[1]});
      }
    }
    if (plan.is_quad) {
      add_quad(plan);
    } else {
      for (const auto& t : plan.triangles) {
        // A warped polygon's triangles each have their own plane, hence their own normal.
        normal_ = plan.planar ? plan.normal : normalized(cross(t[1] - t[0], t[2] - t[0]));
        add_triangle(t, static_cast<long>(plan.patches), static_cast<long>(plan.elements));
      }
    }
  }

  /// Moves the per-surface meshes into the flat vertex array.
  void finish() {
    std::vector<int> offset(surfaces_.size());
    for (size_t s = 0; s < surfaces_.size(); ++s) {
      offset[s] = static_cast<int>(h_.vertices.size());
      const SurfaceMesh& mesh = surfaces_[s].mesh;
      for (size_t i = 0; i < mesh.n_vertices(); ++i) {
        const SurfaceMesh::Point& p = mesh.point(SurfaceMesh::VertexHandle(static_cast<int>(i)));
        h_.vertices.push_back({p[0], p[1], p[2]});
        h_.vertex_surface.push_back(static_cast<int>(s));
      }
    }
    for (Element& e : h_.elements)
      for (int& v : e.vertices) v += offset[e.surface];
  }

 private:
  /// The lattice points of one piece, each computed and welded once: a point is shared
  /// by up to six elements, and they must all get the same vertex anyway.
  struct Lattice {
    long columns = 0;
    std::vector<Vec3> points;
    std::vector<int> ids;  // mesh vertex of each point, -1 where the lattice has none
    long at(long i, long j) const { return j * columns + i; }
  };

  void add_quad(const PolygonPlan& plan) {
    const auto& c = plan.quad;
    normal_ = plan.normal;
    const long ku = static_cast<long>(plan.elements_u), kv = static_cast<long>(plan.elements_v);
    const long nu = static_cast<long>(plan.patches_u) * ku;
    const long nv = static_cast<long>(plan.patches_v) * kv;
    Lattice& l = lattice_;
    l.columns = nu + 1;
    l.points.resize(static_cast<size_t>((nu + 1) * (nv + 1)));
    l.ids.assign(l.points.size(), -1);
    SurfaceBuilder& surface = surfaces_[surface_];
    for (long j = 0; j <= nv; ++j) {
      for (long i = 0; i <= nu; ++i) {
        Vec3 p;
        const bool outline = i == 0 || i == nu || j == 0 || j == nv;
        if (j == 0) p = edge_point(c[0], c[1], i, nu);
        else if (j == nv) p = edge_point(c[3], c[2], i, nu);
        else if (i == 0) p = edge_point(c[0], c[3], j, nv);
        else if (i == nu) p = edge_point(c[1], c[2], j, nv);
        else {
          const double s = static_cast<double>(i) / nu, t = static_cast<double>(j) / nv;
          p = c[0] * ((1 - s) * (1 - t)) + c[1] * (s * (1 - t)) + c[2] * (s * t) +
              c[3] * ((1 - s) * t);
        }
        l.points[l.at(i, j)] = p;
        l.ids[l.at(i, j)] = outline ? surface.weld(p) : surface.new_vertex(p);
      }
    }
    for (long pv = 0; pv < nv; pv += kv) {
      for (long pu = 0; pu < nu; pu += ku) {
        elements_.clear();
        for (long j = pv; j < pv + kv; ++j)
          for (long i = pu; i < pu + ku; ++i)
            elements_.push_back({{l.at(i, j), l.at(i + 1, j), l.at(i + 1, j + 1), l.at(i, j + 1)}, 4});
        emit_patch({l.points[l.at(pu, pv)], l.points[l.at(pu + ku, pv)],
                    l.points[l.at(pu + ku, pv + kv)], l.points[l.at(pu, pv + kv)]});
      }
    }
  }

  /// Barycentric lattice: point (i, j) = a + (b-a) i/n + (c-a) j/n, n = patches * elements.
  void add_triangle(const std::array<Vec3, 3>& t, long patches, long elements) {
    const Vec3 &a = t[0], &b = t[1], &c = t[2];
    const long n = patches * elements, k = elements;
    Lattice& l = lattice_;
    l.columns = n + 1;
    l.points.resize(static_cast<size_t>((n + 1) * (n + 1)));
    l.ids.assign(l.points.size(), -1);
    SurfaceBuilder& surface = surfaces_[surface_];
    for (long j = 0; j <= n; ++j) {
      for (long i = 0; i + j <= n; ++i) {
        Vec3 p;
        if (j == 0) p = edge_point(a, b, i, n);
        else if (i == 0) p = edge_point(a, c, j, n);
        else if (i + j == n) p = edge_point(b, c, j, n);
        else
          p = a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
        const bool outline = i == 0 || j == 0 || i + j == n;
        l.points[l.at(i, j)] = p;
        l.ids[l.at(i, j)] = outline ? surface.weld(p) : surface.new_vertex(p);
      }
    }
    // A patch triangle: lattice origin (oi, oj) and edge directions +-(1,0), +-(0,1).
    // The point reflection that maps an upward patch onto a downward one keeps the
    // orientation, so both are counter-clockwise.
    auto patch = [&](long oi, long oj, long d) {
      auto p = [&](long x, long y) { return l.at(oi + d * x, oj + d * y); };
      elements_.clear();
      for (long y = 0; y < k; ++y) {
        for (long x = 0; x + y < k; ++x) {
          elements_.push_back({{p(x, y), p(x + 1, y), p(x, y + 1), 0}, 3});
          if (x + y + 1 < k) elements_.push_back({{p(x + 1, y), p(x + 1, y + 1), p(x, y + 1), 0}, 3});
        }
      }
      emit_patch({l.points[p(0, 0)], l.points[p(k, 0)], l.points[p(0, k)]});
    };
    for (long pj = 0; pj < patches; ++pj) {
      for (long pi = 0; pi + pj < patches; ++pi) {
        patch(pi * k, pj * k, 1);
        if (pi + pj + 1 < patches) patch((pi + 1) * k, (pj + 1) * k, -1);
      }
    }
  }

  void begin_patch(std::vector<Vec3> corners) {
    Patch p;
    p.corners = std::move(corners);
    p.normal = normal_;
    p.first_element = static_cast<int>(h_.elements.size());
    p.polygon = polygon_;
    p.surface = surface_;
    p.material = material_;
    h_.patches.push_back(std::move(p));
    weighted_centroid_ = {};
  }

  void end_patch() {
    Patch& p = h_.patches.back();
    p.element_count = static_cast<int>(h_.elements.size()) - p.first_element;
    p.area = 0;
    for (int i = p.first_element; i < p.first_element + p.element_count; ++i)
      p.area += h_.elements[i].area;
    p.centroid = p.area > 0 ? weighted_centroid_ / p.area : p.corners[0];
  }

  /// A point of a patch or element while it is cut at contact lines: its mesh vertex
  /// when it is a lattice point, -1 for a point made by a cut (welded when added).
  struct CutPoint {
    Vec3 p;
    int id = -1;
  };
  using CutPolygon = std::vector<CutPoint>;

  // A contact segment's line in the polygon's plane, as a plane through it: unit normal m
  // in the polygon's plane, offset.
  struct CutLine {
    Vec3 m;
    double offset;
    Vec3 a, b;
  };

  // Area of the convex polygon q by the fan from its first corner, and its centroid (the
  // fan triangles' area-weighted centroids): exact for triangles and convex polygons.
  static double fan_area(const CutPolygon& q, Vec3* centroid = nullptr) {
    double area = 0;
    Vec3 moment;
    for (size_t i = 1; i + 1 < q.size(); ++i) {
      const double a = 0.5 * length(cross(q[i].p - q[0].p, q[i + 1].p - q[0].p));
      area += a;
      moment += (q[0].p + q[i].p + q[i + 1].p) * (a / 3);
    }
    if (centroid) *centroid = area > 0 ? moment / area : q.front().p;
    return area;
  }

  // Whether the segment a-b meets the inside of the convex polygon q (CCW about normal_).
  bool segment_meets(const CutLine& c, const CutPolygon& q, double eps) const {
    double t0 = 0, t1 = 1;
    const Vec3 d = c.b - c.a;
    for (size_t i = 0; i < q.size(); ++i) {
      const Vec3& p0 = q[i].p;
      const Vec3& p1 = q[(i + 1) % q.size()].p;
      const Vec3 inward = cross(normal_, p1 - p0);
      const double len = length(inward);
      if (!(len > 0)) continue;
      const double s0 = dot(inward, c.a - p0) / len, ds = dot(inward, d) / len;
      // Inside: s > eps.
      if (std::abs(ds) < 1e-300) {
        if (!(s0 > eps)) return false;
        continue;
      }
      const double t = (eps - s0) / ds;
      if (ds > 0) t0 = std::max(t0, t);
      else t1 = std::min(t1, t);
      if (!(t0 < t1)) return false;
    }
    return t1 - t0 > 0;
  }

  // q cut by the line c into its parts either side (q itself when the line misses its
  // inside). Points made on an edge are computed from the edge's ends in a canonical
  // order, so the two elements that share the edge make the same point.
  void cut(const CutPolygon& q, const CutLine& c, double eps, std::vector<CutPolygon>& out) const {
    std::vector<double> s(q.size());
    bool pos = false, neg = false;
    for (size_t i = 0; i < q.size(); ++i) {
      s[i] = dot(c.m, q[i].p) - c.offset;
      pos |= s[i] > eps;
      neg |= s[i] < -eps;
    }
    if (!(pos && neg) || q.size() + 2 > static_cast<size_t>(kMaxPieceCorners)) {
      out.push_back(q);
      return;
    }
    CutPolygon side[2];
    for (size_t i = 0; i < q.size(); ++i) {
      const size_t j = (i + 1) % q.size();
      const int si = s[i] > eps ? 1 : (s[i] < -eps ? -1 : 0);
      const int sj = s[j] > eps ? 1 : (s[j] < -eps ? -1 : 0);
      if (si >= 0) side[0].push_back(q[i]);
      if (si <= 0) side[1].push_back(q[i]);
      if (si * sj < 0) {
        const bool flip = lexicographic_less(q[j].p, q[i].p);
        const CutPoint& u = flip ? q[j] : q[i];
        const CutPoint& w = flip ? q[i] : q[j];
        const double su = flip ? s[j] : s[i], sw = flip ? s[i] : s[j];
        const CutPoint x{u.p + (w.p - u.p) * (su / (su - sw)), -1};
        side[0].push_back(x);
        side[1].push_back(x);
      }
    }
    for (auto& part : side)
      if (part.size() >= 3) out.push_back(std::move(part));
  }

  // Whether the point of the current polygon lies in one of its hidden pieces.
  bool hidden_at(const Vec3& x) const {
    for (const detail::Piece& piece : contacts_->pieces)
      for (const auto& t : piece.triangles) {
        bool in = true;
        for (int k = 0; k < 3 && in; ++k) in = dot(normal_, cross(t[(k + 1) % 3] - t[k], x - t[k])) >= 0;
        if (in) return piece.hidden;
      }
    return false;
  }

  static bool inside(const CutPolygon& q, const Vec3& x, const Vec3& n) {
    for (size_t k = 0; k < q.size(); ++k)
      if (dot(n, cross(q[(k + 1) % q.size()].p - q[k].p, x - q[k].p)) < 0) return false;
    return true;
  }

  /// A patch with outline `corners` and the elements listed in elements_ (lattice points,
  /// counter-clockwise): as they are, or, for a polygon with contacts, cut at the contact
  /// lines that meet the patch, each part a patch of the element parts inside it, the
  /// hidden parts dropped.
  void emit_patch(std::vector<Vec3> corners) {
    if (!contacts_) {
      begin_patch(std::move(corners));
      for (const auto& e : elements_) add_element(e.first, e.second);
      end_patch();
      return;
    }
    CutPolygon patch;
    for (const Vec3& c : corners) patch.push_back({c, -1});
    double size = 0;
    for (const Vec3& c : corners) size = std::max(size, length(c - corners[0]));
    const double eps = 1e-9 * size;
    const double tiny = 1e-12 * size * size;
    // The patch cut line by line, each line cutting only the parts its segment meets (a
    // footprint inside a patch makes 4 parts around it, not the 8 of its full lines), and
    // every element part cut by a line exactly when the patch part it lies in is: the
    // element parts then nest in the patch parts.
    std::vector<CutPolygon> parts{patch}, next;
    std::vector<std::vector<CutPolygon>> element_parts;
    for (const auto& e : elements_) {
      CutPolygon q;
      for (int i = 0; i < e.second; ++i) q.push_back({lattice_.points[e.first[i]], lattice_.ids[e.first[i]]});
      element_parts.push_back({std::move(q)});
    }
    std::vector<CutPolygon> enext;
    // Only the lines whose segment's box meets the patch's: a polygon with many contacts
    // (a floor under n^2 boxes, 4 n^2 segments) would otherwise test every segment against
    // every patch's parts.
    Vec3 lo = corners[0], hi = corners[0];
    for (const Vec3& c : corners) {
      lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)};
      hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
    }
    auto near_patch = [&](const CutLine& l) {
      return std::min(l.a.x, l.b.x) <= hi.x + eps && std::max(l.a.x, l.b.x) >= lo.x - eps &&
             std::min(l.a.y, l.b.y) <= hi.y + eps && std::max(l.a.y, l.b.y) >= lo.y - eps &&
             std::min(l.a.z, l.b.z) <= hi.z + eps && std::max(l.a.z, l.b.z) >= lo.z - eps;
    };
    for (const CutLine& line : lines_) {
      if (!near_patch(line)) continue;
      next.clear();
      std::vector<bool> was_cut;
      for (const CutPolygon& part : parts) {
        const bool meets = segment_meets(line, part, eps);
        was_cut.push_back(meets);
        if (meets) cut(part, line, eps, next);
        else next.push_back(part);
      }
      bool any = false;
      for (bool c : was_cut) any = any || c;
      if (!any) continue;
      for (auto& eps_list : element_parts) {
        enext.clear();
        for (const CutPolygon& ep : eps_list) {
          Vec3 c;
          fan_area(ep, &c);
          bool cut_here = false;
          for (size_t k = 0; k < parts.size() && !cut_here; ++k)
            if (was_cut[k] && inside(parts[k], c, normal_)) cut_here = true;
          if (cut_here) cut(ep, line, eps, enext);
          else enext.push_back(ep);
        }
        eps_list.swap(enext);
      }
      parts.swap(next);
    }
    for (const CutPolygon& part : parts) {
      Vec3 c;
      const double area = fan_area(part, &c);
      if (!(area > tiny)) continue;
      if (hidden_at(c)) {
        h_.hidden_area[static_cast<size_t>(surface_)] += area;
        ++h_.hidden_pieces;
        continue;
      }
      std::vector<Vec3> pc;
      for (const CutPoint& x : part) pc.push_back(x.p);
      begin_patch(std::move(pc));
      for (const auto& eps_list : element_parts)
        for (const CutPolygon& ep : eps_list) {
          Vec3 ec;
          if (fan_area(ep, &ec) > tiny && inside(part, ec, normal_)) add_element(ep);
        }
      end_patch();
      if (h_.patches.back().element_count == 0) h_.patches.pop_back();
    }
  }

  /// An element on lattice points `at` (counter-clockwise, `count` of them).
  void add_element(const std::array<long, 4>& at, int count) {
    CutPolygon q;
    for (int i = 0; i < count; ++i) q.push_back({lattice_.points[at[i]], lattice_.ids[at[i]]});
    add_element(q);
  }

  /// An element on the points of q (counter-clockwise); points made by a cut are welded.
  void add_element(const CutPolygon& q) {
    const int count = static_cast<int>(q.size());
    std::array<Vec3, kMaxPieceCorners> corners;
    std::array<int, kMaxPieceCorners> ids;
    for (int i = 0; i < count; ++i) {
      corners[i] = q[i].p;
      ids[i] = q[i].id >= 0 ? q[i].id : surfaces_[surface_].weld(q[i].p);
    }
    Element e;
    e.vertices = surfaces_[surface_].add_face(ids.data(), corners.data(), count);
    e.normal = normal_;
    e.area = fan_area(q, &e.centroid);
    e.patch = static_cast<int>(h_.patches.size()) - 1;
    e.polygon = polygon_;
    e.surface = surface_;
    e.material = material_;
    weighted_centroid_ += e.centroid * e.area;
    h_.elements.push_back(std::move(e));
  }

  const Scene& scene_;
  Hierarchy& h_;
  std::vector<SurfaceBuilder> surfaces_;
  Lattice lattice_;  // reused from piece to piece
  std::vector<std::pair<std::array<long, 4>, int>> elements_;  // of the patch being made
  const detail::ContactSplitter::Contacts* contacts_ = nullptr;
  std::vector<CutLine> lines_;  // contacts_' segments as lines
  int polygon_ = 0, surface_ = 0, material_ = 0;
  Vec3 normal_;
  Vec3 weighted_centroid_;
};

}  // namespace

MeshingOptions resolve_options(const Scene& scene, MeshingOptions options) {
  // NaN and infinity count as "not given", like zero: they cannot size anything.
  auto usable = [](double v) { return v > 0 && std::isfinite(v); };
  if (!usable(options.patch_size)) {
    if (scene.settings.patch_size && usable(*scene.settings.patch_size)) {
      options.patch_size = *scene.settings.patch_size;
    } else {
      std::vector<Vec3> all;
      for (const Polygon& p : scene.polygons)
        for (const Vec3& v : p.vertices)
          if (is_finite(v)) all.push_back(v);
      const double diagonal = detail::bbox_diagonal(all);
      // A scene with no extent still needs a size; any positive one will do.
      options.patch_size = diagonal > 0 && std::isfinite(diagonal) ? diagonal / 10 : 1.0;
    }
  }
  if (!usable(options.element_size)) {
    options.element_size = scene.settings.element_size && usable(*scene.settings.element_size)
                               ? *scene.settings.element_size
                               : options.patch_size / 4;
  }
  // A patch is made of whole elements, so an element cannot be larger than its patch.
  options.element_size = std::min(options.element_size, options.patch_size);
  return options;
}

Hierarchy build_hierarchy(const Scene& scene, const MeshingOptions& options) {
  Hierarchy h;
  h.options = resolve_options(scene, options);

  // Each polygon's plan; its patches and elements are cut at the lines where other
  // polygons touch or cross it (contacts.h), and its hidden parts dropped.
  std::vector<PolygonPlan> plans;
  plans.reserve(scene.polygons.size());
  h.hidden_area.assign(scene.surfaces.size(), 0.0);
  double total = 0, total_patches = 0;
  for (int i = 0; i < static_cast<int>(scene.polygons.size()); ++i) {
    const Polygon& p = scene.polygons[i];
    if (p.surface < 0 || p.surface >= static_cast<int>(scene.surfaces.size()))
      polygon_error(scene, i, "surface index " + std::to_string(p.surface) + " is out of range");
    if (p.material < 0 || p.material >= static_cast<int>(scene.materials.size()))
      polygon_error(scene, i, "material index " + std::to_string(p.material) + " is out of range");
    for (const Vec3& v : p.vertices)
      if (!is_finite(v)) polygon_error(scene, i, "vertex coordinate is not finite");
    // Zero-area polygons (only a hand-built scene has them: the loaders drop them)
    // have no elements to light; they are left out rather than made into NaN normals.
    if (detail::is_degenerate(p.vertices)) continue;
    plans.push_back(plan_polygon(scene, i, h.options));
  }
  std::vector<detail::PolygonShape> shapes;
  if (options.split_at_contacts) {
    shapes.resize(scene.polygons.size());
    for (const PolygonPlan& plan : plans)
      shapes[static_cast<size_t>(plan.polygon)] = {true, plan.normal, plan.planar, plan_triangles(plan)};
  }
  const detail::ContactSplitter splitter(scene, shapes);
  std::vector<detail::ContactSplitter::Contacts> contacts;
  contacts.reserve(plans.size());
  for (const PolygonPlan& plan : plans) contacts.push_back(splitter.split(plan.polygon));
  for (const PolygonPlan& plan : plans) {
    total += plan.element_count();
    total_patches += plan.patch_count();
  }
  if (total > kMaxElements) {
    throw InputError(scene.source, 0,
                     "meshing with element_size " + std::to_string(h.options.element_size) +
                         " would make about " + std::to_string(static_cast<long long>(total)) +
                         " elements (more than " +
                         std::to_string(static_cast<long long>(kMaxElements)) +
                         "): use a larger element_size");
  }

  h.elements.reserve(static_cast<size_t>(total));
  h.patches.reserve(static_cast<size_t>(total_patches));
  QuietOpenMeshErrors quiet;
  HierarchyBuilder builder(scene, h);
  for (size_t k = 0; k < plans.size(); ++k) {
    builder.set_contacts(contacts[k].pieces.empty() ? nullptr : &contacts[k]);
    builder.add(plans[k]);
  }
  builder.set_contacts(nullptr);
  for (const PolygonPlan& plan : plans)
    for (const auto& t : plan_triangles(plan)) {
      h.triangle_vertices.insert(h.triangle_vertices.end(), {t[0], t[1], t[2]});
      h.triangle_polygon.push_back(plan.polygon);
    }
  builder.finish();
  return h;
}

Hierarchy build_input_triangulation(const Scene& scene) {
  MeshingOptions o;
  o.patch_size = o.element_size = 1e300;
  o.split_at_contacts = false;
  return build_hierarchy(scene, o);
}

}  // namespace rad::meshing
