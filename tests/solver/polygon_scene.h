#pragma once
// Test helper beside hand_scene.h for shapes that are not rectangles: one input polygon
// (surface, material) made of given convex planar pieces, each piece one patch of one
// element. Discs are fans of triangles, sphere faces single triangles.
#include <cmath>
#include <string>
#include <vector>

#include "hand_scene.h"

namespace rad::test {

/// Adds the pieces as one polygon of `hs` (outline = `outline`, CCW about the normal of
/// the first piece). Returns the surface index.
inline int add_pieces(HandScene& hs, const std::vector<Vec3>& outline,
                      const std::vector<std::vector<Vec3>>& pieces, const std::string& name) {
  const int polygon = static_cast<int>(hs.scene.polygons.size());
  const int surface = static_cast<int>(hs.scene.surfaces.size());
  const int material = static_cast<int>(hs.scene.materials.size());
  hs.scene.surfaces.push_back({name});
  meshing::Material m;
  m.name = name;
  m.rho = {0.5, 0.5, 0.5};
  hs.scene.materials.push_back(m);
  meshing::Polygon poly;
  poly.vertices = outline;
  poly.material = material;
  poly.surface = surface;
  poly.file = "polygon_scene";
  hs.scene.polygons.push_back(poly);
  auto& H = hs.hierarchy;
  RectInfo info;
  info.polygon = polygon;
  info.surface = surface;
  info.material = material;
  info.first_patch = static_cast<int>(H.patches.size());
  info.first_element = static_cast<int>(H.elements.size());
  for (const auto& piece : pieces) {
    Vec3 c{0, 0, 0}, newell{0, 0, 0};
    const size_t n = piece.size();
    for (size_t k = 0; k < n; ++k) {
      c += piece[k];
      newell += meshing::cross(piece[k], piece[(k + 1) % n]);
    }
    c = c / double(n);
    const double area = 0.5 * meshing::length(newell);
    const Vec3 normal = newell / (2 * area);
    // Area centroid (the vertex mean is not one for a general polygon).
    Vec3 ac{0, 0, 0};
    for (size_t k = 1; k + 1 < n; ++k) {
      const double a = 0.5 * meshing::length(meshing::cross(piece[k] - piece[0], piece[k + 1] - piece[0]));
      ac += (piece[0] + piece[k] + piece[k + 1]) * (a / 3);
    }
    ac = ac / area;
    meshing::Patch p;
    p.corners = piece;
    p.centroid = ac;
    p.normal = normal;
    p.area = area;
    p.first_element = static_cast<int>(H.elements.size());
    p.element_count = 1;
    p.polygon = polygon;
    p.surface = surface;
    p.material = material;
    meshing::Element e;
    for (const Vec3& v : piece) {
      e.vertices.push_back(static_cast<int>(H.vertices.size()));
      H.vertices.push_back(v);
      H.vertex_surface.push_back(surface);
    }
    e.centroid = ac;
    e.normal = normal;
    e.area = area;
    e.patch = static_cast<int>(H.patches.size());
    e.polygon = polygon;
    e.surface = surface;
    e.material = material;
    H.elements.push_back(e);
    H.patches.push_back(p);
    for (size_t k = 1; k + 1 < n; ++k) {
      H.triangle_vertices.insert(H.triangle_vertices.end(), {piece[0], piece[k], piece[k + 1]});
      H.triangle_polygon.push_back(polygon);
    }
  }
  info.patch_count = static_cast<int>(pieces.size());
  info.element_count = info.patch_count;
  hs.rects.push_back(info);
  return surface;
}

/// A disc of radius r centred at c in the plane z = c.z, facing +z (up) or -z, as a fan of
/// `sectors` triangles. The N-gon's circumradius is raised so that its area is the disc's:
/// by rotational symmetry the kernel is constant along the circle, so the first-order
/// change of any form factor cancels and the polygon differs from the disc by
/// O((pi/N)^4) (6e-6 at N = 64).
inline int add_disc(HandScene& hs, const Vec3& c, double r, bool up, int sectors,
                    const std::string& name) {
  const double t = 2 * M_PI / sectors;
  const double R = r * std::sqrt(t / std::sin(t));
  std::vector<Vec3> ring;
  for (int k = 0; k < sectors; ++k) {
    const double a = (up ? 1 : -1) * k * t;
    ring.push_back({c.x + R * std::cos(a), c.y + R * std::sin(a), c.z});
  }
  std::vector<std::vector<Vec3>> pieces;
  for (int k = 0; k < sectors; ++k) pieces.push_back({c, ring[size_t(k)], ring[size_t((k + 1) % sectors)]});
  return add_pieces(hs, ring, pieces, name);
}

/// The inside of a sphere (radius r at the origin): an icosahedron subdivided `level`
/// times and pushed out to the sphere, every triangle its own polygon facing inwards.
inline void add_sphere_inside(HandScene& hs, double r, int level) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::vector<int>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                     {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p = meshing::normalized(p) * r;
  for (int l = 0; l < level; ++l) {
    std::vector<std::vector<int>> next;
    for (const auto& t : f) {
      int m[3];
      for (int k = 0; k < 3; ++k) {
        v.push_back(meshing::normalized(v[size_t(t[k])] + v[size_t(t[(k + 1) % 3])]) * r);
        m[k] = static_cast<int>(v.size()) - 1;
      }
      next.push_back({t[0], m[0], m[2]});
      next.push_back({t[1], m[1], m[0]});
      next.push_back({t[2], m[2], m[1]});
      next.push_back({m[0], m[1], m[2]});
    }
    f = next;
  }
  int k = 0;
  for (const auto& t : f) {
    // Outward CCW -> reversed, so that the normal points inwards.
    const std::vector<Vec3> tri = {v[size_t(t[0])], v[size_t(t[2])], v[size_t(t[1])]};
    add_pieces(hs, tri, {tri}, "s" + std::to_string(k++));
  }
}

}  // namespace rad::test
