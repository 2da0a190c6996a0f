#pragma once
// Test helper: a Scene + Hierarchy built by hand from rectangles, with no loader, no
// meshing library code and no third-party types. Each rectangle (origin + two edge
// vectors) is one input polygon, its own surface and material, split into an
// elements_u x elements_v grid of parallelogram elements grouped into
// patches_u x patches_v patches (each patch's elements contiguous, as the Hierarchy
// requires). The normal is unit(edge_u x edge_v); vertices are CCW about it.
//
// Header-only so that any module's tests can include it without a library.
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/meshing/vec3.h"

namespace rad::test {

using meshing::Rgb;
using meshing::Vec3;

struct Rect {
  Vec3 origin;
  Vec3 edge_u;
  Vec3 edge_v;
  int elements_u = 1, elements_v = 1;  ///< element grid
  int patches_u = 1, patches_v = 1;    ///< must divide elements_u, elements_v
  Rgb rho{0.5, 0.5, 0.5};
  Rgb emission{};                      ///< exitance, W/m^2
  std::string name;                    ///< surface and material name; empty: "rect<k>"
};

/// Where a rectangle's pieces ended up.
struct RectInfo {
  int polygon = 0, surface = 0, material = 0;
  int first_patch = 0, patch_count = 0;
  int first_element = 0, element_count = 0;
};

struct HandScene {
  meshing::Scene scene;
  meshing::Hierarchy hierarchy;
  std::vector<RectInfo> rects;

  /// Adds one rectangle; returns its index in `rects`.
  int add(const Rect& r) {
    if (r.elements_u < 1 || r.elements_v < 1 || r.patches_u < 1 || r.patches_v < 1 ||
        r.elements_u % r.patches_u != 0 || r.elements_v % r.patches_v != 0)
      throw std::invalid_argument("HandScene::add: patches must divide the element grid");
    const Vec3 normal = meshing::normalized(meshing::cross(r.edge_u, r.edge_v));
    if (!(meshing::length(normal) > 0.5))
      throw std::invalid_argument("HandScene::add: degenerate rectangle");

    RectInfo info;
    const std::string name = r.name.empty() ? "rect" + std::to_string(rects.size()) : r.name;
    info.polygon = static_cast<int>(scene.polygons.size());
    info.surface = static_cast<int>(scene.surfaces.size());
    info.material = static_cast<int>(scene.materials.size());
    scene.surfaces.push_back({name});
    meshing::Material m;
    m.name = name;
    m.rho = r.rho;
    m.emission = r.emission;
    scene.materials.push_back(m);

    meshing::Polygon poly;
    poly.vertices = {r.origin, r.origin + r.edge_u, r.origin + r.edge_u + r.edge_v,
                     r.origin + r.edge_v};
    poly.material = info.material;
    poly.surface = info.surface;
    poly.file = "hand_scene";
    scene.polygons.push_back(poly);

    // Visibility BVH: the input polygon as two triangles.
    auto& tv = hierarchy.triangle_vertices;
    tv.insert(tv.end(), {poly.vertices[0], poly.vertices[1], poly.vertices[2]});
    tv.insert(tv.end(), {poly.vertices[0], poly.vertices[2], poly.vertices[3]});
    hierarchy.triangle_polygon.push_back(info.polygon);
    hierarchy.triangle_polygon.push_back(info.polygon);

    // Grid vertices, welded within this surface.
    const int nu = r.elements_u, nv = r.elements_v;
    const int base = static_cast<int>(hierarchy.vertices.size());
    auto point = [&](double s, double t) { return r.origin + r.edge_u * s + r.edge_v * t; };
    for (int iu = 0; iu <= nu; ++iu)
      for (int iv = 0; iv <= nv; ++iv) {
        hierarchy.vertices.push_back(point(double(iu) / nu, double(iv) / nv));
        hierarchy.vertex_surface.push_back(info.surface);
      }
    auto vid = [&](int iu, int iv) { return base + iu * (nv + 1) + iv; };

    const double cell_area = meshing::length(meshing::cross(r.edge_u, r.edge_v)) / (nu * nv);
    const int eu = nu / r.patches_u, ev = nv / r.patches_v;  // elements per patch
    info.first_patch = static_cast<int>(hierarchy.patches.size());
    info.first_element = static_cast<int>(hierarchy.elements.size());
    for (int pu = 0; pu < r.patches_u; ++pu)
      for (int pv = 0; pv < r.patches_v; ++pv) {
        meshing::Patch p;
        const double u0 = double(pu * eu) / nu, u1 = double((pu + 1) * eu) / nu;
        const double v0 = double(pv * ev) / nv, v1 = double((pv + 1) * ev) / nv;
        p.corners = {point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1)};
        p.centroid = point(0.5 * (u0 + u1), 0.5 * (v0 + v1));
        p.normal = normal;
        p.area = cell_area * eu * ev;
        p.first_element = static_cast<int>(hierarchy.elements.size());
        p.element_count = eu * ev;
        p.polygon = info.polygon;
        p.surface = info.surface;
        p.material = info.material;
        const int patch_index = static_cast<int>(hierarchy.patches.size());
        for (int iu = pu * eu; iu < (pu + 1) * eu; ++iu)
          for (int iv = pv * ev; iv < (pv + 1) * ev; ++iv) {
            meshing::Element e;
            e.vertices = {vid(iu, iv), vid(iu + 1, iv), vid(iu + 1, iv + 1), vid(iu, iv + 1)};
            e.centroid = point((iu + 0.5) / nu, (iv + 0.5) / nv);
            e.normal = normal;
            e.area = cell_area;
            e.patch = patch_index;
            e.polygon = info.polygon;
            e.surface = info.surface;
            e.material = info.material;
            hierarchy.elements.push_back(e);
          }
        hierarchy.patches.push_back(p);
      }
    info.patch_count = r.patches_u * r.patches_v;
    info.element_count = nu * nv;
    rects.push_back(info);
    return static_cast<int>(rects.size()) - 1;
  }

  /// Surface index of element j's rectangle (= rects index when built by add()).
  int rect_of_element(int j) const { return hierarchy.elements[static_cast<size_t>(j)].surface; }
};

/// The six inward-facing faces of the axis-aligned cube [0, size]^3, in the order
/// -x, +x, -y, +y, -z (floor), +z (ceiling); each with n x n elements in m x m patches.
/// `face` fills rho/emission/name per face index (0..5) after the geometry is set.
template <class Fn>
HandScene make_box(double size, int n, int m, Fn&& face) {
  HandScene hs;
  const Vec3 ex{size, 0, 0}, ey{0, size, 0}, ez{0, 0, size};
  const Vec3 o{0, 0, 0};
  // edge_u x edge_v must point into the box.
  struct Frame {
    Vec3 origin, u, v;
  };
  const Frame faces[6] = {
      {o, ey, ez},       // x = 0, normal +x
      {o + ex, ez, ey},  // x = s, normal -x
      {o, ez, ex},       // y = 0, normal +y
      {o + ey, ex, ez},  // y = s, normal -y
      {o, ex, ey},       // z = 0, normal +z
      {o + ez, ey, ex},  // z = s, normal -z
  };
  static const char* names[6] = {"wall_x0", "wall_x1", "wall_y0", "wall_y1", "floor", "ceiling"};
  for (int k = 0; k < 6; ++k) {
    Rect r;
    r.origin = faces[k].origin;
    r.edge_u = faces[k].u;
    r.edge_v = faces[k].v;
    r.elements_u = r.elements_v = n;
    r.patches_u = r.patches_v = m;
    r.name = names[k];
    face(k, r);
    hs.add(r);
  }
  return hs;
}

inline HandScene make_box(double size, int n, int m, Rgb rho, Rgb emission) {
  return make_box(size, n, m, [&](int, Rect& r) {
    r.rho = rho;
    r.emission = emission;
  });
}

}  // namespace rad::test
