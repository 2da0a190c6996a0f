#include "node_tree.h"

#include <algorithm>
#include <cmath>

#include "kernels.h"

namespace rad::solver::detail {
namespace {

using meshing::Vec3;

struct Builder {
  const meshing::Hierarchy& h;
  NodeTree& t;
  Vec3 e1, e2, n;  // the patch's plane frame

  double u(const Vec3& p) const { return dot(p, e1); }
  double v(const Vec3& p) const { return dot(p, e2); }

  // The convex hull of the group's element corners (Andrew's monotone chain in the
  // patch's plane, collinear corners dropped), counter-clockwise about n; false when it
  // is not the group's union (area differs by more than 1e-6) or has too many corners.
  bool hull(int first, int count, double area, std::vector<Vec3>& out) const {
    std::vector<Vec3> pts;
    for (int k = first; k < first + count; ++k)
      for (int i : h.elements[static_cast<size_t>(t.order[static_cast<size_t>(k)])].vertices)
        pts.push_back(h.vertices[static_cast<size_t>(i)]);
    double size = 0;
    for (const Vec3& p : pts) size = std::max(size, length(p - pts[0]));
    // Lexicographic by (u, v), u taken to 1e-9 of the size: lattice points on one line
    // differ in u by rounding only, and must then go by v (the chain needs that order).
    const double quantum = 1e-9 * size;
    auto key = [&](const Vec3& p) { return std::llround(u(p) / quantum); };
    std::sort(pts.begin(), pts.end(), [&](const Vec3& a, const Vec3& b) {
      const long long ka = key(a), kb = key(b);
      return ka < kb || (ka == kb && v(a) < v(b));
    });
    const double eps = 1e-10 * size * size;
    auto turn = [&](const Vec3& o, const Vec3& a, const Vec3& b) {
      return (u(a) - u(o)) * (v(b) - v(o)) - (v(a) - v(o)) * (u(b) - u(o));
    };
    std::vector<Vec3> hl(2 * pts.size());
    size_t k = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && turn(hl[k - 2], hl[k - 1], pts[i]) <= eps) --k;
      hl[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, lo = k + 1; i-- > 0;) {
      while (k >= lo && turn(hl[k - 2], hl[k - 1], pts[i]) <= eps) --k;
      hl[k++] = pts[i];
    }
    hl.resize(k > 0 ? k - 1 : 0);
    // Corners that repeat (welded apart by rounding) or lie on a line with their
    // neighbours, the wrap-around included, are dropped: the outline's turns are all
    // strictly positive.
    for (bool changed = true; changed && hl.size() >= 3;) {
      changed = false;
      for (size_t i = 0; i < hl.size(); ++i) {
        const Vec3& a = hl[(i + hl.size() - 1) % hl.size()];
        const Vec3& b = hl[i];
        const Vec3& c = hl[(i + 1) % hl.size()];
        if (turn(a, b, c) <= eps) {
          hl.erase(hl.begin() + static_cast<long>(i));
          changed = true;
          break;
        }
      }
    }
    if (hl.size() < 3 || hl.size() > static_cast<size_t>(kMaxCorners)) return false;
    double twice = 0;
    for (size_t i = 0; i < hl.size(); ++i) twice += dot(cross(hl[i], hl[(i + 1) % hl.size()]), n);
    if (!(std::abs(0.5 * twice - area) <= 1e-6 * area)) return false;
    out = std::move(hl);
    return true;
  }

  // The side of element e of the line through a with in-plane normal m: -1, +1, or 0 when
  // it straddles.
  int side(int e, const Vec3& a, const Vec3& m, double tol) const {
    double lo = 1e300, hi = -1e300;
    for (int i : h.elements[static_cast<size_t>(e)].vertices) {
      const double s = dot(m, h.vertices[static_cast<size_t>(i)] - a);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    if (hi <= tol) return -1;
    if (lo >= -tol) return 1;
    return 0;
  }

  // Splits node k (count >= 2) and its new children, depth first.
  void split(int k) {
    NodeTree::Node node = t.nodes[static_cast<size_t>(k)];
    const int first = node.first, count = node.count;
    Vec3 c{0, 0, 0};
    for (int i = first; i < first + count; ++i) {
      const meshing::Element& el = h.elements[static_cast<size_t>(t.order[static_cast<size_t>(i)])];
      c += el.centroid * el.area;
    }
    c = c / node.area;
    double radius = 0;
    for (int i = first; i < first + count; ++i) {
      const meshing::Element& el = h.elements[static_cast<size_t>(t.order[static_cast<size_t>(i)])];
      for (int vi : el.vertices) radius = std::max(radius, length(h.vertices[static_cast<size_t>(vi)] - c));
    }
    const double tol = 1e-9 * radius;
    // Candidate lines: the edges of the (at most 8) elements nearest the node's centroid.
    std::vector<std::pair<double, int>> near;
    for (int i = first; i < first + count; ++i) {
      const int e = t.order[static_cast<size_t>(i)];
      near.push_back({length(h.elements[static_cast<size_t>(e)].centroid - c), e});
    }
    const size_t m_near = std::min<size_t>(near.size(), 8);
    std::partial_sort(near.begin(), near.begin() + static_cast<long>(m_near), near.end());
    double best = 0;
    Vec3 best_a{}, best_m{};
    for (size_t q = 0; q < m_near; ++q) {
      const meshing::Element& el = h.elements[static_cast<size_t>(near[q].second)];
      const size_t nv = el.vertices.size();
      for (size_t i = 0; i < nv; ++i) {
        const Vec3 a = h.vertices[static_cast<size_t>(el.vertices[i])];
        const Vec3 b = h.vertices[static_cast<size_t>(el.vertices[(i + 1) % nv])];
        const Vec3 d = b - a;
        if (!(length(d) > tol)) continue;
        const Vec3 m = normalized(cross(n, d));
        double left = 0, right = 0, lo = 1e300, hi = -1e300;
        bool ok = true;
        for (int j = first; j < first + count && ok; ++j) {
          const int e = t.order[static_cast<size_t>(j)];
          const int s = side(e, a, m, tol);
          if (s == 0) ok = false;
          (s < 0 ? left : right) += h.elements[static_cast<size_t>(e)].area;
          for (int vi : h.elements[static_cast<size_t>(e)].vertices) {
            const double x = dot(m, h.vertices[static_cast<size_t>(vi)] - a);
            lo = std::min(lo, x);
            hi = std::max(hi, x);
          }
        }
        if (!ok || !(left > 0) || !(right > 0)) continue;
        // Balanced halves across the node's longer extent.
        const double score = std::min(left, right) / node.area * (hi - lo);
        if (score > best * (1 + 1e-9)) {
          best = score;
          best_a = a;
          best_m = m;
        }
      }
    }
    std::vector<std::vector<int>> groups;
    if (best > 0) {
      std::vector<int> l, r;
      for (int i = first; i < first + count; ++i) {
        const int e = t.order[static_cast<size_t>(i)];
        (side(e, best_a, best_m, tol) < 0 ? l : r).push_back(e);
      }
      groups = {std::move(l), std::move(r)};
    } else {
      for (int i = first; i < first + count; ++i) groups.push_back({t.order[static_cast<size_t>(i)]});
    }
    // Reorder the node's range so that each group is contiguous, and make the children.
    int at = first;
    std::vector<int> kids;
    for (const std::vector<int>& g : groups) {
      const int gfirst = at;
      for (int e : g) t.order[static_cast<size_t>(at++)] = e;
      if (g.size() == 1) {
        const int leaf = g[0];
        NodeTree::Node& L = t.nodes[static_cast<size_t>(leaf)];
        L.parent = k;
        L.first = gfirst;
        L.depth = node.depth + 1;
        kids.push_back(leaf);
        continue;
      }
      NodeTree::Node in;
      in.parent = k;
      in.first = gfirst;
      in.count = static_cast<int>(g.size());
      in.patch = node.patch;
      in.depth = node.depth + 1;
      for (int e : g) in.area += h.elements[static_cast<size_t>(e)].area;
      std::vector<Vec3> outline;
      in.linkable = hull(in.first, in.count, in.area, outline);
      t.nodes.push_back(in);
      t.shape.push_back(in.linkable ? make_node_shape(std::move(outline)) : NodeShape{});
      kids.push_back(static_cast<int>(t.nodes.size()) - 1);
    }
    NodeTree::Node& K = t.nodes[static_cast<size_t>(k)];
    K.child_begin = static_cast<int>(t.children.size());
    K.child_count = static_cast<int>(kids.size());
    for (int kid : kids) t.children.push_back(kid);
    for (int kid : kids)
      if (!t.is_leaf(kid)) split(kid);
  }
};

}  // namespace

int NodeTree::local_size(int patch, const meshing::Hierarchy& h) const {
  return 1 + inner_count[static_cast<size_t>(patch)] + h.patches[static_cast<size_t>(patch)].element_count;
}

int NodeTree::local(int k, const meshing::Hierarchy& h) const {
  if (k < leaves) {
    const int p = h.elements[static_cast<size_t>(k)].patch;
    return 1 + inner_count[static_cast<size_t>(p)] + (k - h.patches[static_cast<size_t>(p)].first_element);
  }
  if (k < leaves + static_cast<int>(h.patches.size())) return 0;
  const int p = nodes[static_cast<size_t>(k)].patch;
  return 1 + (k - inner_begin[static_cast<size_t>(p)]);
}

NodeTree build_node_tree(const meshing::Hierarchy& h) {
  NodeTree t;
  const int n = static_cast<int>(h.elements.size()), np = static_cast<int>(h.patches.size());
  t.leaves = n;
  t.nodes.resize(static_cast<size_t>(n + np));
  t.shape.resize(static_cast<size_t>(n + np));
  t.order.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const meshing::Element& el = h.elements[static_cast<size_t>(j)];
    NodeTree::Node& L = t.nodes[static_cast<size_t>(j)];
    L.count = 1;
    L.patch = el.patch;
    L.area = el.area;
    std::vector<Vec3> v;
    for (int i : el.vertices) v.push_back(h.vertices[static_cast<size_t>(i)]);
    t.shape[static_cast<size_t>(j)] = make_node_shape(std::move(v));
    t.order[static_cast<size_t>(j)] = j;
  }
  t.inner_begin.assign(static_cast<size_t>(np), 0);
  t.inner_count.assign(static_cast<size_t>(np), 0);
  for (int p = 0; p < np; ++p) {
    const meshing::Patch& P = h.patches[static_cast<size_t>(p)];
    NodeTree::Node& R = t.nodes[static_cast<size_t>(n + p)];
    R.first = P.first_element;
    R.count = P.element_count;
    R.patch = p;
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j) R.area += h.elements[static_cast<size_t>(j)].area;
    t.shape[static_cast<size_t>(n + p)] = make_node_shape(P.corners);
    t.inner_begin[static_cast<size_t>(p)] = static_cast<int>(t.nodes.size());
    Builder b{h, t, {}, {}, P.normal};
    b.e1 = normalized(P.corners[1] - P.corners[0]);
    b.e2 = cross(P.normal, b.e1);
    if (P.element_count >= 2) {
      b.split(n + p);
    } else if (P.element_count == 1) {
      NodeTree::Node& L = t.nodes[static_cast<size_t>(P.first_element)];
      L.parent = n + p;
      L.first = P.first_element;
      L.depth = 1;
      NodeTree::Node& R2 = t.nodes[static_cast<size_t>(n + p)];
      R2.child_begin = static_cast<int>(t.children.size());
      R2.child_count = 1;
      t.children.push_back(P.first_element);
    }
    t.inner_count[static_cast<size_t>(p)] = static_cast<int>(t.nodes.size()) - t.inner_begin[static_cast<size_t>(p)];
  }
  // The elements under every node's profile points: the one containing the point, or
  // else the nearest by centroid (a point on a shared edge: either).
  std::array<int, kProfileCorners + 1> none;
  none.fill(-1);
  t.sample_element.assign(t.nodes.size(), none);
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    const NodeTree::Node& K = t.nodes[k];
    if (static_cast<int>(k) < n) {
      const int m = 1 + std::min(static_cast<int>(t.shape[k].corners.size()), kProfileCorners);
      for (int i = 0; i < m; ++i) t.sample_element[k][static_cast<size_t>(i)] = static_cast<int>(k);
      continue;
    }
    if (!K.linkable) continue;
    Vec3 x[kProfileCorners + 1];
    const int m = profile_points(t.shape[k], x);
    for (int i = 0; i < m; ++i) {
      int best = -1;
      double best_d = 1e300;
      for (int r = K.first; r < K.first + K.count; ++r) {
        const int e = t.order[static_cast<size_t>(r)];
        const NodeShape& es = t.shape[static_cast<size_t>(e)];
        bool inside = true;
        for (size_t c = 0; c < es.corners.size() && inside; ++c)
          inside = dot(cross(es.corners[(c + 1) % es.corners.size()] - es.corners[c], x[i] - es.corners[c]), es.normal) >=
                   -1e-12 * es.area;
        const double d = inside ? -1.0 : length(es.centroid - x[i]);
        if (d < best_d) {
          best_d = d;
          best = e;
        }
        if (inside) break;
      }
      t.sample_element[k][static_cast<size_t>(i)] = best;
    }
  }
  return t;
}

std::vector<Rgb> NodeTree::means(const std::vector<Rgb>& x) const {
  std::vector<Rgb> out(nodes.size(), Rgb{});
  for (size_t j = 0; j < static_cast<size_t>(leaves); ++j) out[j] = x[j];
  for (size_t k = static_cast<size_t>(leaves); k < nodes.size(); ++k) {
    const Node& K = nodes[k];
    if (!(K.area > 0)) continue;
    Rgb s{};
    for (int i = K.first; i < K.first + K.count; ++i) {
      const size_t e = static_cast<size_t>(order[static_cast<size_t>(i)]);
      s += x[e] * nodes[e].area;
    }
    out[k] = s / K.area;
  }
  return out;
}

void linkable_children(const NodeTree& t, int k, std::vector<int>& out) {
  out.clear();
  std::vector<int> stack;
  const NodeTree::Node& K = t[k];
  for (int i = K.child_count - 1; i >= 0; --i) stack.push_back(t.children[static_cast<size_t>(K.child_begin + i)]);
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const NodeTree::Node& C = t[c];
    if (C.linkable) {
      out.push_back(c);
      continue;
    }
    for (int i = C.child_count - 1; i >= 0; --i) stack.push_back(t.children[static_cast<size_t>(C.child_begin + i)]);
  }
}

}  // namespace rad::solver::detail
