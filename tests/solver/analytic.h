#pragma once
// Closed-form and brute-force reference form factors for the solver tests.
#include <cmath>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::test {

/// Howell B-3: differential element to a parallel a x b rectangle at distance c, the
/// element's normal through one corner of the rectangle.
inline double ff_point_parallel_rect_corner(double a, double b, double c) {
  const double A = a / c, B = b / c;
  const double sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * M_PI);
}

/// Differential element (normal +z, at the origin) to the rectangle x = d, 0 <= y <= b,
/// 0 <= z <= c, which stands perpendicular on the element's plane (contour integral).
inline double ff_point_perpendicular_rect(double d, double b, double c) {
  const double s = std::sqrt(d * d + c * c);
  return (std::atan(b / d) - d / s * std::atan(b / s)) / (2 * M_PI);
}

/// Howell C-11: between directly opposed parallel a x b rectangles at distance c.
inline double ff_parallel_rects(double a, double b, double c) {
  const double X = a / c, Y = b / c;
  const double x1 = std::sqrt(1 + X * X), y1 = std::sqrt(1 + Y * Y);
  return 2 / (M_PI * X * Y) *
         (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
          X * y1 * std::atan(X / y1) + Y * x1 * std::atan(Y / x1) - X * std::atan(X) -
          Y * std::atan(Y));
}

/// Howell C-14: two rectangles at 90 degrees sharing an edge of length l; F from the
/// sender (width w away from the edge) to the receiver (height h away from the edge).
inline double ff_perpendicular_rects_common_edge(double l, double w, double h) {
  const double H = h / l, W = w / l;
  const double H2 = H * H, W2 = W * W, S = H2 + W2;
  const double t1 =
      W * std::atan(1 / W) + H * std::atan(1 / H) - std::sqrt(S) * std::atan(1 / std::sqrt(S));
  const double l1 = (1 + W2) * (1 + H2) / (1 + S);
  const double l2 = std::pow(W2 * (1 + S) / ((1 + W2) * S), W2);
  const double l3 = std::pow(H2 * (1 + S) / ((1 + H2) * S), H2);
  return (t1 + 0.25 * std::log(l1 * l2 * l3)) / (M_PI * W);
}

/// Gauss-Legendre nodes and weights on [0, 1].
inline void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(static_cast<size_t>(n), 0);
  w.assign(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[static_cast<size_t>(i)] = 0.5 * (1 - z);
    w[static_cast<size_t>(i)] = 1.0 / ((1 - z * z) * dp * dp);
  }
}

/// Brute-force F(dA -> parallelogram origin + s u + t v, s,t in [0,1]) by an n x n
/// Gauss-Legendre product rule of cos_p cos_q / (pi r^2) (no clipping: the whole
/// parallelogram must be in front of the point and face it).
inline double ff_point_parallelogram_numeric(const meshing::Vec3& p, const meshing::Vec3& n,
                                             const meshing::Vec3& origin, const meshing::Vec3& u,
                                             const meshing::Vec3& v, int order) {
  std::vector<double> x, w;
  gauss_legendre(order, x, w);
  const meshing::Vec3 c = meshing::cross(u, v);
  const double area = meshing::length(c);
  const meshing::Vec3 nq = c / area;
  double sum = 0;
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const meshing::Vec3 q = origin + u * x[size_t(i)] + v * x[size_t(j)];
      const meshing::Vec3 d = q - p;
      const double r2 = meshing::dot(d, d);
      const double cp = meshing::dot(n, d), cq = -meshing::dot(nq, d);
      sum += w[size_t(i)] * w[size_t(j)] * std::abs(cp * cq) / (M_PI * r2 * r2);
    }
  return sum * area;
}

}  // namespace rad::test

namespace rad::test {

/// Howell C-41: between coaxial parallel discs of radii r1 (sender) and r2 at distance h.
inline double ff_coaxial_discs(double r1, double r2, double h) {
  const double R1 = r1 / h, R2 = r2 / h;
  const double X = 1 + (1 + R2 * R2) / (R1 * R1);
  return 0.5 * (X - std::sqrt(X * X - 4 * (R2 / R1) * (R2 / R1)));
}

}  // namespace rad::test
