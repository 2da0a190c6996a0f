#pragma once
// Calculation-grid outputs of a bake (docs/conventions.md, "Calculation grids"): a CSV
// of the values at every point with the statistics in a trailing '#' block, and a
// false-colour PNG of the illuminance with isolux bands and a legend.
#include <filesystem>
#include <string>

#include "rad/io/false_colour.h"
#include "rad/meshing/grid.h"
#include "rad/solver/grid.h"

namespace rad::io {

/// `<output without its extension>.grid-<name><ext>`: out/room.vtp, "desk", ".csv" ->
/// out/room.grid-desk.csv.
std::filesystem::path grid_output_path(const std::filesystem::path& output, const std::string& grid_name,
                                       const std::string& ext);

/// The CSV text: header
///   x,y,z,nx,ny,nz,E_direct_r,E_direct_g,E_direct_b,E_indirect_r,E_indirect_g,
///   E_indirect_b,E_total_r,E_total_g,E_total_b,illuminance_lx
/// then one row per point (positions in scene units, irradiances W/m^2 per channel,
/// 10 significant digits), then '#' lines "# key,value" with the statistics
/// (points, Emin_lx, Eavg_lx, Emax_lx, U0, Emin_over_Emax) and the unit.
/// Throws std::invalid_argument when the result does not fit the grid.
std::string grid_csv(const meshing::CalculationGrid& grid, const solver::GridResult& result, const std::string& unit);

/// grid_csv written atomically. Throws std::runtime_error when it cannot be written.
void write_grid_csv(const std::filesystem::path& path, const meshing::CalculationGrid& grid,
                    const solver::GridResult& result, const std::string& unit);

/// The scale of a grid's picture: auto_false_colour_scale of its illuminances, linear,
/// 10 bands (isolux lines at the band edges), titled "illuminance (lx)".
FalseColourScale grid_scale(const solver::GridResult& result);

/// The false-colour picture of a rectangle grid's illuminance seen along its normal (from
/// the side it faces: u to the right, "up" = normal x u), one square block per point,
/// blocks of ceil(400 / min(columns, rows)) px at least 1 so the picture is >= 400 px on its
/// shorter side (up to 4000 on the longer), plus the legend (with_legend). Throws
/// std::invalid_argument for a point-file grid (no rows and columns: no picture).
Picture8 grid_picture(const meshing::CalculationGrid& grid, const solver::GridResult& result);

/// grid_picture written as a PNG, atomically (write_png8).
void write_grid_png(const std::filesystem::path& path, const meshing::CalculationGrid& grid,
                    const solver::GridResult& result);

}  // namespace rad::io
