// Lambert's contour integral for the unoccluded form factor from a differential area to
// a polygon. It is the inner kernel of every ray-cast row, so it avoids allocation and
// is written to be safe for every input (no NaN, result in [0,1]).
#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels.h"
#include "rad/solver/form_factor.h"

namespace rad::solver {
namespace detail {

int clip_to_half_space(const Vec3* in, int count, const Vec3& p, const Vec3& n, double offset,
                       Vec3* out) {
  int m = 0;
  if (count <= 0) return 0;
  Vec3 prev = in[count - 1];
  double d_prev = dot(n, prev - p) - offset;
  for (int k = 0; k < count; ++k) {
    const Vec3& cur = in[k];
    const double d_cur = dot(n, cur - p) - offset;
    // An edge that crosses the plane contributes its crossing point. Strict signs on
    // both sides keep the division away from zero.
    if ((d_prev >= 0) != (d_cur >= 0)) {
      const double t = d_prev / (d_prev - d_cur);
      out[m++] = prev + (cur - prev) * t;
    }
    if (d_cur >= 0) out[m++] = cur;
    prev = cur;
    d_prev = d_cur;
  }
  return m;
}

namespace {

// Lambert's sum over the edges of a closed contour, fed one vertex at a time (already
// clipped), so that clipping and integration share one pass and no vertex buffer. The
// vertices come relative to p and unnormalised: the edge's angle atan2(|a x b|, a . b)
// and its weight n . (a x b) / |a x b| are both independent of the lengths of a and b.
class ContourSum {
 public:
  explicit ContourSum(const Vec3& n) : n_(n) {}

  void add(const Vec3& b) {
    if (count_ == 0)
      first_ = b;
    else
      edge(prev_, b);
    prev_ = b;
    ++count_;
  }

  double finish() {
    if (count_ < 3) return 0.0;
    edge(prev_, first_);
    return sum_;
  }

 private:
  void edge(const Vec3& a, const Vec3& b) {
    const Vec3 c = cross(a, b);
    const double s2 = dot(c, c), d = dot(a, b);
    // The edge's term is (n . c) * angle / |c| with angle = atan2(|c|, d). An edge that
    // subtends less than pi/8 (every edge of a polygon that is not close): with t = |c|/d,
    // angle / |c| = atan(t) / (t d) = (1 + t^2 P(t^2)) / d -- one division, no sqrt, no
    // atan2. (s2 == 0 there gives 0: a repeated vertex.)
    constexpr double kTan2Pi8 = 0.17157287525381;  // tan^2(pi/8)
    if (d > 0 && s2 <= kTan2Pi8 * (d * d)) {
      const double inv = 1.0 / d;
      sum_ += dot(n_, c) * inv * atan_detail::atan_over_u(s2 * inv * inv);
      return;
    }
    // s == 0 is a repeated vertex or a collinear pair (no contribution); a and b opposite
    // cannot occur because both lie strictly in front of the clip plane.
    if (s2 > 0) {
      const double s = std::sqrt(s2);
      sum_ += dot(n_, c) * (atan2_nonneg(s, d) / s);
    }
  }

  Vec3 n_, first_, prev_;
  double sum_ = 0;
  int count_ = 0;
};

}  // namespace

// (A long chain of multiply-adds: the FMA build pays.)
RAD_CPU_CLONES
double point_to_polygon(const Vec3& p, const Vec3& n_in, const Vec3* poly, int count) {
  if (count < 3) return 0.0;
  // Callers pass unit normals (skip the sqrt then: the kernel runs several times per
  // pair); anything else is renormalised, so F does not depend on the length of n and a
  // zero normal yields 0 rather than garbage.
  const double n2 = dot(n_in, n_in);
  const Vec3 n = std::abs(n2 - 1.0) < 1e-12 ? n_in : normalized(n_in);
  if (!(dot(n, n) > 0.5)) return 0.0;
  // Scale of the problem seen from p: the clip offset is relative to it so that the
  // kernel is unit-free (a scene in mm or km gives the same F).
  double scale2 = 0, lowest = 1e300;
  for (int k = 0; k < count; ++k) {
    const Vec3 d = poly[k] - p;
    scale2 = std::max(scale2, dot(d, d));
    lowest = std::min(lowest, dot(n, d));
  }
  const double scale = std::sqrt(scale2);
  if (!(scale > 0) || !std::isfinite(scale)) return 0.0;

  // Keep the part strictly in front of the receiver's tangent plane. The offset keeps
  // every clipped vertex off the plane, so no direction below is zero and no edge passes
  // through p (which would make the winding ambiguous when p lies in the polygon's
  // plane). 1e-9 of the larger of the polygon's distance and p's coordinates, i.e. well
  // above the rounding of v_k = poly_k - p: the directions next to p are then accurate
  // to ~1e-7, and the sliver cut off changes F by ~0.3 (offset / d)^2 for a point at
  // distance d from an edge of the polygon.
  const double offset =
      1e-9 * std::max(scale, std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));

  ContourSum contour(n);
  if (lowest >= offset) {
    // Wholly in front (the common case): no clipping.
    for (int k = 0; k < count; ++k) contour.add(poly[k] - p);
  } else {
    // Sutherland-Hodgman against one plane, streamed into the contour sum.
    Vec3 prev = poly[count - 1] - p;
    double d_prev = dot(n, prev) - offset;
    for (int k = 0; k < count; ++k) {
      const Vec3 cur = poly[k] - p;
      const double d_cur = dot(n, cur) - offset;
      if ((d_prev >= 0) != (d_cur >= 0)) contour.add(prev + (cur - prev) * (d_prev / (d_prev - d_cur)));
      if (d_cur >= 0) contour.add(cur);
      prev = cur;
      d_prev = d_cur;
    }
  }
  // A planar polygon wholly in front of p projects to one simple region of the
  // hemisphere, so the sum has one sign, set by the winding seen from p. Taking its
  // magnitude accepts either winding; rounding can only push it out of [0,1] by ulps.
  constexpr double kInv2Pi = 0.15915494309189533577;
  const double f = std::abs(contour.finish()) * kInv2Pi;
  if (!std::isfinite(f)) return 0.0;
  return std::min(f, 1.0);
}

double distance_to_convex_polygon(const Vec3& p, const Vec3* poly, int count, const Vec3& n) {
  if (count <= 0) return 0.0;
  const double h = dot(n, p - poly[0]);
  const Vec3 q = p - n * h;  // projection onto the plane
  // Inside a convex polygon every edge sees q on the same side (either winding).
  bool pos = false, neg = false;
  double best = 1e300;
  for (int k = 0; k < count; ++k) {
    const Vec3& a = poly[k];
    const Vec3& b = poly[(k + 1) % count];
    const double side = dot(n, cross(b - a, q - a));
    if (side > 0) pos = true;
    if (side < 0) neg = true;
    const Vec3 ab = b - a;
    const double len2 = dot(ab, ab);
    const double t = len2 > 0 ? std::min(1.0, std::max(0.0, dot(p - a, ab) / len2)) : 0.0;
    const Vec3 to = p - (a + ab * t);
    best = std::min(best, dot(to, to));
  }
  return (pos && neg) ? std::sqrt(best) : std::abs(h);
}

namespace {

// The receiver quadrature. r = h / d is a cell's diameter over its centroid's distance to
// the shooter; the point kernel is smooth on the scale d, so an n-point rule's relative
// error falls like r^(2n). Measured (a square cell under a parallel and beside a
// perpendicular unit square, worst of 9 placements, against a 16x16x3x3 reference):
//     r      0.005   0.01    0.05    0.1     0.2     0.4
//     1 pt   7.8e-6  3.1e-5  7.8e-4  3.1e-3  1.2e-2  5.0e-2
//     2x2    4e-11   7e-10   4e-7    6.6e-6  1.1e-4  1.6e-3
//     3x3    -       -       6e-11   3.5e-9  2.1e-7  1.1e-5
// so with a budget of ~1e-5 per element: one point below r = 0.006, 2x2 below 0.12, 3x3
// below 0.4. Beyond, and for cells straddling
// the shooter's plane, the cell is integrated with both the 2- and the 3-point rule and
// split in four unless they agree to kRelTol: an error estimate rather than h/d, because
// nearly touching plates have h/d >> 1 everywhere yet an integrand that is flat except
// within the gap's width of the edges. |Q3 - Q2| estimates the error of Q2 while Q3 is
// kept, so the error left is well below kRelTol.
// Those thresholds follow from the table's fits, error ~ 0.31 r^2 (1 point),
// 0.066 r^4 (2x2), 0.0033 r^6 (3x3), for any per-element budget `tolerance`:
// r1 = sqrt(tol/0.31), r2 = (tol/0.066)^(1/4), r3 = (tol/0.0033)^(1/6); tol = 1e-5 gives
// 0.0057 / 0.11 / 0.38, the values above. The split test's kRelTol is 10 x tolerance.
struct Thresholds {
  double one_point, two_point, three_point, rel_tol;
  explicit Thresholds(double tol)
      : one_point(std::sqrt(tol / 0.31)),
        two_point(std::pow(tol / 0.066, 0.25)),
        three_point(std::pow(tol / 0.0033, 1.0 / 6)),
        rel_tol(10 * tol) {}
};
constexpr double kAbsTol = 1e-9;

}  // namespace

double one_point_ratio(double tolerance) { return Thresholds(tolerance).one_point; }

namespace {

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * length(cross(b - a, c - a)); }

// Safety nets: splits (2^-30 of the element's size is below any gap a scene in float can
// hold) and cells per element (a shared edge needs ~10; plates 1e-3 of their size apart
// ~10^3 with the anisotropic split, most of them split without a kernel evaluation).
constexpr int kMaxDepth = 30;
constexpr int kMaxCells = 6000;
/// vertex_on_cell's splits stop here: the cell then holds 2^-24 of the element's area.
constexpr int kMaxVertexDepth = 12;
// Cells of a pair touching along a line are not accepted above this depth (element_to_polygon).
constexpr int kLineContactMinDepth = 2;
// A shooter corner at a cell's corner, in the receiver's plane with neither of its edges
// (two polygons touching at a vertex alone): the integrand jumps there with the direction
// of approach, and the rules agreed on the cell around it 9% high (a wall patch whose corner is a floor triangle's,
// the same value at every tolerance from 1e-3 to 3e-6). That cell is quartered down to
// this depth, where it holds 4^-8 of the element (vertex_on_cell).
constexpr int kCornerVertexDepth = 8;

struct Shooter {
  const Vec3* poly;
  int np;
  Vec3 normal;
  Vec3 point;
  double plane_eps;
  Vec3 centroid;  // of the corners, with the largest corner distance: bounds on the
  double radius;  // distance from a cell to the shooter without computing it
  // Occluding triangles (3 vertices each), or none: those that may block the cell being
  // integrated (mutable: narrowed cell by cell, restored on the way back up).
  mutable const Vec3* occ = nullptr;
  mutable int nocc = 0;
  mutable const int* occ_id = nullptr;  // the original index of each (nullptr: 0..nocc-1)
  ShadowScratch* shadow = nullptr;
};

struct Integrator {
  Shooter s;
  Vec3 recv_normal;
  QuadratureStats* stats;
  Thresholds th;

  double f(const Vec3& x) const {
    if (stats) ++stats->kernel_evaluations;
    if (!(dot(s.normal, x - s.point) > s.plane_eps)) return 0.0;  // behind the shooter
    if (s.nocc > 0)
      return occluded_point_to_polygon(x, recv_normal, s.poly, s.np, s.normal, s.occ, s.nocc,
                                       *s.shadow);
    return point_to_polygon(x, recv_normal, s.poly, s.np);
  }

  // f at `count` points (<= 9) at once: the vectorised kernel on those in front.
  void f_batch(const Vec3* x, int count, double* out) const {
    if (stats) stats->kernel_evaluations += count;
    Vec3 front[9];
    int index[9], m = 0;
    for (int i = 0; i < count; ++i) {
      out[i] = 0.0;
      if (dot(s.normal, x[i] - s.point) > s.plane_eps) {
        front[m] = x[i];
        index[m++] = i;
      }
    }
    double f[9];
    if (s.nocc > 0) {
      for (int i = 0; i < m; ++i)
        f[i] = occluded_point_to_polygon(front[i], recv_normal, s.poly, s.np, s.normal, s.occ,
                                         s.nocc, *s.shadow);
    } else {
      point_to_polygon_batch(front, m, recv_normal, s.poly, s.np, f);
    }
    for (int i = 0; i < m; ++i) out[index[i]] = f[i];
  }

  // The distance from x to occluder k (its closest point, Ericson's Real-Time Collision
  // Detection 5.1.5).
  double occluder_distance(int k, const Vec3& p) const {
    const Vec3* t = s.occ + 3 * k;
    const Vec3 &a = t[0], &b = t[1], &c = t[2];
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return length(ap);
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return length(bp);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return length(p - (a + ab * (d1 / (d1 - d3))));
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return length(cp);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return length(p - (a + ac * (d2 / (d2 - d6))));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
      return length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    const double den = va + vb + vc;
    if (!(std::abs(den) > 0)) return length(ap);
    const double v = vb / den, w = vc / den;
    return length(p - (a + ab * v + ac * w));
  }

  // 0: all vertices behind the shooter's plane, 1: all in front, 2: straddling.
  int side(const Vec3* v, int n) const {
    bool front = false, back = false;
    for (int k = 0; k < n; ++k) {
      if (dot(s.normal, v[k] - s.point) > s.plane_eps)
        front = true;
      else
        back = true;
    }
    return front ? (back ? 2 : 1) : 0;
  }

  // The occluders that reach the receiver's plane: there the integrand jumps (a point on
  // one side of the occluder sees past it, one on the other side does not), a line no
  // rule resolves by splitting (the error along it halves per level with the cell, as
  // does its budget). Cells that such a line crosses are cut at the occluder's plane, as
  // at the shooter's; the pieces are smooth. Per occluder: its plane (unit normal, point)
  // and its trace on the receiver's plane (a segment), computed once per pair.
  static constexpr int kMaxCuts = 32;
  struct Cut {
    Vec3 normal, point, a, b;  // plane; the trace's ends
    double eps;
    int occluder;  // its index in the pair's occluders
  };
  Cut* cuts = nullptr;  // kMaxCuts of them (per-thread storage), when there are occluders
  int ncuts = 0;
  mutable uint32_t cut_done = 0;  // bit k: this cell is already one side of cut k
  mutable uint32_t active = ~0u;  // bit k: the pair's occluder k may block this cell

  // The occluders that may block the cell v[0..n) (may_block against the shooter), into
  // sub / ids; returns their count (s.nocc when none drops out).
  int narrow(const Vec3* v, int n, Vec3* sub, int* ids) const {
    int m = 0;
    const double eps = 1e-9 * (s.radius + length(v[0] - s.centroid));
    for (int k = 0; k < s.nocc; ++k) {
      const Vec3* t = s.occ + 3 * k;
      if (!may_block(t, v, n, recv_normal, s.poly, s.np, s.normal, eps)) continue;
      sub[3 * m] = t[0];
      sub[3 * m + 1] = t[1];
      sub[3 * m + 2] = t[2];
      ids[m++] = s.occ_id ? s.occ_id[k] : k;
    }
    return m;
  }

  // The traces of the occluders on the plane of the receiver (through `origin`).
  void find_cuts(const Vec3& origin, double scale) {
    ncuts = 0;
    cut_done = 0;
    active = ~0u;
    const double eps = 1e-9 * scale;
    // (Bit masks: only the first kMaxCuts occluders can be cut at, and only pairs with at
    // most kMaxCuts are narrowed.)
    for (int k = 0; k < s.nocc && k < kMaxCuts; ++k) {
      const Vec3* t = s.occ + 3 * k;
      const Vec3 nt = cross(t[1] - t[0], t[2] - t[0]);
      const double len = length(nt);
      if (!(len > 0)) continue;
      double d[3];
      for (int i = 0; i < 3; ++i) d[i] = dot(recv_normal, t[i] - origin);
      // The trace: vertices in the plane, and the crossings of edges that straddle it.
      Vec3 pts[3];
      int m = 0;
      for (int i = 0; i < 3 && m < 3; ++i) {
        const int j = (i + 1) % 3;
        if (std::abs(d[i]) <= eps) pts[m++] = t[i];
        else if ((d[i] > eps && d[j] < -eps) || (d[i] < -eps && d[j] > eps))
          pts[m++] = t[i] + (t[j] - t[i]) * (d[i] / (d[i] - d[j]));
      }
      if (m < 2) continue;  // misses the plane, or touches it at a point
      Vec3 a = pts[0], b = pts[1];
      if (m == 3) {  // the widest pair
        double best = dot(b - a, b - a);
        for (int i = 0; i < 3; ++i)
          for (int j = i + 1; j < 3; ++j)
            if (dot(pts[j] - pts[i], pts[j] - pts[i]) > best) {
              best = dot(pts[j] - pts[i], pts[j] - pts[i]);
              a = pts[i];
              b = pts[j];
            }
      }
      if (!(length(b - a) > eps)) continue;
      // A triangle lying in the receiver's plane cuts nothing (the pair culling drops it).
      const Vec3 nu = nt * (1.0 / len);
      if (std::abs(dot(nu, recv_normal)) > 1 - 1e-12) continue;
      cuts[ncuts++] = {nu, t[0], a, b, eps, k};
    }
  }

  // Whether an active occluder meets the shaft between the cell and the shooter both
  // shrunk by 1% about their centroids: one that only touches the shaft's boundary (a
  // wall standing on the cell's edge, a face in contact with the shooter) does not.
  bool blocks_inside(const Vec3* v, int n) const {
    Vec3 c{0, 0, 0};
    for (int k = 0; k < n; ++k) c += v[k];
    c = c / n;
    Vec3 cs[4], ps[kMaxCorners];
    for (int k = 0; k < n && k < 4; ++k) cs[k] = c + (v[k] - c) * 0.99;
    for (int k = 0; k < s.np; ++k) ps[k] = s.centroid + (s.poly[k] - s.centroid) * 0.99;
    const double eps = -1e-9 * (s.radius + length(c - s.centroid));
    for (int k = 0; k < s.nocc; ++k)
      if (may_block(s.occ + 3 * k, cs, std::min(n, 4), recv_normal, ps, s.np, s.normal, eps)) return true;
    return false;
  }

  // The first cut not yet applied whose trace passes through the cell (its plane
  // separating the cell's vertices, the trace within the cell's reach); -1: none.
  int cut_through(const Vec3* v, int n) const {
    if (ncuts == 0) return -1;
    Vec3 c{0, 0, 0};
    for (int k = 0; k < n; ++k) c += v[k];
    c = c / n;
    double r2 = 0;
    for (int k = 0; k < n; ++k) r2 = std::max(r2, dot(v[k] - c, v[k] - c));
    for (int k = 0; k < ncuts; ++k) {
      if (cut_done & (1u << k)) continue;
      const Cut& q = cuts[k];
      if (!(active & (1u << q.occluder))) continue;  // cannot block this cell
      bool pos = false, neg = false;
      for (int i = 0; i < n; ++i) {
        const double d = dot(q.normal, v[i] - q.point);
        pos |= d > q.eps;
        neg |= d < -q.eps;
      }
      if (!pos || !neg) continue;
      // The trace's segment against the cell's bounding circle.
      const Vec3 ab = q.b - q.a;
      const double t = std::min(1.0, std::max(0.0, dot(c - q.a, ab) / dot(ab, ab)));
      const Vec3 w = q.a + ab * t - c;
      if (dot(w, w) <= r2 * (1 + 1e-9)) return k;
    }
    return -1;
  }

  // The cell cut at cut k's plane: both sides, each a fan of collapsed quads.
  double cut_cell(const Vec3* v, int n, int k, int depth) const {
    const Cut& q = cuts[k];
    Vec3 side_poly[2 * kMaxCorners];
    double sum = 0;
    const uint32_t saved = cut_done;
    cut_done |= 1u << k;
    for (double sign : {1.0, -1.0}) {
      const int m = clip_to_half_space(v, n, q.point, q.normal * sign, 0.0, side_poly);
      for (int i = 1; i + 1 < m; ++i) {
        if (!(triangle_area(side_poly[0], side_poly[i], side_poly[i + 1]) > min_piece))
          continue;  // a sliver of rounding width: nothing to integrate
        const Vec3 t[4] = {side_poly[0], side_poly[i], side_poly[i + 1], side_poly[i + 1]};
        sum += cell(t, depth + 1);
      }
    }
    cut_done = saved;
    return sum;
  }

  double density_floor = 0;  // occluded pairs: the unoccluded kernel at the centroid
  int min_depth = 0;         // cells above this depth are never accepted on the rules alone
  uint32_t point_contacts = 0;  // shooter corners in the receiver's plane with neither edge in it
  double min_piece = 0;      // fan pieces of a cut below this area are dropped
  mutable double budget_area = 0;  // the error budget's area (see `cell`)
  bool occluded_pair = false;
  mutable int cells = 0;
  mutable double density = 0;
  mutable bool in_clip = false;
  mutable bool density_set = false;

  // The rule for a cell from r = h / d (its diameter over its centroid's distance to the
  // shooter): 1..3 for the Gauss rules, 0 for the error-controlled path. The distance d
  // lies between |c - centroid| - radius and |c - centroid|; when those bounds already
  // decide the rule (far cells, most of them) the exact distance is not computed. `r`:
  // an upper bound on h/d (exact when the bounds did not decide).
  int pick_rule(const Vec3* v, int n, double& r) const {
    Vec3 c{0, 0, 0};
    for (int k = 0; k < n; ++k) c += v[k];
    c = c / n;
    double h2 = 0;
    for (int k = 0; k < n; ++k)
      for (int l = k + 1; l < n; ++l) {
        const Vec3 e = v[k] - v[l];
        h2 = std::max(h2, dot(e, e));
      }
    const double h = std::sqrt(h2);
    const double dcc = length(c - s.centroid), lower = dcc - s.radius;
    if (s.nocc > 0) {
      // Occluded: the integrand also changes wherever a shadow moves across the shooter,
      // on the scale of the cell's distance to the occluders: d is the smaller of the
      // two (a lower bound for the occluders: the plane or the bounding sphere of each).
      double d = distance_to_convex_polygon(c, s.poly, s.np, s.normal);
      for (int k = 0; k < s.nocc; ++k) d = std::min(d, occluder_distance(k, c));
      r = d > 0 ? h / d : 1e300;
      // The occluded integrand is only piecewise smooth (a kink wherever a shadow's corner
      // crosses the shooter's edge), where the fixed rules' r^(2n) law does not hold:
      // the error-controlled rules, unless a cell is so far that the centroid rule's
      // error is at the tolerance even across a kink (first order there: r, not r^2).
      if (r < th.one_point * th.one_point) return 1;
      return 0;
    }
    if (lower > 0) {
      const double r_up = h / lower, r_lo = h / dcc;
      r = r_up;
      // Only well clear of the forced-split range (r >= 0.8), so skipping it stays exact.
      if (r_up < 0.5) {
        if (r_up < th.one_point) return 1;
        if (r_lo >= th.one_point && r_up < th.two_point) return 2;
        if (r_lo >= th.two_point && r_up < th.three_point) return 3;
      }
    }
    const double d = distance_to_convex_polygon(c, s.poly, s.np, s.normal);
    r = d > 0 ? h / d : 1e300;
    if (r < th.one_point) return 1;
    if (r < th.two_point) return 2;
    if (r < th.three_point) return 3;
    return 0;
  }

  // Gauss-Legendre product rule of order o (1..3) over the planar quad a b c d (bilinear
  // map, exact Jacobian); returns the integral and the area (the rule integrates the
  // bilinear Jacobian exactly from order 1 on).
  double quad_rule(const Vec3* q, int o, double& area) const {
    static const double x1[] = {0.5}, w1[] = {1.0};
    static const double x2[] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)},
                        w2[] = {0.5, 0.5};
    static const double x3[] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)},
                        w3[] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
    const double* x = o == 1 ? x1 : (o == 2 ? x2 : x3);
    const double* w = o == 1 ? w1 : (o == 2 ? w2 : w3);
    const Vec3 &a = q[0], &b = q[1], &c = q[2], &d = q[3];
    if (o == 1) {
      // The degree-1 rule: the cell's area centroid, weight its area. The one-point Gauss
      // rule of the bilinear map is that only for a parallelogram; for a triangle (a
      // collapsed quad, whose Jacobian is not constant) its point is off the centroid and
      // the rule only first order -- 1.2e-3 instead of 6.5e-5 for a triangle at h/d = 0.03.
      const double a1 = 0.5 * std::abs(dot(recv_normal, cross(b - a, c - a)));
      const double a2 = 0.5 * std::abs(dot(recv_normal, cross(c - a, d - a)));
      area = a1 + a2;
      if (!(area > 0)) return 0.0;
      return area * f(((a + b + c) * a1 + (a + c + d) * a2) * (1.0 / (3.0 * area)));
    }
    Vec3 pts[9];
    double jws[9], fs[9];
    int k = 0;
    area = 0;
    for (int i = 0; i < o; ++i)
      for (int j = 0; j < o; ++j, ++k) {
        const double u = x[i], t = x[j];
        pts[k] = a * ((1 - u) * (1 - t)) + b * (u * (1 - t)) + c * (u * t) + d * ((1 - u) * t);
        const Vec3 du = (b - a) * (1 - t) + (c - d) * t;
        const Vec3 dv = (d - a) * (1 - u) + (c - b) * u;
        // |du x dv| = |n . (du x dv)| for a planar cell: no sqrt per point.
        jws[k] = w[i] * w[j] * std::abs(dot(recv_normal, cross(du, dv)));
        area += jws[k];
      }
    f_batch(pts, k, fs);
    double sum = 0;
    for (int i = 0; i < k; ++i) sum += jws[i] * fs[i];
    return sum;
  }

  // The integrand of a cell that a shooter edge passes over at a small height h_e (nearly
  // touching plates, a tiny patch just above a big element) drops from its plateau to
  // near 0 within ~h_e of the edge's footprint: a feature the cell's Gauss points can
  // straddle without seeing, so the error estimate would pass. Such a cell is split
  // (across the edge) until it is no wider than ~2 h_e. An edge lying in the receiver's
  // plane (a shared edge, h_e = 0) gives a bounded, log-smooth integrand that the rules
  // handle: not forced. Returns the axis to halve (0: u, 1: v) or -1.
  int forced_split(const Vec3* v) const {
    const Vec3 &a = v[0], &b = v[1], &c = v[2], &d = v[3];
    const Vec3 U = (b + c - a - d) * 0.5, V = (c + d - a - b) * 0.5;
    const double lu = length(U), lv = length(V);
    const Vec3 m = (a + b + c + d) * 0.25;
    // Every edge whose footprint crosses the cell counts (near a corner, two); the one
    // the cell is widest across, relative to its height, decides.
    int axis = -1;
    double worst = 2;  // width / h_e above which a split is forced
    for (int k = 0; k < s.np; ++k) {
      const Vec3& p0 = s.poly[k];
      const Vec3& p1 = s.poly[(k + 1) % s.np];
      const Vec3 e = p1 - p0;
      const double len2 = dot(e, e);
      if (!(len2 > 0)) continue;
      const double t = std::min(1.0, std::max(0.0, dot(m - p0, e) / len2));
      const Vec3 q = p0 + e * t - m;
      const double up = dot(recv_normal, q);
      const double hgt = std::abs(up);
      const double le = std::sqrt(len2);
      // An edge in the receiver's plane up to rounding (a shared edge) has no gap.
      if (!(hgt > 1e-9 * le)) continue;
      if (length(q - recv_normal * up) > 0.5 * std::sqrt(lu * lu + lv * lv) + hgt) continue;  // elsewhere
      // Only an edge whose height is about constant over the cell: where it dips to the
      // receiver's plane (a shared vertex, an edge crossing the plane) the geometry is
      // self-similar and the split would never end; the rules handle those.
      if (std::abs(dot(recv_normal, e)) / le * std::max(lu, lv) > 0.5 * hgt) continue;
      // Halve the axis more nearly perpendicular to the edge.
      const double cu = lu > 0 ? std::abs(dot(U, e)) / (lu * le) : 1.0;
      const double cv = lv > 0 ? std::abs(dot(V, e)) / (lv * le) : 1.0;
      const int ax = cu < cv ? 0 : 1;
      const double ratio = (ax == 0 ? lu : lv) / hgt;
      if (ratio > worst) {
        worst = ratio;
        axis = ax;
      }
    }
    return axis;
  }

  double halve(const Vec3* v, int axis, int depth) const {
    const Vec3 &a = v[0], &b = v[1], &c = v[2], &d = v[3];
    const Vec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, cd = (c + d) * 0.5, da = (d + a) * 0.5;
    if (axis == 0) {
      const Vec3 k0[4] = {a, ab, cd, d}, k1[4] = {ab, b, c, cd};
      return cell(k0, depth + 1) + cell(k1, depth + 1);
    }
    const Vec3 k0[4] = {a, b, bc, da}, k1[4] = {da, bc, c, d};
    return cell(k0, depth + 1) + cell(k1, depth + 1);
  }

  // Integral of f over a quad cell (bilinear, possibly with a collapsed edge: a triangle).
  double cell(const Vec3* v, int depth) const {
    constexpr int n = 4;
    const int sd = side(v, n);
    if (sd == 0) return 0.0;
    if (sd == 2 && !in_clip) {
      // Straddling the shooter's plane: the integrand has a kink along the plane, which
      // the rules resolve only by splitting along a line (2^depth cells). Cut the cell at
      // the plane instead; the part in front is smooth. Its pieces (a fan of collapsed
      // quads) have vertices on the plane, so they are not tested for straddling again.
      Vec3 clipped[2 * kMaxCorners];
      const int m = clip_to_half_space(v, n, s.point, s.normal, s.plane_eps, clipped);
      if (m < 3) return 0.0;
      // The budget's area is then the part in front (the rest integrates to 0).
      if (occluded_pair && !density_set && depth == 0) {
        budget_area = 0;
        for (int k = 1; k + 1 < m; ++k) budget_area += triangle_area(clipped[0], clipped[k], clipped[k + 1]);
      }
      in_clip = true;
      double sum = 0;
      for (int k = 1; k + 1 < m; ++k) {
        if (!(triangle_area(clipped[0], clipped[k], clipped[k + 1]) > min_piece))
          continue;  // a sliver of rounding width (a clip through a vertex)
        const Vec3 t[4] = {clipped[0], clipped[k], clipped[k + 1], clipped[k + 1]};
        sum += cell(t, depth + 1);
      }
      in_clip = false;
      return sum;
    }
    // Below the element, only the occluders that may still block this cell: a cell
    // clear of all of them is integrated as an unoccluded one (its fixed rules, the fast
    // kernel), and a partly shadowed one evaluates fewer shadows.
    if (s.nocc > 0 && s.nocc <= kMaxCuts && depth > 0) {
      Vec3 sub[3 * kMaxCuts];
      int ids[kMaxCuts];
      const int m = narrow(v, n, sub, ids);
      if (m < s.nocc) {
        const Vec3* occ0 = s.occ;
        const int n0 = s.nocc;
        const int* id0 = s.occ_id;
        const uint32_t active0 = active;
        uint32_t mask = 0;
        for (int k = 0; k < m; ++k) mask |= 1u << ids[k];
        s.occ = sub;
        s.nocc = m;
        s.occ_id = ids;
        active = mask;
        const double r = cell(v, depth);
        s.occ = occ0;
        s.nocc = n0;
        s.occ_id = id0;
        active = active0;
        return r;
      }
    }
    // Across a jump of the occluded integrand: cut there first.
    if (depth < kMaxDepth) {
      const int k = cut_through(v, n);
      if (k >= 0) return cut_cell(v, n, k, depth);
    }
    // Here the cell is in front, or a piece of the cut (treated as in front).
    ++cells;
    if (stats) ++stats->cells;
    double r;  // h/d, or an upper bound below 0.5
    const int o = pick_rule(v, n, r);
    // A forced split needs a shooter edge within half the cell's width of its plane and
    // over it, i.e. d <= 1.25 h: impossible below r = 0.8, so far cells skip the test.
    if (r >= 0.5 && depth < kMaxDepth && cells < kMaxCells) {
      const int axis = forced_split(v);
      if (axis >= 0) return halve(v, axis, depth);
      if (depth < kMaxVertexDepth) {
        const int at = vertex_on_cell(v);
        if (at == 1 || (at == 2 && depth < kCornerVertexDepth)) return quarter(v, depth);
      }
    }
    double area;
    auto rule = [&](int order) { return quad_rule(v, order, area); };
    if (o > 0) return rule(o);
    if (s.nocc > 0) s.shadow->shadowed = 0;
    const double q2 = rule(2), q3 = rule(3);
    // The first estimate (the whole element, or its first clipped piece) sets the error
    // budget per unit area, so a
    // cell whose own value is near 0 (along the shooter's plane, where the integrand has
    // a kink) is not refined for an error that cannot matter to the element.
    if (!density_set) {
      // Past occluders, at least the unoccluded kernel at the element's centroid: the
      // error that matters is relative to what the pair could carry (its unoccluded F,
      // the bound the diagnostics report against), and a first piece in full shadow
      // (value 0) would otherwise leave no budget at all -- every sliver along a shadow's
      // edge refined to the cell limit for a pair worth 1e-8.
      density = std::max(std::abs(q3) / std::max(area, 1e-300), density_floor);
      if (!occluded_pair) budget_area = area;
      density_set = true;
    }
    // Allowed: kRelTol of the cell's value plus a share of the element's that halves per
    // level. A share proportional to the cell's area would never be met next to a point
    // or line where the integrand is not smooth (a shared vertex, a clipped corner): the
    // rules' relative error there does not shrink with the cell, so those chains would
    // run to the budget. With 2^-depth the refinement stops a few levels down and the
    // error left sums to ~kRelTol of the element (geometric over the levels).
    // The share's area: past occluders, the element's area in front of the shooter (a
    // first piece of a cut or clip can be a sliver, and a budget from it would be none:
    // refinement to the cell limit along a shadow line); without, as before, the first
    // cell's (tighter where a forced split or a clip came first -- what holds the
    // corner-touching pairs of the doorway rooms' jambs to 1e-5, measured).
    const double budget = density * budget_area * std::ldexp(1.0, -depth);
    // An unseen shadow: occluders that may block part of the cell (narrow() kept them) but
    // no rule point in any shadow. The rules then agree on the unoccluded value whatever
    // the shadow takes away (a corner of a jamb, a thin shadow between the points: 1.5%
    // of a pair in the doorway rooms), so the cell is split until it is clear or worth
    // no more than its error share: a shadow removes at most the cell's whole value.
    const bool unseen = s.nocc > 0 && s.shadow->shadowed == 0 &&
                        std::abs(q3) > th.rel_tol * budget + kAbsTol * area && blocks_inside(v, n);
    if (depth >= kMaxDepth || cells >= kMaxCells ||
        (!unseen && depth >= min_depth && std::abs(q3 - q2) <= th.rel_tol * (std::abs(q3) + budget) + kAbsTol * area))
      return q3;
    const Vec3 &a = v[0], &b = v[1], &c = v[2], &d = v[3];
    const Vec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, cd = (c + d) * 0.5, da = (d + a) * 0.5;
    // Anisotropic split: next to a shared edge or a contact line the integrand varies
    // fast across the line and slowly along it, so halving only across it keeps the
    // cells along the line long (a graded strip, ~2 cells per level instead of 2^level).
    // The direction is the one with the larger second difference of the integrand
    // through the cell's centre (5 kernel evaluations per split).
    const Vec3 m = (a + b + c + d) * 0.25;
    const double fm = 2 * f(m);
    const double du = std::abs(f(da) - fm + f(bc)), dv = std::abs(f(ab) - fm + f(cd));
    if (du > 4 * dv) return halve(v, 0, depth);
    if (dv > 4 * du) return halve(v, 1, depth);
    return quarter(v, depth);
  }

  double quarter(const Vec3* v, int depth) const {
    const Vec3 &a = v[0], &b = v[1], &c = v[2], &d = v[3];
    const Vec3 ab = (a + b) * 0.5, bc = (b + c) * 0.5, cd = (c + d) * 0.5, da = (d + a) * 0.5;
    const Vec3 m = (a + b + c + d) * 0.25;
    const Vec3 k0[4] = {a, ab, m, da}, k1[4] = {ab, b, bc, m}, k2[4] = {m, bc, c, cd},
               k3[4] = {da, m, cd, d};
    return cell(k0, depth + 1) + cell(k1, depth + 1) + cell(k2, depth + 1) + cell(k3, depth + 1);
  }

  // Whether a shooter corner lies in the receiver's plane on the cell (inside it or on
  // its outline) but at none of its corners: where two polygons meet along an edge
  // through different points (two lattices, a T-junction), the shooter's corner in the
  // middle of the receiver's edge. The integrand is singular there in a way the two rules
  // can agree on while both are wrong (8% for a wall element at a ceiling patch's corner,
  // measured), so such a cell is quartered until the corner is at a cell's corner or the
  // cell is 2^-kMaxVertexDepth of the element. 1: a corner inside the cell or on its
  // outline; 2: none such, but one at a cell's corner (kCornerVertexDepth); 0: neither.
  int vertex_on_cell(const Vec3* v) const {
    double h2 = 0;
    for (int k = 0; k < 4; ++k) h2 = std::max(h2, dot(v[k] - v[(k + 2) % 4], v[k] - v[(k + 2) % 4]));
    // A clip at the shooter's plane (a receiver edge lying in it) leaves the piece
    // plane_eps short of that edge: the corner counts within that too.
    const double eps = 1e-9 * std::sqrt(h2) + 2 * s.plane_eps;
    bool at_corner = false;
    for (int i = 0; i < s.np; ++i) {
      const Vec3& p = s.poly[i];
      if (std::abs(dot(recv_normal, p - v[0])) > eps) continue;
      bool corner = false, inside = true;
      for (int k = 0; k < 4 && inside; ++k) {
        const Vec3 &a = v[k], &b = v[(k + 1) % 4];
        if (length(p - a) <= eps) corner = true;
        const Vec3 e = b - a;
        const double le = length(e);
        if (!(le > 0)) continue;  // the collapsed edge of a triangle
        // Outward distance of p from edge a-b (the cell is counter-clockwise about the normal).
        if (dot(cross(e, p - a), recv_normal) / le < -eps) inside = false;
      }
      if (inside && !corner) return 1;
      if (corner && (point_contacts >> i & 1u)) at_corner = true;
    }
    return at_corner ? 2 : 0;
  }
};

// The fallback when the recursive rules run out of cells (kMaxCells): globally adaptive
// cubature over the receiver's fan triangles. The triangle with the largest error
// estimate (|7-point degree-5 rule - 3-point degree-2 rule|) is bisected at its longest
// edge -- slivers become well shaped after a few bisections, and cells gather where the
// integrand changes, wherever that is -- until the estimates sum below the tolerance or
// kMaxFallbackCells. The recursive integrator spends its cells depth first, so at its cap
// the cells not yet reached keep a coarse rule: a sliver shooter along the receiver's
// edge (its factor concentrated within the sliver's width of that edge, tapering to its
// tip) lost up to 75% of its F that way. Here the cap only stops refining where the
// error is smallest.
constexpr int kMaxFallbackCells = 40000;

double global_adaptive(const Integrator& in, const Vec3* recv, int nr, double tolerance, double area) {
  struct Tri {
    Vec3 a, b, c;
    double q, err;
  };
  const double r15 = std::sqrt(15.0);
  const double a1 = (6 - r15) / 21, b1 = (9 + 2 * r15) / 21, w1 = (155 - r15) / 1200;
  const double a2 = (6 + r15) / 21, b2 = (9 - 2 * r15) / 21, w2 = (155 + r15) / 1200;
  auto rule = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double ar = triangle_area(a, b, c);
    Tri t{a, b, c, 0, 0};
    if (!(ar > 0)) return t;
    auto at = [&](double u, double v, double w) { return a * u + b * v + c * w; };
    const Vec3 x[10] = {at(1.0 / 3, 1.0 / 3, 1.0 / 3), at(a1, a1, b1), at(a1, b1, a1), at(b1, a1, a1),
                        at(a2, a2, b2),                at(a2, b2, a2), at(b2, a2, a2),
                        at(2.0 / 3, 1.0 / 6, 1.0 / 6), at(1.0 / 6, 2.0 / 3, 1.0 / 6), at(1.0 / 6, 1.0 / 6, 2.0 / 3)};
    double f[10];
    in.f_batch(x, 9, f);
    f[9] = in.f(x[9]);
    const double hi = ar * (9.0 / 40 * f[0] + w1 * (f[1] + f[2] + f[3]) + w2 * (f[4] + f[5] + f[6]));
    const double lo = ar * (f[7] + f[8] + f[9]) / 3;
    t.q = hi;
    t.err = std::abs(hi - lo);
    return t;
  };
  auto worse = [](const Tri& x, const Tri& y) { return x.err < y.err; };
  std::vector<Tri> heap;
  double total = 0, err = 0;
  for (int k = 1; k + 1 < nr; ++k) {
    heap.push_back(rule(recv[0], recv[k], recv[k + 1]));
    total += heap.back().q;
    err += heap.back().err;
  }
  std::make_heap(heap.begin(), heap.end(), worse);
  int cells = static_cast<int>(heap.size());
  while (!heap.empty() && cells < kMaxFallbackCells && err > tolerance * std::abs(total) + kAbsTol * area) {
    std::pop_heap(heap.begin(), heap.end(), worse);
    const Tri t = heap.back();
    heap.pop_back();
    total -= t.q;
    err -= t.err;
    // Bisect the longest edge: relabel so that it is a-b.
    Vec3 a = t.a, b = t.b, c = t.c;
    const double ab = length(b - a), bc = length(c - b), ca = length(a - c);
    if (bc >= ab && bc >= ca) {
      const Vec3 o = a;
      a = b, b = c, c = o;
    } else if (ca >= ab && ca >= bc) {
      const Vec3 o = a;
      a = c, c = b, b = o;
    }
    const Vec3 m = (a + b) * 0.5;
    for (const Tri& child : {rule(a, m, c), rule(m, b, c)}) {
      total += child.q;
      err += child.err;
      heap.push_back(child);
      std::push_heap(heap.begin(), heap.end(), worse);
    }
    ++cells;
  }
  if (in.stats) in.stats->cells += cells;
  return total;
}

}  // namespace

double element_to_polygon(const Vec3* recv, int nr, const Vec3& recv_normal, const Vec3* poly,
                          int np, const Vec3& poly_normal, double plane_eps,
                          QuadratureStats* stats, double tolerance, const Vec3* occluders,
                          int occluder_count, ShadowScratch* scratch) {
  if (nr < 3 || np < 3) return 0.0;
  if (occluder_count > 0 && !scratch) occluder_count = 0;
  // The thresholds cost two pow()s: computed once per tolerance and thread, not per pair.
  thread_local double cached_tolerance = -1;
  thread_local Thresholds cached(1e-5);
  if (tolerance != cached_tolerance) {
    cached = Thresholds(tolerance);
    cached_tolerance = tolerance;
  }
  Vec3 centroid{0, 0, 0};
  for (int k = 0; k < np; ++k) centroid += poly[k];
  centroid = centroid / np;
  double radius2 = 0;
  for (int k = 0; k < np; ++k) {
    const Vec3 e = poly[k] - centroid;
    radius2 = std::max(radius2, dot(e, e));
  }
  Integrator in{{poly, np, poly_normal, poly[0], plane_eps, centroid, std::sqrt(radius2),
                 occluders, occluder_count, nullptr, scratch},
                recv_normal, stats, cached};
  // The receiver's area (the mean's denominator; fan pieces below 1e-12 of it are
  // rounding slivers).
  double area = 0;
  if (nr == 4) {
    area = 0.5 * length(cross(recv[2] - recv[0], recv[3] - recv[1]));
  } else {
    for (int k = 1; k + 1 < nr; ++k) area += triangle_area(recv[0], recv[k], recv[k + 1]);
  }
  in.min_piece = 1e-12 * area;
  in.budget_area = area;
  {
    // A shooter edge in the receiver's plane (a shared edge, or the receiver's edge
    // inside the shooter's): the integrand is log-singular along it, and the two rules can
    // agree on the first cell while both are wrong (1.3% for a floor triangle whose edge
    // lies inside a wall triangle's, at every tolerance from 1e-3 to 1e-5; measured,
    // test_point_to_polygon). Such a pair's cells are accepted kLineContactMinDepth
    // levels down at the earliest (a clip at the shooter's plane counts as one).
    double size = 0;
    for (int k = 0; k < nr; ++k) size = std::max(size, length(recv[k] - recv[0]));
    const double eps = 1e-9 * size + 2 * plane_eps;
    auto in_plane = [&](int k) { return std::abs(dot(recv_normal, poly[k] - recv[0])) <= eps; };
    for (int k = 0; k < np; ++k) {
      if (in_plane(k) && in_plane((k + 1) % np)) in.min_depth = kLineContactMinDepth;
      // A corner touching the receiver's plane alone (a point contact: vertex_on_cell).
      if (in_plane(k) && !in_plane((k + 1) % np) && !in_plane((k + np - 1) % np) && k < 32)
        in.point_contacts |= 1u << k;
    }
  }
  if (occluder_count > 0) {
    in.occluded_pair = true;
    Vec3 rc{0, 0, 0};
    for (int k = 0; k < nr; ++k) rc += recv[k];
    rc = rc / nr;
    if (dot(poly_normal, rc - poly[0]) > plane_eps)
      in.density_floor = point_to_polygon(rc, recv_normal, poly, np);
    double scale = 0;
    for (int k = 0; k < nr; ++k) scale = std::max(scale, length(recv[k] - centroid));
    thread_local Integrator::Cut cut_storage[Integrator::kMaxCuts];
    in.cuts = cut_storage;
    in.find_cuts(recv[0], scale + std::sqrt(radius2));
  }
  double integral = 0;
  if (nr == 4) {
    integral = in.cell(recv, 0);
  } else {
    for (int k = 1; k + 1 < nr; ++k) {
      // A triangle as a quad with a collapsed edge (a b c c): the bilinear map's Jacobian
      // vanishes there, the Gauss points stay inside, and the quads' anisotropic and forced
      // splits apply (isotropic triangle splits would cost 2^depth cells along a shared
      // edge).
      const Vec3 t[4] = {recv[0], recv[k], recv[k + 1], recv[k + 1]};
      integral += in.cell(t, 0);
    }
  }
  if (in.cells >= kMaxCells) integral = global_adaptive(in, recv, nr, tolerance, area);
  if (!(area > 0) || !std::isfinite(integral)) return 0.0;
  return std::min(1.0, std::max(0.0, integral / area));
}

}  // namespace detail

double point_to_polygon(const Vec3& p, const Vec3& n, const std::vector<Vec3>& poly) {
  return detail::point_to_polygon(p, n, poly.data(), static_cast<int>(poly.size()));
}

}  // namespace rad::solver
