#pragma once
// Scenes assembled in the integration tests, polygon by polygon.
#include <string>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::test {

struct SurfaceIndex {
  int material, surface;
};

/// A grey material and a surface, both named `name`.
inline SurfaceIndex add_grey_surface(meshing::Scene& scene, const std::string& name, double rho, double emission) {
  meshing::Material m;
  m.name = name;
  m.rho = {rho, rho, rho};
  m.emission = {emission, emission, emission};
  scene.materials.push_back(m);
  scene.surfaces.push_back({name});
  return {static_cast<int>(scene.materials.size()) - 1, static_cast<int>(scene.surfaces.size()) - 1};
}

/// A polygon of that material and surface; its "line" is its position, for error messages.
inline void add_polygon(meshing::Scene& scene, std::vector<meshing::Vec3> vertices, SurfaceIndex at,
                        const char* file) {
  meshing::Polygon p;
  p.vertices = std::move(vertices);
  p.material = at.material;
  p.surface = at.surface;
  p.file = file;
  p.line = static_cast<int>(scene.polygons.size()) + 1;
  scene.polygons.push_back(std::move(p));
}

}  // namespace rad::test
