// PLY reading (ascii, binary_little_endian, binary_big_endian). Hand-written rather than
// OpenMesh's reader: that one reports no position for an error and accepts truncated
// files (docs/scene-format.md, "Meshes (.ply)"). Only vertex x/y/z and the face index
// lists are used; every other element and property is skipped by its declared type.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "loader_common.h"
#include "mesh_common.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/mesh_formats.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using detail::Affine;

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<Type> type_of(std::string_view n) {
  if (n == "char" || n == "int8") return Type::i8;
  if (n == "uchar" || n == "uint8") return Type::u8;
  if (n == "short" || n == "int16") return Type::i16;
  if (n == "ushort" || n == "uint16") return Type::u16;
  if (n == "int" || n == "int32") return Type::i32;
  if (n == "uint" || n == "uint32") return Type::u32;
  if (n == "float" || n == "float32") return Type::f32;
  if (n == "double" || n == "float64") return Type::f64;
  return std::nullopt;
}
size_t size_of(Type t) {
  switch (t) {
    case Type::i8: case Type::u8: return 1;
    case Type::i16: case Type::u16: return 2;
    case Type::i32: case Type::u32: case Type::f32: return 4;
    default: return 8;
  }
}
bool is_integer(Type t) { return t != Type::f32 && t != Type::f64; }

struct Property {
  std::string name;
  Type type = Type::f32;
  bool list = false;
  Type count_type = Type::u8;
};
struct Element {
  std::string name;
  unsigned long long count = 0;
  std::vector<Property> properties;
  int header_line = 0;
};

enum class Format { ascii, little, big };

class PlyReader {
 public:
  PlyReader(const fs::path& path, Scene& scene, const double transform[12],
            const Material& material, const std::string& surface)
      : path_(path), file_(path.string()), scene_(scene), transform_(Affine::from(transform)),
        material_(material), surface_(surface.empty() ? path.stem().string() : surface),
        mirrored_(transform_.mirrors(file_)) {}

  void run() {
    data_ = detail::read_text_file(path_, file_, 0, "file");
    read_header();
    for (const Element& e : elements_) {
      if (format_ == Format::ascii) {
        read_ascii_element(e);
      } else {
        read_binary_element(e);
      }
    }
    if (format_ == Format::ascii) {
      std::string_view rest;
      while (next_line(rest)) {
        if (!detail::split_blanks(rest).empty()) fail(line_, "data after the last element");
      }
    } else if (pos_ != data_.size()) {
      fail_at(pos_, std::to_string(data_.size() - pos_) + " bytes after the last element");
    }
    build();
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(file_, line, message);
  }
  [[noreturn]] void fail_at(size_t offset, const std::string& message) const {
    throw InputError(file_, 0, "byte " + std::to_string(offset) + ": " + message);
  }

  /// Next physical line (CR of CRLF removed); false at the end of the file.
  bool next_line(std::string_view& line) {
    if (pos_ >= data_.size()) return false;
    size_t end = data_.find('\n', pos_);
    if (end == std::string::npos) end = data_.size();
    line = std::string_view(data_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = std::min(end + 1, data_.size());
    ++line_;
    return true;
  }

  void read_header() {
    std::string_view line;
    if (!next_line(line) || line != "ply") fail(1, "not a PLY file (the first line must be 'ply')");
    bool have_format = false;
    for (;;) {
      if (!next_line(line)) fail(line_, "the header has no 'end_header'");
      const std::vector<std::string_view> t = detail::split_blanks(line);
      if (t.empty()) continue;
      if (t[0] == "end_header") {
        if (t.size() != 1) fail(line_, "'end_header' takes nothing after it");
        break;
      }
      if (t[0] == "comment" || t[0] == "obj_info") continue;
      if (t[0] == "format") {
        if (have_format) fail(line_, "a second 'format' line");
        if (t.size() != 3) fail(line_, "'format' needs a format and a version ('format ascii 1.0')");
        if (t[1] == "ascii") format_ = Format::ascii;
        else if (t[1] == "binary_little_endian") format_ = Format::little;
        else if (t[1] == "binary_big_endian") format_ = Format::big;
        else fail(line_, "unknown PLY format '" + std::string(t[1]) +
                             "' (expected ascii, binary_little_endian or binary_big_endian)");
        if (t[2] != "1.0") fail(line_, "PLY version '" + std::string(t[2]) + "' (only 1.0 is read)");
        have_format = true;
      } else if (t[0] == "element") {
        if (!have_format) fail(line_, "'element' before 'format'");
        if (t.size() != 3) fail(line_, "'element' needs a name and a count");
        const std::optional<long long> n = detail::parse_integer(t[2]);
        if (!n || *n < 0) fail(line_, "element count '" + std::string(t[2]) + "' is not an integer >= 0");
        for (const Element& e : elements_)
          if (e.name == t[1]) fail(line_, "element '" + std::string(t[1]) + "' is declared twice");
        elements_.push_back(Element{std::string(t[1]), static_cast<unsigned long long>(*n), {}, line_});
      } else if (t[0] == "property") {
        if (elements_.empty()) fail(line_, "'property' before any 'element'");
        Property p;
        if (t.size() >= 2 && t[1] == "list") {
          if (t.size() != 5) fail(line_, "'property list' needs a count type, an item type and a name");
          const auto ct = type_of(t[2]);
          const auto it = type_of(t[3]);
          if (!ct) fail(line_, "unknown type '" + std::string(t[2]) + "'");
          if (!it) fail(line_, "unknown type '" + std::string(t[3]) + "'");
          if (!is_integer(*ct)) fail(line_, "a list count must have an integer type, not '" + std::string(t[2]) + "'");
          p = Property{std::string(t[4]), *it, true, *ct};
        } else {
          if (t.size() != 3) fail(line_, "'property' needs a type and a name");
          const auto ty = type_of(t[1]);
          if (!ty) fail(line_, "unknown type '" + std::string(t[1]) + "'");
          p = Property{std::string(t[2]), *ty, false, Type::u8};
        }
        for (const Property& q : elements_.back().properties)
          if (q.name == p.name) fail(line_, "property '" + p.name + "' is declared twice");
        elements_.back().properties.push_back(p);
      } else {
        fail(line_, "unknown header keyword '" + std::string(t[0]) + "'");
      }
    }
    if (!have_format) fail(line_, "the header has no 'format' line");
    // Which properties carry what we read.
    for (size_t i = 0; i < elements_.size(); ++i) {
      const Element& e = elements_[i];
      if (e.name == "vertex") {
        vertex_element_ = static_cast<int>(i);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          for (int c = 0; c < 3; ++c) {
            if (p.name == std::string(1, "xyz"[c])) {
              if (p.list) fail(e.header_line, "vertex property '" + p.name + "' must not be a list");
              xyz_[c] = static_cast<int>(k);
            }
          }
        }
        for (int c = 0; c < 3; ++c)
          if (xyz_[c] < 0) fail(e.header_line, std::string("element 'vertex' has no property '") + "xyz"[c] + "'");
      } else if (e.name == "face") {
        face_element_ = static_cast<int>(i);
        for (size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (p.name == "vertex_indices" || p.name == "vertex_index") {
            if (!p.list || !is_integer(p.type)) {
              fail(e.header_line, "face property '" + p.name + "' must be a list of integers");
            }
            indices_property_ = static_cast<int>(k);
          }
        }
        if (indices_property_ < 0) {
          fail(e.header_line, "element 'face' has no list property 'vertex_indices'");
        }
      }
    }
    if (vertex_element_ < 0) fail(line_, "the header declares no 'vertex' element");
    if (face_element_ < 0) fail(line_, "the header declares no 'face' element");
  }

  // --- ascii ------------------------------------------------------------------------

  void read_ascii_element(const Element& e) {
    const bool is_vertex = &e == &elements_[vertex_element_];
    const bool is_face = &e == &elements_[face_element_];
    for (unsigned long long n = 0; n < e.count; ++n) {
      std::string_view line;
      std::vector<std::string_view> t;
      while (t.empty()) {
        if (!next_line(line)) {
          fail(line_, "the file ends in element '" + e.name + "' (" + std::to_string(n) + " of " +
                          std::to_string(e.count) + " read)");
        }
        t = detail::split_blanks(line);
      }
      size_t k = 0;
      Vec3 p;
      std::vector<long long> face;
      for (size_t pi = 0; pi < e.properties.size(); ++pi) {
        const Property& prop = e.properties[pi];
        auto value = [&](Type type, const char* what) {
          if (k >= t.size()) {
            fail(line_, "element '" + e.name + "' " + std::to_string(n) + ": too few values (" +
                            what + " '" + prop.name + "' missing)");
          }
          const std::string_view tok = t[k++];
          const std::optional<double> v = detail::parse_double(tok);
          if (!v) fail(line_, "malformed number '" + std::string(tok) + "' for property '" + prop.name + "'");
          if (is_integer(type) && (*v != std::floor(*v) || !std::isfinite(*v))) {
            fail(line_, "'" + std::string(tok) + "' is not an integer (property '" + prop.name + "')");
          }
          return *v;
        };
        if (!prop.list) {
          const double v = value(prop.type, "property");
          if (is_vertex) {
            for (int c = 0; c < 3; ++c) {
              if (static_cast<int>(pi) == xyz_[c]) {
                if (!std::isfinite(v)) fail(line_, "vertex coordinate '" + std::string(t[k - 1]) + "' is not finite");
                (c == 0 ? p.x : c == 1 ? p.y : p.z) = v;
              }
            }
          }
          continue;
        }
        const double count = value(prop.count_type, "list count");
        if (count < 0 || count > static_cast<double>(t.size())) {
          fail(line_, "list count " + detail::format_number(count) + " of '" + prop.name +
                          "' does not fit the line's " + std::to_string(t.size()) + " values");
        }
        for (long long i = 0; i < static_cast<long long>(count); ++i) {
          const double v = value(prop.type, "list item");
          if (is_face && static_cast<int>(pi) == indices_property_) {
            // Past the long long range is out of range anyway (and the cast undefined).
            face.push_back(std::abs(v) < 9e18 ? static_cast<long long>(v) : -1);
          }
        }
      }
      if (k != t.size()) {
        fail(line_, "element '" + e.name + "' " + std::to_string(n) + ": " +
                        std::to_string(t.size() - k) + " values more than its properties declare");
      }
      if (is_vertex) positions_.push_back(p);
      if (is_face) faces_.push_back(Face{std::move(face), line_, 0});
    }
  }

  // --- binary -----------------------------------------------------------------------

  double read_binary(Type t, const std::string& what) {
    const size_t n = size_of(t);
    if (data_.size() - pos_ < n) {
      fail_at(pos_, "the file ends inside " + what + " (" + std::to_string(n) + " bytes needed, " +
                        std::to_string(data_.size() - pos_) + " left)");
    }
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    const bool swap = format_ == Format::big;  // the host is little-endian (x86-64, arm64)
    if (swap) std::reverse(b, b + n);
    switch (t) {
      case Type::i8: return static_cast<int8_t>(b[0]);
      case Type::u8: return b[0];
      case Type::i16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::u16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::i32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::u32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
      default: { double v; std::memcpy(&v, b, 8); return v; }
    }
  }

  void read_binary_element(const Element& e) {
    const bool is_vertex = &e == &elements_[vertex_element_];
    const bool is_face = &e == &elements_[face_element_];
    // Each instance needs at least this many bytes: refuse a count the file cannot hold
    // before allocating anything for it.
    size_t min_size = 0;
    for (const Property& p : e.properties) min_size += p.list ? size_of(p.count_type) : size_of(p.type);
    if (min_size > 0 && e.count > (data_.size() - pos_) / min_size) {
      fail_at(pos_, "element '" + e.name + "' declares " + std::to_string(e.count) +
                        " instances but only " + std::to_string(data_.size() - pos_) +
                        " bytes are left");
    }
    if (min_size == 0) return;  // no properties: the instances take no bytes
    for (unsigned long long n = 0; n < e.count; ++n) {
      const size_t start = pos_;
      Vec3 p;
      std::vector<long long> face;
      const std::string what = "element '" + e.name + "' " + std::to_string(n);
      for (size_t pi = 0; pi < e.properties.size(); ++pi) {
        const Property& prop = e.properties[pi];
        if (!prop.list) {
          const size_t at = pos_;
          const double v = read_binary(prop.type, what);
          if (is_vertex) {
            for (int c = 0; c < 3; ++c) {
              if (static_cast<int>(pi) == xyz_[c]) {
                if (!std::isfinite(v)) fail_at(at, "vertex coordinate is not finite");
                (c == 0 ? p.x : c == 1 ? p.y : p.z) = v;
              }
            }
          }
          continue;
        }
        const size_t at = pos_;
        const double count = read_binary(prop.count_type, what);
        if (count < 0) fail_at(at, "negative list count " + detail::format_number(count));
        if (count * static_cast<double>(size_of(prop.type)) > static_cast<double>(data_.size() - pos_)) {
          fail_at(at, "list of " + detail::format_number(count) + " items runs past the end of the file");
        }
        const bool keep = is_face && static_cast<int>(pi) == indices_property_;
        for (long long i = 0; i < static_cast<long long>(count); ++i) {
          const double v = read_binary(prop.type, what);
          if (keep) face.push_back(static_cast<long long>(v));
        }
      }
      if (is_vertex) positions_.push_back(p);
      if (is_face) faces_.push_back(Face{std::move(face), 0, start});
    }
  }

  // --- faces ------------------------------------------------------------------------

  struct Face {
    std::vector<long long> indices;
    int line;       // ascii
    size_t offset;  // binary
  };

  void build() {
    const int material = detail::add_material(scene_, material_, path_.stem().string());
    detail::SurfaceNamer names(scene_, path_.stem().string());
    int surface = -1;
    for (size_t f = 0; f < faces_.size(); ++f) {
      const Face& face = faces_[f];
      const std::string where = face.line > 0 ? "face " + std::to_string(f) + ": "
                                              : "byte " + std::to_string(face.offset) + ": face " +
                                                    std::to_string(f) + ": ";
      auto bad = [&](const std::string& m) { throw InputError(file_, face.line, where + m); };
      if (face.indices.size() < 3) {
        bad("face has " + std::to_string(face.indices.size()) + " vertices; at least 3 are needed");
      }
      std::vector<Vec3> v;
      v.reserve(face.indices.size());
      for (long long i : face.indices) {
        if (i < 0 || i >= static_cast<long long>(positions_.size())) {
          bad("vertex index " + std::to_string(i) + " is out of range (" +
              std::to_string(positions_.size()) + " vertices)");
        }
        const Vec3 q = transform_.apply(positions_[static_cast<size_t>(i)]);
        if (!is_finite(q)) bad("vertex coordinate is not finite after the mesh's transform");
        v.push_back(q);
      }
      if (surface < 0) surface = names.add(scene_, surface_);
      detail::add_face(scene_, std::move(v), material, surface,
                       detail::FaceSource{file_, face.line, where}, mirrored_);
    }
  }

  fs::path path_;
  std::string file_;
  Scene& scene_;
  Affine transform_;
  Material material_;
  std::string surface_;
  bool mirrored_ = false;  // after transform_: initialised from it

  std::string data_;
  size_t pos_ = 0;
  int line_ = 0;
  Format format_ = Format::ascii;
  std::vector<Element> elements_;
  int vertex_element_ = -1, face_element_ = -1, indices_property_ = -1;
  int xyz_[3] = {-1, -1, -1};
  std::vector<Vec3> positions_;
  std::vector<Face> faces_;
};

}  // namespace

void load_ply(const std::filesystem::path& path, Scene& scene, const double transform[12],
              const Material& material, const std::string& surface) {
  PlyReader(path, scene, transform, material, surface).run();
}

}  // namespace rad::meshing
