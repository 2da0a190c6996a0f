#pragma once
// Test helper: closed rooms built by hand (hand_scene.h rectangles), every face facing the
// inside, for the class "closed, not convex": rooms whose floor plan is a set of unit
// cells (an L, a U, a ring round a free-standing pillar), and two rooms joined by a
// doorway in a thick partition. No surface is hidden anywhere (floors and walls are split
// where a wall stands on them), so with uniform emission E and reflectance rho the exact
// answer is B = E / (1 - rho) at every point.
#include <set>
#include <utility>
#include <vector>

#include "hand_scene.h"

namespace rad::test {

/// One face: an axis-aligned rectangle origin + u + v with its inward normal `want`.
inline Rect room_face(Vec3 o, Vec3 u, Vec3 v, Vec3 want, int elements, int patches, Rgb rho, Rgb e) {
  Rect r;
  r.origin = o;
  if (meshing::dot(meshing::cross(u, v), want) < 0) std::swap(u, v);
  r.edge_u = u;
  r.edge_v = v;
  r.elements_u = r.elements_v = elements;
  r.patches_u = r.patches_v = patches;
  r.rho = rho;
  r.emission = e;
  return r;
}

/// A room over the unit cells `cells` (i, j) of side `s`, height h: a floor and a
/// ceiling square per cell and a wall on every cell edge that borders a cell outside.
inline HandScene plan_room(const std::vector<std::pair<int, int>>& cells, double s, double h,
                           int elements, int patches, Rgb rho, Rgb e) {
  HandScene hs;
  const std::set<std::pair<int, int>> inside(cells.begin(), cells.end());
  for (const auto& [i, j] : cells) {
    const double x = i * s, y = j * s;
    hs.add(room_face({x, y, 0}, {s, 0, 0}, {0, s, 0}, {0, 0, 1}, elements, patches, rho, e));
    hs.add(room_face({x, y, h}, {s, 0, 0}, {0, s, 0}, {0, 0, -1}, elements, patches, rho, e));
    struct Side {
      int di, dj;
      Vec3 o, u, n;
    };
    const Side sides[4] = {{-1, 0, {x, y, 0}, {0, s, 0}, {1, 0, 0}},
                           {1, 0, {x + s, y, 0}, {0, s, 0}, {-1, 0, 0}},
                           {0, -1, {x, y, 0}, {s, 0, 0}, {0, 1, 0}},
                           {0, 1, {x, y + s, 0}, {s, 0, 0}, {0, -1, 0}}};
    for (const Side& sd : sides)
      if (!inside.count({i + sd.di, j + sd.dj}))
        hs.add(room_face(sd.o, sd.u, {0, 0, h}, sd.n, elements, patches, rho, e));
  }
  return hs;
}

inline HandScene l_room(int el, int pa, Rgb rho, Rgb e) {
  return plan_room({{0, 0}, {1, 0}, {0, 1}}, 1.0, 1.0, el, pa, rho, e);
}
inline HandScene u_room(int el, int pa, Rgb rho, Rgb e) {
  return plan_room({{0, 0}, {1, 0}, {2, 0}, {0, 1}, {2, 1}}, 1.0, 1.0, el, pa, rho, e);
}
/// A 3 x 3 room with the middle cell a free-standing pillar, floor to ceiling.
inline HandScene pillar_room(int el, int pa, Rgb rho, Rgb e) {
  std::vector<std::pair<int, int>> cells;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != 1 || j != 1) cells.push_back({i, j});
  return plan_room(cells, 1.0, 1.0, el, pa, rho, e);
}

/// Two 1 x 1 x 1 rooms side by side, x in [0, 1] and [1 + t, 2 + t], joined through a
/// partition of thickness t = 0.25 by a doorway y in [0.25, 0.75], floor to ceiling.
inline HandScene doorway_rooms(int el, int pa, Rgb rho, Rgb e) {
  HandScene hs;
  const double t = 0.25, W = 2 + t, d0 = 0.25, d1 = 0.75;
  auto add = [&](Vec3 o, Vec3 u, Vec3 v, Vec3 n) { hs.add(room_face(o, u, v, n, el, pa, rho, e)); };
  for (double z : {0.0, 1.0}) {
    const Vec3 n{0, 0, z == 0 ? 1.0 : -1.0};
    add({0, 0, z}, {1, 0, 0}, {0, 1, 0}, n);
    add({1 + t, 0, z}, {1, 0, 0}, {0, 1, 0}, n);
    add({1, d0, z}, {t, 0, 0}, {0, d1 - d0, 0}, n);  // the doorway's floor / head
  }
  add({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0});
  add({W, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0});
  for (double x0 : {0.0, 1 + t}) {
    add({x0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0});
    add({x0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, -1, 0});
  }
  // The partition's faces either side of the doorway, and its jambs.
  for (auto [ya, yb] : {std::pair<double, double>{0, d0}, {d1, 1}}) {
    add({1, ya, 0}, {0, yb - ya, 0}, {0, 0, 1}, {-1, 0, 0});
    add({1 + t, ya, 0}, {0, yb - ya, 0}, {0, 0, 1}, {1, 0, 0});
  }
  add({1, d0, 0}, {t, 0, 0}, {0, 0, 1}, {0, 1, 0});
  add({1, d1, 0}, {t, 0, 0}, {0, 0, 1}, {0, -1, 0});
  return hs;
}

}  // namespace rad::test
