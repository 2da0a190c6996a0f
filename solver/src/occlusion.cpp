// Exact visibility for partly hidden pairs: which input triangles can block a pair
// (a conservative shaft test), and the form factor from a point to the part of a convex
// polygon that it sees past a set of triangles (the polygon minus the triangles' shadows,
// cast from the point onto the polygon's plane, by Lambert's contour integral). See
// kernels.h for the contracts.
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.h"

namespace rad::solver::detail {

namespace {

// Support point of the Minkowski difference conv(a) - conv(b) in direction d.
Vec3 support(const Vec3* a, int na, const Vec3* b, int nb, const Vec3& d) {
  int ia = 0, ib = 0;
  double ba = dot(d, a[0]), bb = dot(d, b[0]);
  for (int k = 1; k < na; ++k) {
    const double v = dot(d, a[k]);
    if (v > ba) { ba = v; ia = k; }
  }
  for (int k = 1; k < nb; ++k) {
    const double v = dot(d, b[k]);
    if (v < bb) { bb = v; ib = k; }
  }
  return a[ia] - b[ib];
}

// GJK's simplex step (Muratori's formulation): the simplex s[0..n) with s[n-1] the newest
// point; reduces it to the feature nearest the origin and sets the next direction d.
// Returns true when the simplex encloses the origin (or it lies on it).
bool do_simplex(Vec3* s, int& n, Vec3& d) {
  auto same = [](const Vec3& u, const Vec3& v) { return dot(u, v) > 0; };
  if (n == 2) {
    const Vec3 a = s[1], b = s[0], ab = b - a, ao = a * -1.0;
    if (same(ab, ao)) {
      d = cross(cross(ab, ao), ab);
      if (!(dot(d, d) > 0)) return true;  // the origin on the segment
    } else {
      s[0] = a;
      n = 1;
      d = ao;
    }
    return false;
  }
  if (n == 3) {
    const Vec3 a = s[2], b = s[1], c = s[0];
    const Vec3 ab = b - a, ac = c - a, ao = a * -1.0, abc = cross(ab, ac);
    // The origin beyond edge (a, q) -- or, past its end, nearest a alone.
    auto toward_edge = [&](const Vec3& q, const Vec3& aq) {
      if (same(aq, ao)) {
        s[0] = q;
        s[1] = a;
        n = 2;
        d = cross(cross(aq, ao), aq);
      } else {
        s[0] = a;
        n = 1;
        d = ao;
      }
    };
    if (same(cross(abc, ac), ao)) {
      if (same(ac, ao))
        toward_edge(c, ac);
      else
        toward_edge(b, ab);
    } else if (same(cross(ab, abc), ao)) {
      toward_edge(b, ab);
    } else if (same(abc, ao)) {
      d = abc;
    } else if (dot(abc, ao) == 0) {
      return true;  // the origin in the triangle's plane, inside it
    } else {
      s[0] = b;
      s[1] = c;
      s[2] = a;
      d = abc * -1.0;
    }
    if (!(dot(d, d) > 0)) return true;
    return false;
  }
  // Tetrahedron a (newest), b, c, e.
  const Vec3 a = s[3], b = s[2], c = s[1], e = s[0];
  const Vec3 ao = a * -1.0;
  const Vec3 abc = cross(b - a, c - a), acd = cross(c - a, e - a), adb = cross(e - a, b - a);
  // Orient each face normal away from the opposite vertex.
  const Vec3 n1 = dot(abc, e - a) > 0 ? abc * -1.0 : abc;
  const Vec3 n2 = dot(acd, b - a) > 0 ? acd * -1.0 : acd;
  const Vec3 n3 = dot(adb, c - a) > 0 ? adb * -1.0 : adb;
  if (same(n1, ao)) {
    s[0] = c; s[1] = b; s[2] = a; n = 3;
    return do_simplex(s, n, d);
  }
  if (same(n2, ao)) {
    s[0] = e; s[1] = c; s[2] = a; n = 3;
    return do_simplex(s, n, d);
  }
  if (same(n3, ao)) {
    s[0] = b; s[1] = e; s[2] = a; n = 3;
    return do_simplex(s, n, d);
  }
  return true;
}

}  // namespace

bool hulls_intersect(const Vec3* a, int na, const Vec3* b, int nb, double eps) {
  if (na <= 0 || nb <= 0) return false;
  Vec3 ca{0, 0, 0}, cb{0, 0, 0};
  for (int k = 0; k < na; ++k) ca += a[k];
  for (int k = 0; k < nb; ++k) cb += b[k];
  Vec3 d = ca / na - cb / nb;
  if (!(dot(d, d) > 0)) d = {1, 0, 0};
  Vec3 simplex[4];
  int n = 1;
  simplex[0] = support(a, na, b, nb, d);
  d = simplex[0] * -1.0;
  if (!(dot(d, d) > 0)) return true;
  for (int iter = 0; iter < 64; ++iter) {
    const Vec3 p = support(a, na, b, nb, d);
    // The sets are apart by more than eps along d: separated. (Touching, or closer than
    // eps, counts as meeting: the test must never drop a triangle that can block.)
    if (dot(p, d) < -eps * length(d)) return false;
    simplex[n++] = p;
    if (do_simplex(simplex, n, d)) return true;
    if (n > 4) return true;  // cannot happen; safety
  }
  return true;  // undecided after many steps: keep it
}

bool may_block(const Vec3* t, const Vec3* a, int na, const Vec3& a_normal, const Vec3* b, int nb,
               const Vec3& b_normal, double eps, bool shaft) {
  // On or behind either surface's plane: every segment between them leaves that plane
  // into its front (or runs inside it, a set of measure zero), so it cannot meet t.
  auto behind = [&](const Vec3& p0, const Vec3& n) {
    for (int k = 0; k < 3; ++k)
      if (dot(n, t[k] - p0) > eps) return false;
    return true;
  };
  if (behind(a[0], a_normal) || behind(b[0], b_normal)) return false;
  // Both surfaces on one (closed) side of the triangle's plane: no segment between them
  // crosses it.
  const Vec3 n = cross(t[1] - t[0], t[2] - t[0]);
  const double len = length(n);
  if (!(len > 0)) return false;  // a degenerate triangle blocks nothing
  const Vec3 u = n / len;
  bool pos = false, neg = false;
  for (int k = 0; k < na; ++k) {
    const double d = dot(u, a[k] - t[0]);
    pos |= d > eps;
    neg |= d < -eps;
  }
  for (int k = 0; k < nb; ++k) {
    const double d = dot(u, b[k] - t[0]);
    pos |= d > eps;
    neg |= d < -eps;
  }
  if (!(pos && neg)) return false;
  if (!shaft) return true;
  // Last, the shaft itself: the triangle must meet the convex hull of both polygons
  // (each at most 2 kMaxCorners vertices: clipped once).
  Vec3 hull[4 * kMaxCorners];
  int k = 0;
  for (int i = 0; i < na && k < 4 * kMaxCorners; ++i) hull[k++] = a[i];
  for (int i = 0; i < nb && k < 4 * kMaxCorners; ++i) hull[k++] = b[i];
  return hulls_intersect(t, 3, hull, k, eps);
}

namespace {

// Newell normal of a planar polygon (twice its area times its unit normal).
Vec3 newell(const Vec3* p, int n) {
  Vec3 s{0, 0, 0};
  for (int k = 0; k < n; ++k) s += cross(p[k], p[k + 1 == n ? 0 : k + 1]);
  return s;
}

// Whether the convex polygons a and b (CCW about `normal`, in one plane) are disjoint: an
// edge of either with every vertex of the other on or outside it.
bool separated(const Vec3* a, int na, const Vec3* b, int nb, const Vec3& normal) {
  auto edge_separates = [&](const Vec3* p, int np, const Vec3* q, int nq) {
    for (int e = 0; e < np; ++e) {
      const Vec3 inward = cross(normal, p[e + 1 == np ? 0 : e + 1] - p[e]);
      if (!(dot(inward, inward) > 0)) continue;  // a repeated vertex: no edge
      bool all_out = true;
      for (int k = 0; k < nq && all_out; ++k) all_out = dot(inward, q[k] - p[e]) <= 0;
      if (all_out) return true;
    }
    return false;
  };
  return edge_separates(a, na, b, nb) || edge_separates(b, nb, a, na);
}

// Whether every vertex of q lies inside (or on) the convex polygon p (CCW about normal).
bool contains(const Vec3* p, int np, const Vec3* q, int nq, const Vec3& normal) {
  for (int e = 0; e < np; ++e) {
    const Vec3 inward = cross(normal, p[e + 1 == np ? 0 : e + 1] - p[e]);
    for (int k = 0; k < nq; ++k)
      if (dot(inward, q[k] - p[e]) < 0) return false;
  }
  return true;
}

// Vertices a rounding error apart. A clip through a vertex, or a shadow corner on the
// polygon's plane, leaves such pairs: the "edge" between them has a direction of pure
// noise, and a test or a split by its line (`separated`, the subtraction below) would cut
// a convex region along a random line -- what made visible area appear inside shadows.
// So a vertex within sqrt(tol2) of the last one kept is not appended (push_distinct), and
// at the end the last ones are dropped while they repeat the first (close_distinct).
void push_distinct(Vec3* out, int& count, const Vec3& v, double tol2) {
  if (count > 0) {
    const Vec3 d = v - out[count - 1];
    if (dot(d, d) <= tol2) return;
  }
  out[count++] = v;
}
void close_distinct(const Vec3* out, int& count, double tol2) {
  while (count > 1) {
    const Vec3 d = out[count - 1] - out[0];
    if (dot(d, d) > tol2) break;
    --count;
  }
}

// The closed polygon p[0..n) without such repeats, in place; returns the count left.
int drop_repeats(Vec3* p, int n, double tol2) {
  int m = 0;
  for (int k = 0; k < n; ++k) push_distinct(p, m, p[k], tol2);
  close_distinct(p, m, tol2);
  return m;
}

// Splits the convex polygon `in` by the plane dot(m, x - a) = 0 into the part with
// dot >= 0 (`pos`) and the part with dot <= 0 (`neg`), in one pass, each without repeats
// (as drop_repeats would leave it); returns their counts.
void split(const Vec3* in, int n, const Vec3& a, const Vec3& m, Vec3* pos, int& np_, Vec3* neg,
           int& nn, double tol2) {
  np_ = nn = 0;
  Vec3 prev = in[n - 1];
  double dp = dot(m, prev - a);
  for (int k = 0; k < n; ++k) {
    const Vec3& cur = in[k];
    const double dc = dot(m, cur - a);
    if ((dp >= 0) != (dc >= 0)) {
      const Vec3 x = prev + (cur - prev) * (dp / (dp - dc));
      push_distinct(pos, np_, x, tol2);
      push_distinct(neg, nn, x, tol2);
    }
    if (dc >= 0)
      push_distinct(pos, np_, cur, tol2);
    else
      push_distinct(neg, nn, cur, tol2);
    prev = cur;
    dp = dc;
  }
  close_distinct(pos, np_, tol2);
  close_distinct(neg, nn, tol2);
}

}  // namespace

double occluded_point_to_polygon(const Vec3& x, const Vec3& n, const Vec3* poly, int np,
                                 const Vec3& poly_normal, const Vec3* tris, int ntris,
                                 ShadowScratch& s) {
  if (np < 3) return 0.0;
  const Vec3& p0 = poly[0];
  const double dx = dot(poly_normal, x - p0);
  if (!(dx > 0)) return 0.0;  // behind the polygon's plane: it faces away
  // Scale of the problem, for the tolerances: the largest distance from x to a corner.
  double scale2 = 0;
  for (int k = 0; k < np; ++k) scale2 = std::max(scale2, dot(poly[k] - x, poly[k] - x));
  const double eps = 1e-12 * std::sqrt(scale2);
  // Vertices closer than this are one (drop_repeats): 1e-9 of the scale, far above the
  // rounding of the projections and clips (~1e-14 of it), far below any real edge.
  const double tol2 = 1e-18 * scale2;

  // The visible region: convex pieces in the polygon's plane (CCW about poly_normal),
  // stored one after the other (s.verts, piece i from s.start[i] to s.start[i + 1]).
  s.verts.assign(poly, poly + np);
  s.start.assign({0, np});
  if (dot(newell(poly, np), poly_normal) < 0) std::reverse(s.verts.begin(), s.verts.end());
  // The polygon itself, counter-clockwise, for the quick tests.
  s.rem.assign(s.verts.begin(), s.verts.end());
  const Vec3* outline = s.rem.data();

  // The pyramid from x over the polygon: a triangle wholly outside one of its side planes
  // casts no shadow on it (the cheap test first, before any clipping or projection).
  Vec3 side[kMaxCorners];
  const int nside = std::min(np, kMaxCorners);
  for (int e = 0; e < nside; ++e) {
    const Vec3& a = outline[e];
    const Vec3& b = outline[e + 1 == np ? 0 : e + 1];
    side[e] = cross(b - x, a - x);  // inward for a CCW outline seen from its front (x)
  }
  Vec3 c1[8], c2[16], shadow[16];
  for (int k = 0; k < ntris && s.start.size() > 1; ++k) {
    const Vec3* t = tris + 3 * k;
    bool culled = false;
    for (int e = 0; e < nside && !culled; ++e)
      culled = dot(side[e], t[0] - x) < 0 && dot(side[e], t[1] - x) < 0 && dot(side[e], t[2] - x) < 0;
    if (culled) continue;
    // The part of the triangle strictly between the polygon's plane and the plane through
    // x parallel to it: what the central projection from x maps onto the polygon's side.
    const double hi = dx * (1 - 1e-9);
    double d[3];
    bool inside = true, outside_lo = true, outside_hi = true;
    for (int i = 0; i < 3; ++i) {
      d[i] = dot(poly_normal, t[i] - p0);
      inside &= d[i] > eps && d[i] < hi;
      outside_lo &= d[i] <= eps;
      outside_hi &= d[i] >= hi;
    }
    if (outside_lo || outside_hi) continue;
    int m = 3;
    const Vec3* src = t;
    if (!inside) {
      m = clip_to_half_space(t, 3, p0, poly_normal, eps, c1);
      if (m < 3) continue;
      m = clip_to_half_space(c1, m, p0, -poly_normal, -hi, c2);
      if (m < 3) continue;
      src = c2;
    }
    for (int i = 0; i < m; ++i) {
      const double di = inside ? d[i] : dot(poly_normal, src[i] - p0);
      shadow[i] = x + (src[i] - x) * (dx / (dx - di));
    }
    m = drop_repeats(shadow, m, tol2);
    if (m < 3) continue;
    const double sa = dot(newell(shadow, m), poly_normal);
    if (!(std::abs(sa) > 1e-24 * scale2)) continue;  // seen edge-on: no shadow
    if (sa < 0) std::reverse(shadow, shadow + m);
    // Quick outcomes: the shadow misses the polygon, or covers all of it.
    if (separated(outline, np, shadow, m, poly_normal)) continue;
    ++s.shadowed;
    if (contains(shadow, m, outline, np, poly_normal)) return 0.0;

    // Every piece minus the shadow: the parts of the piece outside each shadow edge in
    // turn (convex pieces), the rest, inside the shadow, dropped.
    s.next_verts.clear();
    s.next_start.assign(1, 0);
    for (size_t pc = 0; pc + 1 < s.start.size(); ++pc) {
      const int first = s.start[pc], count = s.start[pc + 1] - first;
      const Vec3* piece = s.verts.data() + first;
      if (separated(piece, count, shadow, m, poly_normal)) {
        s.next_verts.insert(s.next_verts.end(), piece, piece + count);
        s.next_start.push_back(static_cast<int>(s.next_verts.size()));
        continue;
      }
      // Convex pieces clipped by at most m <= 5 lines: at most count + 5 vertices.
      const size_t cap = static_cast<size_t>(count) + 2 * static_cast<size_t>(m) + 4;
      s.buf.resize(cap);
      s.buf2.resize(cap);
      s.buf3.resize(cap);
      std::copy(piece, piece + count, s.buf.begin());
      int rn = count;
      for (int e = 0; e < m && rn >= 3; ++e) {
        const Vec3& a = shadow[e];
        const Vec3 inward = cross(poly_normal, shadow[e + 1 == m ? 0 : e + 1] - a);
        if (!(dot(inward, inward) > 0)) continue;
        int in_n, out_n;
        split(s.buf.data(), rn, a, inward, s.buf2.data(), in_n, s.buf3.data(), out_n, tol2);
        if (out_n >= 3) {
          s.next_verts.insert(s.next_verts.end(), s.buf3.begin(), s.buf3.begin() + out_n);
          s.next_start.push_back(static_cast<int>(s.next_verts.size()));
        }
        std::copy(s.buf2.begin(), s.buf2.begin() + in_n, s.buf.begin());
        rn = in_n;
      }
    }
    s.verts.swap(s.next_verts);
    s.start.swap(s.next_start);
    if (static_cast<int>(s.start.size()) - 1 > kMaxShadowPieces) {
      s.overflow = true;
      return 0.0;
    }
  }
  double f = 0;
  for (size_t pc = 0; pc + 1 < s.start.size(); ++pc)
    f += point_to_polygon(x, n, s.verts.data() + s.start[pc], s.start[pc + 1] - s.start[pc]);
  return std::min(f, 1.0);
}

}  // namespace rad::solver::detail
