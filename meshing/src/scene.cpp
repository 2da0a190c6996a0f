#include "rad/meshing/scene.h"

#include "rad/core/path.h"
#include "rad/core/photometry.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "polygon_geometry.h"

#include "loader_common.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/mesh_formats.h"

namespace rad::meshing {

int Scene::surface_index(const std::string& name) {
  for (size_t i = 0; i < surfaces.size(); ++i)
    if (surfaces[i].name == name) return static_cast<int>(i);
  surfaces.push_back(Surface{name});
  return static_cast<int>(surfaces.size()) - 1;
}

double spot_attenuation(const PointLight& light, const Vec3& to_point) {
  if (!(light.spot_outer_rad < 3.14159265358979323846)) return 1.0;
  const double co = std::cos(light.spot_outer_rad), ci = std::cos(light.spot_inner_rad);
  const double a = dot(light.spot_direction, to_point);
  const double t = std::clamp((a - co) / std::max(1e-3, ci - co), 0.0, 1.0);
  return t * t;
}

void luminaire_angles(const PointLight& light, const Vec3& to_point, double& c_deg,
                      double& gamma_deg) {
  const Vec3 c90 = cross(light.c0, light.nadir);
  const double down = std::clamp(dot(to_point, light.nadir), -1.0, 1.0);
  gamma_deg = std::acos(down) * (180 / 3.14159265358979323846);
  const double x = dot(to_point, light.c0), y = dot(to_point, c90);
  double c = (x == 0 && y == 0) ? 0.0 : std::atan2(y, x) * (180 / 3.14159265358979323846);
  if (c < 0) c += 360;
  c_deg = c >= 360 ? 0 : c;
}

PointLight luminaire_light(std::shared_ptr<const IntensityDistribution> distribution,
                           const LuminairePlacement& p) {
  constexpr double kPi = 3.14159265358979323846;
  if (!distribution) throw std::invalid_argument("luminaire: no intensity distribution");
  if (!(length(p.aim) > 0) || !std::isfinite(length(p.aim))) throw std::invalid_argument("luminaire: 'aim' must be finite and non-zero");
  if (!(p.multiplier >= 0) || !std::isfinite(p.multiplier))
    throw std::invalid_argument("luminaire: 'multiplier' must be >= 0");
  if (!(core::luminance_weight(p.color) > 0))
    throw std::invalid_argument("a luminaire's 'color' needs a luminance Y > 0 (its candela are Y)");
  PointLight light;
  light.position = p.position;
  light.color = p.color;
  light.distribution_multiplier = p.multiplier;
  Vec3 aim = normalized(p.aim);
  // C0: the scene's +X projected off the aim (+Z when the aim is along X).
  Vec3 x{1, 0, 0};
  if (std::abs(aim.x) > 0.9) x = {0, 0, 1};
  Vec3 c0 = normalized(x - aim * dot(x, aim));
  if (p.rotate_deg != 0) {
    const double r = p.rotate_deg * kPi / 180;
    const Vec3 c90 = cross(c0, aim);
    c0 = normalized(c0 * std::cos(r) + c90 * std::sin(r));
  }
  if (p.tilt_deg != 0) {
    const double a = p.tilt_deg * kPi / 180;
    const Vec3 new_aim = normalized(aim * std::cos(a) + c0 * std::sin(a));
    c0 = normalized(c0 * std::cos(a) - aim * std::sin(a));
    aim = new_aim;
  }
  light.nadir = aim;
  light.c0 = normalized(c0 - aim * dot(c0, aim));
  light.distribution = std::move(distribution);
  // An IES tilt block: the lamp's output at the installed tilt (the aim's angle from
  // straight down, -Y) scales the candela.
  if (!light.distribution->tilt_factors.empty()) {
    const double down = std::clamp(-light.nadir.y, -1.0, 1.0);
    light.distribution_multiplier *= tilt_factor(*light.distribution, std::acos(down) * 180 / kPi);
  }
  // power_W: the radiant power per unit colour, so that power_W x color is W per channel.
  light.power_W = distribution_lumens(*light.distribution) * light.distribution_multiplier /
                  (core::kLuminousEfficacy * core::luminance_weight(light.color));
  return light;
}

Rgb light_intensity(const PointLight& light, const Vec3& to_point) {
  if (light.distribution) {
    double c, g;
    luminaire_angles(light, to_point, c, g);
    const double cd = intensity_cd(*light.distribution, c, g) * light.distribution_multiplier;
    // Luminous intensity cd -> W/sr per channel with the colour's chromaticity: its Y is cd/683.
    return light.color * (cd / (core::kLuminousEfficacy * core::luminance_weight(light.color)));
  }
  return light.color * (light.power_W / (4 * 3.14159265358979323846) * spot_attenuation(light, to_point));
}

std::optional<double> meters_per_unit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  if (unit == "km") return 1000.0;
  if (unit == "in") return 0.0254;  // exact by definition (1959)
  if (unit == "ft") return 0.3048;
  return std::nullopt;
}

void drop_duplicate_faces(Scene& scene) {
  // Candidates share a rounded centroid (the grid 1e-6 of the scene's size: any two
  // duplicates within it land in the same or a neighbouring cell; both are looked at).
  std::vector<Vec3> all;
  for (const Polygon& p : scene.polygons) all.insert(all.end(), p.vertices.begin(), p.vertices.end());
  const double size = detail::bbox_diagonal(all);
  if (!(size > 0) || !std::isfinite(size)) return;
  const double tol = 1e-6 * size;
  struct Key {
    long long x, y, z;
    bool operator<(const Key& o) const { return x != o.x ? x < o.x : (y != o.y ? y < o.y : z < o.z); }
  };
  std::map<Key, std::vector<size_t>> cells;
  auto centroid = [](const Polygon& p) {
    Vec3 c{0, 0, 0};
    for (const Vec3& v : p.vertices) c += v;
    return c / static_cast<double>(p.vertices.size());
  };
  // The same corners (each within tol of one of the other's), on the same side.
  auto same = [&](const Polygon& a, const Polygon& b) {
    if (a.vertices.size() != b.vertices.size()) return false;
    for (const Vec3& v : a.vertices) {
      bool found = false;
      for (const Vec3& w : b.vertices) found = found || length(v - w) <= tol;
      if (!found) return false;
    }
    return dot(detail::newell_vector(a.vertices), detail::newell_vector(b.vertices)) > 0;
  };
  std::vector<Polygon> kept;
  kept.reserve(scene.polygons.size());
  for (Polygon& p : scene.polygons) {
    const Vec3 c = centroid(p);
    const Key k{std::llround(c.x / tol / 4), std::llround(c.y / tol / 4), std::llround(c.z / tol / 4)};
    const Polygon* twin = nullptr;
    for (long long dx = -1; dx <= 1 && !twin; ++dx)
      for (long long dy = -1; dy <= 1 && !twin; ++dy)
        for (long long dz = -1; dz <= 1 && !twin; ++dz) {
          const auto it = cells.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == cells.end()) continue;
          for (size_t i : it->second)
            if (same(kept[i], p)) {
              twin = &kept[i];
              break;
            }
        }
    if (twin) {
      const std::string where = p.file.empty() ? scene.source : p.file + ":" + std::to_string(p.line);
      const std::string other = twin->file.empty() ? scene.source : twin->file + ":" + std::to_string(twin->line);
      scene.warnings.push_back(where + ": face duplicates the one at " + other +
                               " (same corners, same side: the two would z-fight); dropped");
      continue;
    }
    cells[k].push_back(kept.size());
    kept.push_back(std::move(p));
  }
  scene.polygons = std::move(kept);
}

Scene load_scene(const std::filesystem::path& path, const std::string& default_unit) {
  const std::string ext = core::lower_extension(path);
  if (ext == ".toml") {
    Scene scene = detail::load_toml_scene(path);
    drop_duplicate_faces(scene);
    return scene;
  }
  const std::optional<MeshFormat> format = mesh_format_of(path);
  if (format == MeshFormat::ply || format == MeshFormat::stl) {
    throw InputError(path.string(), 0,
                     "a " + path.extension().string() +
                         " file carries no material: list it in a .toml scene that gives "
                         "one, e.g.\n  [[mesh]]\n  file = \"" + path.filename().string() +
                         "\"\n  material = { reflectance = [0.5, 0.5, 0.5], emission = [0, 0, 0] }");
  }
  if (format != MeshFormat::obj && format != MeshFormat::gltf) {
    throw InputError(path.string(), 0,
                     "unsupported scene format '" + path.extension().string() +
                         "' (expected a .toml scene file, an .obj mesh or a .gltf/.glb model)");
  }
  Scene scene;
  scene.source = path.string();
  const std::optional<double> mpu = meters_per_unit(default_unit);
  if (!mpu) {
    throw InputError(path.string(), 0,
                     "unknown unit '" + default_unit + "' (expected m, cm, mm, km, in or ft)");
  }
  scene.unit = default_unit;
  scene.meters_per_unit = *mpu;
  if (format == MeshFormat::gltf) {
    load_gltf(path, scene, nullptr);
  } else {
    load_obj(path, scene, nullptr);
  }
  drop_duplicate_faces(scene);
  validate_scene(scene);
  return scene;
}

void validate_scene(const Scene& scene) {
  const std::string& source = scene.source;
  if (scene.polygons.empty()) {
    throw InputError(source, 0, "the scene has no polygons (nothing to light)");
  }
  if (!(scene.meters_per_unit > 0 && std::isfinite(scene.meters_per_unit))) {
    throw InputError(source, 0, "meters_per_unit must be a positive finite number");
  }
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    for (int c = 0; c < 3; ++c) {
      if (!(m.rho[c] >= 0 && m.rho[c] < 1)) {
        throw InputError(source, 0,
                         "material '" + m.name + "': reflectance " +
                             detail::format_number(m.rho[c]) +
                             " is outside [0,1): a surface cannot reflect all the light it "
                             "receives");
      }
      if (!(m.emission[c] >= 0 && std::isfinite(m.emission[c]))) {
        throw InputError(source, 0,
                         "material '" + m.name + "': emission " +
                             detail::format_number(m.emission[c]) +
                             " must be finite and >= 0");
      }
      if (m.emission[c] > kMaxRadiometricValue) {
        throw InputError(source, 0,
                         "material '" + m.name + "': emission " + detail::format_number(m.emission[c]) +
                             " W/m^2 is too large (at most 1e100: the solver squares radiosities in its "
                             "error norms, which would overflow)");
      }
    }
  }
  for (size_t i = 0; i < scene.polygons.size(); ++i) {
    const Polygon& p = scene.polygons[i];
    const std::string& file = p.file.empty() ? source : p.file;
    const int line = p.file.empty() ? 0 : p.line;
    const std::string which = p.file.empty() ? "polygon " + std::to_string(i) + ": " : "";
    if (p.vertices.size() < 3) {
      throw InputError(file, line, which + "a polygon needs at least 3 vertices");
    }
    for (const Vec3& v : p.vertices) {
      if (!is_finite(v)) throw InputError(file, line, which + "vertex coordinate is not finite");
    }
    if (p.material < 0 || p.material >= static_cast<int>(scene.materials.size())) {
      throw InputError(file, line, which + "material index " + std::to_string(p.material) +
                                       " is out of range (" +
                                       std::to_string(scene.materials.size()) + " materials)");
    }
    if (p.surface < 0 || p.surface >= static_cast<int>(scene.surfaces.size())) {
      throw InputError(file, line, which + "surface index " + std::to_string(p.surface) +
                                       " is out of range (" +
                                       std::to_string(scene.surfaces.size()) + " surfaces)");
    }
  }
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const PointLight& l = scene.lights[i];
    const std::string which = "light " + std::to_string(i) + ": ";
    if (!is_finite(l.position)) throw InputError(source, 0, which + "position is not finite");
    if (!(l.power_W >= 0 && std::isfinite(l.power_W))) {
      throw InputError(source, 0, which + "power_W " + detail::format_number(l.power_W) +
                                      " must be finite and >= 0");
    }
    for (int c = 0; c < 3; ++c) {
      if (!(l.color[c] >= 0 && std::isfinite(l.color[c]))) {
        throw InputError(source, 0, which + "color components must be finite and >= 0");
      }
      if (!(l.power_W * l.color[c] <= kMaxRadiometricValue)) {
        throw InputError(source, 0, which + "power " + detail::format_number(l.power_W * l.color[c]) +
                                        " W per channel is too large (at most 1e100: the solver's norms "
                                        "would overflow)");
      }
    }
    if (l.distribution) {
      if (!(std::abs(length(l.nadir) - 1) < 1e-9 && std::abs(length(l.c0) - 1) < 1e-9 &&
            std::abs(dot(l.nadir, l.c0)) < 1e-9)) {
        throw InputError(source, 0, which + "a luminaire's nadir and C0 directions must be unit and orthogonal");
      }
      if (!(l.distribution_multiplier >= 0 && std::isfinite(l.distribution_multiplier))) {
        throw InputError(source, 0, which + "the luminaire's multiplier must be finite and >= 0");
      }
      if (!(core::luminance_weight(l.color) > 0)) {
        throw InputError(source, 0, which + "a luminaire's color needs a luminance Y > 0 (its candela are Y)");
      }
      check_distribution(*l.distribution);
    } else if (l.spot_outer_rad < 3.14159265358979323846) {
      if (!(std::abs(length(l.spot_direction) - 1) < 1e-9)) {
        throw InputError(source, 0, which + "spot_direction must be a unit vector");
      }
      if (!(l.spot_inner_rad >= 0 && l.spot_inner_rad < l.spot_outer_rad)) {
        throw InputError(source, 0, which + "the spot cone needs 0 <= inner < outer angle");
      }
    }
  }
}

}  // namespace rad::meshing
