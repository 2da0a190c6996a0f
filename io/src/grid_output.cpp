// Calculation-grid CSV and false-colour PNG (grid_output.h).
#include "rad/io/grid_output.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/io/image.h"

namespace rad::io {
namespace {

void check_fit(const meshing::CalculationGrid& grid, const solver::GridResult& result) {
  if (result.values.size() != grid.positions.size() || grid.normals.size() != grid.positions.size())
    throw std::invalid_argument("grid '" + grid.name + "': " + std::to_string(result.values.size()) +
                                " values for " + std::to_string(grid.positions.size()) + " points");
}

std::string g10(double v) { return core::format_g(v, 10); }

}  // namespace

std::filesystem::path grid_output_path(const std::filesystem::path& output, const std::string& grid_name,
                                       const std::string& ext) {
  std::filesystem::path p = output;
  p.replace_extension();
  p += ".grid-" + grid_name + ext;
  return p;
}

std::string grid_csv(const meshing::CalculationGrid& grid, const solver::GridResult& result, const std::string& unit) {
  check_fit(grid, result);
  std::ostringstream o;
  o << "x,y,z,nx,ny,nz,E_direct_r,E_direct_g,E_direct_b,E_indirect_r,E_indirect_g,E_indirect_b,"
       "E_total_r,E_total_g,E_total_b,illuminance_lx\n";
  for (size_t i = 0; i < grid.positions.size(); ++i) {
    const meshing::Vec3& p = grid.positions[i];
    const meshing::Vec3& n = grid.normals[i];
    const solver::GridPointValue& v = result.values[i];
    o << g10(p.x) << ',' << g10(p.y) << ',' << g10(p.z) << ',' << g10(n.x) << ',' << g10(n.y) << ',' << g10(n.z);
    for (const meshing::Rgb* c : {&v.direct, &v.indirect, &v.total})
      o << ',' << g10(c->r) << ',' << g10(c->g) << ',' << g10(c->b);
    o << ',' << g10(v.illuminance_lx) << '\n';
  }
  const solver::GridStatistics& s = result.statistics;
  o << "# statistics of illuminance_lx over the points (positions in " << unit
    << "; E_* irradiance W/m^2 per channel; illuminance = 683 x CIE Y of E_total)\n"
    << "# grid," << grid.name << "\n"
    << "# points," << s.points << "\n"
    << "# Emin_lx," << g10(s.min_lx) << "\n"
    << "# Eavg_lx," << g10(s.avg_lx) << "\n"
    << "# Emax_lx," << g10(s.max_lx) << "\n"
    << "# U0," << g10(s.u0) << "\n"
    << "# Emin_over_Emax," << g10(s.min_over_max) << "\n";
  return o.str();
}

void write_grid_csv(const std::filesystem::path& path, const meshing::CalculationGrid& grid,
                    const solver::GridResult& result, const std::string& unit) {
  const std::string text = grid_csv(grid, result, unit);
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

FalseColourScale grid_scale(const solver::GridResult& result) {
  std::vector<double> lux;
  lux.reserve(result.values.size());
  for (const solver::GridPointValue& v : result.values) lux.push_back(v.illuminance_lx);
  return auto_false_colour_scale(lux, false, 10, "illuminance (lx)");
}

Picture8 grid_picture(const meshing::CalculationGrid& grid, const solver::GridResult& result) {
  check_fit(grid, result);
  if (grid.columns <= 0 || grid.rows <= 0)
    throw std::invalid_argument("grid '" + grid.name + "' is a point list: it has no picture");
  const int shorter = std::min(grid.columns, grid.rows), longer = std::max(grid.columns, grid.rows);
  const int block = std::max(1, std::min((400 + shorter - 1) / shorter, std::max(1, 4000 / longer)));
  // Seen along the normal from the side it faces: u to the right, up = n x u. Rows run
  // along v; they go up the picture when v points along n x u, down when against it.
  const meshing::Vec3 n = grid.normals.empty() ? meshing::Vec3{0, 1, 0} : grid.normals.front();
  const bool v_up = dot(cross(n, grid.u), grid.v) >= 0;
  const FalseColourScale scale = grid_scale(result);
  Picture8 pic(grid.columns * block, grid.rows * block);
  for (int r = 0; r < grid.rows; ++r) {
    const int y0 = (v_up ? grid.rows - 1 - r : r) * block;
    for (int c = 0; c < grid.columns; ++c) {
      const Colour8 col = false_colour(result.values[static_cast<size_t>(r) * grid.columns + c].illuminance_lx, scale);
      for (int y = y0; y < y0 + block; ++y)
        for (int x = c * block; x < (c + 1) * block; ++x) std::copy(col.begin(), col.end(), pic.at(x, y));
    }
  }
  return with_legend(pic, scale);
}

void write_grid_png(const std::filesystem::path& path, const meshing::CalculationGrid& grid,
                    const solver::GridResult& result) {
  const Picture8 pic = grid_picture(grid, result);
  write_png8(pic.rgb, pic.width, pic.height, path,
             "calculation grid '" + grid.name + "': illuminance (lx), seen along its normal");
}

}  // namespace rad::io
