// export_mesh(): the format dispatch, units and axes, and the triangles every mesh
// export writes -- on the radiosity mesh or on the user's own mesh (docs/conventions.md,
// "Exports").
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "export_support.h"
#include "rad/core/atomic_file.h"
#include "rad/meshing/polygon_triangulation.h"
#include "rad/meshing/scene.h"
#include "rad/core/path.h"
#include "rad/io/export.h"
#include "rad/io/lightmap.h"

namespace rad::io {
namespace detail {
namespace {

constexpr double kCreaseCos = 0.86602540378443865;  // cos(30 deg), the display mesh's crease angle


Vec3 newell(const std::vector<Vec3>& v) {
  Vec3 n{0, 0, 0};
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec3& a = v[i];
    const Vec3& b = v[(i + 1) % v.size()];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

// Closest point to p on triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;
  return a + ab * (vb / denom) + ac * (vc / denom);
}

using NormalKey = std::tuple<long long, long long, long long>;
NormalKey normal_key(const Vec3& n) {
  return {std::llround(n.x * 1e6), std::llround(n.y * 1e6), std::llround(n.z * 1e6)};
}

// UV of a point on input polygon k's plane: the affine map fitted (least squares) to the
// polygon's corners and their polygon_uv. A chart is laid flat in the polygon's plane
// (lightmap.h), so this is exactly the lightmap's own mapping.
class ChartMaps {
 public:
  ChartMaps(const BakedSolution& s, const Lightmap& lm) : s_(s), lm_(lm), maps_(s.input_polygons.size()) {}

  std::array<double, 2> uv(int polygon, const Vec3& p) {
    const std::size_t k = static_cast<std::size_t>(polygon);
    if (!maps_[k]) maps_[k] = fit(k);
    const Map& m = *maps_[k];
    const Vec3 d = p - m.origin;
    const double a = dot(d, m.e1), b = dot(d, m.e2);
    return {m.u[0] * a + m.u[1] * b + m.u[2], m.v[0] * a + m.v[1] * b + m.v[2]};
  }

 private:
  struct Map {
    Vec3 origin, e1, e2;
    std::array<double, 3> u{}, v{};
  };
  Map fit(std::size_t k) const {
    const auto& outline = s_.input_polygons[k];
    Map m;
    if (k >= lm_.polygon_uv.size() || lm_.polygon_uv[k].size() != outline.size() || outline.size() < 3)
      return m;  // no chart: UV (0,0)
    std::vector<Vec3> v;
    for (int i : outline) v.push_back(s_.input_points[static_cast<std::size_t>(i)]);
    const Vec3 n = normalized(newell(v));
    m.origin = v[0];
    Vec3 e1{0, 0, 0};
    for (std::size_t i = 1; i < v.size() && !(length(e1) > 0); ++i) e1 = v[i] - v[0];
    e1 = e1 - n * dot(e1, n);
    m.e1 = normalized(e1);
    m.e2 = cross(n, m.e1);
    // Normal equations of [a b 1] x = u over the corners.
    double A[3][3] = {}, bu[3] = {}, bv[3] = {};
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Vec3 d = v[i] - m.origin;
      const double r[3] = {dot(d, m.e1), dot(d, m.e2), 1};
      for (int x = 0; x < 3; ++x) {
        for (int y = 0; y < 3; ++y) A[x][y] += r[x] * r[y];
        bu[x] += r[x] * lm_.polygon_uv[k][i][0];
        bv[x] += r[x] * lm_.polygon_uv[k][i][1];
      }
    }
    // Cramer's rule (3x3, well conditioned for a non-degenerate polygon).
    auto det3 = [](const double M[3][3]) {
      return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
             M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    const double det = det3(A);
    if (!(std::abs(det) > 0)) return m;
    for (int col = 0; col < 3; ++col) {
      double Mu[3][3], Mv[3][3];
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y) Mu[x][y] = Mv[x][y] = A[x][y];
      for (int x = 0; x < 3; ++x) {
        Mu[x][col] = bu[x];
        Mv[x][col] = bv[x];
      }
      m.u[static_cast<std::size_t>(col)] = det3(Mu) / det;
      m.v[static_cast<std::size_t>(col)] = det3(Mv) / det;
    }
    return m;
  }
  const BakedSolution& s_;
  const Lightmap& lm_;
  std::vector<std::optional<Map>> maps_;
};

void check_input_mesh(const BakedSolution& s, const char* why) {
  if (s.input_polygons.empty())
    throw std::runtime_error(std::string(why) +
                             " needs the input mesh, which this solution does not have (a .vtp "
                             "written before it was recorded: bake it again)");
  if (s.cell_input_polygon.size() != s.cells.size() ||
      s.input_polygon_surface.size() != s.input_polygons.size() ||
      s.input_polygon_material.size() != s.input_polygons.size())
    throw std::runtime_error(std::string(why) + ": the solution's input mesh is inconsistent");
  for (std::size_t c = 0; c < s.cell_input_polygon.size(); ++c)
    if (s.cell_input_polygon[c] < 0 ||
        static_cast<std::size_t>(s.cell_input_polygon[c]) >= s.input_polygons.size())
      throw std::runtime_error(std::string(why) + ": cell " + std::to_string(c) + " has input polygon " +
                               std::to_string(s.cell_input_polygon[c]) + " of " +
                               std::to_string(s.input_polygons.size()));
  for (std::size_t k = 0; k < s.input_polygons.size(); ++k)
    if (s.input_polygon_surface[k] < 0)
      throw std::runtime_error(std::string(why) + ": input polygon " + std::to_string(k) +
                               " has a negative surface index");
}

// Builds parts per surface from triangles with a vertex key.
class PartBuilder {
 public:
  PartBuilder(const BakedSolution& s, const ExportFrame& frame) : frame_(frame), parts_(s.surface_names.size()) {
    for (std::size_t i = 0; i < parts_.size(); ++i) parts_[i].name = s.surface_names[i];
  }
  using Key = std::tuple<long long, long long, NormalKey>;
  std::uint32_t vertex(int surface, const Key& key, const Vec3& p, const Vec3& n, const Rgb& b,
                       const std::optional<std::array<double, 2>>& uv) {
    grow(surface);
    auto& index = index_[static_cast<std::size_t>(surface)];
    auto [it, added] = index.emplace(key, 0u);
    ExportPart& part = parts_[static_cast<std::size_t>(surface)];
    if (added) {
      it->second = static_cast<std::uint32_t>(part.position.size());
      part.position.push_back(frame_.apply(p));
      part.normal.push_back(normalized(frame_.rotate(n)));
      part.radiosity.push_back(b);
      if (uv) part.uv.push_back(*uv);
    }
    return it->second;
  }
  void triangle(int surface, const std::array<std::uint32_t, 3>& t) {
    grow(surface);
    parts_[static_cast<std::size_t>(surface)].triangles.push_back(t);
  }
  std::vector<ExportPart> take() {
    std::vector<ExportPart> out;
    for (ExportPart& p : parts_)
      if (!p.triangles.empty()) out.push_back(std::move(p));
    return out;
  }

 private:
  void grow(int surface) {
    if (surface < 0) throw std::runtime_error("export: negative surface index");
    while (parts_.size() <= static_cast<std::size_t>(surface)) {
      parts_.emplace_back();
      parts_.back().name = "surface_" + std::to_string(parts_.size() - 1);
    }
    if (index_.size() < parts_.size()) index_.resize(parts_.size());
  }
  const ExportFrame& frame_;
  std::vector<ExportPart> parts_;
  std::vector<std::map<Key, std::uint32_t>> index_;
};

std::vector<ExportPart> solution_parts(const BakedSolution& s, const ExportOptions& o,
                                       const ExportFrame& frame) {
  if (s.point_radiosity.size() != s.points.size())
    throw std::runtime_error("export: point_radiosity does not match points");
  if (s.cell_surface.size() != s.cells.size())
    throw std::runtime_error("export: cell_surface does not match cells");
  std::optional<ChartMaps> charts;
  if (o.lightmap) {
    check_input_mesh(s, "a lightmap");
    charts.emplace(s, *o.lightmap);
  }
  PartBuilder builder(s, frame);
  for (std::size_t c = 0; c < s.cells.size(); ++c) {
    std::vector<Vec3> outline;
    for (int v : s.cells[c]) {
      if (v < 0 || static_cast<std::size_t>(v) >= s.points.size())
        throw std::runtime_error("export: cell " + std::to_string(c) + " refers to point " + std::to_string(v));
      outline.push_back(s.points[static_cast<std::size_t>(v)]);
    }
    const Vec3 nv = newell(outline);
    if (!(length(nv) > 0)) continue;  // zero area: nothing to draw
    const Vec3 n = normalized(nv);
    const int surface = s.cell_surface[c];
    const int chart = charts ? s.cell_input_polygon[c] : -1;
    for (const auto& t : cell_triangles(s, c)) {
      std::array<std::uint32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        const int p = t[static_cast<std::size_t>(k)];
        const Vec3& pos = s.points[static_cast<std::size_t>(p)];
        std::optional<std::array<double, 2>> uv;
        if (charts) uv = charts->uv(chart, pos);
        tri[static_cast<std::size_t>(k)] = builder.vertex(
            surface, {p, chart, normal_key(n)}, pos, n, s.point_radiosity[static_cast<std::size_t>(p)], uv);
      }
      builder.triangle(surface, tri);
    }
  }
  return builder.take();
}

std::vector<ExportPart> input_parts(const BakedSolution& s, const ExportOptions& o,
                                    const ExportFrame& frame) {
  check_input_mesh(s, "--onto input");
  const std::size_t n_poly = s.input_polygons.size();
  std::vector<std::vector<std::size_t>> cells_of(n_poly);
  for (std::size_t c = 0; c < s.cells.size(); ++c) {
    const int k = s.cell_input_polygon[c];
    if (k < 0 || static_cast<std::size_t>(k) >= n_poly)
      throw std::runtime_error("export: cell " + std::to_string(c) + " has input polygon " + std::to_string(k));
    cells_of[static_cast<std::size_t>(k)].push_back(c);
  }
  // Weld tolerance: the display mesh's (1e-7 of the diagonal).
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const Vec3& p : s.input_points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double tol = std::max(1e-7 * length(hi - lo), std::numeric_limits<double>::min());

  struct Corner {
    std::size_t polygon;
    Vec3 position, normal;
    Rgb value;
    int group = -1;
  };
  struct Group {
    Vec3 normal{0, 0, 0};  // sum of the corners' normals
    Vec3 first{0, 0, 0};
    Rgb sum;
    int count = 0;
  };
  std::vector<std::vector<std::array<int, 3>>> triangles(n_poly);
  std::vector<std::vector<std::size_t>> corner_of(n_poly);
  std::vector<Corner> corners;
  std::vector<Group> groups;
  std::map<std::tuple<int, int, long long, long long, long long>, std::vector<int>> by_place;
  for (std::size_t k = 0; k < n_poly; ++k) {
    std::vector<Vec3> v;
    for (int i : s.input_polygons[k]) {
      if (i < 0 || static_cast<std::size_t>(i) >= s.input_points.size())
        throw std::runtime_error("export: input polygon " + std::to_string(k) + " refers to point " + std::to_string(i));
      v.push_back(s.input_points[static_cast<std::size_t>(i)]);
    }
    const Vec3 nv = newell(v);
    if (!(length(nv) > 0)) continue;
    const Vec3 n = normalized(nv);
    try {
      triangles[k] = meshing::triangulate_outline(v);
    } catch (const std::runtime_error& e) {
      const std::size_t surface = static_cast<std::size_t>(s.input_polygon_surface[k]);
      throw std::runtime_error("export: input polygon " + std::to_string(k) + " (surface '" +
                               (surface < s.surface_names.size() ? s.surface_names[surface] : "?") +
                               "'): " + e.what());
    }
    for (const Vec3& p : v) {
      // What the picture shows at the corner: the polygon's cell nearest to it.
      Rgb value{0, 0, 0};  // a polygon with no cells is wholly hidden: radiosity 0
      double best = std::numeric_limits<double>::infinity();
      std::size_t best_cell = 0;
      for (std::size_t c : cells_of[k])
        for (const auto& t : cell_triangles(s, c)) {
          const Vec3 q = closest_on_triangle(p, s.points[static_cast<std::size_t>(t[0])],
                                             s.points[static_cast<std::size_t>(t[1])],
                                             s.points[static_cast<std::size_t>(t[2])]);
          const double d = length(q - p);
          if (d < best) {
            best = d;
            best_cell = c;
          }
        }
      if (!cells_of[k].empty()) value = displayed_radiosity(s, best_cell, p);
      Corner corner{k, p, n, value};
      // Weld with corners of the same surface and material at the same place whose
      // normals are within the crease angle of the group's first.
      const auto place = std::make_tuple(s.input_polygon_surface[k], s.input_polygon_material[k],
                                         std::llround(p.x / tol), std::llround(p.y / tol),
                                         std::llround(p.z / tol));
      std::vector<int>& candidates = by_place[place];
      for (int g : candidates)
        if (dot(groups[static_cast<std::size_t>(g)].first, n) >= kCreaseCos) {
          corner.group = g;
          break;
        }
      if (corner.group < 0) {
        corner.group = static_cast<int>(groups.size());
        groups.push_back({});
        groups.back().first = n;
        candidates.push_back(corner.group);
      }
      Group& g = groups[static_cast<std::size_t>(corner.group)];
      g.normal += n;
      g.sum += value;
      ++g.count;
      corner_of[k].push_back(corners.size());
      corners.push_back(corner);
    }
  }

  PartBuilder builder(s, frame);
  const bool with_uv = o.lightmap != nullptr;
  for (std::size_t k = 0; k < n_poly; ++k) {
    if (triangles[k].empty()) continue;
    const bool has_chart = with_uv && k < o.lightmap->polygon_uv.size() &&
                           o.lightmap->polygon_uv[k].size() == s.input_polygons[k].size();
    const int surface = s.input_polygon_surface[k];
    for (const auto& t : triangles[k]) {
      std::array<std::uint32_t, 3> tri{};
      for (int j = 0; j < 3; ++j) {
        const std::size_t local = static_cast<std::size_t>(t[static_cast<std::size_t>(j)]);
        const Corner& c = corners[corner_of[k][local]];
        const Group& g = groups[static_cast<std::size_t>(c.group)];
        std::optional<std::array<double, 2>> uv;
        if (with_uv)
          uv = has_chart ? o.lightmap->polygon_uv[k][local] : std::array<double, 2>{0, 0};
        // With a lightmap the charts differ per polygon: vertices split per polygon
        // (same welded colour), else one vertex per weld group.
        const long long chart = with_uv ? static_cast<long long>(k) : -1;
        tri[static_cast<std::size_t>(j)] = builder.vertex(
            surface, {c.group, chart, NormalKey{0, 0, 0}}, c.position, normalized(g.normal),
            g.sum / g.count, uv);
      }
      builder.triangle(surface, tri);
    }
  }
  return builder.take();
}

}  // namespace

std::string format_g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

Vec3 ExportFrame::rotate(const Vec3& v) const {
  if (scene_up == output_up) return v;
  if (scene_up == 'z') return {v.x, v.z, -v.y};  // Z-up -> Y-up: -90 degrees about x
  return {v.x, -v.z, v.y};                       // Y-up -> Z-up: +90 degrees about x
}

Vec3 ExportFrame::apply(const Vec3& p) const { return rotate(p) * length_scale; }

ExportFormat export_format(const std::filesystem::path& path) {
  const std::string ext = core::lower_extension(path);
  if (ext == ".ply") return ExportFormat::ply;
  if (ext == ".obj") return ExportFormat::obj;
  if (ext == ".gltf") return ExportFormat::gltf;
  if (ext == ".glb") return ExportFormat::glb;
  throw std::runtime_error(path.string() + ": unsupported export format '" + path.extension().string() +
                           "' (use .ply, .obj, .gltf or .glb)");
}

ExportFrame export_frame(const BakedSolution& solution, const ExportOptions& options,
                         ExportFormat format) {
  const bool gltf = format == ExportFormat::gltf || format == ExportFormat::glb;
  ExportFrame f;
  if (options.up != 'y' && options.up != 'z')
    throw std::runtime_error(std::string("export: the scene's up axis must be y or z, not '") + options.up + "'");
  if (options.output_up != 0 && options.output_up != 'y' && options.output_up != 'z')
    throw std::runtime_error(std::string("export: the output up axis must be y or z, not '") + options.output_up + "'");
  if (gltf && options.output_up == 'z')
    throw std::runtime_error("export: glTF is always Y-up (an output up axis 'z' is for PLY and OBJ only)");
  f.scene_up = options.up;
  f.output_up = gltf ? 'y' : (options.output_up == 0 ? options.up : options.output_up);
  f.unit = options.to_unit.empty() ? (gltf ? std::string("m") : solution.unit) : options.to_unit;
  if (gltf && f.unit != "m")
    throw std::runtime_error("export: glTF lengths are metres by the specification; cannot write unit '" +
                             f.unit + "' (leave the unit out or use m)");
  const std::optional<double> out_mpu = meshing::meters_per_unit(f.unit);
  if (!out_mpu)
    throw std::runtime_error("export: unknown length unit '" + f.unit + "' (use m, cm, mm, km, in or ft)");
  if (!(solution.meters_per_unit > 0 && std::isfinite(solution.meters_per_unit)))
    throw std::runtime_error("export: the solution's meters_per_unit is not a positive number");
  f.length_scale = f.unit == solution.unit ? 1.0 : solution.meters_per_unit / *out_mpu;
  return f;
}

std::vector<ExportPart> export_parts(const BakedSolution& solution, const ExportOptions& options,
                                     const ExportFrame& frame) {
  return options.onto == ExportOptions::Onto::input ? input_parts(solution, options, frame)
                                                    : solution_parts(solution, options, frame);
}

std::filesystem::path lightmap_png_path(const std::filesystem::path& path) {
  std::filesystem::path p = path;
  p.replace_filename(path.stem().string() + "_lightmap.png");
  return p;
}

std::vector<std::string> export_comments(const BakedSolution& solution, const ExportOptions& options,
                                         const ExportFrame& frame, double scale) {
  std::vector<std::string> out;
  out.push_back(exposure_record(options.exposure, scale));
  out.push_back("unit " + frame.unit + " (scene unit " + solution.unit + ", x " +
                format_g17(frame.length_scale) + ")");
  out.push_back(std::string("up ") + frame.output_up + " (scene up " + frame.scene_up + ")");
  out.push_back(std::string("onto ") +
                (options.onto == ExportOptions::Onto::input ? "input" : "solution") + " mesh");
  return out;
}

void write_bytes_atomically(const std::filesystem::path& path, const std::string& bytes) {
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed (disk full?)");
  });
}

}  // namespace detail

void check_export(const std::filesystem::path& path, const ExportOptions& options) {
  const detail::ExportFormat format = detail::export_format(path);
  BakedSolution probe;  // the frame checks need only the unit
  probe.unit = "m";
  probe.meters_per_unit = 1;
  detail::export_frame(probe, options, format);
}

void export_mesh(const BakedSolution& solution, const std::filesystem::path& path,
                 const ExportOptions& options) {
  switch (detail::export_format(path)) {
    case detail::ExportFormat::ply: detail::write_ply(solution, path, options); return;
    case detail::ExportFormat::obj: detail::write_obj(solution, path, options); return;
    case detail::ExportFormat::gltf: detail::write_gltf(solution, path, options, false); return;
    case detail::ExportFormat::glb: detail::write_gltf(solution, path, options, true); return;
  }
}

}  // namespace rad::io
