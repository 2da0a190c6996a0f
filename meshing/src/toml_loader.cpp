// The .toml scene file: which meshes, placed how, lit by which point lights, seen from
// which cameras, and the settings the scene asks for. docs/scene-format.md documents
// every key; keep the two in step. Unknown keys are errors so that a typo
// ("pach_size") cannot silently fall back to a default.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <initializer_list>

#include <toml++/toml.h>

#include "grid_loader.h"
#include "loader_common.h"
#include "mesh_common.h"
#include "rad/core/photometry.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/mesh_formats.h"
#include "rad/meshing/scene.h"

namespace rad::meshing::detail {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

const char* describe_type(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }
int line_of(const toml::key& k) { return static_cast<int>(k.source().begin.line); }

class TomlSceneReader {
 public:
  explicit TomlSceneReader(const fs::path& path) : path_(path), file_(path.string()) {
    scene_.source = file_;
  }

  Scene read() {
    const std::string text = read_text_file(path_, file_, 0, "file");
    toml::table root;
    try {
      root = toml::parse(text, file_);
    } catch (const toml::parse_error& e) {
      throw InputError(file_, static_cast<int>(e.source().begin.line),
                       "TOML syntax error: " + std::string(e.description()));
    }

    // The unit first: it does not depend on anything, and the order of keys in the
    // file should not matter.
    if (const toml::node* unit = root.get("unit")) read_unit(*unit);
    bool any_mesh = false;
    for (auto&& [key, node] : root) {
      const std::string_view k = key.str();
      if (k == "unit") continue;
      if (k == "mesh") {
        for_each_table(node, "mesh", [&](const toml::table& t) { read_mesh(t); });
        any_mesh = true;
      } else if (k == "light") {
        for_each_table(node, "light", [&](const toml::table& t) { read_light(t); });
      } else if (k == "luminaire") {
        for_each_table(node, "luminaire", [&](const toml::table& t) { read_luminaire_table(t); });
      } else if (k == "camera") {
        for_each_table(node, "camera", [&](const toml::table& t) { read_camera(t); });
      } else if (k == "meshing") {
        read_meshing(as_table(node, "meshing"));
      } else if (k == "solver") {
        read_solver(as_table(node, "solver"));
      } else if (k == "scene") {
        read_scene_table(node, file_, scene_);
      } else if (k == "grid") {
        read_grid_tables(node, path_, scene_);
      } else {
        fail(line_of(key), "unknown key '" + std::string(k) +
                               "' (expected unit, [[mesh]], [[light]], [[luminaire]], [[camera]], [meshing], "
                               "[solver], [scene] or [[grid]])");
      }
    }
    if (!any_mesh) fail(0, "the scene has no [[mesh]]: there is nothing to light");
    validate_scene(scene_);
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(file_, line, message);
  }

  // --- typed access; every error names the key and the line of its value -----------

  const toml::table& as_table(const toml::node& n, const std::string& key) const {
    if (!n.is_table()) {
      fail(line_of(n), "'" + key + "' must be a table ([" + key + "]), not " + describe_type(n));
    }
    return *n.as_table();
  }

  template <typename Fn>
  void for_each_table(const toml::node& n, const std::string& key, Fn&& fn) const {
    const toml::array* array = n.as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      fail(line_of(n), "'" + key + "' must be written as [[" + key +
                           "]] (an array of tables), not " +
                           describe_type(n));
    }
    for (const toml::node& t : *array) fn(*t.as_table());
  }

  double number(const toml::node& n, const std::string& key) const {
    if (!n.is_number()) {
      fail(line_of(n), "'" + key + "' must be a number, not " + describe_type(n));
    }
    const double v = n.value<double>().value_or(0.0);
    if (!std::isfinite(v)) fail(line_of(n), "'" + key + "' must be finite");
    return v;
  }

  double positive(const toml::node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0)) fail(line_of(n), "'" + key + "' must be > 0, got " + format_number(v));
    return v;
  }

  int positive_integer(const toml::node& n, const std::string& key) const {
    if (!n.is_integer()) {
      fail(line_of(n), "'" + key + "' must be an integer, not " + describe_type(n));
    }
    const long long v = n.value<long long>().value_or(0);
    if (v < 1 || v > INT_MAX) {
      fail(line_of(n), "'" + key + "' must be between 1 and " + std::to_string(INT_MAX) +
                           ", got " + std::to_string(v));
    }
    return static_cast<int>(v);
  }

  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) {
      fail(line_of(n), "'" + key + "' must be a string, not " + describe_type(n));
    }
    return n.value<std::string>().value_or("");
  }

  Vec3 vec3(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 3) {
      fail(line_of(n), "'" + key + "' must be an array of 3 numbers [x, y, z], not " +
                           (a ? "an array of " + std::to_string(a->size())
                              : std::string(describe_type(n))));
    }
    return {number((*a)[0], key), number((*a)[1], key), number((*a)[2], key)};
  }

  /// Rejects keys outside `allowed`, listing them so the fix is obvious.
  void check_keys(const toml::table& t, std::initializer_list<std::string_view> allowed,
                  const std::string& where) const {
    for (auto&& [key, node] : t) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(line_of(key), "unknown key '" + std::string(key.str()) + "' in " + where +
                             " (expected " + list + ")");
    }
  }

  const toml::node& required(const toml::table& t, std::string_view key,
                             const std::string& where) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) fail(line_of(t), where + " needs '" + std::string(key) + "'");
    return *n;
  }

  // --- sections ---------------------------------------------------------------------

  void read_unit(const toml::node& n) {
    const std::string unit = string(n, "unit");
    const std::optional<double> mpu = meters_per_unit(unit);
    if (!mpu) {
      fail(line_of(n), "unknown unit '" + unit + "' (expected m, cm, mm, km, in or ft)");
    }
    scene_.unit = unit;
    scene_.meters_per_unit = *mpu;
  }

  void read_mesh(const toml::table& t) {
    check_keys(t, {"file", "translate", "scale", "rotate_deg", "unit", "material", "surface"},
               "[[mesh]]");
    const toml::node& file_node = required(t, "file", "[[mesh]]");
    const std::string name = string(file_node, "file");
    if (name.empty()) fail(line_of(file_node), "'file' must name a mesh file");

    Vec3 translate, scale{1, 1, 1}, rotate;
    if (const toml::node* n = t.get("translate")) translate = vec3(*n, "translate");
    if (const toml::node* n = t.get("scale")) {
      if (n->is_array()) {
        scale = vec3(*n, "scale");
      } else {
        const double s = number(*n, "scale");
        scale = {s, s, s};
      }
      if (scale.x == 0 || scale.y == 0 || scale.z == 0) {
        fail(line_of(*n), "'scale' must not be zero (it would flatten the mesh)");
      }
    }
    if (const toml::node* n = t.get("rotate_deg")) rotate = vec3(*n, "rotate_deg");

    // x' = T + Rz Ry Rx S x: scale, then rotate about x, y, z in that order, then move.
    const double cx = std::cos(rotate.x * kPi / 180), sx = std::sin(rotate.x * kPi / 180);
    const double cy = std::cos(rotate.y * kPi / 180), sy = std::sin(rotate.y * kPi / 180);
    const double cz = std::cos(rotate.z * kPi / 180), sz = std::sin(rotate.z * kPi / 180);
    const double r[3][3] = {{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
                            {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
                            {-sy, cy * sx, cy * cx}};
    const double s[3] = {scale.x, scale.y, scale.z};
    const double t3[3] = {translate.x, translate.y, translate.z};
    double m[12];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[4 * i + j] = r[i][j] * s[j];
      m[4 * i + 3] = t3[i];
    }

    fs::path mesh_path = fs::path(name);
    if (mesh_path.is_relative()) mesh_path = (path_.parent_path() / mesh_path).lexically_normal();
    const std::optional<MeshFormat> format = mesh_format_of(mesh_path);
    if (!format) {
      fail(line_of(file_node), "unsupported mesh format '" + mesh_path.extension().string() +
                                   "' in '" + name +
                                   "' (expected .obj, .gltf, .glb, .ply or .stl)");
    }
    // The mesh's own unit: its coordinates become scene units before the transform
    // (x' = T + R S (f x), f = metres per mesh unit / metres per scene unit). glTF is in
    // metres unless `unit` says otherwise; the other formats are in the scene's unit.
    if (const toml::node* n = t.get("unit")) {
      const std::string unit = string(*n, "unit");
      const std::optional<double> mpu = meters_per_unit(unit);
      if (!mpu) fail(line_of(*n), "unknown unit '" + unit + "' (expected m, cm, mm, km, in or ft)");
      // load_gltf divides metres by the scene's metres per unit itself.
      const double f = *format == MeshFormat::gltf ? *mpu : *mpu / scene_.meters_per_unit;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m[4 * i + j] *= f;
    }
    const bool takes_material = *format == MeshFormat::ply || *format == MeshFormat::stl;
    Material material;
    std::string surface;
    if (const toml::node* n = t.get("material")) {
      if (!takes_material) {
        fail(line_of(*n), "'material' is only for .ply and .stl meshes (an " +
                              mesh_path.extension().string() + " file gives its own materials)");
      }
      material = read_material(*n);
    } else if (takes_material) {
      fail(line_of(t), "a " + mesh_path.extension().string() +
                           " mesh carries no material: give one, e.g. material = { reflectance = "
                           "[0.5, 0.5, 0.5], emission = [0, 0, 0] }");
    }
    if (const toml::node* n = t.get("surface")) {
      if (!takes_material) {
        fail(line_of(*n), "'surface' is only for .ply and .stl meshes (an " +
                              mesh_path.extension().string() + " file names its own surfaces)");
      }
      surface = string(*n, "surface");
      if (surface.empty()) fail(line_of(*n), "'surface' must not be empty");
    }
    if (takes_material) material.name = surface.empty() ? mesh_path.stem().string() : surface;
    std::error_code ec;
    if (!fs::is_regular_file(mesh_path, ec)) {
      fail(line_of(file_node),
           "cannot open mesh file '" + name + "' (looked for '" + mesh_path.string() + "')");
    }
    try {
      switch (*format) {
        case MeshFormat::obj: load_obj(mesh_path, scene_, m); break;
        case MeshFormat::gltf: load_gltf(mesh_path, scene_, m); break;
        case MeshFormat::ply: load_ply(mesh_path, scene_, m, material, surface); break;
        case MeshFormat::stl: load_stl(mesh_path, scene_, m, material, surface); break;
      }
    } catch (const InputError& e) {
      // The OBJ's own file:line leads; where it was included from follows.
      throw included_error(e, "mesh", line_of(file_node));
    }
  }

  /// `material = { reflectance = [r, g, b], emission = [r, g, b] }` of a .ply/.stl mesh:
  /// reflectance in [0, 1) (default 0.5 grey), emission = exitance E in W/m^2 (default 0).
  Material read_material(const toml::node& n) const {
    const toml::table* t = n.as_table();
    if (t == nullptr) {
      fail(line_of(n), "'material' must be a table { reflectance = [r, g, b], emission = "
                       "[r, g, b] }, not " + std::string(describe_type(n)));
    }
    check_keys(*t, {"reflectance", "emission"}, "the mesh's material");
    Material m;
    if (const toml::node* r = t->get("reflectance")) {
      const Vec3 c = vec3(*r, "reflectance");
      for (int i = 0; i < 3; ++i) {
        if (!(c[i] >= 0 && c[i] < 1)) {
          fail(line_of(*r), "'reflectance' component " + format_number(c[i]) +
                                " is outside [0,1): a surface cannot reflect all the light it receives");
        }
      }
      m.rho = {c.x, c.y, c.z};
    }
    if (const toml::node* e = t->get("emission")) {
      const Vec3 c = vec3(*e, "emission");
      if (c.x < 0 || c.y < 0 || c.z < 0) fail(line_of(*e), "'emission' components must be >= 0");
      m.emission = {c.x, c.y, c.z};
    }
    return m;
  }

  void read_light(const toml::table& t) {
    check_keys(t, {"position", "power_W", "lumens", "candela", "color", "spot_direction",
                   "spot_inner_deg", "spot_outer_deg"},
               "[[light]]");
    PointLight light;
    light.position = vec3(required(t, "position", "[[light]]"), "position");
    // One of power_W (W per channel x color), lumens (the flux it emits) or candela (its
    // luminous intensity, on the axis for a spot).
    const toml::node* power = t.get("power_W");
    const toml::node* lumens = t.get("lumens");
    const toml::node* candela = t.get("candela");
    const int given = (power != nullptr) + (lumens != nullptr) + (candela != nullptr);
    if (given != 1) {
      // None: the table's line; two or three: the line of the last one.
      const toml::node* last = candela ? candela : lumens;
      fail(given == 0 ? line_of(t) : line_of(*last),
           "[[light]] needs exactly one of 'power_W', 'lumens' or 'candela'");
    }
    const toml::node& amount = power ? *power : lumens ? *lumens : *candela;
    const std::string amount_key = power ? "power_W" : lumens ? "lumens" : "candela";
    const double value = number(amount, amount_key);
    if (value < 0) fail(line_of(amount), "'" + amount_key + "' must be >= 0, got " + format_number(value));
    light.color = read_color(t);
    if (!power && !(core::luminance_weight(light.color) > 0)) {
      fail(line_of(amount), "'" + amount_key + "' needs a 'color' of luminance Y > 0 (the lumens "
                            "or candela are its Y)");
    }
    // A spot: spot_direction and spot_outer_deg together, spot_inner_deg optional (0).
    const toml::node* dir = t.get("spot_direction");
    const toml::node* outer = t.get("spot_outer_deg");
    const toml::node* inner = t.get("spot_inner_deg");
    if ((dir != nullptr) != (outer != nullptr) || (inner != nullptr && dir == nullptr)) {
      fail(line_of(dir ? *dir : outer ? *outer : *inner),
           "a spot light needs both 'spot_direction' and 'spot_outer_deg' ('spot_inner_deg' "
           "is optional)");
    }
    if (dir != nullptr) {
      const Vec3 d = vec3(*dir, "spot_direction");
      if (!(length(d) > 0)) fail(line_of(*dir), "'spot_direction' must not be zero");
      light.spot_direction = normalized(d);
      const double o = number(*outer, "spot_outer_deg");
      const double i = inner ? number(*inner, "spot_inner_deg") : 0.0;
      if (!(i >= 0 && i < o && o <= 90)) {
        fail(line_of(inner ? *inner : *outer),
             "the spot cone needs 0 <= spot_inner_deg < spot_outer_deg <= 90, got " +
                 format_number(i) + " and " + format_number(o));
      }
      light.spot_inner_rad = i * kPi / 180;
      light.spot_outer_rad = o * kPi / 180;
    }
    // power_W from lm or cd: I = power_W x color / (4 pi) W/sr inside the cone, whose
    // luminous intensity is 683 Y(color) power_W / (4 pi) cd; the flux is that times the
    // solid angle the cone's curve weighs (spot_solid_angle).
    const double y = core::kLuminousEfficacy * core::luminance_weight(light.color);
    if (candela) light.power_W = 4 * kPi * value / y;
    if (lumens) light.power_W = 4 * kPi * value / (y * spot_solid_angle(light));
    if (power) light.power_W = value;
    scene_.lights.push_back(light);
  }

  Rgb read_color(const toml::table& t) const {
    if (const toml::node* n = t.get("color")) {
      const Vec3 c = vec3(*n, "color");
      if (c.x < 0 || c.y < 0 || c.z < 0) fail(line_of(*n), "'color' components must be >= 0");
      return {c.x, c.y, c.z};
    }
    return {1, 1, 1};
  }

  /// The integral of spot_attenuation over the sphere, sr (4 pi for an isotropic light):
  /// 2 pi [w / 3 + 1 - (cos outer + w)], w = max(1e-3, cos inner - cos outer), where the
  /// curve ((a - co) / w)^2 rises from the outer cone to 1 at a = co + w.
  static double spot_solid_angle(const PointLight& l) {
    if (!(l.spot_outer_rad < kPi)) return 4 * kPi;
    const double co = std::cos(l.spot_outer_rad), ci = std::cos(l.spot_inner_rad);
    const double w = std::max(1e-3, ci - co);
    return 2 * kPi * (w / 3 + std::max(0.0, 1 - (co + w)));
  }

  /// An included file's error: its own file:line leads, then "(in the <what> included at
  /// scene.toml:N)".
  InputError included_error(const InputError& e, const std::string& what, int line) const {
    const std::string prefix = e.line() > 0 ? e.file() + ":" + std::to_string(e.line()) + ": " : e.file() + ": ";
    std::string message = e.what();
    if (message.compare(0, prefix.size(), prefix) == 0) message.erase(0, prefix.size());
    return InputError(e.file(), e.line(),
                      message + " (in the " + what + " included at " + file_ + ":" + std::to_string(line) + ")");
  }

  /// [[luminaire]]: an IES or EULUMDAT file placed at `position`, its nadir along `aim`
  /// (default -Y, down in the bundled Y-up scenes), spun by `rotate_deg` about the aim
  /// (C0 turns towards C90), then tilted by `tilt_deg` (nadir towards C0).
  void read_luminaire_table(const toml::table& t) {
    check_keys(t, {"file", "position", "aim", "rotate_deg", "tilt_deg", "multiplier", "color"},
               "[[luminaire]]");
    const toml::node& file_node = required(t, "file", "[[luminaire]]");
    const std::string name = string(file_node, "file");
    if (name.empty()) fail(line_of(file_node), "'file' must name an .ies or .ldt file");
    fs::path lum_path = fs::path(name);
    if (lum_path.is_relative()) lum_path = (path_.parent_path() / lum_path).lexically_normal();
    LuminairePlacement place;
    place.position = vec3(required(t, "position", "[[luminaire]]"), "position");
    if (const toml::node* n = t.get("aim")) {
      place.aim = vec3(*n, "aim");
      if (!(length(place.aim) > 0)) fail(line_of(*n), "'aim' must not be zero");
    }
    if (const toml::node* n = t.get("rotate_deg")) place.rotate_deg = number(*n, "rotate_deg");
    if (const toml::node* n = t.get("tilt_deg")) place.tilt_deg = number(*n, "tilt_deg");
    if (const toml::node* n = t.get("multiplier")) {
      place.multiplier = number(*n, "multiplier");
      if (place.multiplier < 0) {
        fail(line_of(*n), "'multiplier' must be >= 0, got " + format_number(place.multiplier));
      }
    }
    place.color = read_color(t);
    if (!(core::luminance_weight(place.color) > 0)) {
      fail(line_of(t), "a luminaire's 'color' needs a luminance Y > 0 (its candela are Y)");
    }
    std::error_code ec;
    if (!fs::is_regular_file(lum_path, ec)) {
      fail(line_of(file_node),
           "cannot open luminaire file '" + name + "' (looked for '" + lum_path.string() + "')");
    }
    std::shared_ptr<const IntensityDistribution> table;
    try {
      table = std::make_shared<const IntensityDistribution>(read_luminaire(lum_path));
    } catch (const InputError& e) {
      throw included_error(e, "luminaire", line_of(file_node));
    }
    const PointLight light = luminaire_light(std::move(table), place);
    scene_.lights.push_back(light);
  }

  void read_camera(const toml::table& t) {
    check_keys(t, {"name", "eye", "look_at", "up", "fov_deg"}, "[[camera]]");
    Camera camera;
    camera.name = "camera_" + std::to_string(scene_.cameras.size());
    if (const toml::node* n = t.get("name")) {
      camera.name = string(*n, "name");
      for (const Camera& other : scene_.cameras) {
        if (other.name == camera.name) {
          fail(line_of(*n), "a camera named '" + camera.name + "' already exists");
        }
      }
    }
    camera.eye = vec3(required(t, "eye", "[[camera]]"), "eye");
    const toml::node& look_at = required(t, "look_at", "[[camera]]");
    camera.look_at = vec3(look_at, "look_at");
    const Vec3 view = camera.look_at - camera.eye;
    if (length(view) == 0) fail(line_of(look_at), "'look_at' must differ from 'eye'");
    if (const toml::node* n = t.get("up")) {
      camera.up = vec3(*n, "up");
      if (length(cross(normalized(camera.up), normalized(view))) < 1e-9) {
        fail(line_of(*n), "'up' must not be zero or parallel to the view direction");
      }
    } else if (length(cross(normalized(camera.up), normalized(view))) < 1e-9) {
      fail(line_of(t), "the camera looks straight along the default up [0, 1, 0]: give 'up'");
    }
    if (const toml::node* n = t.get("fov_deg")) {
      camera.fov_deg = number(*n, "fov_deg");
      if (!(camera.fov_deg > 0 && camera.fov_deg < 180)) {
        fail(line_of(*n),
             "'fov_deg' must be inside (0, 180), got " + format_number(camera.fov_deg));
      }
    }
    scene_.cameras.push_back(camera);
  }

  void read_meshing(const toml::table& t) {
    check_keys(t, {"patch_size", "element_size"}, "[meshing]");
    if (const toml::node* n = t.get("patch_size"))
      scene_.settings.patch_size = positive(*n, "patch_size");
    if (const toml::node* n = t.get("element_size"))
      scene_.settings.element_size = positive(*n, "element_size");
  }

  void read_solver(const toml::table& t) {
    check_keys(t, {"tolerance", "max_iterations", "visibility_rays"}, "[solver]");
    if (const toml::node* n = t.get("tolerance")) {
      const double v = positive(*n, "tolerance");
      if (v < kMinTolerance || v > kMaxTolerance)
        fail(line_of(*n), "'tolerance' must be between " + format_number(kMinTolerance) + " and " +
                              format_number(kMaxTolerance) + ", got " + format_number(v));
      scene_.settings.tolerance = v;
    }
    if (const toml::node* n = t.get("max_iterations"))
      scene_.settings.max_iterations = positive_integer(*n, "max_iterations");
    if (const toml::node* n = t.get("visibility_rays")) {
      const int v = positive_integer(*n, "visibility_rays");
      // Each pair's rays are sampled into one buffer: a billion grew to 24 GB.
      if (v > kMaxVisibilityRays)
        fail(line_of(*n), "'visibility_rays' must be between 1 and " + std::to_string(kMaxVisibilityRays) +
                              ", got " + std::to_string(v));
      scene_.settings.visibility_rays = v;
    }
  }

  fs::path path_;
  std::string file_;
  Scene scene_;
};

}  // namespace

Scene load_toml_scene(const std::filesystem::path& path) { return TomlSceneReader(path).read(); }

}  // namespace rad::meshing::detail
