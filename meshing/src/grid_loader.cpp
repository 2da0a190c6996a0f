// `[scene]` and `[[grid]]` in a .toml scene: the quantity system and calculation grids
// (docs/scene-format.md, "Calculation grids"). Every error names the file and the line.
#include "grid_loader.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include "loader_common.h"
#include "rad/meshing/grid.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/probe_points.h"

namespace rad::meshing {

CalculationGrid make_rectangle_grid(const std::string& name, const Vec3& origin, const Vec3& u, const Vec3& v,
                                    double spacing, const Vec3& normal) {
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw std::invalid_argument("grid '" + name + "': spacing must be a positive finite number, got " +
                                detail::format_number(spacing));
  if (!is_finite(origin) || !is_finite(u) || !is_finite(v) || !is_finite(normal))
    throw std::invalid_argument("grid '" + name + "': coordinates must be finite");
  const double lu = length(u), lv = length(v);
  if (!(lu > 0) || !(lv > 0) || !(length(cross(u, v)) > 1e-12 * lu * lv))
    throw std::invalid_argument("grid '" + name + "': the rectangle has zero size (its edges " +
                                (lu > 0 && lv > 0 ? "are parallel" : "include a zero one") + ")");
  if (!(length(normal) > 0)) throw std::invalid_argument("grid '" + name + "': the normal is zero");
  const double cu = std::ceil(lu / spacing * (1 - 1e-9)), cv = std::ceil(lv / spacing * (1 - 1e-9));
  const double nu = std::max(1.0, cu), nv = std::max(1.0, cv);
  if (nu * nv > static_cast<double>(kMaxGridPoints))
    throw std::invalid_argument("grid '" + name + "': " + detail::format_number(nu) + " x " +
                                detail::format_number(nv) + " points at spacing " +
                                detail::format_number(spacing) + " is more than the " +
                                std::to_string(kMaxGridPoints) + " a grid may have");
  CalculationGrid g;
  g.name = name;
  g.origin = origin;
  g.u = u;
  g.v = v;
  g.columns = static_cast<int>(nu);
  g.rows = static_cast<int>(nv);
  g.spacing = spacing;
  const Vec3 n = normalized(normal);
  g.positions.reserve(static_cast<size_t>(nu * nv));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.columns; ++c) {
      g.positions.push_back(origin + u * ((c + 0.5) / nu) + v * ((r + 0.5) / nv));
      g.normals.push_back(n);
    }
  return g;
}

namespace detail {
namespace {

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }
int line_of(const toml::key& k) { return static_cast<int>(k.source().begin.line); }

struct Reader {
  std::string file;

  [[noreturn]] void fail(int line, const std::string& message) const { throw InputError(file, line, message); }

  double number(const toml::node& n, const std::string& key) const {
    if (!n.is_number()) fail(line_of(n), "'" + key + "' must be a number");
    const double v = n.value<double>().value_or(0.0);
    if (!std::isfinite(v)) fail(line_of(n), "'" + key + "' must be finite, got " + format_number(v));
    return v;
  }
  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) fail(line_of(n), "'" + key + "' must be a string");
    return n.value<std::string>().value_or("");
  }
  std::vector<double> numbers(const toml::node& n, const std::string& key, size_t count,
                              const std::string& shape) const {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != count)
      fail(line_of(n), "'" + key + "' must be an array of " + std::to_string(count) + " numbers " + shape);
    std::vector<double> out;
    for (const toml::node& x : *a) out.push_back(number(x, key));
    return out;
  }
  Vec3 vec3(const toml::node& n, const std::string& key) const {
    const std::vector<double> x = numbers(n, key, 3, "[x, y, z]");
    return {x[0], x[1], x[2]};
  }
  void check_keys(const toml::table& t, std::initializer_list<std::string_view> allowed, const std::string& where) const {
    for (auto&& [key, node] : t) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(line_of(key), "unknown key '" + std::string(key.str()) + "' in " + where + " (expected " + list + ")");
    }
  }
};

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

CalculationGrid read_grid(const Reader& rd, const toml::table& t, const std::filesystem::path& scene_path,
                          const Scene& scene) {
  const int line = line_of(t);
  rd.check_keys(t, {"name", "points", "origin", "u", "v", "size", "height", "spacing", "normal"}, "[[grid]]");
  const toml::node* name_node = t.get("name");
  if (name_node == nullptr) rd.fail(line, "[[grid]] needs 'name'");
  const std::string name = rd.string(*name_node, "name");
  if (!valid_name(name))
    rd.fail(line_of(*name_node), "grid name '" + name +
                                     "' must be 1 to 64 letters, digits, '_' or '-' (it names the output files)");
  for (const CalculationGrid& g : scene.grids)
    if (g.name == name)
      rd.fail(line_of(*name_node), "grid name '" + name + "' is already used at line " + std::to_string(g.line));

  CalculationGrid grid;
  if (const toml::node* p = t.get("points")) {
    for (const char* k : {"origin", "u", "v", "size", "height", "spacing", "normal"})
      if (t.get(k))
        rd.fail(line_of(*t.get(k)), std::string("'") + k +
                                        "' does not go with 'points' (a point file gives positions and normals)");
    const std::string rel = rd.string(*p, "points");
    std::filesystem::path csv(rel);
    if (csv.is_relative()) csv = (scene_path.parent_path() / csv).lexically_normal();
    const std::vector<ProbePointRow> rows = read_probe_points(csv);  // InputError with the CSV's file:line
    if (rows.size() > kMaxGridPoints)
      rd.fail(line_of(*p), csv.string() + " has " + std::to_string(rows.size()) + " points, more than the " +
                               std::to_string(kMaxGridPoints) + " a grid may have");
    grid.name = name;
    for (const ProbePointRow& r : rows) {
      grid.positions.push_back(r.position);
      grid.normals.push_back(normalized(r.normal));
    }
  } else {
    const toml::node* spacing = t.get("spacing");
    if (spacing == nullptr) rd.fail(line, "[[grid]] '" + name + "' needs 'spacing' (or 'points = \"file.csv\"')");
    const double s = rd.number(*spacing, "spacing");
    if (!(s > 0)) rd.fail(line_of(*spacing), "'spacing' must be > 0, got " + format_number(s));
    Vec3 origin, u, v;
    const toml::node* size = t.get("size");
    if (size != nullptr) {
      for (const char* k : {"u", "v"})
        if (t.get(k))
          rd.fail(line_of(*t.get(k)), std::string("'") + k + "' does not go with 'size' (give size and height, or origin, u and v)");
      const std::vector<double> wd = rd.numbers(*size, "size", 2, "[width along x, depth along z]");
      const toml::node* height = t.get("height");
      if (height == nullptr) rd.fail(line_of(*size), "a grid with 'size' needs 'height' (the y of its plane)");
      const double y = rd.number(*height, "height");
      double x0 = 0, z0 = 0;
      if (const toml::node* o = t.get("origin")) {
        const std::vector<double> xz = rd.numbers(*o, "origin", 2, "[x, z] (with 'size': the corner of least x and z)");
        x0 = xz[0];
        z0 = xz[1];
      }
      if (!(wd[0] > 0) || !(wd[1] > 0))
        rd.fail(line_of(*size), "'size' must be two numbers > 0, got [" + format_number(wd[0]) + ", " +
                                    format_number(wd[1]) + "]");
      origin = {x0, y, z0};
      u = {wd[0], 0, 0};
      v = {0, 0, wd[1]};
    } else {
      if (t.get("height")) rd.fail(line_of(*t.get("height")), "'height' goes with 'size' (origin, u and v place the grid themselves)");
      for (const char* k : {"origin", "u", "v"})
        if (!t.get(k)) rd.fail(line, "[[grid]] '" + name + "' needs 'origin', 'u' and 'v' (or 'size' and 'height', or 'points')");
      origin = rd.vec3(*t.get("origin"), "origin");
      u = rd.vec3(*t.get("u"), "u");
      v = rd.vec3(*t.get("v"), "v");
    }
    Vec3 normal{0, 1, 0};
    if (const toml::node* n = t.get("normal")) normal = rd.vec3(*n, "normal");
    try {
      grid = make_rectangle_grid(name, origin, u, v, s, normal);
    } catch (const std::invalid_argument& e) {
      rd.fail(line, e.what());
    }
  }
  grid.file = rd.file;
  grid.line = line;
  return grid;
}

}  // namespace

void read_scene_table(const toml::node& node, const std::string& file, Scene& scene) {
  const Reader rd{file};
  const toml::table* t = node.as_table();
  if (t == nullptr) rd.fail(line_of(node), "'scene' must be a table ([scene])");
  rd.check_keys(*t, {"quantities"}, "[scene]");
  if (const toml::node* q = t->get("quantities")) {
    const std::string s = rd.string(*q, "quantities");
    if (s == "radiometric") {
      scene.quantities = core::QuantitySystem::radiometric;
    } else if (s == "photometric") {
      scene.quantities = core::QuantitySystem::photometric;
    } else {
      rd.fail(line_of(*q), "unknown quantities '" + s + "' (expected radiometric or photometric)");
    }
  }
}

void read_grid_tables(const toml::node& node, const std::filesystem::path& scene_path, Scene& scene) {
  const Reader rd{scene_path.string()};
  const toml::array* array = node.as_array();
  if (array == nullptr || !array->is_array_of_tables())
    rd.fail(line_of(node), "'grid' must be written as [[grid]] (an array of tables)");
  for (const toml::node& t : *array) scene.grids.push_back(read_grid(rd, *t.as_table(), scene_path, scene));
}

}  // namespace detail
}  // namespace rad::meshing
