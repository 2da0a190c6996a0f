// Lambert's point-to-polygon kernel at 4 points at once (the Gauss points of one receiver
// cell against one shooter), vectorised: GCC vector types, built for x86-64-v3 (AVX2,
// FMA) and the baseline, the CPU's version picked at load time. The lanes take the
// common case -- polygon in front of the point (no clipping), every edge seen
// under at most 90 degrees -- by the half-angle form of each edge's angle, which needs
// neither atan2 nor a division by |a x b|:
//   theta = 2 atan(t),  t = |a x b| / (|a||b| + a.b) = tan(theta / 2) <= 1,
//   theta / |a x b| = 2 A(t^2) / (|a||b| + a.b),  A(z) = atan(sqrt z) / sqrt z.
// Any point off that case goes to the scalar kernel, so the results are
// point_to_polygon's to rounding (tested).
#include <algorithm>
#include <cmath>

#include "kernels.h"

namespace rad::solver::detail {
namespace {

typedef double v4d __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));

[[gnu::always_inline]] inline v4d vmin(v4d a, v4d b) { return a < b ? a : b; }
[[gnu::always_inline]] inline v4d vmax(v4d a, v4d b) { return a > b ? a : b; }
[[gnu::always_inline]] inline v4d vabs(v4d a) { return a < 0 ? -a : a; }
[[gnu::always_inline]] inline v4d vsqrt(v4d a) {
  v4d r;
  for (int l = 0; l < 4; ++l) r[l] = __builtin_sqrt(a[l]);
  return r;
}

// A(z) = atan(sqrt z)/sqrt z on [0, 1] as 1 + z P(z), P of degree 16: a Chebyshev
// interpolant of (A(z) - 1)/z (fitted for this file; relative error 5.4e-15 on a
// 60,000-point grid over t in 1e-8..1), evaluated by Estrin's scheme.
[[gnu::always_inline]] inline v4d atan_over_t(v4d z) {
  const v4d z2 = z * z, z4 = z2 * z2, z8 = z4 * z4, z16 = z8 * z8;
  const v4d e0 = -0.3333333333333253 + 0.19999999999563284 * z;
  const v4d e1 = -0.14285714244402986 + 0.11111109543908887 * z;
  const v4d e2 = -0.09090877386634713 + 0.07691913734504982 * z;
  const v4d e3 = -0.06663397257187519 + 0.058632139958329874 * z;
  const v4d e4 = -0.051810617189349775 + 0.044965415593918916 * z;
  const v4d e5 = -0.03686986901704907 + 0.027066146393361336 * z;
  const v4d e6 = -0.01670881622361348 + 0.008094809538520435 * z;
  const v4d e7 = -0.0028287987498676077 + 0.0006261323304737316 * z;
  const v4d p = ((e0 + e1 * z2) + (e2 + e3 * z2) * z4) + ((e4 + e5 * z2) + (e6 + e7 * z2) * z4) * z8 +
                -6.538980147417854e-05 * z16;
  return 1.0 + z * p;
}

constexpr double kInvPi = 0.31830988618379067154;  // (2 / (2 pi)): theta = 2 atan t

RAD_CPU_CLONES
void chunk(const double* px_, const double* py_, const double* pz_, const double* nx_,
           const double* ny_, const double* nz_, const Vec3* poly, int np, double* out, int* ok) {
  v4d px, py, pz;
  struct {
    v4d x, y, z;
  } n;
  for (int l = 0; l < 4; ++l) {
    px[l] = px_[l];
    py[l] = py_[l];
    pz[l] = pz_[l];
    n.x[l] = nx_[l];
    n.y[l] = ny_[l];
    n.z[l] = nz_[l];
  }
  const v4d zero = px * 0;
  v4d lowest = zero + 1e300, scale2 = zero;
  for (int k = 0; k < np; ++k) {
    const v4d vx = poly[k].x - px, vy = poly[k].y - py, vz = poly[k].z - pz;
    lowest = vmin(lowest, n.x * vx + n.y * vy + n.z * vz);
    scale2 = vmax(scale2, vx * vx + vy * vy + vz * vz);
  }
  // point_to_polygon clips at offset = 1e-9 max(scale, |p|_inf). The lanes take a
  // polygon in front of the point up to that offset -- lowest >= -offset, compared here
  // squared -- unclipped: corners in the point's plane (a wall meeting the shooter's
  // edge), at rounding level on either side, cut off or add a sliver of height <= offset,
  // which changes F by ~(offset / d)^2 (horizon weighting is quadratic), far below
  // rounding. Deeper corners take the scalar kernel's clipping.
  const v4d pinf = vmax(vabs(px), vmax(vabs(py), vabs(pz)));
  v4i good = (lowest >= 0) | (lowest * lowest <= 1e-18 * vmax(scale2, pinf * pinf));
  v4d ax = poly[np - 1].x - px, ay = poly[np - 1].y - py, az = poly[np - 1].z - pz;
  v4d la2 = ax * ax + ay * ay + az * az;
  v4d sum = zero;
  for (int k = 0; k < np; ++k) {
    const v4d bx = poly[k].x - px, by = poly[k].y - py, bz = poly[k].z - pz;
    const v4d lb2 = bx * bx + by * by + bz * bz;
    const v4d qx = ay * bz - az * by;
    const v4d qy = az * bx - ax * bz;
    const v4d qz = ax * by - ay * bx;
    const v4d s2 = qx * qx + qy * qy + qz * qz;
    const v4d d = ax * bx + ay * by + az * bz;
    const v4d m = vsqrt(la2 * lb2) + d;  // |a||b| + a.b, >= |a||b| where d >= 0
    const v4i fine = (d >= 0) & (m > 0);
    const v4d inv = 1.0 / (fine ? m : zero + 1.0);
    const v4d term = (n.x * qx + n.y * qy + n.z * qz) * inv * atan_over_t(s2 * inv * inv);
    sum += fine ? term : zero;
    good &= fine;
    ax = bx;
    ay = by;
    az = bz;
    la2 = lb2;
  }
  const v4d f = vmin(vabs(sum) * kInvPi, zero + 1.0);
  for (int l = 0; l < 4; ++l) {
    out[l] = f[l];
    ok[l] = good[l] != 0;
  }
}

// Points pts[i] with normals normals[i * nstride] (nstride 0: one normal for all).
void batch(const Vec3* pts, const Vec3* normals, int nstride, int count, const Vec3* poly, int np,
           double* out) {
  if (count <= 0) return;
  auto scalar = [&](int i) {
    return point_to_polygon(pts[i], normals[static_cast<size_t>(i) * nstride], poly, np);
  };
  // The lanes assume unit normals and at least 3 corners (as from the quadrature and the
  // meshing); a single point is not worth a padded chunk. A shared normal is checked
  // once, a normal per point in its chunk.
  auto is_unit = [](const Vec3& n) { return std::abs(dot(n, n) - 1.0) < 1e-12; };
  if (count == 1 || np < 3 || (nstride == 0 && !is_unit(normals[0]))) {
    for (int i = 0; i < count; ++i) out[i] = scalar(i);
    return;
  }
  for (int first = 0; first < count; first += 4) {
    const int m = std::min(4, count - first);
    if (m == 1) {
      out[first] = scalar(first);
      break;
    }
    alignas(32) double px[4], py[4], pz[4], nx[4], ny[4], nz[4], f[4];
    alignas(32) int ok[4];
    bool unit = true;
    for (int l = 0; l < 4; ++l) {
      const int i = first + std::min(l, m - 1);  // pad with the last point
      const Vec3& p = pts[i];
      const Vec3& n = normals[static_cast<size_t>(i) * nstride];
      px[l] = p.x;
      py[l] = p.y;
      pz[l] = p.z;
      nx[l] = n.x;
      ny[l] = n.y;
      nz[l] = n.z;
      if (nstride != 0) unit &= is_unit(n);
    }
    if (unit) chunk(px, py, pz, nx, ny, nz, poly, np, f, ok);
    for (int l = 0; l < m; ++l)
      out[first + l] = (unit && ok[l] && std::isfinite(f[l])) ? f[l] : scalar(first + l);
  }
}

}  // namespace

void point_to_polygon_batch(const Vec3* pts, int count, const Vec3& n, const Vec3* poly, int np,
                            double* out) {
  batch(pts, &n, 0, count, poly, np, out);
}

void point_to_polygon_batch(const Vec3* pts, const Vec3* normals, int count, const Vec3* poly,
                            int np, double* out) {
  batch(pts, normals, 1, count, poly, np, out);
}

}  // namespace rad::solver::detail
