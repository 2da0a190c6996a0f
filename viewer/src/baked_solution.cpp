#include "rad/viewer/baked_solution.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rad::viewer {
namespace {

// %.17g round-trips every double exactly, so a report read back from a .vtp compares
// equal to the one the solver produced.
std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string format_number(int v) { return std::to_string(v); }
std::string format_number(std::uint64_t v) { return std::to_string(v); }
std::string format_bool(bool v) { return v ? "true" : "false"; }

// One line per SolveReport field: keep in step with solver/solve.h (a field left out here
// is silently missing from every .vtp).
void add_report(const solver::SolveReport& r, std::map<std::string, std::string>& meta) {
  meta["report.input_polygons"] = format_number(r.input_polygons);
  meta["report.patches"] = format_number(r.patches);
  meta["report.elements"] = format_number(r.elements);
  meta["report.rays_cast"] = format_number(r.rays_cast);
  meta["report.form_factors_stored"] = format_number(r.form_factors_stored);
  meta["report.form_factor_seconds"] = format_number(r.form_factor_seconds);
  meta["report.solve_seconds"] = format_number(r.solve_seconds);
  meta["report.iterations"] = format_number(r.iterations);
  meta["report.unshot_fraction"] = format_number(r.unshot_fraction);
  meta["report.residual"] = format_number(r.residual);
  meta["report.converged"] = format_bool(r.converged);
  meta["report.emitted_power"] = format_number(r.emitted_power);
  meta["report.absorbed_power"] = format_number(r.absorbed_power);
  meta["report.tolerance"] = format_number(r.tolerance);
  meta["report.injected_power"] = format_number(r.injected_power);
  meta["report.escaped_power"] = format_number(r.escaped_power);
  meta["report.residual_seconds"] = format_number(r.residual_seconds);
}

}  // namespace

BakedSolution make_baked_solution(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
                                  const solver::Solution& solution,
                                  const std::map<std::string, std::string>& settings) {
  const std::size_t n_elements = hierarchy.elements.size();
  const std::size_t n_points = hierarchy.vertices.size();
  if (solution.radiosity.size() != n_elements) {
    throw std::invalid_argument("make_baked_solution: " + std::to_string(solution.radiosity.size()) +
                                " radiosity values for " + std::to_string(n_elements) +
                                " elements");
  }

  BakedSolution out;
  out.points = hierarchy.vertices;
  out.cells.reserve(n_elements);
  out.cell_radiosity = solution.radiosity;
  out.cell_reflectance.reserve(n_elements);
  out.cell_emission.reserve(n_elements);
  out.cell_surface.reserve(n_elements);

  // vertex_surface is optional in a hand-built hierarchy; when it is there it lets us
  // enforce "average within one surface" even if a vertex were (wrongly) shared.
  const bool know_vertex_surface = hierarchy.vertex_surface.size() == n_points;
  std::vector<Rgb> weighted(n_points);
  std::vector<double> weight(n_points, 0.0);
  std::vector<int> vertex_material(n_points, -1);
  std::vector<meshing::Vec3> vertex_normal(n_points);

  for (std::size_t e = 0; e < n_elements; ++e) {
    const meshing::Element& el = hierarchy.elements[e];
    if (el.material < 0 || static_cast<std::size_t>(el.material) >= scene.materials.size()) {
      throw std::invalid_argument("make_baked_solution: element " + std::to_string(e) +
                                  " has material " + std::to_string(el.material) + " of " +
                                  std::to_string(scene.materials.size()));
    }
    for (int v : el.vertices) {
      if (v < 0 || static_cast<std::size_t>(v) >= n_points) {
        throw std::invalid_argument("make_baked_solution: element " + std::to_string(e) +
                                    " refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(n_points));
      }
      if (know_vertex_surface && hierarchy.vertex_surface[static_cast<std::size_t>(v)] != el.surface)
        continue;
      // Area weighting: a vertex shared by a large and a small element should lean
      // towards the value that covers more of its neighbourhood, and a uniformly lit
      // surface stays exactly uniform regardless of how unevenly it was split.
      weighted[static_cast<std::size_t>(v)] += solution.radiosity[e] * el.area;
      weight[static_cast<std::size_t>(v)] += el.area;
      if (vertex_material[static_cast<std::size_t>(v)] < 0) {
        vertex_material[static_cast<std::size_t>(v)] = el.material;
        vertex_normal[static_cast<std::size_t>(v)] = el.normal;
      }
    }
    out.cells.push_back(el.vertices);
    const meshing::Material& m = scene.materials[static_cast<std::size_t>(el.material)];
    out.cell_reflectance.push_back(m.rho);
    out.cell_emission.push_back(m.emission);
    out.cell_surface.push_back(el.surface);
  }

  // Across surfaces: vertices at the same position, of the same material, whose elements
  // lie in one plane (normals within 1e-9) are averaged together, so that a surface split
  // into several groups (the Cornell ceiling round its lamp) shows no seam along their
  // shared edges; creases (other normals) and colour boundaries (other materials) stay
  // sharp.
  {
    std::vector<std::size_t> order;
    for (std::size_t v = 0; v < n_points; ++v)
      if (weight[v] > 0) order.push_back(v);
    auto less = [&](std::size_t a, std::size_t b) {
      const meshing::Vec3 &p = out.points[a], &q = out.points[b];
      if (p.x != q.x) return p.x < q.x;
      if (p.y != q.y) return p.y < q.y;
      if (p.z != q.z) return p.z < q.z;
      return vertex_material[a] < vertex_material[b];
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<std::size_t> group, merged;
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i + 1;
      while (j < order.size() && out.points[order[j]] == out.points[order[i]] &&
             vertex_material[order[j]] == vertex_material[order[i]])
        ++j;
      if (j - i > 1) {
        // Within one position and material: merge those whose planes agree.
        group.assign(order.begin() + static_cast<std::ptrdiff_t>(i), order.begin() + static_cast<std::ptrdiff_t>(j));
        std::vector<bool> used(group.size(), false);
        for (std::size_t a = 0; a < group.size(); ++a) {
          if (used[a]) continue;
          merged.assign(1, group[a]);
          for (std::size_t b = a + 1; b < group.size(); ++b)
            if (!used[b] && meshing::dot(vertex_normal[group[a]], vertex_normal[group[b]]) > 1 - 1e-9) {
              used[b] = true;
              merged.push_back(group[b]);
            }
          if (merged.size() < 2) continue;
          Rgb sum{};
          double w = 0;
          for (std::size_t v : merged) {
            sum += weighted[v];
            w += weight[v];
          }
          for (std::size_t v : merged) {
            weighted[v] = sum;
            weight[v] = w;
          }
        }
      }
      i = j;
    }
  }

  out.point_radiosity.resize(n_points);
  for (std::size_t v = 0; v < n_points; ++v) {
    // Unreferenced vertices (none in a well-formed hierarchy) stay black.
    if (weight[v] > 0) out.point_radiosity[v] = weighted[v] / weight[v];
  }

  out.surface_names.reserve(scene.surfaces.size());
  for (const meshing::Surface& s : scene.surfaces) out.surface_names.push_back(s.name);
  // Elements may name a surface the scene did not list (hand-built data): give those a
  // name too so that every cell_surface indexes surface_names.
  for (int s : out.cell_surface) {
    if (s < 0) throw std::invalid_argument("make_baked_solution: negative surface index");
    while (out.surface_names.size() <= static_cast<std::size_t>(s))
      out.surface_names.push_back("surface_" + std::to_string(out.surface_names.size()));
  }

  out.cameras = scene.cameras;
  out.unit = scene.unit;
  out.meters_per_unit = scene.meters_per_unit;
  out.metadata = settings;
  if (!scene.source.empty()) out.metadata["scene.source"] = scene.source;
  add_report(solution.report, out.metadata);
  return out;
}

}  // namespace rad::viewer
