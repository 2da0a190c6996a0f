#include "mesh_common.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "loader_common.h"
#include "polygon_geometry.h"
#include "rad/meshing/input_error.h"
#include "triangulate.h"

namespace rad::meshing::detail {

std::vector<MergedFace> merge_coplanar_triangles(const std::vector<std::array<Vec3, 3>>& tris) {
  const std::size_t n = tris.size();
  // Corners welded by equal coordinates.
  std::map<std::array<double, 3>, int> ids;
  std::vector<Vec3> corner;
  std::vector<std::array<int, 3>> t(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = tris[i][static_cast<std::size_t>(k)];
      const auto [it, added] = ids.emplace(std::array<double, 3>{p.x, p.y, p.z}, static_cast<int>(corner.size()));
      if (added) corner.push_back(p);
      t[i][static_cast<std::size_t>(k)] = it->second;
    }
  std::vector<char> usable(n);
  std::vector<Vec3> normal(n);
  std::map<std::pair<int, int>, std::size_t> edge;  // directed edge -> its triangle
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<Vec3> v{tris[i][0], tris[i][1], tris[i][2]};
    usable[i] = t[i][0] != t[i][1] && t[i][1] != t[i][2] && t[i][2] != t[i][0] && !is_degenerate(v);
    if (!usable[i]) continue;
    normal[i] = normalized(cross(v[1] - v[0], v[2] - v[0]));
    for (int k = 0; k < 3; ++k) {
      const std::pair<int, int> e{t[i][static_cast<std::size_t>(k)], t[i][static_cast<std::size_t>((k + 1) % 3)]};
      if (!edge.emplace(e, i).second) usable[i] = 0;  // an edge used twice the same way: not a manifold
    }
  }
  std::vector<MergedFace> out;
  std::vector<char> done(n);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (done[seed]) continue;
    done[seed] = 1;
    std::vector<std::size_t> group{seed};
    if (usable[seed]) {
      // Grow across shared edges while the group stays in the seed's plane.
      const Vec3 n0 = normal[seed], p0 = tris[seed][0];
      std::vector<Vec3> pts{tris[seed][0], tris[seed][1], tris[seed][2]};
      for (std::size_t q = 0; q < group.size(); ++q) {
        const std::size_t i = group[q];
        for (int k = 0; k < 3; ++k) {
          const auto it = edge.find({t[i][static_cast<std::size_t>((k + 1) % 3)], t[i][static_cast<std::size_t>(k)]});
          if (it == edge.end()) continue;
          const std::size_t j = it->second;
          if (done[j] || !usable[j] || dot(normal[j], n0) < 0.99) continue;
          std::vector<Vec3> with = pts;
          with.insert(with.end(), tris[j].begin(), tris[j].end());
          const double tol = kPlanarityTolerance * bbox_diagonal(with);
          bool flat = true;
          for (const Vec3& p : tris[j]) flat = flat && std::abs(dot(p - p0, n0)) <= tol;
          if (!flat) continue;
          done[j] = 1;
          group.push_back(j);
          pts = std::move(with);
        }
      }
    }
    auto as_triangles = [&] {
      std::sort(group.begin(), group.end());
      for (std::size_t i : group) out.push_back({{tris[i][0], tris[i][1], tris[i][2]}, {i}});
    };
    if (group.size() == 1) {
      as_triangles();
      continue;
    }
    // The outline: directed edges whose reverse is not in the group, one out of each corner.
    std::set<std::pair<int, int>> inside;
    for (std::size_t i : group)
      for (int k = 0; k < 3; ++k)
        inside.insert({t[i][static_cast<std::size_t>(k)], t[i][static_cast<std::size_t>((k + 1) % 3)]});
    std::map<int, int> next;
    bool simple = true;
    std::size_t boundary = 0;
    for (const auto& [a, b] : inside)
      if (!inside.count({b, a})) {
        ++boundary;
        simple = simple && next.emplace(a, b).second;
      }
    std::vector<Vec3> loop;
    if (simple) {
      const int start = next.count(t[seed][0]) ? t[seed][0] : next.begin()->first;
      int c = start;
      do {
        loop.push_back(corner[static_cast<std::size_t>(c)]);
        const auto it = next.find(c);
        if (it == next.end() || loop.size() > boundary) break;
        c = it->second;
      } while (c != start);
      simple = c == start && loop.size() == boundary;
    }
    if (simple) simple = is_planar(loop, normalized(newell_vector(loop)));
    if (!simple) {
      as_triangles();
      continue;
    }
    std::sort(group.begin(), group.end());
    out.push_back({std::move(loop), std::move(group)});
  }
  return out;
}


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

bool Affine::mirrors(const std::string& file) const {
  const double det = determinant();
  if (!(std::isfinite(det) && det != 0))
    throw InputError(file, 0, "the transform applied to this mesh is singular or not finite");
  return det < 0;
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


}  // namespace rad::meshing::detail
