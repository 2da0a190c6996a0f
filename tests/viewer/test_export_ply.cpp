#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"
#include "viewer_test_util.h"

using namespace rad;
using namespace rad::viewer;
using rad::viewer::test::TempDir;

namespace {

float f32_at(const std::string& s, std::size_t at) {
  // The file is little endian; so is every machine this runs on, but don't assume it.
  std::uint32_t bits = 0;
  for (int i = 3; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
std::int32_t i32_at(const std::string& s, std::size_t at) {
  std::uint32_t bits = 0;
  for (int i = 3; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
  return static_cast<std::int32_t>(bits);
}

}  // namespace

TEST(ViewerPly, HeaderCountsAndValues) {
  TempDir dir;
  BakedSolution s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  s.cells = {{0, 1, 2, 3}, {1, 4, 2}};
  s.point_radiosity = {{1, 2, 3}, {0.5, 0.5, 0.5}, {0, 0, 0}, {10, 0, 0}, {3.25, 1, 0}};
  s.cell_radiosity = {{1, 1, 1}, {2, 2, 2}};
  s.cell_reflectance = s.cell_emission = {{0, 0, 0}, {0, 0, 0}};
  s.cell_surface = {0, 0};
  s.surface_names = {"a"};
  const double ev = 0.5;
  export_ply(s, dir / "out.ply", ev);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.ply"});

  const std::string file = test::slurp(dir / "out.ply");
  const std::string end = "end_header\n";
  const std::size_t body = file.find(end);
  ASSERT_NE(body, std::string::npos);
  std::istringstream header(file.substr(0, body));
  std::vector<std::string> lines;
  for (std::string l; std::getline(header, l);)
    if (l.rfind("comment", 0) != 0) lines.push_back(l);
  const std::vector<std::string> want = {"ply",
                                         "format binary_little_endian 1.0",
                                         "element vertex 5",
                                         "property float x",
                                         "property float y",
                                         "property float z",
                                         "property float radiosity_r",
                                         "property float radiosity_g",
                                         "property float radiosity_b",
                                         "property uchar red",
                                         "property uchar green",
                                         "property uchar blue",
                                         "element face 2",
                                         "property list uchar int vertex_indices"};
  EXPECT_EQ(lines, want);

  const std::size_t v0 = body + end.size();
  constexpr std::size_t kVertexBytes = 6 * 4 + 3;
  ASSERT_EQ(file.size(), v0 + 5 * kVertexBytes + (1 + 4 * 4) + (1 + 3 * 4));
  const double scale = solution_exposure_scale(s);
  for (std::size_t i = 0; i < 5; ++i) {
    const std::size_t at = v0 + i * kVertexBytes;
    EXPECT_EQ(f32_at(file, at + 0), static_cast<float>(s.points[i].x));
    EXPECT_EQ(f32_at(file, at + 4), static_cast<float>(s.points[i].y));
    EXPECT_EQ(f32_at(file, at + 12), static_cast<float>(s.point_radiosity[i].r));
    EXPECT_EQ(f32_at(file, at + 20), static_cast<float>(s.point_radiosity[i].b));
    const auto rgb = to_srgb8(s.point_radiosity[i] / test::kPi, scale, ev);
    EXPECT_EQ(static_cast<unsigned char>(file[at + 24]), rgb[0]) << i;
    EXPECT_EQ(static_cast<unsigned char>(file[at + 25]), rgb[1]) << i;
    EXPECT_EQ(static_cast<unsigned char>(file[at + 26]), rgb[2]) << i;
  }
  const std::size_t f0 = v0 + 5 * kVertexBytes;
  EXPECT_EQ(static_cast<unsigned char>(file[f0]), 4);
  EXPECT_EQ(i32_at(file, f0 + 1), 0);
  EXPECT_EQ(i32_at(file, f0 + 13), 3);
  EXPECT_EQ(static_cast<unsigned char>(file[f0 + 17]), 3);
  EXPECT_EQ(i32_at(file, f0 + 18), 1);
  EXPECT_EQ(i32_at(file, f0 + 22), 4);
  EXPECT_EQ(i32_at(file, f0 + 26), 2);
}

TEST(ViewerPly, BadInputLeavesNoFile) {
  TempDir dir;
  BakedSolution s;
  s.points = {{0, 0, 0}};
  s.point_radiosity = {{0, 0, 0}};
  s.cells = {{0, 0}};  // two vertices: not a face
  EXPECT_THROW(export_ply(s, dir / "x.ply", 0), std::runtime_error);
  EXPECT_THROW(export_ply(s, dir / "missing" / "x.ply", 0), std::runtime_error);
  EXPECT_TRUE(dir.entries().empty());
}
