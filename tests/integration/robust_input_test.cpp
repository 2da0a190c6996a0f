// Issue 12, item 4: awkward input polygons as a class. Closed rooms whose every face is
// tiled by awkward polygons -- concave (an L and its notch), holed (a keyhole outline round
// a hole, the hole a polygon of its own), with collinear and repeated points, fans of
// sliver triangles (aspect ratios past 1000), and two concave polygons either side of a
// random zigzag -- with or without a block standing across them, sizes and shapes drawn
// from a seed. For every instance, the whole pipeline against closed forms:
//   - meshing: the elements plus the hidden parts add up to every polygon's area, and
//     what is hidden is exactly the floor under the block;
//   - solve: every surface uniformly emitting E with reflectance rho in a closed room gives
//     B = E / (1 - rho) everywhere inside (exact visibility); the block's bottom, facing
//     out of the room, receives nothing: B = E (on average to 1e-4, every element to 5e-3);
//   - display mesh: conforming and closed -- every edge of every cell is used by exactly
//     two cells (no crack, no T-junction left), whatever the polygons.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"
#include "rad/viewer/baked_solution.h"
#include "scene_builder.h"

using namespace rad;
using meshing::Vec3;

namespace {

struct P2 {
  double s, t;
};

constexpr double kRho = 0.9, kE = 1.0;

// Polygons tiling the unit square (s, t) in [0, 1]^2, counter-clockwise.
using Tiling = std::vector<std::vector<P2>>;

Tiling plain() { return {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}; }

// An L (six corners, one reflex) and the rectangle in its notch.
Tiling l_and_notch(double a, double b) {
  return {{{0, 0}, {1, 0}, {1, b}, {a, b}, {a, 1}, {0, 1}}, {{a, b}, {1, b}, {1, 1}, {a, 1}}};
}

// The square with a rectangular hole, as one outline (outside counter-clockwise, a bridge
// in from the left edge, the hole clockwise, the bridge back: repeated points and two
// overlapping edges), and the hole as a polygon of its own.
Tiling keyhole(double h0, double h1, double k0, double k1) {
  return {{{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, k0}, {h0, k0}, {h0, k1}, {h1, k1}, {h1, k0}, {h0, k0}, {0, k0}},
          {{h0, k0}, {h1, k0}, {h1, k1}, {h0, k1}}};
}

// The square with extra points along its edges and one repeated corner.
Tiling collinear(double a, double b) {
  return {{{0, 0}, {a, 0}, {b, 0}, {1, 0}, {1, a}, {1, 1}, {1, 1}, {b, 1}, {0, 1}, {0, b}, {0, a}}};
}

// A fan of triangles from (0, 0) to points along the right and top edges, the first ones
// slivers: the thinnest (1, 0)-(1, thin) has aspect ratio 1 / thin.
Tiling slivers(double thin) {
  const std::vector<P2> rim = {{1, 0},   {1, thin}, {1, 3 * thin}, {1, 0.01}, {1, 0.1}, {1, 0.5},
                               {1, 1},   {0.999, 1}, {0.99, 1},   {0.5, 1},  {0, 1}};
  Tiling t;
  for (size_t i = 0; i + 1 < rim.size(); ++i) t.push_back({{0, 0}, rim[i], rim[i + 1]});
  return t;
}

// Two concave polygons either side of a zigzag from the left edge to the right edge.
Tiling zigzag(std::mt19937& rng, int teeth) {
  std::uniform_real_distribution<double> height(0.2, 0.8);
  std::vector<P2> line;
  for (int i = 0; i <= teeth; ++i) line.push_back({static_cast<double>(i) / teeth, height(rng)});
  std::vector<P2> top = line, bottom = {{0, 0}, {1, 0}};
  top.push_back({1, 1});
  top.push_back({0, 1});
  for (auto it = line.rbegin(); it != line.rend(); ++it) bottom.push_back(*it);
  return {top, bottom};
}

struct Builder {
  meshing::Scene scene;
  double polygon_area = 0;

  // The face o + s u + t v, (s, t) in the unit square, facing u x v; one surface.
  void face(const std::string& name, Vec3 o, Vec3 u, Vec3 v, const Tiling& tiling) {
    const test::SurfaceIndex at = test::add_grey_surface(scene, name, kRho, kE);
    for (const auto& poly : tiling) {
      std::vector<Vec3> vertices;
      for (const P2& q : poly) vertices.push_back(o + u * q.s + v * q.t);
      test::add_polygon(scene, std::move(vertices), at, "robust_input_test");
      // Shoelace in (s, t), scaled: the keyhole's bridge cancels, its hole is subtracted.
      double a2 = 0;
      for (size_t i = 0; i < poly.size(); ++i) {
        const P2 &a = poly[i], &b = poly[(i + 1) % poly.size()];
        a2 += a.s * b.t - b.s * a.t;
      }
      polygon_area += 0.5 * a2 * length(cross(u, v));
    }
  }
};

struct Instance {
  meshing::Scene scene;
  double polygon_area = 0;
  double footprint = 0;  // the block's, 0 without one
  Vec3 size;
};

// Seed -> a room W x D x H, its six faces tiled by the six kinds in an order the seed
// rotates, with parameters from the seed; a block across the floor when `block`.
Instance make_instance(unsigned seed, bool block) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dim(0.8, 1.6), frac(0.25, 0.75), thin(1e-3, 3e-3);
  const double W = dim(rng), D = dim(rng), H = dim(rng);
  std::vector<Tiling> kinds;
  {
    const double a = frac(rng), b = frac(rng);
    kinds.push_back(l_and_notch(a, b));
    const double h0 = 0.1 + 0.3 * frac(rng), k0 = 0.1 + 0.3 * frac(rng);
    kinds.push_back(keyhole(h0, h0 + 0.3, k0, k0 + 0.25));
    kinds.push_back(collinear(0.2 + 0.2 * frac(rng), 0.6 + 0.2 * frac(rng)));
    kinds.push_back(slivers(thin(rng)));
    kinds.push_back(zigzag(rng, 3 + static_cast<int>(seed % 5)));
    kinds.push_back(plain());
  }
  Builder b;
  const Vec3 X{W, 0, 0}, Y{0, D, 0}, Z{0, 0, H};
  // Faces facing into the room [0, W] x [0, D] x [0, H].
  struct Face {
    const char* name;
    Vec3 o, u, v;
  };
  const Face faces[6] = {{"floor", {0, 0, 0}, X, Y},          {"ceiling", Z, Y, X},
                         {"wall_y0", {0, 0, 0}, Z, X},        {"wall_y1", Y, X, Z},
                         {"wall_x0", {0, 0, 0}, Y, Z},        {"wall_x1", X, Z, Y}};
  for (int f = 0; f < 6; ++f) b.face(faces[f].name, faces[f].o, faces[f].u, faces[f].v, kinds[(f + seed) % 6]);
  Instance in;
  in.size = {W, D, H};
  if (block) {
    // A solid box standing on the floor (all six faces, facing out), across whatever the
    // floor's tiling has in its middle.
    const double x0 = W * (0.2 + 0.2 * frac(rng)), x1 = x0 + 0.3 * W, y0 = D * (0.2 + 0.2 * frac(rng)),
                 y1 = y0 + 0.35 * D, z1 = 0.3 * H;
    const Vec3 o{x0, y0, 0}, dx{x1 - x0, 0, 0}, dy{0, y1 - y0, 0}, dz{0, 0, z1};
    b.face("block_bottom", o, dy, dx, plain());
    b.face("block_top", o + dz, dx, dy, plain());
    b.face("block_y0", o, dx, dz, plain());
    b.face("block_y1", o + dy, dz, dx, plain());
    b.face("block_x0", o, dz, dy, plain());
    b.face("block_x1", o + dx, dy, dz, plain());
    in.footprint = (x1 - x0) * (y1 - y0);
  }
  in.scene = b.scene;
  in.polygon_area = b.polygon_area;
  return in;
}

int surface_index(const meshing::Scene& s, const std::string& name) {
  for (size_t k = 0; k < s.surfaces.size(); ++k)
    if (s.surfaces[k].name == name) return static_cast<int>(k);
  return -1;
}

class AwkwardRoom : public ::testing::TestWithParam<std::tuple<unsigned, bool>> {};

}  // namespace

TEST_P(AwkwardRoom, MeshesSolvesAndDisplaysExactly) {
  const auto [seed, block] = GetParam();
  const Instance in = make_instance(seed, block);
  meshing::MeshingOptions opt;
  opt.patch_size = 0.5;
  opt.element_size = 0.25;
  const meshing::Hierarchy h = meshing::build_hierarchy(in.scene, opt);

  // Meshing: areas add up; only the floor under the block is hidden.
  double elements = 0, hidden = 0;
  for (const meshing::Element& e : h.elements) elements += e.area;
  for (double a : h.hidden_area) hidden += a;
  EXPECT_NEAR(elements + hidden, in.polygon_area, 1e-9 * in.polygon_area);
  const int floor = surface_index(in.scene, "floor");
  EXPECT_NEAR(h.hidden_area[static_cast<size_t>(floor)], in.footprint, 1e-9 * in.polygon_area);
  EXPECT_NEAR(hidden, in.footprint, 1e-9 * in.polygon_area);

  // Solve: B = E / (1 - rho) inside, B = E on the block's bottom (it faces out of the room).
  solver::SolverSettings settings;
  // Tight enough that the iteration's error is negligible; the hierarchy's tolerance also
  // drives its refinement, and a furnace needs none (its signed bounds cancel), so 1e-4
  // (1e-9 would refine every pair to elements: 140 s with the block).
  settings.tolerance = settings.solver == solver::SolverKind::hierarchical ? 1e-4 : 1e-9;
  settings.form_factors.visibility = solver::VisibilityMethod::exact;
  const solver::Solution sol = solver::solve(in.scene, h, settings);
  ASSERT_TRUE(sol.report.converged);
  const int bottom = surface_index(in.scene, "block_bottom");
  double worst = 0, mean = 0, area = 0;
  for (size_t j = 0; j < h.elements.size(); ++j) {
    const double want = h.elements[j].surface == bottom ? kE : kE / (1 - kRho);
    const double err = std::abs(sol.radiosity[j].r - want) / want;
    worst = std::max(worst, err);
    mean += err * h.elements[j].area;
    area += h.elements[j].area;
  }
  mean /= area;
  // Measured over these instances: area-weighted mean error 1e-6..5e-5, worst element
  // 2.5e-4..2.8e-3 -- always a sliver element (aspect ratio 700..2400, from the fans and
  // from the triangulations of the zigzags and keyholes) or one beside the block: the
  // receiver quadrature's accuracy there (docs/performance.md). Before the quadrature's
  // fallback and corner splits (this issue) a sliver's row lost up to 4.6% and the worst
  // element was 1.2% off.
  EXPECT_LT(mean, 1e-4) << "seed " << seed << " block " << block;
  EXPECT_LT(worst, 5e-3) << "seed " << seed << " block " << block;

  // Display mesh: closed and conforming.
  const viewer::BakedSolution s = viewer::make_baked_solution(in.scene, h, sol, {});
  using Key = std::tuple<double, double, double, double, double, double>;
  std::map<Key, int> uses;
  for (const auto& c : s.cells)
    for (size_t i = 0; i < c.size(); ++i) {
      Vec3 a = s.points[static_cast<size_t>(c[i])], b = s.points[static_cast<size_t>(c[(i + 1) % c.size()])];
      if (a == b) continue;  // a repeated corner
      if (std::tie(b.x, b.y, b.z) < std::tie(a.x, a.y, a.z)) std::swap(a, b);
      ++uses[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  int bad = 0, footprint_edges = 0;
  for (const auto& [k, n] : uses) {
    if (n == 2) continue;
    // Round the block's foot three cells meet: the floor outside it, the block's side
    // and its bottom.
    if (block && n == 3 && std::get<2>(k) == 0 && std::get<5>(k) == 0) {
      ++footprint_edges;
      continue;
    }
    if (++bad <= 3)
      ADD_FAILURE() << "edge used " << n << " times: (" << std::get<0>(k) << ", " << std::get<1>(k) << ", "
                    << std::get<2>(k) << ") - (" << std::get<3>(k) << ", " << std::get<4>(k) << ", "
                    << std::get<5>(k) << "), seed " << seed << " block " << block;
  }
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(footprint_edges > 0, block);
}

// Six empty rooms (each face kind on each face once over the seeds) and two with a block
// (exact visibility past it is the slow part).
INSTANTIATE_TEST_SUITE_P(Seeds, AwkwardRoom,
                         ::testing::Values(std::make_tuple(1u, false), std::make_tuple(2u, false),
                                           std::make_tuple(3u, false), std::make_tuple(4u, false),
                                           std::make_tuple(5u, false), std::make_tuple(6u, false),
                                           std::make_tuple(7u, true), std::make_tuple(8u, true)),
                         [](const auto& param_info) {
                           return "seed" + std::to_string(std::get<0>(param_info.param)) +
                                  (std::get<1>(param_info.param) ? "_block" : "_empty");
                         });
