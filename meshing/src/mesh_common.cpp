#include "mesh_common.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "loader_common.h"
#include "polygon_geometry.h"
#include "rad/meshing/input_error.h"
#include "triangulate.h"

namespace rad::meshing::detail {

Affine Affine::from(const double transform[12]) {
  Affine a;
  if (transform != nullptr) std::copy(transform, transform + 12, a.m.begin());
  return a;
}

Vec3 Affine::apply(const Vec3& p) const {
  return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
          m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
          m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
}

double Affine::determinant() const {
  return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
         m[2] * (m[4] * m[9] - m[5] * m[8]);
}

Affine Affine::then_after(const Affine& o) const {
  Affine r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double v = j == 3 ? m[4 * i + 3] : 0.0;
      for (int k = 0; k < 3; ++k) v += m[4 * i + k] * o.m[4 * k + j];
      r.m[4 * i + j] = v;
    }
  }
  return r;
}

int add_face(Scene& scene, std::vector<Vec3> vertices, int material, int surface,
             const FaceSource& src, bool reverse) {
  auto warn = [&](const std::string& message) {
    scene.warnings.push_back((src.line > 0 ? src.file + ":" + std::to_string(src.line)
                                           : src.file) +
                             ": " + src.where + message);
  };
  auto fail = [&](const std::string& message) {
    throw InputError(src.file, src.line, src.where + message);
  };
  remove_repeated_vertices(vertices);
  if (is_degenerate(vertices)) {
    warn("degenerate (zero-area) face dropped");
    return 0;
  }
  if (reverse) std::reverse(vertices.begin(), vertices.end());
  auto add = [&](std::vector<Vec3> v) {
    scene.polygons.push_back(Polygon{std::move(v), material, surface, src.file, src.line});
  };
  const Vec3 normal = normalized(newell_vector(vertices));
  const bool planar = is_planar(vertices, normal);
  if (vertices.size() == 3 || (planar && is_strictly_convex(vertices, normal))) {
    add(std::move(vertices));
    return 1;
  }
  std::vector<std::array<int, 3>> triangles;
  try {
    triangles = triangulate_polygon(vertices, normal);
  } catch (const TriangulationError&) {
    fail("face is self-intersecting: two of its edges cross");
  }
  if (!planar) {
    const double deviation = max_plane_deviation(vertices, normal);
    int kept = 0;
    for (const auto& tri : triangles) {
      std::vector<Vec3> v{vertices[tri[0]], vertices[tri[1]], vertices[tri[2]]};
      if (is_degenerate(v)) continue;
      add(std::move(v));
      ++kept;
    }
    warn("non-planar face (a vertex lies " + format_number(deviation) +
         " from its best-fit plane) split into " + std::to_string(kept) + " triangles");
    return kept;
  }
  double covered = 0;
  for (const auto& tri : triangles) {
    covered += 0.5 * dot(cross(vertices[tri[1]] - vertices[tri[0]],
                               vertices[tri[2]] - vertices[tri[0]]),
                         normal);
  }
  const double area = polygon_area(vertices);
  if (std::abs(covered - area) > 1e-9 * std::max(covered, area)) {
    fail("face overlaps itself: its outline winds around part of its area more than once");
  }
  add(std::move(vertices));
  return 1;
}

SurfaceNamer::SurfaceNamer(const Scene& scene, std::string stem) : stem_(std::move(stem)) {
  for (const Surface& s : scene.surfaces) earlier_.insert(s.name);
  taken_ = earlier_;
}

int SurfaceNamer::add(Scene& scene, const std::string& wanted) {
  std::string name = earlier_.count(wanted) > 0 ? stem_ + "/" + wanted : wanted;
  const std::string base = name;
  for (int k = 2; taken_.count(name) > 0; ++k) name = base + "#" + std::to_string(k);
  taken_.insert(name);
  scene.surfaces.push_back(Surface{name});
  return static_cast<int>(scene.surfaces.size()) - 1;
}

int add_material(Scene& scene, Material m, const std::string& stem) {
  auto find = [&](const std::string& name) -> int {
    for (size_t i = 0; i < scene.materials.size(); ++i)
      if (scene.materials[i].name == name) return static_cast<int>(i);
    return -1;
  };
  auto same = [](const Material& a, const Material& b) {
    for (int c = 0; c < 3; ++c)
      if (a.rho[c] != b.rho[c] || a.emission[c] != b.emission[c]) return false;
    return true;
  };
  int i = find(m.name);
  if (i >= 0 && same(scene.materials[i], m)) return i;
  if (i >= 0) {
    const std::string base = stem + "/" + m.name;
    m.name = base;
    for (int k = 2; (i = find(m.name)) >= 0 && !same(scene.materials[i], m); ++k)
      m.name = base + "#" + std::to_string(k);
    if (i >= 0) return i;
  }
  scene.materials.push_back(std::move(m));
  return static_cast<int>(scene.materials.size()) - 1;
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace rad::meshing::detail
