#include "display_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace rad::io::detail {
namespace {

/// Points closer than this (times the scene's diagonal) are one point; a point this close
/// to a cell's edge lies on it. Lattice points, contact points and the corners shared by
/// OBJ groups agree to ~1e-15 of the scene; 1e-7 also forgives files written with 7-8
/// significant digits while moving nothing anyone can see.
constexpr double kWeldTolerance = 1e-7;

struct GridKey {
  std::int64_t x, y, z;
  bool operator==(const GridKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct GridKeyHash {
  std::size_t operator()(const GridKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// A uniform hash grid of point ids.
class Grid {
 public:
  Grid(Vec3 origin, double cell) : origin_(origin), inv_(1 / cell) {}
  GridKey key(const Vec3& p) const {
    auto f = [&](double v) {
      const double c = std::floor(v * inv_);
      return static_cast<std::int64_t>(std::clamp(c, -4e18, 4e18));
    };
    return {f(p.x - origin_.x), f(p.y - origin_.y), f(p.z - origin_.z)};
  }
  void insert(const Vec3& p, int id) { cells_[key(p)].push_back(id); }
  /// How many grid cells the box lo..hi touches.
  double cells_in(const Vec3& lo, const Vec3& hi) const {
    const GridKey a = key(lo), b = key(hi);
    return static_cast<double>(b.x - a.x + 1) * static_cast<double>(b.y - a.y + 1) * static_cast<double>(b.z - a.z + 1);
  }
  /// Calls fn(id) for every id in the grid cells the box lo..hi touches.
  template <class Fn>
  void in_box(const Vec3& lo, const Vec3& hi, Fn&& fn) const {
    const GridKey a = key(lo), b = key(hi);
    for (std::int64_t x = a.x; x <= b.x; ++x)
      for (std::int64_t y = a.y; y <= b.y; ++y)
        for (std::int64_t z = a.z; z <= b.z; ++z) {
          const auto it = cells_.find({x, y, z});
          if (it == cells_.end()) continue;
          for (int id : it->second) fn(id);
        }
  }
  /// Calls fn(id) for every id in the 27 cells round p's cell.
  template <class Fn>
  void around(const Vec3& p, Fn&& fn) const {
    const GridKey k = key(p);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == cells_.end()) continue;
          for (int id : it->second) fn(id);
        }
  }

 private:
  Vec3 origin_;
  double inv_;
  std::unordered_map<GridKey, std::vector<int>, GridKeyHash> cells_;
};

/// One corner of one cell after the T-junctions are resolved.
struct Corner {
  int cell = 0;
  int slot = 0;       ///< position in the cell's new outline
  int point = -1;     ///< the input point, or -1 for an inserted corner
  int from = 0, to = 0;  ///< inserted: the slots of the edge's ends
  double t = 0;          ///< inserted: where along that edge
};

/// Whether a, b, c turn (not collinear): |(b-a) x (c-a)| above 1e-9 of |b-a| |c-a|.
bool turns(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, v = c - a;
  return length(cross(u, v)) > 1e-9 * length(u) * length(v);
}

bool fan_is_proper(const std::vector<Vec3>& points, const std::vector<int>& cell, std::size_t apex) {
  const std::size_t n = cell.size();
  const Vec3& o = points[static_cast<std::size_t>(cell[apex])];
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (!turns(o, points[static_cast<std::size_t>(cell[(apex + k) % n])],
               points[static_cast<std::size_t>(cell[(apex + k + 1) % n])]))
      return false;
  return true;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

DisplayMesh conforming_display_mesh(const std::vector<Vec3>& points, const std::vector<int>& vertex_surface,
                                    const std::vector<DisplayCell>& cells) {
  const std::size_t n_points = points.size();
  DisplayMesh out;
  out.points = points;

  // The scene's size, over the points the cells use.
  std::vector<char> used(n_points, 0);
  for (const DisplayCell& c : cells)
    for (int v : c.vertices) used[static_cast<std::size_t>(v)] = 1;
  Vec3 lo{}, hi{};
  bool any = false;
  double edge_sum = 0;
  std::size_t edge_count = 0;
  for (std::size_t v = 0; v < n_points; ++v) {
    if (!used[v]) continue;
    const Vec3& p = points[v];
    if (!any) lo = hi = p;
    any = true;
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  for (const DisplayCell& c : cells)
    for (std::size_t i = 0; i < c.vertices.size(); ++i) {
      edge_sum += length(points[static_cast<std::size_t>(c.vertices[(i + 1) % c.vertices.size()])] -
                         points[static_cast<std::size_t>(c.vertices[i])]);
      ++edge_count;
    }
  const double tol = kWeldTolerance * length(hi - lo);

  // 1. Weld: every used point joins the first cluster whose representative is within tol.
  std::vector<int> cluster_of(n_points, -1);
  std::vector<Vec3> cluster_pos;
  if (any && tol > 0) {
    Grid weld(lo, 2 * tol);
    for (std::size_t v = 0; v < n_points; ++v) {
      if (!used[v]) continue;
      int found = -1;
      const Vec3 r{tol, tol, tol};
      weld.in_box(points[v] - r, points[v] + r, [&](int c) {
        if (found < 0 && length(cluster_pos[static_cast<std::size_t>(c)] - points[v]) <= tol) found = c;
      });
      if (found < 0) {
        found = static_cast<int>(cluster_pos.size());
        cluster_pos.push_back(points[v]);
        weld.insert(points[v], found);
      }
      cluster_of[v] = found;
      out.points[v] = cluster_pos[static_cast<std::size_t>(found)];
    }
  } else {
    for (std::size_t v = 0; v < n_points; ++v) {
      if (!used[v]) continue;
      cluster_of[v] = static_cast<int>(cluster_pos.size());
      cluster_pos.push_back(points[v]);
    }
  }
  const std::size_t n_clusters = cluster_pos.size();

  // 2. T-junctions: clusters lying inside an edge are inserted into it, in order.
  std::vector<std::vector<int>> corner_cluster(cells.size());  // per cell, per slot
  std::vector<Corner> corners;
  {
    const double mean_edge = edge_count ? edge_sum / static_cast<double>(edge_count) : 1;
    const double h = std::max(2 * mean_edge, 1e3 * tol);
    Grid grid(lo, h > 0 ? h : 1);
    for (std::size_t c = 0; c < n_clusters; ++c) grid.insert(cluster_pos[c], static_cast<int>(c));
    std::vector<std::uint32_t> stamp(n_clusters, 0);
    std::uint32_t edge_id = 0;
    std::vector<std::pair<double, int>> on_edge;
    for (std::size_t ci = 0; ci < cells.size(); ++ci) {
      const DisplayCell& cell = cells[ci];
      const std::size_t n = cell.vertices.size();
      std::vector<int>& slots = corner_cluster[ci];
      for (std::size_t i = 0; i < n; ++i) {
        const int va = cell.vertices[i], vb = cell.vertices[(i + 1) % n];
        const int ca = cluster_of[static_cast<std::size_t>(va)], cb = cluster_of[static_cast<std::size_t>(vb)];
        const int from = static_cast<int>(slots.size());
        slots.push_back(ca);
        corners.push_back({static_cast<int>(ci), from, va, 0, 0, 0});
        const Vec3 pa = cluster_pos[static_cast<std::size_t>(ca)], d = cluster_pos[static_cast<std::size_t>(cb)] - pa;
        const double len = length(d);
        if (ca == cb || len <= 2 * tol || tol <= 0) continue;
        ++edge_id;
        on_edge.clear();
        auto test = [&](int k) {
          if (stamp[static_cast<std::size_t>(k)] == edge_id) return;
          stamp[static_cast<std::size_t>(k)] = edge_id;
          if (k == ca || k == cb) return;
          const Vec3 q = cluster_pos[static_cast<std::size_t>(k)] - pa;
          const double t = dot(q, d) / (len * len);
          if (t * len <= tol || (1 - t) * len <= tol) return;
          if (length(q - d * t) > tol) return;
          on_edge.emplace_back(t, k);
        };
        // The grid cells of the edge's box (a short edge: a few), or, for a long edge
        // across many, the cells round points every h along it.
        const Vec3 pb = pa + d, r{tol, tol, tol};
        const Vec3 box_lo = Vec3{std::min(pa.x, pb.x), std::min(pa.y, pb.y), std::min(pa.z, pb.z)} - r;
        const Vec3 box_hi = Vec3{std::max(pa.x, pb.x), std::max(pa.y, pb.y), std::max(pa.z, pb.z)} + r;
        if (grid.cells_in(box_lo, box_hi) <= 27) {
          grid.in_box(box_lo, box_hi, test);
        } else {
          const int samples = std::max(1, static_cast<int>(std::ceil(len / h)));
          for (int s = 0; s <= samples; ++s) grid.around(pa + d * (static_cast<double>(s) / samples), test);
        }
        std::sort(on_edge.begin(), on_edge.end());
        // The edge's far end is the next original corner: the slot after the inserted
        // ones, or slot 0 after the last edge.
        const int to = i + 1 < n ? from + 1 + static_cast<int>(on_edge.size()) : 0;
        for (const auto& [t, k] : on_edge) {
          const int slot = static_cast<int>(slots.size());
          slots.push_back(k);
          corners.push_back({static_cast<int>(ci), slot, -1, from, to, t});
          ++out.inserted_corners;
        }
      }
    }
  }

  // 3. Shading classes round every cluster.
  std::vector<std::vector<int>> at_cluster(n_clusters);
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const Corner& c = corners[k];
    at_cluster[static_cast<std::size_t>(corner_cluster[static_cast<std::size_t>(c.cell)][static_cast<std::size_t>(c.slot)])]
        .push_back(static_cast<int>(k));
  }
  const double crease_cos = std::cos(kCreaseAngleDeg * 3.14159265358979323846 / 180);
  auto same_class = [&](const DisplayCell& a, const DisplayCell& b) {
    if (a.material != b.material) return false;
    const double c = dot(a.normal, b.normal);
    return a.surface == b.surface ? c >= crease_cos : c > 1 - 1e-9;
  };

  // The angle of a cell's outline at one corner (0 for a repeated point).
  auto corner_angle = [&](const Corner& c) {
    const std::vector<int>& slots = corner_cluster[static_cast<std::size_t>(c.cell)];
    const std::size_t n = slots.size(), i = static_cast<std::size_t>(c.slot);
    const Vec3& p = cluster_pos[static_cast<std::size_t>(slots[i])];
    const Vec3 u = cluster_pos[static_cast<std::size_t>(slots[(i + n - 1) % n])] - p;
    const Vec3 v = cluster_pos[static_cast<std::size_t>(slots[(i + 1) % n])] - p;
    return std::atan2(length(cross(u, v)), dot(u, v));
  };
  // Corners are stored cell by cell in slot order.
  std::vector<std::size_t> first_corner(cells.size() + 1, 0);
  for (std::size_t ci = 0; ci < cells.size(); ++ci) first_corner[ci + 1] = first_corner[ci] + corner_cluster[ci].size();

  // Classes round every cluster; inside a class, one *side* per surface. A side's own
  // value at the point is its own reconstruction there: the angle-weighted mean of its
  // cells round the point where it has a corner of its own, or, where it only passes
  // through (an inserted corner), the linear interpolation along its edge of its own
  // values at the edge's ends. The class's value is the angle-weighted mean of its
  // sides' own values: on a seam, the mean of the two surfaces' reconstructions, which
  // changes smoothly along the seam however close the two lattices' points come.
  struct Side {
    int surface = 0;
    std::vector<int> corners;
    bool has_original = false;
    Rgb own;
    double angle = 0;
  };
  struct Class {
    std::size_t cluster = 0;
    std::vector<int> corners;
    std::vector<Side> sides;
    bool has_original = false;
  };
  std::vector<Class> classes;
  std::vector<int> parent;
  for (std::size_t cl = 0; cl < n_clusters; ++cl) {
    const std::vector<int>& here = at_cluster[cl];
    const int m = static_cast<int>(here.size());
    parent.resize(static_cast<std::size_t>(m));
    std::iota(parent.begin(), parent.end(), 0);
    for (int a = 0; a < m; ++a)
      for (int b = a + 1; b < m; ++b) {
        const Corner &ca = corners[static_cast<std::size_t>(here[static_cast<std::size_t>(a)])],
                     &cb = corners[static_cast<std::size_t>(here[static_cast<std::size_t>(b)])];
        if (same_class(cells[static_cast<std::size_t>(ca.cell)], cells[static_cast<std::size_t>(cb.cell)]))
          parent[static_cast<std::size_t>(find_root(parent, a))] = find_root(parent, b);
      }
    const std::size_t begin = classes.size();
    std::vector<int> class_of_root(static_cast<std::size_t>(m), -1);
    for (int a = 0; a < m; ++a) {
      const int r = find_root(parent, a);
      if (class_of_root[static_cast<std::size_t>(r)] < 0) {
        class_of_root[static_cast<std::size_t>(r)] = static_cast<int>(classes.size() - begin);
        classes.emplace_back();
        classes.back().cluster = cl;
      }
      classes[begin + static_cast<std::size_t>(class_of_root[static_cast<std::size_t>(r)])].corners.push_back(
          here[static_cast<std::size_t>(a)]);
    }
    // A class holding a corner its point's own surface made goes first, so that it keeps
    // the input point's index.
    auto owns = [&](const Class& cls) {
      for (int k : cls.corners) {
        const Corner& c = corners[static_cast<std::size_t>(k)];
        if (c.point >= 0 && !vertex_surface.empty() &&
            vertex_surface[static_cast<std::size_t>(c.point)] == cells[static_cast<std::size_t>(c.cell)].surface)
          return true;
      }
      return false;
    };
    std::stable_partition(classes.begin() + static_cast<std::ptrdiff_t>(begin), classes.end(), owns);
  }
  // Each corner's angle, once (the sides' weights and their means both use it).
  std::vector<double> angle(corners.size());
  for (std::size_t k = 0; k < corners.size(); ++k) angle[k] = corner_angle(corners[k]);
  for (Class& cls : classes) {
    for (int k : cls.corners) {
      const Corner& c = corners[static_cast<std::size_t>(k)];
      const int surface = cells[static_cast<std::size_t>(c.cell)].surface;
      Side* side = nullptr;
      for (Side& sd : cls.sides)
        if (sd.surface == surface) side = &sd;
      if (side == nullptr) {
        side = &cls.sides.emplace_back();
        side->surface = surface;
      }
      side->corners.push_back(k);
      side->has_original = side->has_original || c.point >= 0;
      side->angle += angle[static_cast<std::size_t>(k)];
      cls.has_original = cls.has_original || c.point >= 0;
    }
  }

  std::vector<Rgb> own_at(corners.size());  // the own value of the side each corner is in
  auto mean_by_angle = [&](const std::vector<int>& ks) {
    Rgb sum{};
    double w = 0;
    for (int k : ks) {
      const Corner& c = corners[static_cast<std::size_t>(k)];
      const double a = angle[static_cast<std::size_t>(k)];
      sum += cells[static_cast<std::size_t>(c.cell)].value * a;
      w += a;
    }
    if (w > 0) return sum / w;
    sum = Rgb{};  // only repeated points here: the plain mean
    for (int k : ks) sum += cells[static_cast<std::size_t>(corners[static_cast<std::size_t>(k)].cell)].value;
    return sum / static_cast<double>(ks.size());
  };
  // Sides with corners of their own first; then those only passing through, from the
  // former at their edges' ends (an edge's ends are its cell's own corners).
  for (Class& cls : classes)
    for (Side& sd : cls.sides) {
      if (!sd.has_original) continue;
      sd.own = mean_by_angle(sd.corners);
      for (int k : sd.corners) own_at[static_cast<std::size_t>(k)] = sd.own;
    }
  for (Class& cls : classes)
    for (Side& sd : cls.sides) {
      if (sd.has_original) continue;
      Rgb sum{};
      for (int k : sd.corners) {
        const Corner& c = corners[static_cast<std::size_t>(k)];
        const std::size_t f = first_corner[static_cast<std::size_t>(c.cell)];
        sum += own_at[f + static_cast<std::size_t>(c.from)] * (1 - c.t) + own_at[f + static_cast<std::size_t>(c.to)] * c.t;
      }
      sd.own = sum / static_cast<double>(sd.corners.size());
    }

  std::vector<std::vector<int>> new_cells(cells.size());
  for (std::size_t ci = 0; ci < cells.size(); ++ci) new_cells[ci].assign(corner_cluster[ci].size(), -1);
  out.point_value.assign(n_points, Rgb{});
  std::vector<char> claimed(n_points, 0);  // 1 once a class has taken the input point's index
  for (const Class& cls : classes) {
    Rgb sum{};
    double w = 0;
    for (const Side& sd : cls.sides) {
      sum += sd.own * sd.angle;
      w += sd.angle;
    }
    if (!(w > 0)) {
      sum = Rgb{};
      for (const Side& sd : cls.sides) sum += sd.own;
      w = static_cast<double>(cls.sides.size());
    }
    const Rgb value = sum / w;
    if (!cls.has_original) {
      // Inserted corners only: a point of their own.
      const int id = static_cast<int>(out.points.size());
      out.points.push_back(cluster_pos[cls.cluster]);
      out.point_value.push_back(value);
      for (int k : cls.corners) {
        const Corner& c = corners[static_cast<std::size_t>(k)];
        new_cells[static_cast<std::size_t>(c.cell)][static_cast<std::size_t>(c.slot)] = id;
      }
      continue;
    }
    // Every input point of the class keeps its index (or, taken by another class, gets a
    // copy); inserted corners use the first of them.
    int shared = -1;
    std::vector<std::pair<int, int>> copies;  // input point -> its index for this class
    for (int k : cls.corners) {
      const Corner& c = corners[static_cast<std::size_t>(k)];
      if (c.point < 0) continue;
      int id = -1;
      for (const auto& [from, to] : copies)
        if (from == c.point) id = to;
      if (id < 0) {
        if (!claimed[static_cast<std::size_t>(c.point)]) {
          claimed[static_cast<std::size_t>(c.point)] = 1;
          id = c.point;
          out.point_value[static_cast<std::size_t>(id)] = value;
        } else {
          id = static_cast<int>(out.points.size());
          out.points.push_back(cluster_pos[cls.cluster]);
          out.point_value.push_back(value);
        }
        copies.emplace_back(c.point, id);
      }
      new_cells[static_cast<std::size_t>(c.cell)][static_cast<std::size_t>(c.slot)] = id;
      if (shared < 0) shared = id;
    }
    for (int k : cls.corners) {
      const Corner& c = corners[static_cast<std::size_t>(k)];
      if (c.point < 0) new_cells[static_cast<std::size_t>(c.cell)][static_cast<std::size_t>(c.slot)] = shared;
    }
  }
  // Where a cell gained corners, start its outline at a corner whose fan draws every
  // corner (when one exists), so that tools drawing polygons as fans (ParaView, PLY
  // readers) show it without a seam too.
  for (std::vector<int>& c : new_cells) {
    if (c.size() <= 3 || fan_is_proper(out.points, c, 0)) continue;
    for (std::size_t apex = 1; apex < c.size(); ++apex)
      if (fan_is_proper(out.points, c, apex)) {
        std::rotate(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(apex), c.end());
        break;
      }
  }
  out.cells = std::move(new_cells);
  return out;
}

std::vector<std::array<int, 3>> display_triangles(const std::vector<Vec3>& points, const std::vector<int>& cell) {
  std::vector<std::array<int, 3>> tris;
  const std::size_t n = cell.size();
  if (n < 3) return tris;
  if (fan_is_proper(points, cell, 0)) {
    for (std::size_t k = 1; k + 1 < n; ++k) tris.push_back({cell[0], cell[k], cell[k + 1]});
    return tris;
  }
  // Clip ears at corners where the outline turns; the collinear (inserted) corners stay
  // until a neighbour is clipped and they turn. A convex outline stays convex.
  std::vector<int> left = cell;
  while (left.size() >= 3) {
    const std::size_t m = left.size();
    bool clipped = false;
    for (std::size_t i = 0; i < m; ++i) {
      const int a = left[(i + m - 1) % m], b = left[i], c = left[(i + 1) % m];
      if (!turns(points[static_cast<std::size_t>(a)], points[static_cast<std::size_t>(b)],
                 points[static_cast<std::size_t>(c)]))
        continue;
      tris.push_back({a, b, c});
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // what is left is a line: nothing more to draw
  }
  return tris;
}

}  // namespace rad::io::detail
