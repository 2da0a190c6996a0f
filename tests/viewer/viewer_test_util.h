#pragma once
// Hand-built inputs for the viewer tests: no meshing or solver code runs.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>
#include <string>

#include <unistd.h>

#include "rad/viewer/baked_solution.h"

namespace rad::viewer::test {

constexpr double kPi = 3.14159265358979323846;

/// A fresh folder removed again at the end of the test.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("rad_viewer_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  /// Names of the entries in the folder, sorted.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

/// A square [-h,h]^2 in the z = 0 plane as one cell, CCW seen from +z, with the given
/// per-point radiosity function of (x, y) and a uniform cell radiosity.
template <class PointB>
BakedSolution square_solution(double h, PointB point_b, Rgb cell_b) {
  BakedSolution s;
  s.points = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  s.cells = {{0, 1, 2, 3}};
  for (const Vec3& p : s.points) s.point_radiosity.push_back(point_b(p.x, p.y));
  s.cell_radiosity = {cell_b};
  s.cell_reflectance = {{0.5, 0.5, 0.5}};
  s.cell_emission = {{0, 0, 0}};
  s.cell_surface = {0};
  s.surface_names = {"square"};
  return s;
}

inline bool has_display() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

}  // namespace rad::viewer::test
