#include "rad/io/quantity.h"

#include <stdexcept>

#include "rad/core/format.h"

#include "rad/core/photometry.h"

namespace rad::io {
namespace {
constexpr double kPi = 3.14159265358979323846;

void need_irradiance(const BakedSolution& s, Quantity q) {
  if (s.cell_irradiance.size() != s.cells.size())
    throw std::runtime_error(quantity_name(q) +
                             " needs the irradiance per cell, which this solution does not have "
                             "(a .vtp written before irradiance was stored: bake it again)");
}
}  // namespace

const std::vector<Quantity>& all_quantities() {
  static const std::vector<Quantity> all = {Quantity::radiosity, Quantity::irradiance,
                                            Quantity::illuminance, Quantity::luminance,
                                            Quantity::reflectance};
  return all;
}

std::string quantity_name(Quantity q) {
  switch (q) {
    case Quantity::radiosity: return "radiosity";
    case Quantity::irradiance: return "irradiance";
    case Quantity::illuminance: return "illuminance";
    case Quantity::luminance: return "luminance";
    case Quantity::reflectance: return "reflectance";
  }
  return "?";
}

std::string quantity_unit(Quantity q) {
  switch (q) {
    case Quantity::radiosity:
    case Quantity::irradiance: return "W/m^2";
    case Quantity::illuminance: return "lx";
    case Quantity::luminance: return "cd/m^2";
    case Quantity::reflectance: return "1";
  }
  return "?";
}

std::string quantity_title(Quantity q) { return quantity_name(q) + " (" + quantity_unit(q) + ")"; }

Quantity parse_quantity(const std::string& name) {
  std::string names;
  for (Quantity q : all_quantities()) {
    if (quantity_name(q) == name) return q;
    names += (names.empty() ? "" : ", ") + quantity_name(q);
  }
  throw std::invalid_argument("unknown quantity '" + name + "' (use " + names + ")");
}

double quantity_at(const BakedSolution& s, Quantity q, std::size_t cell, const Rgb& b) {
  if (cell >= s.cells.size())
    throw std::runtime_error("quantity_at: cell " + std::to_string(cell) + " of " +
                             std::to_string(s.cells.size()));
  auto irradiance = [&] {
    need_irradiance(s, q);
    const Rgb& stored = s.cell_irradiance[cell];
    const Rgb e = cell < s.cell_emission.size() ? s.cell_emission[cell] : Rgb{};
    const Rgb rho = cell < s.cell_reflectance.size() ? s.cell_reflectance[cell] : Rgb{};
    Rgb h = stored;
    for (int c = 0; c < 3; ++c)
      if (rho[c] > 0) h[c] = (b[c] - e[c]) / rho[c];
    return h;
  };
  switch (q) {
    case Quantity::radiosity: return core::luminance_weight(b);
    case Quantity::irradiance: return core::luminance_weight(irradiance());
    case Quantity::illuminance: return core::photometric(irradiance());
    case Quantity::luminance: return core::photometric(b) / kPi;
    case Quantity::reflectance:
      return cell < s.cell_reflectance.size() ? core::luminance_weight(s.cell_reflectance[cell]) : 0.0;
  }
  return 0;
}

std::vector<double> cell_quantity(const BakedSolution& s, Quantity q) {
  if (q == Quantity::irradiance || q == Quantity::illuminance) need_irradiance(s, q);
  std::vector<double> out(s.cells.size());
  for (std::size_t c = 0; c < s.cells.size(); ++c) {
    if (q == Quantity::irradiance)
      out[c] = core::luminance_weight(s.cell_irradiance[c]);
    else if (q == Quantity::illuminance)
      out[c] = core::photometric(s.cell_irradiance[c]);
    else
      out[c] = quantity_at(s, q, c, c < s.cell_radiosity.size() ? s.cell_radiosity[c] : Rgb{});
  }
  return out;
}

PointReport point_report(const BakedSolution& s, std::size_t cell, const Vec3& point, const Rgb& radiosity) {
  if (cell >= s.cells.size())
    throw std::runtime_error("point_report: cell " + std::to_string(cell) + " of " + std::to_string(s.cells.size()));
  PointReport r;
  r.cell = static_cast<int>(cell);
  const int surface = cell < s.cell_surface.size() ? s.cell_surface[cell] : -1;
  r.surface = surface >= 0 && static_cast<std::size_t>(surface) < s.surface_names.size()
                  ? s.surface_names[static_cast<std::size_t>(surface)]
                  : "surface_" + std::to_string(surface);
  r.point = point;
  r.radiosity = radiosity;
  const bool has_h = s.cell_irradiance.size() == s.cells.size();
  const Rgb cell_b = cell < s.cell_radiosity.size() ? s.cell_radiosity[cell] : Rgb{};
  for (Quantity q : all_quantities()) {
    if (!has_h && (q == Quantity::irradiance || q == Quantity::illuminance)) continue;
    QuantityValue v;
    v.quantity = q;
    v.at_point = quantity_at(s, q, cell, radiosity);
    if (q == Quantity::irradiance) v.cell = core::luminance_weight(s.cell_irradiance[cell]);
    else if (q == Quantity::illuminance) v.cell = core::photometric(s.cell_irradiance[cell]);
    else v.cell = quantity_at(s, q, cell, cell_b);
    r.values.push_back(v);
  }
  return r;
}

std::string point_report_text(const PointReport& r, const std::string& unit) {
  if (r.cell < 0) return "no surface\n";
  std::string out = "surface '" + r.surface + "', cell " + std::to_string(r.cell) + ", point (" +
                    core::format_g(r.point.x, 6) + ", " + core::format_g(r.point.y, 6) + ", " +
                    core::format_g(r.point.z, 6) + ") " + unit + "\n";
  for (const QuantityValue& v : r.values) {
    std::string name = quantity_name(v.quantity);
    name.resize(12, ' ');
    out += "  " + name + " " + core::format_g(v.at_point, 6) + " " + quantity_unit(v.quantity) + " (cell " +
           core::format_g(v.cell, 6) + ")\n";
  }
  return out;
}

}  // namespace rad::io
