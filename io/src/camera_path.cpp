// Camera paths and camera files (rad/io/camera_path.h). Unknown keys are errors, as in the
// scene file, so that a typo ("look-at") cannot fall back to a default.
#include "rad/io/camera_path.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/core/input_error.h"
#include "rad/io/image.h"

namespace rad::io {
namespace {

using meshing::Vec3;

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

class PathReader {
 public:
  explicit PathReader(std::string file) : file_(std::move(file)) {}

  CameraPath read(const std::string& text) {
    toml::table root;
    try {
      root = toml::parse(text, file_);
    } catch (const toml::parse_error& e) {
      fail(static_cast<int>(e.source().begin.line), "TOML syntax error: " + std::string(e.description()));
    }
    CameraPath path;
    double fps = 0;
    for (auto&& [key, node] : root) {
      const std::string k(key.str());
      const int line = static_cast<int>(key.source().begin.line);
      if (k == "interpolation") {
        const std::string v = string(node, k);
        if (v == "linear") path.interpolation = PathInterpolation::linear;
        else if (v == "catmull-rom") path.interpolation = PathInterpolation::catmull_rom;
        else fail(line_of(node), "'interpolation' must be \"linear\" or \"catmull-rom\", not \"" + v + "\"");
      } else if (k == "fps") {
        fps = number(node, k);
        if (!(fps > 0)) fail(line_of(node), "'fps' must be > 0, got " + core::format_g(fps, 6));
      } else if (k != "camera") {
        fail(line, "unknown key '" + k + "' (expected interpolation, fps, [[camera]])");
      }
    }
    const toml::node* cams = root.get("camera");
    if (cams == nullptr) fail(0, "no [[camera]] keyframe");
    const toml::array* array = cams->as_array();
    if (array == nullptr || !array->is_array_of_tables())
      fail(line_of(*cams), "'camera' must be written as [[camera]] (an array of tables)");
    for (const toml::node& n : *array) path.keys.push_back(keyframe(*n.as_table(), fps, array->size() == 1));
    for (std::size_t i = 1; i < path.keys.size(); ++i)
      if (path.keys[i].frame <= path.keys[i - 1].frame)
        fail(path.keys[i].line, "keyframe at frame " + std::to_string(path.keys[i].frame) +
                                    " does not come after the previous one (frame " +
                                    std::to_string(path.keys[i - 1].frame) + ", line " +
                                    std::to_string(path.keys[i - 1].line) + ")");
    return path;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const { throw core::InputError(file_, line, what); }

  double number(const toml::node& n, const std::string& key) const {
    if (!n.is_number()) fail(line_of(n), "'" + key + "' must be a number");
    const double v = n.value<double>().value_or(0.0);
    if (!std::isfinite(v)) fail(line_of(n), "'" + key + "' must be finite");
    return v;
  }
  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) fail(line_of(n), "'" + key + "' must be a string");
    return n.value<std::string>().value_or("");
  }
  Vec3 vec3(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 3) fail(line_of(n), "'" + key + "' must be an array of 3 numbers [x, y, z]");
    return {number((*a)[0], key), number((*a)[1], key), number((*a)[2], key)};
  }

  CameraKeyframe keyframe(const toml::table& t, double fps, bool only) const {
    CameraKeyframe k;
    k.line = line_of(t);
    bool has_eye = false, has_look = false, has_frame = false;
    for (auto&& [key, node] : t) {
      const std::string name(key.str());
      if (name == "name") {
        k.camera.name = string(node, name);
      } else if (name == "eye") {
        k.camera.eye = vec3(node, name);
        has_eye = true;
      } else if (name == "look_at") {
        k.camera.look_at = vec3(node, name);
        has_look = true;
      } else if (name == "up") {
        k.camera.up = vec3(node, name);
      } else if (name == "fov_deg") {
        k.camera.fov_deg = number(node, name);
      } else if (name == "frame") {
        if (has_frame) fail(line_of(node), "give either 'frame' or 'time', not both");
        if (!node.is_integer()) fail(line_of(node), "'frame' must be an integer");
        const long long f = node.value<long long>().value_or(-1);
        if (f < 0 || f > INT_MAX / 2) fail(line_of(node), "'frame' must be >= 0, got " + std::to_string(f));
        k.frame = static_cast<int>(f);
        has_frame = true;
      } else if (name == "time") {
        if (has_frame) fail(line_of(node), "give either 'frame' or 'time', not both");
        const double s = number(node, name);
        if (s < 0) fail(line_of(node), "'time' must be >= 0, got " + core::format_g(s, 6));
        if (!(fps > 0)) fail(line_of(node), "'time' needs 'fps' at the top of the file");
        const double f = std::round(s * fps);
        if (f > INT_MAX / 2) fail(line_of(node), "'time' is too far (" + core::format_g(f, 6) + " frames)");
        k.frame = static_cast<int>(f);
        has_frame = true;
      } else {
        fail(static_cast<int>(key.source().begin.line),
             "unknown key '" + name + "' in [[camera]] (expected name, eye, look_at, up, fov_deg, frame, time)");
      }
    }
    if (!has_eye) fail(k.line, "[[camera]] needs 'eye'");
    if (!has_look) fail(k.line, "[[camera]] needs 'look_at'");
    if (!has_frame && !only) fail(k.line, "[[camera]] needs 'frame' or 'time' (the path has several keyframes)");
    try {
      check_camera(k.camera);
    } catch (const std::runtime_error& e) {
      fail(k.line, e.what());
    }
    return k;
  }

  std::string file_;
};

Vec3 lerp(const Vec3& a, const Vec3& b, double t) { return a * (1 - t) + b * t; }

// Uniform Catmull-Rom between p1 and p2 at t in [0, 1].
Vec3 catmull_rom(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return (p1 * 2 + (p2 - p0) * t + (p0 * 2 - p1 * 5 + p2 * 4 - p3) * t2 + (p1 * 3 - p0 - p2 * 3 + p3) * t3) * 0.5;
}
double catmull_rom(double p0, double p1, double p2, double p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * (2 * p1 + (p2 - p0) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (3 * p1 - p0 - 3 * p2 + p3) * t3);
}

}  // namespace

CameraPath parse_camera_path(const std::string& text, const std::string& file) {
  return PathReader(file).read(text);
}

CameraPath read_camera_path(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path.string(), 0, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_camera_path(text.str(), path.string());
}

meshing::Camera camera_at(const CameraPath& path, int frame) {
  if (path.keys.empty()) throw std::runtime_error("camera_at: the camera path has no keyframes");
  const auto& keys = path.keys;
  const std::string base = keys.front().camera.name.empty() ? "path" : keys.front().camera.name;
  meshing::Camera c;
  if (frame <= keys.front().frame) {
    c = keys.front().camera;
  } else if (frame >= keys.back().frame) {
    c = keys.back().camera;
  } else {
    std::size_t i = 0;
    while (keys[i + 1].frame <= frame) ++i;  // keys[i].frame <= frame < keys[i+1].frame
    const double t = static_cast<double>(frame - keys[i].frame) / (keys[i + 1].frame - keys[i].frame);
    const auto& a = keys[i].camera;
    const auto& b = keys[i + 1].camera;
    if (path.interpolation == PathInterpolation::linear) {
      c.eye = lerp(a.eye, b.eye, t);
      c.look_at = lerp(a.look_at, b.look_at, t);
      c.up = lerp(a.up, b.up, t);
      c.fov_deg = a.fov_deg * (1 - t) + b.fov_deg * t;
    } else {
      const auto& p = keys[i > 0 ? i - 1 : 0].camera;
      const auto& n = keys[std::min(i + 2, keys.size() - 1)].camera;
      c.eye = catmull_rom(p.eye, a.eye, b.eye, n.eye, t);
      c.look_at = catmull_rom(p.look_at, a.look_at, b.look_at, n.look_at, t);
      c.up = catmull_rom(p.up, a.up, b.up, n.up, t);
      c.fov_deg = catmull_rom(p.fov_deg, a.fov_deg, b.fov_deg, n.fov_deg, t);
    }
  }
  c.name = base + " frame " + std::to_string(frame);
  return c;
}

std::filesystem::path frame_file(const std::filesystem::path& pattern, int frame) {
  const std::string name = pattern.filename().string();
  const std::size_t first = name.find('#');
  std::string out;
  if (first != std::string::npos) {
    std::size_t last = first;
    while (last < name.size() && name[last] == '#') ++last;
    std::string digits = std::to_string(frame);
    if (digits.size() < last - first) digits.insert(0, last - first - digits.size(), '0');
    out = name.substr(0, first) + digits + name.substr(last);
  } else {
    std::string digits = std::to_string(frame);
    if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
    out = pattern.stem().string() + "_" + digits + pattern.extension().string();
  }
  return pattern.parent_path() / out;
}

void write_camera_file(const meshing::Camera& camera, const std::filesystem::path& path) {
  auto v = [](const Vec3& p) {
    return "[" + core::format_exact(p.x) + ", " + core::format_exact(p.y) + ", " + core::format_exact(p.z) + "]";
  };
  std::string name;
  for (char ch : camera.name) {
    if (ch == '"' || ch == '\\') name += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) name += ch;
  }
  const std::string text = "# camera saved by radiosity-view (a [[camera]] of a scene, or a one-frame path)\n"
                           "[[camera]]\nname = \"" + name + "\"\neye = " + v(camera.eye) +
                           "\nlook_at = " + v(camera.look_at) + "\nup = " + v(camera.up) +
                           "\nfov_deg = " + core::format_exact(camera.fov_deg) + "\n";
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": cannot write the camera file");
  });
}

}  // namespace rad::io
