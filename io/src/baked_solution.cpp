#include "rad/io/baked_solution.h"

#include "display_mesh.h"
#include "rad/core/format.h"
#include "rad/solver/form_factors.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rad::io {
namespace {

// %.17g round-trips every double exactly, so a report read back from a .vtp compares
// equal to the one the solver produced.
std::string format_number(double v) { return core::format_exact(v); }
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
  meta["report.links_coarse"] = format_number(r.links_coarse);
  meta["report.links_fine"] = format_number(r.links_fine);
  meta["report.links_element"] = format_number(r.links_element);
  meta["report.links_refined"] = format_number(r.links_refined);
  meta["report.nodes"] = format_number(r.nodes);
  meta["report.links_capped"] = format_bool(r.links_capped);
  meta["report.residual_seconds"] = format_number(r.residual_seconds);
  meta["report.quadrature_tolerance"] = format_number(r.quadrature_tolerance);
  meta["settings.ff_tolerance"] = format_number(r.quadrature_tolerance);  // the budget used
  meta["report.matrix_bytes"] = format_number(static_cast<std::uint64_t>(r.matrix_bytes));
  meta["report.solver"] = solver::to_string(r.solver);
  meta["report.stop_reason"] = r.stop_reason;
  meta["report.error_estimate"] = format_number(r.error_estimate);
  const solver::FormFactorDiagnostics& d = r.form_factor_diagnostics;
  meta["report.ff_max_row_sum"] = format_number(d.max_row_sum);
  meta["report.ff_max_row_sum_deviation"] = format_number(d.max_row_sum_deviation);
  meta["report.ff_mean_row_sum_deviation"] = format_number(d.mean_row_sum_deviation);
  meta["report.ff_max_reciprocity_error"] = format_number(d.max_reciprocity_error);
  meta["report.ff_weighted_reciprocity_error"] = format_number(d.weighted_reciprocity_error);
  meta["report.ff_rays_per_second"] = format_number(d.rays_per_second);
  meta["history"] = solver::history_csv(r.history);
}

}  // namespace

std::map<std::string, std::string> bake_settings_metadata(const std::string& scene_path,
                                                          const meshing::Scene& scene,
                                                          const meshing::Hierarchy& hierarchy,
                                                          const solver::SolverSettings& s) {
  return {
      {"scene", scene_path},
      {"unit", scene.unit},
      {"settings.patch_size", format_number(hierarchy.options.patch_size)},
      {"settings.element_size", format_number(hierarchy.options.element_size)},
      {"settings.tolerance", format_number(s.tolerance)},
      {"settings.max_iterations", format_number(s.max_iterations)},
      {"settings.visibility_rays", format_number(s.form_factors.visibility_rays)},
      {"settings.visibility", solver::to_string(s.form_factors.visibility)},
      {"settings.seed", format_number(static_cast<std::uint64_t>(s.form_factors.seed))},
      {"settings.form_factors", solver::to_string(s.form_factors.method)},
      {"settings.hemicube_resolution", format_number(s.form_factors.hemicube_resolution)},
      {"settings.solver", solver::to_string(s.solver)},
      {"settings.overshoot", format_bool(s.overshoot)},
      {"settings.max_seconds", format_number(s.max_seconds)},
  };
}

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
  out.cell_radiosity = solution.radiosity;
  if (solution.irradiance.size() == n_elements) out.cell_irradiance = solution.irradiance;
  out.cell_reflectance.reserve(n_elements);
  out.cell_emission.reserve(n_elements);
  out.cell_surface.reserve(n_elements);

  std::vector<detail::DisplayCell> cells;
  cells.reserve(n_elements);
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
    }
    cells.push_back({el.vertices, solution.radiosity[e], el.normal, el.surface, el.material});
    const meshing::Material& m = scene.materials[static_cast<std::size_t>(el.material)];
    out.cell_reflectance.push_back(m.rho);
    out.cell_emission.push_back(m.emission);
    out.cell_surface.push_back(el.surface);
    out.cell_input_polygon.push_back(el.polygon);
  }
  out.input_polygons.reserve(scene.polygons.size());
  for (const meshing::Polygon& poly : scene.polygons) {
    std::vector<int>& outline = out.input_polygons.emplace_back();
    for (const Vec3& v : poly.vertices) {
      outline.push_back(static_cast<int>(out.input_points.size()));
      out.input_points.push_back(v);
    }
    out.input_polygon_surface.push_back(poly.surface);
    out.input_polygon_material.push_back(poly.material);
  }

  // The display mesh: welded, T-junctions resolved, one value per vertex and shading class
  // (display_mesh.h). vertex_surface is optional in a hand-built hierarchy; when it is
  // there it decides which class keeps a vertex index that cells of several share.
  const bool know_vertex_surface = hierarchy.vertex_surface.size() == n_points;
  detail::DisplayMesh mesh = detail::conforming_display_mesh(
      hierarchy.vertices, know_vertex_surface ? hierarchy.vertex_surface : std::vector<int>{}, cells);
  out.points = std::move(mesh.points);
  out.cells = std::move(mesh.cells);
  out.point_radiosity = std::move(mesh.point_value);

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

std::vector<std::array<int, 3>> cell_triangles(const BakedSolution& solution, std::size_t cell) {
  return detail::display_triangles(solution.points, solution.cells.at(cell));
}

Rgb displayed_radiosity(const BakedSolution& solution, std::size_t cell, const Vec3& p) {
  double best_min = -1e300;
  Rgb best{};
  for (const auto& t : cell_triangles(solution, cell)) {
    const auto ia = static_cast<std::size_t>(t[0]), ib = static_cast<std::size_t>(t[1]),
               ic = static_cast<std::size_t>(t[2]);
    const Vec3 a = solution.points[ia], b = solution.points[ib], c = solution.points[ic];
    const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
    const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
    const double den = d00 * d11 - d01 * d01;
    if (!(den > 0)) continue;
    double wb = (d11 * d20 - d01 * d21) / den, wc = (d00 * d21 - d01 * d20) / den, wa = 1 - wb - wc;
    const double lowest = std::min({wa, wb, wc});
    if (lowest <= best_min) continue;
    best_min = lowest;
    wa = std::max(wa, 0.0), wb = std::max(wb, 0.0), wc = std::max(wc, 0.0);
    const double sum = wa + wb + wc;
    const auto& v = solution.point_radiosity;
    best = (v[ia] * wa + v[ib] * wb + v[ic] * wc) / sum;
    if (lowest >= 0) break;
  }
  return best;
}

}  // namespace rad::io
