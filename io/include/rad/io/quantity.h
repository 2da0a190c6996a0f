#pragma once
// The scalar a measuring picture shows per cell (render --false-colour, --pick, the window's
// arrays): one quantity of the baked solution with its unit (docs/conventions.md,
// "Quantities shown").
#include <string>
#include <vector>

#include "rad/io/baked_solution.h"

namespace rad::io {

enum class Quantity { radiosity, irradiance, illuminance, luminance, reflectance };

/// Every quantity, in the order the window cycles through them.
const std::vector<Quantity>& all_quantities();

/// "radiosity", "irradiance", "illuminance", "luminance", "reflectance".
std::string quantity_name(Quantity q);
/// "W/m^2", "W/m^2", "lx", "cd/m^2", "1".
std::string quantity_unit(Quantity q);
/// The legend's title: "illuminance (lx)".
std::string quantity_title(Quantity q);

/// The quantity named `name` (case-sensitive, as quantity_name); throws
/// std::invalid_argument listing the names.
Quantity parse_quantity(const std::string& name);

/// The scalar of `q` from a cell's B at a point (or the cell's mean B) and the cell's own
/// emission E and reflectance rho (H = (B - E) / rho per channel where rho > 0, else the
/// cell's stored H): radiosity = Y(B), irradiance = Y(H), illuminance = 683 Y(H),
/// luminance = 683 Y(B) / pi, reflectance = Y(rho). Y: the Rec.709 weights of
/// core/photometry.h. Throws std::runtime_error for irradiance/illuminance when the
/// solution has no irradiance (a .vtp written before it did).
double quantity_at(const BakedSolution& solution, Quantity q, std::size_t cell, const Rgb& radiosity);

/// quantity_at of every cell at its own B (the per-cell value, what --flat shows).
std::vector<double> cell_quantity(const BakedSolution& solution, Quantity q);

/// One quantity at a picked point: its value there (as the smooth picture shows it) and the
/// cell's value (as the flat one does).
struct QuantityValue {
  Quantity quantity = Quantity::radiosity;
  double at_point = 0, cell = 0;
};

/// What picking a point reports (render --pick, the window's pick).
struct PointReport {
  int cell = -1;            ///< -1: nothing there
  std::string surface;      ///< the cell's surface name
  Vec3 point{};             ///< world point, scene units
  Rgb radiosity{};          ///< B at the point (W/m^2 per channel)
  std::vector<QuantityValue> values;  ///< every quantity the solution has (irradiance and
                                      ///< illuminance left out without cell_irradiance)
};

/// The report for `point` on `cell` with B `radiosity` there. Throws std::runtime_error for
/// a cell out of range.
PointReport point_report(const BakedSolution& solution, std::size_t cell, const Vec3& point,
                         const Rgb& radiosity);

/// The report as text, one line a quantity: "surface 'floor', cell 12, point (x, y, z) m\n
///   illuminance  123.4 lx (cell 120.1)\n...", 6 significant digits; "no surface" for a miss.
std::string point_report_text(const PointReport& report, const std::string& unit);

}  // namespace rad::io
