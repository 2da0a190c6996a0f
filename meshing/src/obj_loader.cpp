// Wavefront OBJ and MTL reading. Only what a radiosity solver can use is read: polygon
// faces, their grouping into surfaces and diffuse/emissive materials. Everything else a
// renderer would want (textures, specular terms, ...) is recognised and skipped, and a
// keyword we do not know is an error rather than silently lost geometry.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "loader_common.h"
#include "polygon_geometry.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/scene.h"
#include "triangulate.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using detail::format_number;

constexpr double kPi = 3.14159265358979323846;

/// Cuts a file into logical lines: '#' comments dropped, a line ending in '\' joined with
/// the next, CR of CRLF files removed. Each line is numbered by its first physical line.
class LineReader {
 public:
  explicit LineReader(std::string text) : text_(std::move(text)) {
    // A UTF-8 byte-order mark would otherwise make the first keyword unknown.
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
  }

  bool next(std::string& line, int& number) {
    if (pos_ >= text_.size()) return false;
    line.clear();
    number = physical_ + 1;
    while (pos_ < text_.size()) {
      size_t end = text_.find('\n', pos_);
      if (end == std::string::npos) end = text_.size();
      std::string_view piece(text_.data() + pos_, end - pos_);
      pos_ = end + 1;
      ++physical_;
      // Comments are cut per physical line first, so a '\' inside a comment
      // never swallows the next line.
      if (const size_t hash = piece.find('#'); hash != std::string_view::npos)
        piece = piece.substr(0, hash);
      piece = detail::trim_blanks(piece);
      if (!piece.empty() && piece.back() == '\\') {
        line.append(piece.substr(0, piece.size() - 1));
        line.push_back(' ');
        continue;
      }
      line.append(piece);
      return true;
    }
    return true;
  }

 private:
  std::string text_;
  size_t pos_ = 0;
  int physical_ = 0;
};

/// The text after the keyword, for names that may contain blanks (o, newmtl, usemtl).
/// `line` starts with `keyword` (the reader trims lines).
std::string rest_of_line(std::string_view line, std::string_view keyword) {
  return std::string(detail::trim_blanks(line.substr(keyword.size())));
}

[[noreturn]] void throw_input_error(const std::string& file, int line, const std::string& message) {
  throw InputError(file, line, message);
}

struct LibraryMaterial {
  Material material;
  std::string file;
  int line = 0;
};
// Ordered, so that an error listing the defined materials lists them alphabetically.
using MaterialLibrary = std::map<std::string, LibraryMaterial>;

bool is_ignored_mtl_keyword(std::string_view k) {
  static const std::unordered_set<std::string_view> ignored = {
      "Ka", "Ks", "Ns", "Ni", "d", "Tr", "Tf", "illum", "sharpness", "bump", "disp", "decal",
      "refl",
      // The widely written PBR extension (Blender, Substance): renderer-only as well.
      "Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "norm"};
  return ignored.count(k) > 0 || k.rfind("map_", 0) == 0;
}

/// Reads one MTL file into `library`. Errors name the MTL file and its line.
void read_mtl(const fs::path& path, const std::string& obj_file, int obj_line,
              MaterialLibrary& library) {
  const std::string file = path.string();
  LineReader reader(detail::read_text_file(path, obj_file, obj_line, "file"));
  std::string line;
  int number = 0;
  LibraryMaterial* current = nullptr;
  auto fail = [&](const std::string& message) { throw_input_error(file, number, message); };

  // Kd and Ke: "r g b" or a single grey value.
  auto read_rgb = [&](const std::vector<std::string_view>& t) {
    if (t.size() != 2 && t.size() != 4) {
      fail("'" + std::string(t[0]) + "' needs 3 components (r g b) or 1 (grey), got " +
           std::to_string(t.size() - 1));
    }
    double c[3];
    for (size_t i = 1; i < t.size(); ++i) {
      const std::optional<double> v = detail::parse_double(t[i]);
      if (!v) {
        fail("malformed number '" + std::string(t[i]) + "' in '" + std::string(t[0]) +
             "' (expected 3 components)");
      }
      if (!std::isfinite(*v)) {
        fail("'" + std::string(t[0]) + "' component '" + std::string(t[i]) + "' is not finite");
      }
      c[i - 1] = *v;
    }
    if (t.size() == 2) c[1] = c[2] = c[0];
    return Rgb{c[0], c[1], c[2]};
  };

  while (reader.next(line, number)) {
    const std::vector<std::string_view> t = detail::split_blanks(line);
    if (t.empty()) continue;
    const std::string_view key = t[0];
    if (key == "newmtl") {
      const std::string name = rest_of_line(line, "newmtl");
      if (name.empty()) fail("'newmtl' needs a material name");
      if (const auto it = library.find(name); it != library.end()) {
        fail("material '" + name + "' is defined twice (first at " + it->second.file + ":" +
             std::to_string(it->second.line) + ")");
      }
      LibraryMaterial& m = library[name];
      m.material.name = name;
      m.file = file;
      m.line = number;
      current = &m;
    } else if (key == "Kd" || key == "Ke") {
      if (current == nullptr) fail("'" + std::string(key) + "' before any 'newmtl'");
      const Rgb c = read_rgb(t);
      for (int i = 0; i < 3; ++i) {
        if (key == "Kd" && !(c[i] >= 0 && c[i] < 1)) {
          fail("Kd component " + format_number(c[i]) +
               " is outside [0,1): a surface cannot reflect all the light it receives");
        }
        if (key == "Ke" && c[i] < 0) {
          fail("Ke component " + format_number(c[i]) + " is negative: emission cannot be negative");
        }
      }
      if (key == "Kd") {
        current->material.rho = c;
      } else {
        // Ke is emitted radiance (as renderers read it); a diffuse emitter's exitance is pi L.
        current->material.emission = c * kPi;
      }
    } else if (is_ignored_mtl_keyword(key)) {
      if (current == nullptr) fail("'" + std::string(key) + "' before any 'newmtl'");
    } else {
      fail("unknown keyword '" + std::string(key) + "'");
    }
  }
}

class ObjReader {
 public:
  ObjReader(const fs::path& path, Scene& scene, const double transform[12])
      : path_(path), file_(path.string()), scene_(scene) {
    static const double identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    const double* m = transform != nullptr ? transform : identity;
    std::copy(m, m + 12, m_);
    const double det = m_[0] * (m_[5] * m_[10] - m_[6] * m_[9]) -
                       m_[1] * (m_[4] * m_[10] - m_[6] * m_[8]) +
                       m_[2] * (m_[4] * m_[9] - m_[5] * m_[8]);
    if (!(std::isfinite(det) && det != 0)) {
      throw InputError(file_, 0, "the transform applied to this mesh is singular or not finite");
    }
    // A mirroring transform would turn every face's lit side inside; reversing the vertex
    // order keeps the normals pointing where the file meant them to.
    mirrored_ = det < 0;
    stem_ = path.stem().string();
    for (const Surface& s : scene_.surfaces) taken_surface_names_.insert(s.name);
  }

  void run() {
    LineReader reader(detail::read_text_file(path_, file_, 0, "file"));
    std::string text;
    while (reader.next(text, line_)) {
      const std::vector<std::string_view> t = detail::split_blanks(text);
      if (t.empty()) continue;
      const std::string_view key = t[0];
      if (key == "v") {
        read_position(t);
      } else if (key == "f") {
        read_face(t);
      } else if (key == "vn") {
        check_numbers(t, 3, 3, "3 components");
        ++normal_count_;
      } else if (key == "vt") {
        check_numbers(t, 1, 3, "1 to 3 coordinates");
        ++texcoord_count_;
      } else if (key == "o") {
        select_surface(rest_of_line(text, "o"));
      } else if (key == "g") {
        // "g a b" puts the faces in several groups; a face has one surface: the first.
        select_surface(t.size() > 1 ? std::string(t[1]) : std::string());
      } else if (key == "usemtl") {
        use_material(rest_of_line(text, "usemtl"));
      } else if (key == "mtllib") {
        read_libraries(rest_of_line(text, "mtllib"));
      } else if (key == "s" || key == "l" || key == "p") {
        // Smoothing groups, lines and points carry nothing a radiosity solver can use.
      } else {
        fail("unknown keyword '" + std::string(key) + "'");
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(file_, line_, message);
  }

  double number(std::string_view token, std::string_view key, const char* expected) const {
    const std::optional<double> v = detail::parse_double(token);
    if (!v) {
      fail("malformed number '" + std::string(token) + "' in '" + std::string(key) +
           "' (expected " + expected + ")");
    }
    return *v;
  }

  void check_numbers(const std::vector<std::string_view>& t, size_t min, size_t max,
                     const char* expected) const {
    const size_t n = t.size() - 1;
    if (n < min || n > max) {
      fail("'" + std::string(t[0]) + "' needs " + expected + ", got " + std::to_string(n));
    }
    for (size_t i = 1; i < t.size(); ++i) number(t[i], t[0], expected);
  }

  void read_position(const std::vector<std::string_view>& t) {
    // x y z, optionally w (a weight for rational curves; meaningless for polygons) or
    // r g b (the common vertex-colour extension), neither of which the solver uses.
    const size_t n = t.size() - 1;
    if (n != 3 && n != 4 && n != 6) {
      fail("'v' needs 3 coordinates (x y z, optionally w or r g b), got " + std::to_string(n));
    }
    double c[3];
    for (size_t i = 1; i < t.size(); ++i) {
      const double v = number(t[i], "v", "3 coordinates");
      if (i <= 3) {
        if (!std::isfinite(v)) {
          fail("vertex coordinate '" + std::string(t[i]) + "' is not finite");
        }
        c[i - 1] = v;
      }
    }
    const Vec3 p{m_[0] * c[0] + m_[1] * c[1] + m_[2] * c[2] + m_[3],
                 m_[4] * c[0] + m_[5] * c[1] + m_[6] * c[2] + m_[7],
                 m_[8] * c[0] + m_[9] * c[1] + m_[10] * c[2] + m_[11]};
    if (!is_finite(p)) fail("vertex coordinate is not finite after the mesh's transform");
    positions_.push_back(p);
  }

  /// OBJ index (1-based, or negative counting back from the newest) -> 0-based.
  size_t resolve_index(std::string_view token, size_t count, const char* what) const {
    const std::optional<long long> v = detail::parse_integer(token);
    if (!v) {
      fail(std::string(what) + " index '" + std::string(token) + "' is not an integer");
    }
    const long long n = static_cast<long long>(count);
    if (*v == 0) {
      fail(std::string(what) +
           " index 0 is invalid: OBJ indices start at 1 (negative ones count back from the last)");
    }
    const long long i = *v > 0 ? *v - 1 : n + *v;
    if (i < 0 || i >= n) {
      fail(std::string(what) + " index " + std::string(token) + " is out of range: " +
           std::to_string(count) + " defined so far");
    }
    return static_cast<size_t>(i);
  }

  void read_face(const std::vector<std::string_view>& t) {
    std::vector<Vec3> vertices;
    vertices.reserve(t.size() - 1);
    for (size_t k = 1; k < t.size(); ++k) {
      const std::string_view ref = t[k];
      // v, v/vt, v/vt/vn or v//vn
      std::string_view parts[3];
      size_t count = 0, start = 0;
      for (;;) {
        const size_t slash = ref.find('/', start);
        if (count == 3) fail("malformed face vertex '" + std::string(ref) +
                             "' (expected v, v/vt, v/vt/vn or v//vn)");
        parts[count++] =
            ref.substr(start, slash == std::string_view::npos ? ref.npos : slash - start);
        if (slash == std::string_view::npos) break;
        start = slash + 1;
      }
      if (parts[0].empty()) {
        fail("malformed face vertex '" + std::string(ref) +
             "' (expected v, v/vt, v/vt/vn or v//vn)");
      }
      vertices.push_back(positions_[resolve_index(parts[0], positions_.size(), "vertex")]);
      if (!parts[1].empty()) resolve_index(parts[1], texcoord_count_, "texture coordinate");
      if (!parts[2].empty()) resolve_index(parts[2], normal_count_, "normal");
    }
    if (vertices.size() < 3) {
      fail("face has " + std::to_string(vertices.size()) + " vertices; at least 3 are needed");
    }

    detail::remove_repeated_vertices(vertices);
    if (detail::is_degenerate(vertices)) {
      scene_.warnings.push_back(file_ + ":" + std::to_string(line_) +
                                ": degenerate (zero-area) face dropped");
      return;
    }
    if (mirrored_) std::reverse(vertices.begin(), vertices.end());

    const Vec3 normal = normalized(detail::newell_vector(vertices));
    const int surface = current_surface();
    const int material = current_material();
    auto add = [&](std::vector<Vec3> v) {
      scene_.polygons.push_back(Polygon{std::move(v), material, surface, file_, line_});
    };

    const bool planar = detail::is_planar(vertices, normal);
    if (vertices.size() == 3 || (planar && detail::is_strictly_convex(vertices, normal))) {
      add(std::move(vertices));
      return;
    }
    std::vector<std::array<int, 3>> triangles;
    try {
      triangles = detail::triangulate_polygon(vertices, normal);
    } catch (const detail::TriangulationError&) {
      fail("face is self-intersecting: two of its edges cross");
    }

    if (!planar) {
      // The solver needs one normal per polygon: a warped face becomes the triangles
      // that best follow its shape, each planar by construction.
      const double deviation = detail::max_plane_deviation(vertices, normal);
      int kept = 0;
      for (const auto& tri : triangles) {
        std::vector<Vec3> v{vertices[tri[0]], vertices[tri[1]], vertices[tri[2]]};
        if (detail::is_degenerate(v)) continue;
        add(std::move(v));
        ++kept;
      }
      scene_.warnings.push_back(file_ + ":" + std::to_string(line_) +
                                ": non-planar face (a vertex lies " + format_number(deviation) +
                                " from its best-fit plane) split into " + std::to_string(kept) +
                                " triangles");
      return;
    }

    // Edges that touch without crossing pass the triangulation; an outline that winds
    // around some area twice (two lobes of opposite orientation) shows up as a
    // triangulated area larger than the polygon's signed area.
    double covered = 0;
    for (const auto& tri : triangles) {
      covered += 0.5 * dot(cross(vertices[tri[1]] - vertices[tri[0]],
                                 vertices[tri[2]] - vertices[tri[0]]),
                           normal);
    }
    const double area = detail::polygon_area(vertices);
    if (std::abs(covered - area) > 1e-9 * std::max(covered, area)) {
      fail("face overlaps itself: its outline winds around part of its area more than once");
    }
    add(std::move(vertices));
  }

  // --- surfaces -------------------------------------------------------------------

  int new_surface(std::string name) {
    if (taken_surface_names_.count(name) > 0) {
      const std::string base = name;
      for (int k = 2; taken_surface_names_.count(name) > 0; ++k)
        name = base + "#" + std::to_string(k);
    }
    taken_surface_names_.insert(name);
    scene_.surfaces.push_back(Surface{name});
    return static_cast<int>(scene_.surfaces.size()) - 1;
  }

  // Surfaces and materials enter the scene when a face first uses them, so that a
  // group without faces (exporters write "g default" before the vertices) leaves no
  // empty surface behind, and an unused material no entry.
  void select_surface(std::string name) {
    pending_surface_ = std::move(name);  // empty: a bare "g", back to the default group
    current_surface_ = -1;
  }

  int current_surface() {
    if (current_surface_ >= 0) return current_surface_;
    if (pending_surface_.empty()) {
      if (default_surface_ < 0)
        default_surface_ = new_surface("surface_" + std::to_string(scene_.surfaces.size()));
      current_surface_ = default_surface_;
    } else if (const auto it = local_surfaces_.find(pending_surface_);
               it != local_surfaces_.end()) {
      current_surface_ = it->second;
    } else {
      // A name an earlier mesh already used is a different surface: prefix it with this
      // file's stem so that reports can tell the two apart.
      const bool clash = taken_surface_names_.count(pending_surface_) > 0;
      current_surface_ = new_surface(clash ? stem_ + "/" + pending_surface_ : pending_surface_);
      local_surfaces_[pending_surface_] = current_surface_;
    }
    return current_surface_;
  }

  // --- materials ------------------------------------------------------------------

  /// Index of `m` in the scene: an identical material (from another mesh) is shared, a
  /// different one of the same name is renamed "stem/name".
  int scene_material(Material m) {
    auto find = [&](const std::string& name) -> int {
      for (size_t i = 0; i < scene_.materials.size(); ++i)
        if (scene_.materials[i].name == name) return static_cast<int>(i);
      return -1;
    };
    auto same = [](const Material& a, const Material& b) {
      return a.rho.r == b.rho.r && a.rho.g == b.rho.g && a.rho.b == b.rho.b &&
             a.emission.r == b.emission.r && a.emission.g == b.emission.g &&
             a.emission.b == b.emission.b;
    };
    int i = find(m.name);
    if (i >= 0 && same(scene_.materials[i], m)) return i;
    if (i >= 0) {
      const std::string base = stem_ + "/" + m.name;
      m.name = base;
      for (int k = 2; (i = find(m.name)) >= 0 && !same(scene_.materials[i], m); ++k)
        m.name = base + "#" + std::to_string(k);
      if (i >= 0) return i;
    }
    scene_.materials.push_back(std::move(m));
    return static_cast<int>(scene_.materials.size()) - 1;
  }

  int current_material() {
    if (current_material_ >= 0) return current_material_;
    if (pending_material_.empty()) {
      if (default_material_ < 0)
        default_material_ = scene_material(Material{"default", {0.5, 0.5, 0.5}, {}});
      current_material_ = default_material_;
    } else if (const auto it = used_materials_.find(pending_material_);
               it != used_materials_.end()) {
      current_material_ = it->second;
    } else {
      current_material_ = scene_material(library_.at(pending_material_).material);
      used_materials_[pending_material_] = current_material_;
    }
    return current_material_;
  }

  void use_material(const std::string& name) {
    if (name.empty()) fail("'usemtl' needs a material name");
    // Checked here rather than at the first face, so the error points at the usemtl.
    if (library_.count(name) == 0) {
      std::string message = "usemtl '" + name + "': material not defined";
      if (library_files_ == 0) {
        message += " (no 'mtllib' before this line)";
      } else {
        message += " in the material libraries read so far (they define:";
        size_t listed = 0;
        for (const auto& entry : library_) {
          if (listed++ == 10) {
            message += " ...";
            break;
          }
          message += " '" + entry.first + "'";
        }
        message += ")";
      }
      fail(message);
    }
    pending_material_ = name;
    current_material_ = -1;
  }

  void read_libraries(const std::string& names) {
    if (names.empty()) fail("'mtllib' needs a file name");
    const fs::path folder = path_.parent_path();
    // Several libraries are separated by blanks, but exporters also write one file name
    // containing blanks: take the whole text when it names an existing file.
    std::vector<std::string> files;
    std::error_code ec;
    if (fs::is_regular_file(folder / names, ec)) {
      files.push_back(names);
    } else {
      for (std::string_view n : detail::split_blanks(names)) files.emplace_back(n);
    }
    for (const std::string& f : files) {
      read_mtl((folder / f).lexically_normal(), file_, line_, library_);
      ++library_files_;
    }
  }

  fs::path path_;
  std::string file_;
  Scene& scene_;
  double m_[12];
  bool mirrored_ = false;
  std::string stem_;
  int line_ = 0;

  std::vector<Vec3> positions_;  // already transformed
  size_t normal_count_ = 0, texcoord_count_ = 0;

  std::unordered_set<std::string> taken_surface_names_;
  std::unordered_map<std::string, int> local_surfaces_;
  std::string pending_surface_;  // name of the latest o/g; empty: the default surface
  int current_surface_ = -1;     // pending_surface_'s index once a face has needed it
  int default_surface_ = -1;

  MaterialLibrary library_;
  int library_files_ = 0;
  std::unordered_map<std::string, int> used_materials_;
  std::string pending_material_;  // of the latest usemtl; empty: the default material
  int current_material_ = -1;      // pending_material_'s index once a face has needed it
  int default_material_ = -1;
};

}  // namespace

void load_obj(const std::filesystem::path& path, Scene& scene, const double transform[12]) {
  ObjReader(path, scene, transform).run();
}

}  // namespace rad::meshing
