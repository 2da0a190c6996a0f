// STL reading (ascii and binary). Hand-written, like the PLY reader, so that errors carry
// a line (ascii) or byte offset (binary) and a truncated file is refused. Facet normals
// are ignored: the winding (counter-clockwise seen from outside, as STL requires) decides
// the lit side, as for every other format.
#include <array>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "loader_common.h"
#include "mesh_common.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/mesh_formats.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;
using detail::Affine;

class StlReader {
 public:
  StlReader(const fs::path& path, Scene& scene, const double transform[12],
            const Material& material, const std::string& surface)
      : path_(path), file_(path.string()), scene_(scene), transform_(Affine::from(transform)),
        material_(material), surface_(surface.empty() ? path.stem().string() : surface),
        mirrored_(transform_.mirrors(file_)) {}

  void run() {
    data_ = detail::read_text_file(path_, file_, 0, "file");
    material_index_ = detail::add_material(scene_, material_, path_.stem().string());
    detail::SurfaceNamer names(scene_, path_.stem().string());
    surface_index_ = names.add(scene_, surface_);
    // A binary file may start with "solid" too (some exporters write it in the 80-byte
    // header): the size 84 + 50 n decides first.
    if (data_.size() >= 84) {
      uint32_t n = 0;
      std::memcpy(&n, data_.data() + 80, 4);  // little-endian host, as the format
      if (84 + 50 * static_cast<uint64_t>(n) == data_.size()) {
        read_binary(n);
        finish();
        return;
      }
    }
    size_t i = 0;
    while (i < data_.size() && std::isspace(static_cast<unsigned char>(data_[i]))) ++i;
    if (data_.compare(i, 5, "solid") == 0) {
      read_ascii();
      finish();
      return;
    }
    if (data_.size() < 84) {
      throw InputError(file_, 0, "not an STL file: " + std::to_string(data_.size()) +
                                     " bytes is too short for a binary STL (84 bytes of header "
                                     "and count) and it does not start with 'solid' (ascii)");
    }
    uint32_t n = 0;
    std::memcpy(&n, data_.data() + 80, 4);
    throw InputError(file_, 0, "byte 80: binary STL with " + std::to_string(n) +
                                   " triangles must have 84 + 50 x " + std::to_string(n) + " = " +
                                   std::to_string(84 + 50 * static_cast<uint64_t>(n)) +
                                   " bytes, the file has " + std::to_string(data_.size()) +
                                   " (and it does not start with 'solid', so it is not ascii)");
  }

 private:
  void add(std::vector<Vec3> v, int line, const std::string& where) {
    for (Vec3& p : v) {
      p = transform_.apply(p);
      if (!is_finite(p)) {
        throw InputError(file_, line, where + "vertex coordinate is not finite after the mesh's transform");
      }
    }
    if (v.size() != 3) {  // (facets are triangles; kept general)
      detail::add_face(scene_, std::move(v), material_index_, surface_index_,
                       detail::FaceSource{file_, line, where}, mirrored_);
      return;
    }
    triangles_.push_back({v[0], v[1], v[2]});
    sources_.push_back({file_, line, where});
  }

  // STL holds triangles only: coplanar neighbours are joined back into the polygons they
  // were cut from (mesh_common.h), so a face meshes as it did in its source.
  void finish() {
    for (detail::MergedFace& face : detail::merge_coplanar_triangles(triangles_)) {
      detail::FaceSource src = sources_[face.triangles.front()];
      if (face.triangles.size() > 1)
        src.where += "(with " + std::to_string(face.triangles.size() - 1) + " coplanar neighbours) ";
      detail::add_face(scene_, std::move(face.vertices), material_index_, surface_index_, src, mirrored_);
    }
    triangles_.clear();
    sources_.clear();
  }

  std::vector<std::array<Vec3, 3>> triangles_;
  std::vector<detail::FaceSource> sources_;

  void read_binary(uint32_t n) {
    for (uint32_t t = 0; t < n; ++t) {
      const size_t at = 84 + 50 * static_cast<size_t>(t);
      float f[12];
      std::memcpy(f, data_.data() + at, sizeof f);
      std::vector<Vec3> v;
      for (int k = 0; k < 3; ++k) {
        const float* c = f + 3 + 3 * k;
        if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) {
          throw InputError(file_, 0, "byte " + std::to_string(at + 12 + 12 * k) + ": triangle " +
                                         std::to_string(t) + ": vertex coordinate is not finite");
        }
        v.push_back(Vec3{c[0], c[1], c[2]});
      }
      add(std::move(v), 0, "byte " + std::to_string(at) + ": triangle " + std::to_string(t) + ": ");
    }
  }

  // --- ascii: a token stream with line numbers --------------------------------------

  bool next_token(std::string_view& tok) {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (c == '\n') ++line_;
      if (!std::isspace(static_cast<unsigned char>(c))) break;
      ++pos_;
    }
    if (pos_ >= data_.size()) return false;
    const size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    tok = std::string_view(data_).substr(start, pos_ - start);
    return true;
  }
  /// The rest of the current line (a solid's name), consumed.
  void skip_line() {
    while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(file_, line_, message); }

  void expect(std::string_view word, const char* context) {
    std::string_view tok;
    if (!next_token(tok)) fail("the file ends where '" + std::string(word) + "' was expected " + context);
    if (tok != word) {
      fail("expected '" + std::string(word) + "' " + context + ", found '" + std::string(tok) + "'");
    }
  }
  double number(const char* what) {
    std::string_view tok;
    if (!next_token(tok)) fail(std::string("the file ends inside ") + what);
    const std::optional<double> v = detail::parse_double(tok);
    if (!v) fail("malformed number '" + std::string(tok) + "' in " + what);
    if (!std::isfinite(*v)) fail(std::string(what) + " '" + std::string(tok) + "' is not finite");
    return *v;
  }

  void read_ascii() {
    line_ = 1;
    std::string_view tok;
    int solids = 0;
    while (next_token(tok)) {
      if (tok != "solid") fail("expected 'solid', found '" + std::string(tok) + "'");
      ++solids;
      skip_line();
      for (;;) {
        if (!next_token(tok)) fail("the file ends inside a solid (no 'endsolid')");
        if (tok == "endsolid") {
          skip_line();
          break;
        }
        if (tok != "facet") fail("expected 'facet' or 'endsolid', found '" + std::string(tok) + "'");
        const int facet_line = line_;
        expect("normal", "after 'facet'");
        for (int k = 0; k < 3; ++k) number("the facet normal");
        expect("outer", "after the facet normal");
        expect("loop", "after 'outer'");
        std::vector<Vec3> v;
        for (;;) {
          if (!next_token(tok)) fail("the file ends inside a facet (no 'endloop')");
          if (tok == "endloop") break;
          if (tok != "vertex") fail("expected 'vertex' or 'endloop', found '" + std::string(tok) + "'");
          const double x = number("a vertex coordinate");
          const double y = number("a vertex coordinate");
          const double z = number("a vertex coordinate");
          v.push_back(Vec3{x, y, z});
        }
        if (v.size() != 3) {
          line_ = facet_line;
          fail("facet has " + std::to_string(v.size()) + " vertices; STL facets have 3");
        }
        expect("endfacet", "after 'endloop'");
        add(std::move(v), facet_line, "");
      }
    }
    if (solids == 0) fail("no 'solid'");
  }

  fs::path path_;
  std::string file_;
  Scene& scene_;
  Affine transform_;
  Material material_;
  std::string surface_;
  bool mirrored_ = false;  // after transform_: initialised from it
  int material_index_ = 0, surface_index_ = 0;
  std::string data_;
  size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

void load_stl(const std::filesystem::path& path, Scene& scene, const double transform[12],
              const Material& material, const std::string& surface) {
  StlReader(path, scene, transform, material, surface).run();
}

}  // namespace rad::meshing
