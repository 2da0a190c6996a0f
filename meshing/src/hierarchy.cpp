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

#include "polygon_geometry.h"
#include "rad/meshing/input_error.h"
#include "triangulate.h"

namespace rad::meshing {
namespace {

// Double points: the welded positions must survive the round trip through the mesh.
using SurfaceMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMesh::DefaultTraitsDouble>;

/// Far more than a radiosity solve can use, and small enough that every index fits an int.
constexpr double kMaxElements = 1e8;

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
    std::array<SurfaceMesh::VertexHandle, 4> handles;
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
    const auto& c = plan.quad;
    const double len_u = std::max(length(c[1] - c[0]), length(c[2] - c[3]));
    const double len_v = std::max(length(c[3] - c[0]), length(c[2] - c[1]));
    plan.patches_u = segment_count(len_u, options.patch_size);
    plan.patches_v = segment_count(len_v, options.patch_size);
    plan.elements_u = segment_count(len_u / plan.patches_u, options.element_size);
    plan.elements_v = segment_count(len_v / plan.patches_v, options.element_size);
    return plan;
  }

  if (v.size() == 3) {
    plan.triangles.push_back({v[0], v[1], v[2]});
  } else {
    try {
      for (const auto& t : detail::triangulate_polygon(v, plan.normal))
        plan.triangles.push_back({v[t[0]], v[t[1]], v[t[2]]});
    } catch (const detail::TriangulationError& e) {
      polygon_error(scene, index, e.what());
    }
  }
  double longest = 0;
  for (const auto& t : plan.triangles) {
    for (int e = 0; e < 3; ++e) longest = std::max(longest, length(t[(e + 1) % 3] - t[e]));
  }
  plan.patches = segment_count(longest, options.patch_size);
  plan.elements = segment_count(longest / plan.patches, options.element_size);
  return plan;
}

class HierarchyBuilder {
 public:
  HierarchyBuilder(const Scene& scene, Hierarchy& h)
      : scene_(scene), h_(h), surfaces_(scene.surfaces.size()) {}

  void add(const PolygonPlan& plan) {
    const Polygon& polygon = scene_.polygons[plan.polygon];
    polygon_ = plan.polygon;
    surface_ = polygon.surface;
    material_ = polygon.material;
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
        begin_patch({l.points[l.at(pu, pv)], l.points[l.at(pu + ku, pv)],
                     l.points[l.at(pu + ku, pv + kv)], l.points[l.at(pu, pv + kv)]});
        for (long j = pv; j < pv + kv; ++j)
          for (long i = pu; i < pu + ku; ++i)
            add_element({l.at(i, j), l.at(i + 1, j), l.at(i + 1, j + 1), l.at(i, j + 1)}, 4);
        end_patch();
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
      begin_patch({l.points[p(0, 0)], l.points[p(k, 0)], l.points[p(0, k)]});
      for (long y = 0; y < k; ++y) {
        for (long x = 0; x + y < k; ++x) {
          add_element({p(x, y), p(x + 1, y), p(x, y + 1)}, 3);
          if (x + y + 1 < k) add_element({p(x + 1, y), p(x + 1, y + 1), p(x, y + 1)}, 3);
        }
      }
      end_patch();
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

  /// An element on lattice points `at` (counter-clockwise, `count` of them).
  void add_element(const std::array<long, 4>& at, int count) {
    std::array<Vec3, 4> corners;
    std::array<int, 4> ids;
    for (int i = 0; i < count; ++i) {
      corners[i] = lattice_.points[at[i]];
      ids[i] = lattice_.ids[at[i]];
    }
    Element e;
    e.vertices = surfaces_[surface_].add_face(ids.data(), corners.data(), count);
    e.normal = normal_;
    // Fan from the first corner: exact for triangles, and for a convex quad the two
    // triangles' area-weighted centroids give the quad's centroid.
    Vec3 moment;
    for (int i = 1; i + 1 < count; ++i) {
      const double a = 0.5 * length(cross(corners[i] - corners[0], corners[i + 1] - corners[0]));
      e.area += a;
      moment += (corners[0] + corners[i] + corners[i + 1]) * (a / 3);
    }
    e.centroid = e.area > 0 ? moment / e.area : corners[0];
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

  std::vector<PolygonPlan> plans;
  plans.reserve(scene.polygons.size());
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
    total += plans.back().element_count();
    total_patches += plans.back().patch_count();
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
  for (const PolygonPlan& plan : plans) {
    builder.add(plan);
    auto add_triangle = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
      h.triangle_vertices.insert(h.triangle_vertices.end(), {a, b, c});
      h.triangle_polygon.push_back(plan.polygon);
    };
    if (plan.is_quad) {
      add_triangle(plan.quad[0], plan.quad[1], plan.quad[2]);
      add_triangle(plan.quad[0], plan.quad[2], plan.quad[3]);
    } else {
      for (const auto& t : plan.triangles) add_triangle(t[0], t[1], t[2]);
    }
  }
  builder.finish();
  return h;
}

Hierarchy build_input_triangulation(const Scene& scene) {
  MeshingOptions o;
  o.patch_size = o.element_size = 1e300;
  return build_hierarchy(scene, o);
}

}  // namespace rad::meshing
