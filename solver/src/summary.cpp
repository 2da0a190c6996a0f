// Per-surface reports and the progressive-refinement ambient term.
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/core/photometry.h"
#include "rad/solver/solve.h"

namespace rad::solver {

std::vector<SurfaceSummary> summarize_surfaces(const meshing::Scene& scene,
                                               const meshing::Hierarchy& hierarchy,
                                               const Solution& solution) {
  const size_t n = hierarchy.elements.size();
  if (solution.radiosity.size() != n)
    throw std::invalid_argument("summarize_surfaces: solution has " +
                                std::to_string(solution.radiosity.size()) +
                                " radiosities for " + std::to_string(n) + " elements");
  std::vector<SurfaceSummary> out(scene.surfaces.size());
  std::vector<double> area(scene.surfaces.size(), 0.0);
  for (size_t s = 0; s < out.size(); ++s) out[s].name = scene.surfaces[s].name;
  for (size_t j = 0; j < n; ++j) {
    const meshing::Element& e = hierarchy.elements[j];
    if (e.surface < 0 || e.surface >= static_cast<int>(out.size()))
      throw std::invalid_argument("summarize_surfaces: element " + std::to_string(j) +
                                  " names surface " + std::to_string(e.surface));
    if (e.material < 0 || e.material >= static_cast<int>(scene.materials.size()))
      throw std::invalid_argument("summarize_surfaces: element " + std::to_string(j) +
                                  " names material " + std::to_string(e.material));
    const meshing::Material& m = scene.materials[static_cast<size_t>(e.material)];
    SurfaceSummary& s = out[static_cast<size_t>(e.surface)];
    area[static_cast<size_t>(e.surface)] += e.area;
    s.rho += m.rho * e.area;
    s.emission += m.emission * e.area;
    s.radiosity += solution.radiosity[j] * e.area;
    if (j < solution.irradiance.size()) s.irradiance += solution.irradiance[j] * e.area;
  }
  const double m2 = scene.meters_per_unit * scene.meters_per_unit;
  for (size_t s = 0; s < out.size(); ++s) {
    // Hidden parts (meshing: no elements) count with radiosity 0 in the surface's mean and
    // area; its reflectance and emission are its elements'.
    const double hidden = s < hierarchy.hidden_area.size() ? hierarchy.hidden_area[s] : 0.0;
    if (area[s] > 0) {
      out[s].rho = out[s].rho / area[s];
      out[s].emission = out[s].emission / area[s];
      out[s].radiosity = out[s].radiosity / (area[s] + hidden);
      out[s].irradiance = out[s].irradiance / (area[s] + hidden);
    }
    out[s].illuminance_lx = core::photometric(out[s].irradiance);
    out[s].luminous_exitance_lm_m2 = core::photometric(out[s].radiosity);
    out[s].luminance_cd_m2 = out[s].luminous_exitance_lm_m2 / 3.14159265358979323846;
    out[s].area_m2 = (area[s] + hidden) * m2;
  }
  return out;
}

Rgb ambient_term(const meshing::Hierarchy& hierarchy, const meshing::Scene& scene,
                 const std::vector<Rgb>& unshot) {
  const size_t n = hierarchy.elements.size();
  if (unshot.size() != n)
    throw std::invalid_argument("ambient_term: " + std::to_string(unshot.size()) +
                                " unshot values for " + std::to_string(n) + " elements");
  double area = 0;
  Rgb unshot_area{}, rho_area{};
  for (size_t j = 0; j < n; ++j) {
    const meshing::Element& e = hierarchy.elements[j];
    if (e.material < 0 || e.material >= static_cast<int>(scene.materials.size()))
      throw std::invalid_argument("ambient_term: element " + std::to_string(j) +
                                  " names material " + std::to_string(e.material));
    area += e.area;
    unshot_area += unshot[j] * e.area;
    rho_area += scene.materials[static_cast<size_t>(e.material)].rho * e.area;
  }
  if (!(area > 0)) return {};
  // The unshot power, spread evenly over the scene, then reflected an unbounded number of
  // times at the mean reflectance: the geometric series 1 + rho + rho^2 + ... = 1/(1-rho).
  Rgb ambient{};
  for (int c = 0; c < 3; ++c) {
    const double rho_avg = rho_area[c] / area;
    ambient[c] = (unshot_area[c] / area) / (1.0 - rho_avg);
  }
  return ambient;
}

}  // namespace rad::solver
