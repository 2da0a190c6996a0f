// One row of the ray-cast form-factor matrix: patch -> every element that can see it.
//
// F(A_j -> patch) is Lambert's exact point kernel integrated over the receiving element
// by adaptive quadrature (kernels.h element_to_polygon). Visibility: the input triangles
// that may block the pair are found first (a box query on the BVH, plane tests and a GJK
// shaft test); a pair with none has V = 1 exactly; one with some is integrated with the
// occluded kernel (the patch minus the shadows, occlusion.cpp) or, with the rays method,
// gets stratified shadow rays -- `rays`, or fewer for a far pair that carries little of
// the row (kernels.h kFullRayShare) -- all of a block's rays traced together, before the
// quadrature, so that a pair every ray finds hidden costs none. Elements are taken in
// blocks of kBlock, in parallel.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels.h"
#include "rad/solver/form_factor.h"
#include "sampling.h"

namespace rad::solver {
namespace {

using detail::ConvexSampler;
using detail::kMaxCorners;

// Elements per parallel task: large enough that the per-block output vector and task
// overhead vanish next to the work (>= hundreds of plane tests), small enough to balance
// rows where only a few regions of the scene see the patch.
constexpr int kBlock = 512;

// Relative tolerance of the "in front of a plane" tests, times the square root of the
// area of the surface whose plane it is: coplanar pieces of different input polygons
// (a floor split in two) have centroid distances at rounding level and must not couple.
constexpr double kPlaneEps = 1e-7;
constexpr double kPi = 3.14159265358979323846;


// Largest distance from an element's centroid to its vertices.
double elem_radius(const meshing::Hierarchy& h, const meshing::Element& e) {
  double r2 = 0;
  for (int v : e.vertices) {
    const Vec3 d = h.vertices[static_cast<size_t>(v)] - e.centroid;
    r2 = std::max(r2, dot(d, d));
  }
  return std::sqrt(r2);
}

// Largest number of candidate occluders a pair is integrated with exactly; beyond it
// (a cluttered shaft) the shadow pieces would multiply, and rays are cheaper.
constexpr int kMaxExactOccluders = 24;

// With rays, the most candidates that survive the cheap tests for which a pair is still
// given the shaft test (beyond, it takes its rays: see the candidate loop).
constexpr int kShaftTests = 2;
// With the hidden-pair proof: the candidates of a receiving patch whose planes separate it
// from the shooter, largest piece first, that are tried on each element pair.
constexpr int kCoverTests = 4;

// A row sum above 1 + this (plus the row's own error bound) is scaled back to 1 (see the
// end of patch_row).
constexpr double kRowSumGuard = 1e-3;

// At most this many input triangles: find_candidates scans the row's list of triangles in
// front of the patch instead of querying the BVH.
constexpr int kScanTriangles = 256;

// How a pair's visibility is found.
enum class Vis : uint8_t {
  clear,  // no input triangle can block it: V = 1 exactly, no rays
  exact,  // occluded quadrature against its candidate occluders
  rays,   // stratified shadow rays, the kernel-weighted fraction
  hidden, // one convex piece of an input polygon covers every segment: V = 0 exactly
};

// A pair that passed the culling and has an unoccluded F > 0, waiting for its visibility.
struct Pair {
  int element;
  double f;        // (A_j / A_p) F(A_j -> patch): unoccluded, then (exact) occluded; < 0: not yet
  bool elem_front; // every element vertex in front of the patch's plane
  double d_cc, e_radius;  // centroid distance to the patch's centroid, element radius
  uint64_t hash;   // of (seed, patch, element): the pair's sample scrambles
  Vis vis;
  bool sampled;    // has sampling polygons (false: a sliver overlap, V = 1)
  int elem_first, elem_count;    // its sampling polygon on the element, in Scratch::poly
  int patch_first, patch_count;  // on the patch (patch_count 0: the whole patch)
  int occ_first, occ_count;      // its candidate occluders, in Scratch::occ (3 vertices each)
  SurfacePlane elem_plane;
  bool traced;                   // has had its rays
  int ray_first;                 // its rays in Scratch::from/to/hit (once traced)
  int nrays;                     // how many (pair_rays)
  double area_product;           // of its two sampled polygons (once traced)
  double v;                      // visibility once decided
};

// An input triangle that may block some segment between the patch and a receiving
// patch, with its plane (unit normal, offset) and on which sides of it the patch's
// corners lie (bit 0: in front, bit 1: behind), for the per-element tests.
struct Candidate {
  int triangle;
  Vec3 normal;
  double offset;
  uint8_t patch_side;
};

// A candidate's convex piece of its input polygon, for the hidden-pair proof: the
// triangle itself, or the convex quad it forms with its neighbour (a quad polygon is
// stored as two triangles sharing a diagonal), CCW about the plane's unit normal, with
// twice its area.
struct Piece {
  Vec3 normal;
  double offset;
  Vec3 v[4];
  int n = 0;
  double area2 = 0;
};

// Whether the convex piece c covers every segment between the convex polygons a (na
// vertices) and b (nb): its plane separates them strictly (margin eps) and every segment
// between their vertices crosses it inside the piece (by 1000 eps) -- then every
// segment between the two polygons does, since the crossing points of all of them lie in
// the hull of the vertex pairs' crossings. Exact (V = 0), not an estimate.
bool covers(const Piece& c, const Vec3* a, int na, const Vec3* b, int nb, double eps) {
  // Inside the piece by 1000 eps (1e-6 of the pair's size): far above the float rounding
  // of the traced rays, so that a pair proven hidden is one every shadow ray would find
  // hidden too (the rays are the plain reference it is tested against).
  const double inside = 1000 * eps;
  double da[2 * kMaxCorners], db[2 * kMaxCorners];
  double sa = 0;
  for (int i = 0; i < na; ++i) {
    da[i] = dot(c.normal, a[i]) - c.offset;
    if (i == 0) sa = da[i];
    if (!(std::abs(da[i]) > eps) || (da[i] > 0) != (sa > 0)) return false;
  }
  for (int k = 0; k < nb; ++k) {
    db[k] = dot(c.normal, b[k]) - c.offset;
    if (!(std::abs(db[k]) > eps) || (db[k] > 0) == (sa > 0)) return false;
  }
  Vec3 edge[4];
  double len[4];
  for (int e = 0; e < c.n; ++e) {
    edge[e] = c.v[(e + 1) % c.n] - c.v[e];
    len[e] = length(edge[e]);
  }
  for (int i = 0; i < na; ++i)
    for (int k = 0; k < nb; ++k) {
      const double t = da[i] / (da[i] - db[k]);
      const Vec3 x = a[i] + (b[k] - a[i]) * t;
      for (int e = 0; e < c.n; ++e)
        if (!(dot(c.normal, cross(edge[e], x - c.v[e])) > inside * len[e])) return false;
    }
  return true;
}

// What find_candidates needs of an input triangle that depends only on the row's patch,
// kept per worker thread for the row (`row` its stamp) so that each triangle is worked out
// once per row rather than once per receiving patch: its plane (unit normal, offset;
// degenerate: no normal), the farthest of its vertices in front of the patch's plane, and
// the patch corners' signed distances to its plane (least, greatest).
struct TriangleRow {
  uint64_t row = 0;
  bool degenerate;
  Vec3 normal;
  double offset, front, patch_min, patch_max;
};

// Per worker thread, reused across blocks and rows: no allocation per pair.
struct Scratch {
  std::vector<Pair> pairs;
  std::vector<Vec3> poly;
  std::vector<Vec3> from, to;
  std::vector<uint8_t> hit;
  std::vector<int> traced;  // the pairs whose rays are in from/to/hit, in order
  std::vector<const SurfacePlane*> planes;
  std::vector<int> far;  // pairs whose F is the centroid rule, batched
  std::vector<Vec3> far_pts, far_normals;
  std::vector<double> far_f;
  std::vector<int> box;               // triangles near a receiving patch
  std::vector<Candidate> candidates;  // those that may block it
  std::vector<Piece> coverers;        // exact: the pieces of those whose plane separates it from the shooter
  bool patch_hidden = false;          // one of them covers it whole
  std::vector<Vec3> occ;             // per pair, the vertices of its candidate occluders
  detail::ShadowScratch shadow;
  std::vector<Vec3> hull = std::vector<Vec3>(4 * kMaxCorners);  // a pair's shaft points
  std::vector<TriangleRow> triangle_row;  // indexed by input triangle
};

// A stamp per patch_row call, for Scratch::triangle_row (0: never computed).
std::atomic<uint64_t> row_stamps{0};

// An axis-aligned box, grown point by point: the query box of a pair and its test.
struct Box {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void grow(const Vec3* p, int n) {
    for (int k = 0; k < n; ++k) {
      lo = {std::min(lo.x, p[k].x), std::min(lo.y, p[k].y), std::min(lo.z, p[k].z)};
      hi = {std::max(hi.x, p[k].x), std::max(hi.y, p[k].y), std::max(hi.z, p[k].z)};
    }
  }
  // The triangle t[0..2] wholly outside the box widened by eps.
  bool misses(const Vec3* t, double eps) const {
    for (int a = 0; a < 3; ++a) {
      const double t0 = t[0][a], t1 = t[1][a], t2 = t[2][a];
      if (std::max({t0, t1, t2}) < lo[a] - eps || std::min({t0, t1, t2}) > hi[a] + eps) return true;
    }
    return false;
  }
};

// Kernel-weighted visibility sums over n rays: w = cos_e cos_p / r^4 of each ray.
void add_weights(const Vec3* from, const Vec3* to, const uint8_t* hit, int n,
                 const Vec3& elem_normal, const Vec3& patch_normal, double& wsum, double& vsum) {
  for (int i = 0; i < n; ++i) {
    const Vec3 d = to[i] - from[i];
    const double r2 = dot(d, d);
    const double ce = dot(elem_normal, d), cp = -dot(patch_normal, d);
    const double w = (r2 > 0 && ce > 0 && cp > 0) ? ce * cp / (r2 * r2) : 0.0;
    wsum += w;
    if (hit[i]) vsum += w;
  }
}

// Ray ends i in [first, last) of a pair's stratified sequence, appended to from/to.
void sample_rays(const ConvexSampler& elem, const ConvexSampler& patch, uint64_t pair_hash, int m,
                 int first, int last, std::vector<Vec3>& from, std::vector<Vec3>& to) {
  const detail::Scramble2 se = detail::make_scramble(pair_hash);
  const detail::Scramble2 sp = detail::make_scramble(detail::mix64(pair_hash ^ 0x5bd1e995u));
  const size_t base = from.size();
  from.resize(base + static_cast<size_t>(last - first));
  to.resize(from.size());
  Vec3* f = &from[base];
  Vec3* t = &to[base];
  if (m <= 8) {
    // The common case (<= 256 rays per pair): the points in batches of 8.
    alignas(64) double eu[8], ev[8], pu[8], pv[8];
    for (int i = first; i < last; i += 8) {
      const int c = std::min(8, last - i);
      detail::sample_2d_pairs8(static_cast<uint32_t>(i), se, sp, m, eu, ev, pu, pv);
      for (int l = 0; l < c; ++l) {
        *f++ = elem.sample(eu[l], ev[l]);
        *t++ = patch.sample(pu[l], pv[l]);
      }
    }
    return;
  }
  for (int i = first; i < last; ++i) {
    double u, v;
    detail::sample_2d(static_cast<uint32_t>(i), se, m, false, u, v);
    *f++ = elem.sample(u, v);
    detail::sample_2d(static_cast<uint32_t>(i), sp, m, true, u, v);
    *t++ = patch.sample(u, v);
  }
}

}  // namespace

namespace detail {

std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed,
                                       double quadrature_tolerance, VisibilityMethod method,
                                       RowVisibilityStats* stats, bool prove_hidden,
                                       double full_ray_share, const std::vector<char>* receivers) {
  if (!(quadrature_tolerance > 0 && quadrature_tolerance < 1))
    throw std::invalid_argument("patch_row: quadrature tolerance must be in (0, 1)");
  if (patch < 0 || patch >= static_cast<int>(hierarchy.patches.size()))
    throw std::out_of_range("patch_row: patch " + std::to_string(patch) + " out of range");
  const meshing::Patch& P = hierarchy.patches[patch];
  const int nc = static_cast<int>(P.corners.size());
  if (nc < 3 || nc > kMaxCorners)
    throw std::invalid_argument("patch_row: patch " + std::to_string(patch) + " has " +
                                std::to_string(nc) + " corners (3.." +
                                std::to_string(kMaxCorners) + " supported)");
  if (!(P.area > 0)) return {};
  const Vec3* corners = P.corners.data();
  const double inv_area = 1.0 / P.area;
  const double eps_p = kPlaneEps * std::sqrt(P.area);

  const SurfacePlane patch_plane{P.centroid, P.normal};
  double patch_radius = 0;
  for (int k = 0; k < nc; ++k) patch_radius = std::max(patch_radius, length(corners[k] - P.centroid));
  ConvexSampler full_patch;
  const bool patch_ok = full_patch.init(corners, nc);
  if (!patch_ok) return {};
  Box patch_box;
  patch_box.grow(corners, nc);
  const auto& tri_v = hierarchy.triangle_vertices;
  const auto& tri_poly = hierarchy.triangle_polygon;

  // The convex piece of candidate c (triangle t of input polygon tp, vertices tv): with
  // the neighbour that shares its diagonal (a b c + a c d, one plane, a b c d convex),
  // else the triangle itself.
  auto make_piece = [&](const Candidate& cand, int tp, const Vec3* tv, double eps) {
    const int t = cand.triangle;
    Piece c;
    c.normal = cand.normal;
    c.offset = cand.offset;
    c.n = 3;
    c.v[0] = tv[0];
    c.v[1] = tv[1];
    c.v[2] = tv[2];
    for (int nb : {t - 1, t + 1}) {
      if (nb < 0 || nb >= static_cast<int>(tri_poly.size()) || tri_poly[static_cast<size_t>(nb)] != tp) continue;
      const Vec3* t0 = nb > t ? tv : &tri_v[3 * static_cast<size_t>(nb)];
      const Vec3* t1 = nb > t ? &tri_v[3 * static_cast<size_t>(nb)] : tv;
      if (!(t0[0] == t1[0]) || !(t0[2] == t1[1])) continue;
      const Vec3 quad[4] = {t0[0], t0[1], t0[2], t1[2]};
      bool convex = std::abs(dot(c.normal, quad[3]) - c.offset) <= eps;
      for (int k = 0; k < 4 && convex; ++k)
        convex = dot(c.normal, cross(quad[(k + 1) % 4] - quad[k], quad[(k + 2) % 4] - quad[(k + 1) % 4])) > 0;
      if (!convex) continue;
      for (int k = 0; k < 4; ++k) c.v[k] = quad[k];
      c.n = 4;
      break;
    }
    c.area2 = length(cross(c.v[1] - c.v[0], c.v[2] - c.v[0]));
    if (c.n == 4) c.area2 += length(cross(c.v[2] - c.v[0], c.v[3] - c.v[0]));
    return c;
  };

  // The candidate occluders of a receiving polygon q (nq corners, normal qn, of input
  // polygon qpoly: the receiving patch, once per patch) into `out`: the input triangles
  // in the box of both that may block a segment between them (`box`: scratch).
  const uint64_t row_stamp = ++row_stamps;
  // A small scene: the triangles with a vertex in front of the patch's plane, listed once
  // per row and scanned with the box test, cost less than a BVH query per receiving patch
  // (the room: 6% of its form-factor time in the queries). Only triangles wholly outside
  // the box are dropped, as by the query: none of those can meet a segment between the two.
  const bool scan_front = tri_poly.size() <= static_cast<size_t>(kScanTriangles);
  std::vector<int> front_triangles;
  if (scan_front)
    for (size_t t = 0; t < tri_poly.size(); ++t) {
      const Vec3* tv = &tri_v[3 * t];
      bool front = false;
      for (int k = 0; k < 3 && !front; ++k) front = dot(P.normal, tv[k] - corners[0]) > 0;
      if (front && tri_poly[t] != P.polygon) front_triangles.push_back(static_cast<int>(t));
    }
  auto find_candidates = [&](Scratch& S, const Vec3* q, int nq, const Vec3& qn, int qpoly) {
    if (S.triangle_row.size() < tri_poly.size()) S.triangle_row.resize(tri_poly.size());
    std::vector<int>& box = S.box;
    std::vector<Candidate>& out = S.candidates;
    out.clear();
    box.clear();
    S.coverers.clear();
    S.patch_hidden = false;
    Box b = patch_box;
    b.grow(q, nq);
    const double eps = 1e-9 * length(b.hi - b.lo);
    if (scan_front) {
      for (int t : front_triangles)
        if (!b.misses(&tri_v[3 * static_cast<size_t>(t)], eps)) box.push_back(t);
    } else {
      vis.triangles_in_box(b.lo, b.hi, box);
    }
    // A point inside each polygon (the vertex mean): a piece that covers the two whole
    // covers the segment between these, so only a candidate whose own triangle that
    // segment crosses is given the full cover test (its piece is the only one that can).
    Vec3 qc{0, 0, 0};
    for (int k = 0; k < nq; ++k) qc += q[k];
    qc = qc / nq;
    const bool exact = method == VisibilityMethod::exact;
    int nh = -1;  // the shaft's points in S.hull, gathered on the first test
    for (int t : box) {
      const int tp = tri_poly[static_cast<size_t>(t)];
      if (tp == P.polygon || tp == qpoly) continue;
      const Vec3* tv = &tri_v[3 * static_cast<size_t>(t)];
      TriangleRow& tr = S.triangle_row[static_cast<size_t>(t)];
      if (tr.row != row_stamp) {
        tr.row = row_stamp;
        tr.front = -1e300;
        for (int k = 0; k < 3; ++k) tr.front = std::max(tr.front, dot(P.normal, tv[k] - corners[0]));
        const Vec3 tn = cross(tv[1] - tv[0], tv[2] - tv[0]);
        const double tlen = length(tn);
        tr.degenerate = !(tlen > 0);
        if (!tr.degenerate) {
          tr.normal = tn / tlen;
          tr.offset = dot(tr.normal, tv[0]);
          tr.patch_min = 1e300;
          tr.patch_max = -1e300;
          for (int k = 0; k < nc; ++k) {
            const double d = dot(tr.normal, corners[k]) - tr.offset;
            tr.patch_min = std::min(tr.patch_min, d);
            tr.patch_max = std::max(tr.patch_max, d);
          }
        }
      }
      // may_block's tests (kernels.h), sharing the candidate's plane: on or behind either
      // surface's plane, it blocks nothing (every segment between them leaves that plane
      // into its front); then both surfaces on one closed side of its plane.
      if (!(tr.front > eps) || tr.degenerate) continue;  // a degenerate triangle blocks nothing
      bool q_behind = true;
      for (int k = 0; k < 3 && q_behind; ++k) q_behind = !(dot(qn, tv[k] - q[0]) > eps);
      if (q_behind) continue;
      Candidate c;
      c.triangle = t;
      c.normal = tr.normal;
      c.offset = tr.offset;
      c.patch_side = static_cast<uint8_t>((tr.patch_max > eps ? 1 : 0) | (tr.patch_min < -eps ? 2 : 0));
      uint8_t q_side = 0;
      bool q_all_front = true, q_all_back = true;  // strictly, by eps
      for (int k = 0; k < nq; ++k) {
        const double d = dot(c.normal, q[k]) - c.offset;
        if (d > eps) q_side |= 1; else q_all_front = false;
        if (d < -eps) q_side |= 2; else q_all_back = false;
      }
      if ((c.patch_side | q_side) != 3) continue;
      // The shaft test (GJK) here only for exact visibility, where every candidate costs
      // in each kernel evaluation; for rays the plane tests (the elements' few GJK tests
      // come after): on the office the patch-level GJK tests cost a quarter of the
      // form-factor time and saved fewer rays than that.
      if (exact) {
        if (nh < 0) {
          nh = 0;
          for (int k = 0; k < nc; ++k) S.hull[static_cast<size_t>(nh++)] = corners[k];
          for (int k = 0; k < nq && nh < 4 * kMaxCorners; ++k) S.hull[static_cast<size_t>(nh++)] = q[k];
        }
        if (!detail::hulls_intersect(tv, 3, S.hull.data(), nh, eps)) continue;
      }
      // The hidden-pair proof's candidates: planes that separate the receiving polygon
      // from the shooter (every element pair inside is then separated too). Exact
      // visibility keeps them all, with their convex pieces, for the per-element tries;
      // the whole receiving polygon is tried only against a piece whose triangle the
      // centroid segment crosses.
      const bool separates = (c.patch_side == 1 && q_all_back) || (c.patch_side == 2 && q_all_front);
      if (prove_hidden && separates) {
        bool crossed = false;
        if (!S.patch_hidden) {
          const double d0 = dot(c.normal, qc) - c.offset, d1 = dot(c.normal, P.centroid) - c.offset;
          const Vec3 x = qc + (P.centroid - qc) * (d0 / (d0 - d1));
          crossed = true;
          for (int e = 0; e < 3 && crossed; ++e)
            crossed = dot(c.normal, cross(tv[(e + 1) % 3] - tv[e], x - tv[e])) >= -eps * length(tv[(e + 1) % 3] - tv[e]);
        }
        if (exact || crossed) {
          const Piece piece = make_piece(c, tp, tv, eps);
          if (exact) S.coverers.push_back(piece);
          if (crossed && covers(piece, q, nq, corners, nc, eps)) S.patch_hidden = true;
        }
      }
      out.push_back(c);
    }
    // Largest piece first: the likeliest to cover an element pair (only exact visibility
    // tries them per element).
    if (S.coverers.size() > 1 && method == VisibilityMethod::exact)
      std::stable_sort(S.coverers.begin(), S.coverers.end(),
                       [](const Piece& x, const Piece& y) { return x.area2 > y.area2; });
  };

  const int n = static_cast<int>(hierarchy.elements.size());
  const int blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<FormFactorEntry>> parts(static_cast<size_t>(blocks));
  std::vector<RowVisibilityStats> part_stats(static_cast<size_t>(blocks));

  const double one_point = detail::one_point_ratio(quadrature_tolerance);
  const int m = rays > 0 ? detail::net_digits(rays) : 2;
  // Whether a pair's ray count depends on its share of the row (see kFullRayShare): a far
  // pair, when fewer rays than `rays` are allowed at all; every other takes all `rays`.
  auto share_decides = [&](const Pair& pr) {
    return full_ray_share > 0 && rays > kMinPairRays && patch_radius + pr.e_radius < kFarPairRatio * pr.d_cc;
  };
  // The rays of such a pair carrying `share` of the row: rays * share / full_ray_share
  // rounded up to a power of two, in [kMinPairRays, rays] (all of them when the share is
  // unknown: not positive).
  auto pair_rays = [&](double share) {
    if (!(share > 0)) return rays;
    const double want = rays * share / full_ray_share;
    int k = kMinPairRays;
    while (k < want && k < rays) k *= 2;
    return std::min(k, rays);
  };

  // (A_j / A_p) F(A_j -> patch) of every pair of the block still without it (f < 0):
  // Lambert's point kernel averaged over the element by adaptive quadrature (the centroid
  // alone is off by O((h/d)^2) for close pairs) -- past the pair's candidate occluders
  // for an exact pair. A far element wholly in front with no occluders -- its diameter
  // over a lower bound of its distance to the patch below the quadrature's one-point
  // threshold -- is what the quadrature would integrate by the centroid rule anyway:
  // those are done without its set-up, their centroids 4 at a time in the vectorised
  // kernel.
  auto is_far = [&](const Pair& pr) {
    return pr.vis != Vis::exact && pr.elem_front && pr.d_cc - patch_radius > 0 &&
           2 * pr.e_radius < one_point * (pr.d_cc - patch_radius);
  };
  // The centroid rule of the pairs S.far lists, into S.far_f: (A_j / A_p) F(centroid_j ->
  // patch), 4 at a time in the vectorised kernel.
  auto centroid_rule = [&](Scratch& S) {
    const size_t nf = S.far.size();
    S.far_pts.resize(nf);
    S.far_normals.resize(nf);
    S.far_f.resize(nf);
    for (size_t i = 0; i < nf; ++i) {
      const meshing::Element& e =
          hierarchy.elements[static_cast<size_t>(S.pairs[static_cast<size_t>(S.far[i])].element)];
      S.far_pts[i] = e.centroid;
      S.far_normals[i] = e.normal;
    }
    if (nf > 0)
      detail::point_to_polygon_batch(S.far_pts.data(), S.far_normals.data(), static_cast<int>(nf),
                                     corners, nc, S.far_f.data());
    for (size_t i = 0; i < nf; ++i)
      S.far_f[i] *= hierarchy.elements[static_cast<size_t>(S.pairs[static_cast<size_t>(S.far[i])].element)].area * inv_area;
  };
  auto integrate = [&](Scratch& S, Vec3* elem_pts) {
    S.far.clear();
    for (size_t i = 0; i < S.pairs.size(); ++i) {
      Pair& pr = S.pairs[i];
      if (!(pr.f < 0)) continue;
      const bool exact = pr.vis == Vis::exact;
      if (is_far(pr)) {
        S.far.push_back(static_cast<int>(i));
        continue;
      }
      const meshing::Element& e = hierarchy.elements[static_cast<size_t>(pr.element)];
      const int ne = static_cast<int>(e.vertices.size());
      // The element's vertices: kept in round 1 as its sampling polygon when it lies
      // wholly in front, else gathered again (the polygon kept is the clipped one).
      const Vec3* pts = elem_pts;
      if (pr.elem_front && pr.elem_count == ne) {
        pts = &S.poly[static_cast<size_t>(pr.elem_first)];
      } else {
        for (int k = 0; k < ne; ++k)
          elem_pts[k] = hierarchy.vertices[static_cast<size_t>(e.vertices[static_cast<size_t>(k)])];
      }
      S.shadow.overflow = false;
      const double mean = detail::element_to_polygon(
          pts, ne, e.normal, corners, nc, P.normal, eps_p, nullptr, quadrature_tolerance,
          exact ? &S.occ[static_cast<size_t>(pr.occ_first) * 3] : nullptr, exact ? pr.occ_count : 0,
          exact ? &S.shadow : nullptr);
      if (exact && S.shadow.overflow) {
        // Too fragmented to follow exactly: its rays, in round 2, with the unoccluded F.
        pr.vis = Vis::rays;
        pr.f = e.area * inv_area *
               detail::element_to_polygon(pts, ne, e.normal, corners, nc, P.normal, eps_p, nullptr,
                                          quadrature_tolerance);
        continue;
      }
      pr.f = e.area * inv_area * mean;
    }
    centroid_rule(S);
    for (size_t i = 0; i < S.far.size(); ++i) S.pairs[static_cast<size_t>(S.far[i])].f = S.far_f[i];
  };

  // The rays of every ray pair of the block that has none yet, traced together in full
  // 16-wide packets of neighbouring pairs, and its visibility from them: the
  // kernel-weighted mean of its ray visibilities, V = sum_i K_i v_i / sum_i K_i,
  // K_i = cos_e cos_p / r^4 of ray i, not the plain fraction of rays. F = F_unoccluded * V
  // is exact only with the weighted mean (V is the fraction of the pair's *energy* that
  // gets through); the plain fraction weights the ray ends uniformly, which biases partly
  // hidden pairs whose kernel varies across them. Each ray pair takes the count its share
  // of the row gives it (pair_rays), fixed before any of its rays is traced: deciding on
  // the first few and stopping is what biased the rows (docs/conventions.md).
  // A pair without F yet that every ray finds hidden gets, in place of F, the estimate of
  // its unoccluded F from its rays' kernel (for the row's noise estimate only: it carries
  // nothing), so that integrate() skips it.
  auto trace_pending = [&](Scratch& S, ConvexSampler& es, ConvexSampler& ps) {
    S.from.clear();
    S.to.clear();
    S.planes.clear();
    S.traced.clear();
    // The share of the row each far pending pair carries, for its ray count: its F where
    // known, else the centroid rule (exactly its F when the quadrature would take that
    // rule too, is_far, and then kept; else an estimate: a wrong one costs noise, not bias).
    S.far.clear();
    for (size_t i = 0; i < S.pairs.size(); ++i) {
      Pair& pr = S.pairs[i];
      if (pr.vis != Vis::rays || pr.traced || !pr.sampled) continue;
      if (!share_decides(pr))
        pr.nrays = rays;
      else if (pr.f < 0)
        S.far.push_back(static_cast<int>(i));
      else
        pr.nrays = pair_rays(pr.f);
    }
    centroid_rule(S);
    for (size_t k = 0; k < S.far.size(); ++k) {
      Pair& pr = S.pairs[static_cast<size_t>(S.far[k])];
      if (is_far(pr)) pr.f = S.far_f[k];
      pr.nrays = pair_rays(S.far_f[k]);
    }
    for (size_t i = 0; i < S.pairs.size(); ++i) {
      Pair& pr = S.pairs[i];
      if (pr.vis != Vis::rays || pr.traced || !pr.sampled) continue;
      const ConvexSampler* psp = &full_patch;
      if (!es.init(&S.poly[static_cast<size_t>(pr.elem_first)], pr.elem_count) ||
          (pr.patch_count > 0 && !ps.init(&S.poly[static_cast<size_t>(pr.patch_first)], pr.patch_count))) {
        pr.sampled = false;  // degenerate: a sliver at rounding level, V = 1 (see the loop)
        continue;
      }
      if (pr.patch_count > 0) psp = &ps;
      pr.traced = true;
      pr.area_product = es.area() * psp->area();
      pr.ray_first = static_cast<int>(S.from.size());
      S.traced.push_back(static_cast<int>(i));
      sample_rays(es, *psp, pr.hash, m, 0, pr.nrays, S.from, S.to);
      // The start plane of each ray, for the coplanarity filter.
      S.planes.insert(S.planes.end(), static_cast<size_t>(pr.nrays), &pr.elem_plane);
    }
    if (S.from.empty()) return;
    S.hit.resize(S.from.size());
    vis.count_visible_batch(S.from.data(), S.to.data(), static_cast<int>(S.from.size()),
                            S.planes.data(), &patch_plane, S.hit.data());
    for (int i : S.traced) {
      Pair& pr = S.pairs[static_cast<size_t>(i)];
      double wsum = 0, vsum = 0;
      const size_t f1 = static_cast<size_t>(pr.ray_first);
      const int nr = pr.nrays;
      add_weights(&S.from[f1], &S.to[f1], &S.hit[f1], nr, pr.elem_plane.normal, P.normal, wsum, vsum);
      int seen = 0;
      for (int k = 0; k < nr; ++k) seen += S.hit[f1 + static_cast<size_t>(k)];
      // All weights 0 (ray ends at rounding level of the planes): the plain fraction.
      pr.v = (!(wsum > 0) || !std::isfinite(wsum)) ? static_cast<double>(seen) / nr
                                                   : std::min(1.0, vsum / wsum);
      if (pr.v == 0 && pr.f < 0)
        pr.f = std::isfinite(wsum) ? pr.area_product * (wsum / nr) / (kPi * P.area) : 0.0;
    }
  };

  tbb::parallel_for(tbb::blocked_range<int>(0, blocks), [&](const tbb::blocked_range<int>& r) {
    thread_local Scratch scratch;
    Scratch& S = scratch;
    Vec3 elem_pts[kMaxCorners];
    Vec3 clipped[2 * kMaxCorners];
    ConvexSampler elem_sampler, clipped_patch, es, ps;

    for (int b = r.begin(); b != r.end(); ++b) {
      S.pairs.clear();
      S.poly.clear();
      S.occ.clear();
      RowVisibilityStats& st = part_stats[static_cast<size_t>(b)];
      const int end = std::min(n, (b + 1) * kBlock);

      // Per element of the block: culling, the facing parts, and the pair's candidate
      // occluders (the receiving patch's first, then the element's own).
      int verdict_patch = -1, candidate_patch = -1;
      for (int j = b * kBlock; j < end; ++j) {
        const meshing::Element& e = hierarchy.elements[static_cast<size_t>(j)];
        // Same input polygon: coplanar, F = 0 (for a non-convex polygon, split into
        // patches, this is what keeps its pieces from "seeing" each other).
        if (e.polygon == P.polygon) continue;
        if (receivers && !(e.patch >= 0 && static_cast<size_t>(e.patch) < receivers->size() &&
                           (*receivers)[static_cast<size_t>(e.patch)]))
          continue;
        // Whole receiving patches first (elements come patch by patch, each inside its
        // patch's convex outline, in its plane): one that lies wholly behind the shooter's
        // plane, or with the shooter wholly behind its own, is skipped with all its
        // elements -- the tests below would reject each of them.
        const bool has_patch = e.patch >= 0 && e.patch < static_cast<int>(hierarchy.patches.size());
        if (e.patch != verdict_patch && has_patch) {
          verdict_patch = e.patch;
          const meshing::Patch& Q = hierarchy.patches[static_cast<size_t>(e.patch)];
          const int last = std::min(end, Q.first_element + Q.element_count);
          if (Q.first_element <= j && last > j + 1) {
            bool q_in_front = false, p_in_front = false;
            for (const Vec3& c : Q.corners) q_in_front |= dot(P.normal, c - P.centroid) > eps_p;
            // The shooter against the receiving patch's plane, with a margin far above
            // rounding and below every element's own eps_e test.
            const double eps_q = -kPlaneEps * std::sqrt(Q.area);
            for (int k = 0; k < nc; ++k) p_in_front |= dot(Q.normal, corners[k] - Q.centroid) > eps_q;
            if (!q_in_front || !p_in_front) {
              j = last - 1;
              continue;
            }
          }
        }
        const int ne = static_cast<int>(e.vertices.size());
        if (ne < 3 || ne > kMaxCorners)
          throw std::invalid_argument("patch_row: element " + std::to_string(j) + " has " +
                                      std::to_string(ne) + " vertices");
        // Cheap reject first (most pairs of a big scene): the element's bounding sphere
        // wholly behind the patch's plane.
        const double side_c = dot(P.normal, e.centroid - P.centroid);
        const double e_radius = elem_radius(hierarchy, e);
        if (side_c <= eps_p && side_c + e_radius <= eps_p) continue;
        bool elem_front = true, elem_any_front = false;
        for (int k = 0; k < ne; ++k) {
          elem_pts[k] = hierarchy.vertices[static_cast<size_t>(e.vertices[k])];
          if (dot(P.normal, elem_pts[k] - P.centroid) <= eps_p)
            elem_front = false;
          else
            elem_any_front = true;
        }
        // Every point of the element on or behind the patch's plane: F = 0. An element
        // straddling the plane keeps the part in front (the quadrature zeroes the rest).
        if (!elem_any_front) continue;
        const double eps_e = kPlaneEps * std::sqrt(e.area);
        bool any_front = false, all_front = true;
        for (int k = 0; k < nc; ++k) {
          if (dot(e.normal, corners[k] - e.centroid) > eps_e)
            any_front = true;
          else
            all_front = false;
        }
        if (!any_front) continue;

        Pair pr{};
        pr.element = j;
        pr.elem_front = elem_front;
        pr.d_cc = length(e.centroid - P.centroid);
        pr.e_radius = e_radius;
        pr.f = -1.0;
        pr.v = 1.0;
        pr.vis = Vis::clear;
        pr.traced = false;
        pr.nrays = rays;
        pr.elem_count = 0;
        if (rays > 0) {
          // The parts of each surface that face the other: ray ends are sampled there (a
          // ray from behind the patch's plane, or to behind the element's, carries no
          // energy, and counting it would bias V), and the shaft test uses them.
          bool ok;
          pr.elem_first = static_cast<int>(S.poly.size());
          if (elem_front) {
            // The element whole: a meshed element has area, and trace_pending checks the
            // sampler it builds (initialising one here for every pair cost 5% of the
            // office's form factors).
            ok = true;
            S.poly.insert(S.poly.end(), elem_pts, elem_pts + ne);
          } else {
            const int mc = detail::clip_to_half_space(elem_pts, ne, P.centroid, P.normal, eps_p,
                                                      clipped);
            ok = mc >= 3 && elem_sampler.init(clipped, mc);
            if (ok) S.poly.insert(S.poly.end(), clipped, clipped + mc);
          }
          pr.elem_count = static_cast<int>(S.poly.size()) - pr.elem_first;
          pr.patch_first = static_cast<int>(S.poly.size());
          pr.patch_count = 0;
          if (ok && !all_front) {
            const int mc = detail::clip_to_half_space(corners, nc, e.centroid, e.normal, eps_e,
                                                      clipped);
            ok = mc >= 3 && clipped_patch.init(clipped, mc);
            if (ok) {
              S.poly.insert(S.poly.end(), clipped, clipped + mc);
              pr.patch_count = mc;
            }
          }
          // Degenerate overlap (a sliver at rounding level): its F is negligible; keep the
          // unoccluded value rather than inventing a visibility.
          pr.sampled = ok;
          if (ok) {
            // The receiving patch's candidate occluders, once per patch (an element
            // without a patch, which no built hierarchy has, stands for itself).
            if (!has_patch) {
              candidate_patch = -1;
              find_candidates(S, elem_pts, ne, e.normal, e.polygon);
            } else if (e.patch != candidate_patch) {
              candidate_patch = e.patch;
              const meshing::Patch& Q = hierarchy.patches[static_cast<size_t>(e.patch)];
              find_candidates(S, Q.corners.data(), static_cast<int>(Q.corners.size()), Q.normal, Q.polygon);
            }
            // The element's own candidates among them, against the parts that face (and
            // inside their box).
            pr.occ_first = static_cast<int>(S.occ.size() / 3);
            bool ray_blocked = false;  // rays: whether anything may block (not what)
            bool hidden = false;       // a candidate's piece covers the whole pair
            if (!S.candidates.empty()) {
              const Vec3* ep = &S.poly[static_cast<size_t>(pr.elem_first)];
              const bool patch_was_clipped = pr.patch_count > 0;
              const Vec3* pp = patch_was_clipped ? &S.poly[static_cast<size_t>(pr.patch_first)] : corners;
              const int pn = patch_was_clipped ? pr.patch_count : nc;
              const double eps = 1e-9 * (pr.d_cc + patch_radius + e_radius);
              Box pair_box;
              pair_box.grow(ep, pr.elem_count);
              pair_box.grow(pp, pn);
              // may_block's tests in order of cost, its plane tests against the element's
              // and the patch's planes already passed by the receiving patch (the same
              // planes): the box, then whether the candidate's plane separates the two
              // facing parts (the patch's side cached per candidate), then the shaft
              // (GJK against the hull of both, built once per element).
              auto straddles = [&](const Candidate& c) {
                bool pos, neg;
                if (patch_was_clipped) {
                  pos = neg = false;
                  for (int k = 0; k < pn; ++k) {
                    const double d = dot(c.normal, pp[k]) - c.offset;
                    pos |= d > eps;
                    neg |= d < -eps;
                  }
                } else {
                  pos = (c.patch_side & 1) != 0;
                  neg = (c.patch_side & 2) != 0;
                }
                for (int k = 0; k < pr.elem_count && !(pos && neg); ++k) {
                  const double d = dot(c.normal, ep[k]) - c.offset;
                  pos |= d > eps;
                  neg |= d < -eps;
                }
                return pos && neg;
              };
              // The hull's points (both facing parts) gathered on the first shaft test:
              // most pairs need none, and the array is kMaxCorners-sized.
              int nh = -1;
              auto in_shaft = [&](const Vec3* tv) {
                if (nh < 0) {
                  nh = 0;
                  for (int k = 0; k < pr.elem_count && nh < 4 * kMaxCorners; ++k) S.hull[static_cast<size_t>(nh++)] = ep[k];
                  for (int k = 0; k < pn && nh < 4 * kMaxCorners; ++k) S.hull[static_cast<size_t>(nh++)] = pp[k];
                }
                return detail::hulls_intersect(tv, 3, S.hull.data(), nh, eps);
              };
              // A candidate whose plane separates the pair may cover it whole (covers():
              // a wall between two rooms, a block's face between the floor and the
              // ceiling): then V = 0 exactly, with no rays and no quadrature. Cornell
              // box: half of the pairs exact visibility would integrate, 1.12x faster
              // (docs/performance.md).
              if (S.patch_hidden) {
                hidden = true;
              } else {
                // Per element only for exact visibility, where a hidden pair saves its
                // quadrature past every occluder; with rays the tries cost more than the
                // rays they save (the office: 22.5 s against 19.3 s).
                const int tries = method == VisibilityMethod::exact
                                      ? std::min(kCoverTests, static_cast<int>(S.coverers.size()))
                                      : 0;
                for (int k = 0; k < tries && !hidden; ++k) {
                  hidden = covers(S.coverers[static_cast<size_t>(k)], ep, pr.elem_count, pp, pn, eps);
                }
              }
              if (hidden) {
                // V = 0: nothing to gather
              } else if (method == VisibilityMethod::exact) {
                for (const Candidate& c : S.candidates) {
                  const Vec3* tv = &tri_v[3 * static_cast<size_t>(c.triangle)];
                  if (!pair_box.misses(tv, eps) && straddles(c) && in_shaft(tv)) S.occ.insert(S.occ.end(), tv, tv + 3);
                }
              } else {
                // Rays need only whether anything may block, not what: the cheap tests
                // on every candidate, the shaft test (GJK, ~10x their cost, about that of
                // a few rays) only when at most kShaftTests remain -- past that the rays
                // are cheaper than proving the pair clear. A clear pair that takes rays
                // gets V = 1 from them exactly (every ray visible).
                int near[kShaftTests], count = 0;
                for (const Candidate& c : S.candidates) {
                  const Vec3* tv = &tri_v[3 * static_cast<size_t>(c.triangle)];
                  if (pair_box.misses(tv, eps) || !straddles(c)) continue;
                  if (count < kShaftTests) near[count] = c.triangle;
                  if (++count > kShaftTests) break;
                }
                ray_blocked = count > kShaftTests;
                for (int k = 0; k < count && !ray_blocked; ++k)
                  ray_blocked = in_shaft(&tri_v[3 * static_cast<size_t>(near[k])]);
              }
            }
            pr.occ_count = static_cast<int>(S.occ.size() / 3) - pr.occ_first;
            if (hidden) {
              pr.vis = Vis::hidden;
              pr.f = 0;  // nothing to integrate
              pr.v = 0;
            } else if (ray_blocked || pr.occ_count > kMaxExactOccluders)
              pr.vis = Vis::rays;
            else if (pr.occ_count > 0)
              pr.vis = Vis::exact;
            pr.hash = detail::hash3(seed, static_cast<uint64_t>(patch), static_cast<uint64_t>(j));
            pr.elem_plane = {e.centroid, e.normal};
          }
        }
        S.pairs.push_back(pr);
      }
      if (S.pairs.empty()) continue;
      auto& out = parts[static_cast<size_t>(b)];

      // The ray pairs' rays first, so that a pair every ray finds hidden costs no
      // quadrature (on the office a third of the ray pairs); then F of every pair that can
      // still carry energy: unoccluded (clear and ray pairs) or exactly occluded; then the
      // rays of exact pairs that fell back to them (their visible region too fragmented).
      trace_pending(S, es, ps);
      integrate(S, elem_pts);
      trace_pending(S, es, ps);

      for (Pair& pr : S.pairs) {
        if (pr.vis == Vis::hidden) {
          ++st.hidden;
          continue;
        }
        if (pr.vis == Vis::clear || !pr.sampled) {
          ++st.clear;
          continue;
        }
        if (pr.vis == Vis::exact) {
          ++st.exact;
          st.exact_bound += quadrature_tolerance * std::max(pr.f, 0.0);
          continue;
        }
        ++st.rays;
        st.ray_count += static_cast<uint64_t>(pr.nrays);
        // Its standard error, as of independent rays (stratified ones do better): with a
        // 1/N floor, so that a pair whose rays all agree is not taken as certain.
        const double var = (pr.v * (1 - pr.v) + 1.0 / pr.nrays) / pr.nrays;
        st.ray_variance += pr.f * pr.f * var;
      }
      for (const Pair& pr : S.pairs) {
        if (!(pr.v > 0) || !(pr.f > 0)) continue;
        const float value = static_cast<float>(pr.f * pr.v);
        if (value > 0) out.push_back({pr.element, value});
      }
    }
  });

  RowVisibilityStats row_stats;
  for (const RowVisibilityStats& st : part_stats) row_stats.add(st);
  if (stats) *stats = row_stats;
  size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<FormFactorEntry> row;
  row.reserve(total);
  double sum = 0;
  for (const auto& p : parts) {
    row.insert(row.end(), p.begin(), p.end());
    for (const FormFactorEntry& f : p) sum += f.value;
  }
  // No scaling of a row that came out a little above 1: in a closed scene a row sum is 1
  // to the quadrature's tolerance and the rays' noise, and scaling down the rows above 1
  // but not those below is what turned noise into a loss of energy (docs/conventions.md).
  // Only a sum far above any such error -- above 1 + kRowSumGuard plus 6 standard errors
  // of the row's ray noise and 10 times its exact pairs' budget: a failed quadrature,
  // which no test has produced -- is scaled back, so that the solver never creates energy.
  // (A fixed 1e-3 was not enough: 16 rays a pair on 0.5 m patches of a 1 m room leave a
  // row 6e-4 of noise, and scaling back the 5% of rows above 1.001 cost 1e-4 a row.)
  const double guard =
      kRowSumGuard + 6 * std::sqrt(row_stats.ray_variance) + 10 * row_stats.exact_bound;
  if (sum > 1.0 + guard) {
    const double s = 1.0 / sum;
    for (FormFactorEntry& f : row) f.value = static_cast<float>(f.value * s);
  }
  return row;
}

}  // namespace detail

std::vector<FormFactorEntry> patch_row(const meshing::Hierarchy& hierarchy, const Visibility& vis,
                                       int patch, int rays, uint64_t seed,
                                       double quadrature_tolerance, VisibilityMethod method,
                                       RowVisibilityStats* stats) {
  return detail::patch_row(hierarchy, vis, patch, rays, seed, quadrature_tolerance, method, stats, true);
}

}  // namespace rad::solver
