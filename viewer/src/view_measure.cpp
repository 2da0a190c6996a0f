// The VTK-free measuring parts of the window (view_controls.h): which array is shown, its
// scale and per-point values, the triangle -> cell map for picking, camera file names.
#include <stdexcept>
#include <system_error>

#include "display_mesh.h"
#include "view_controls.h"

namespace rad::viewer::detail {

bool apply_show_key(ShowState& state, char key, const BakedSolution& solution) {
  if (key >= '1' && key <= '5') {
    const io::Quantity q = io::all_quantities()[static_cast<std::size_t>(key - '1')];
    if ((q == io::Quantity::irradiance || q == io::Quantity::illuminance) &&
        solution.cell_irradiance.size() != solution.cells.size())
      throw std::runtime_error(io::quantity_name(q) + " is not in this solution (no irradiance stored)");
    state.quantity = q;
    state.false_colour = true;
    return true;
  }
  switch (key) {
    case 'f': state.false_colour = !state.false_colour; return true;
    case 'l': state.log = !state.log; return true;
    case 'i': state.flat = !state.flat; return true;
    default: return false;
  }
}

io::FalseColourScale show_scale(const BakedSolution& solution, const ShowState& state) {
  return io::auto_false_colour_scale(io::cell_quantity(solution, state.quantity), state.log, 0,
                                     io::quantity_title(state.quantity));
}

std::vector<double> point_quantity(const BakedSolution& solution, io::Quantity quantity) {
  std::vector<int> first_cell(solution.points.size(), -1);
  for (std::size_t c = 0; c < solution.cells.size(); ++c)
    for (int v : solution.cells[c])
      if (v >= 0 && static_cast<std::size_t>(v) < first_cell.size() && first_cell[static_cast<std::size_t>(v)] < 0)
        first_cell[static_cast<std::size_t>(v)] = static_cast<int>(c);
  std::vector<double> out(solution.points.size(), 0.0);
  for (std::size_t p = 0; p < out.size(); ++p)
    if (first_cell[p] >= 0)
      out[p] = io::quantity_at(solution, quantity, static_cast<std::size_t>(first_cell[p]), solution.point_radiosity[p]);
  return out;
}

std::vector<int> triangle_cells(const BakedSolution& solution) {
  std::vector<int> out;
  for (std::size_t c = 0; c < solution.cells.size(); ++c) {
    const std::size_t n = io::detail::display_triangles(solution.points, solution.cells[c]).size();
    out.insert(out.end(), n, static_cast<int>(c));
  }
  return out;
}

std::vector<io::Colour8> lookup_colours(int n) {
  std::vector<io::Colour8> out(static_cast<std::size_t>(std::max(n, 1)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = io::colour_map((i + 0.5) / static_cast<double>(out.size()));
  return out;
}

std::filesystem::path next_camera_path(const std::filesystem::path& folder) {
  std::error_code ec;
  for (unsigned n = 1;; ++n) {
    std::filesystem::path p = folder / ("radiosity_camera_" + std::to_string(n) + ".toml");
    if (!std::filesystem::exists(p, ec)) return p;
  }
}

}  // namespace rad::viewer::detail
