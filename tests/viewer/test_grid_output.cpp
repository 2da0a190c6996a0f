// Calculation-grid outputs (io/grid_output.h): the CSV read back value for value with its
// statistics block, the file names, and the false-colour PNG read back with OpenImageIO:
// one block per point in the right orientation and the legend beside it.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rad/core/photometry.h"
#include "rad/io/grid_output.h"

namespace {

namespace fs = std::filesystem;
using rad::meshing::Rgb;
using rad::meshing::Vec3;

// A 4 x 3 floor grid (u = x, v = z, normal up) with a distinct value at every point.
struct Fixture {
  rad::meshing::CalculationGrid grid =
      rad::meshing::make_rectangle_grid("desk", {0, 0.75, 0}, {4, 0, 0}, {0, 0, 3}, 1.0, {0, 1, 0});
  rad::solver::GridResult result;
  Fixture() {
    std::vector<double> lux;
    for (size_t i = 0; i < grid.positions.size(); ++i) {
      rad::solver::GridPointValue v;
      v.direct = Rgb{1.0 + i, 0.5 + i, 0.25 * i};
      v.indirect = Rgb{0.1 * i, 0.2, 0.3};
      v.total = v.direct + v.indirect;
      v.illuminance_lx = rad::core::photometric(v.total);
      lux.push_back(v.illuminance_lx);
      result.values.push_back(v);
    }
    result.statistics = rad::solver::grid_statistics(lux);
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

TEST(GridOutput, FileNamesBesideTheOutput) {
  EXPECT_EQ(rad::io::grid_output_path("out/room.vtp", "desk", ".csv"), fs::path("out/room.grid-desk.csv"));
  EXPECT_EQ(rad::io::grid_output_path("room", "a-1", ".png"), fs::path("room.grid-a-1.png"));
}

TEST(GridOutput, CsvReadsBack) {
  Fixture f;
  const fs::path dir = fs::temp_directory_path() / ("rad_grid_csv_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "x.grid-desk.csv";
  rad::io::write_grid_csv(p, f.grid, f.result, "m");
  std::ifstream in(p);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = split(line);
  ASSERT_EQ(header.size(), 16u);
  EXPECT_EQ(header[0], "x");
  EXPECT_EQ(header[6], "E_direct_r");
  EXPECT_EQ(header[9], "E_indirect_r");
  EXPECT_EQ(header[12], "E_total_r");
  EXPECT_EQ(header[15], "illuminance_lx");
  size_t row = 0;
  std::map<std::string, double> stats;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const std::vector<std::string> kv = split(line.substr(2));
      if (kv.size() == 2 && kv[0] != "grid") stats[kv[0]] = std::stod(kv[1]);
      continue;
    }
    const std::vector<std::string> v = split(line);
    ASSERT_EQ(v.size(), 16u) << line;
    ASSERT_LT(row, f.grid.positions.size());
    const auto& pv = f.result.values[row];
    // 10 significant digits are written: 1e-9 relative reads them back.
    auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-9 * std::max(1.0, std::abs(b))); };
    near(std::stod(v[0]), f.grid.positions[row].x);
    near(std::stod(v[2]), f.grid.positions[row].z);
    near(std::stod(v[4]), 1.0);
    near(std::stod(v[6]), pv.direct.r);
    near(std::stod(v[10]), pv.indirect.g);
    near(std::stod(v[14]), pv.total.b);
    near(std::stod(v[15]), pv.illuminance_lx);
    ++row;
  }
  EXPECT_EQ(row, 12u);
  EXPECT_EQ(stats["points"], 12);
  EXPECT_NEAR(stats["Emin_lx"], f.result.statistics.min_lx, 1e-9 * f.result.statistics.min_lx);
  EXPECT_NEAR(stats["Eavg_lx"], f.result.statistics.avg_lx, 1e-9 * f.result.statistics.avg_lx);
  EXPECT_NEAR(stats["Emax_lx"], f.result.statistics.max_lx, 1e-9 * f.result.statistics.max_lx);
  EXPECT_NEAR(stats["U0"], f.result.statistics.u0, 1e-9);
  EXPECT_NEAR(stats["Emin_over_Emax"], f.result.statistics.min_over_max, 1e-9);
  fs::remove_all(dir);
}

TEST(GridOutput, PngHasOneBlockPerPointAndTheLegend) {
  Fixture f;
  const fs::path dir = fs::temp_directory_path() / ("rad_grid_png_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "x.grid-desk.png";
  rad::io::write_grid_png(p, f.grid, f.result);
  auto in = OIIO::ImageInput::open(p.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  const OIIO::ImageSpec spec = in->spec();
  std::vector<unsigned char> px(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
  in->close();
  ASSERT_EQ(spec.nchannels, 3);
  // 3 rows: blocks of ceil(400 / 3) = 134 px, so the map is 536 x 402 and the legend
  // panel adds at least 150 px on the right.
  const int block = 134, map_w = 4 * block;
  EXPECT_EQ(spec.height, 3 * block);
  EXPECT_GE(spec.width, map_w + 150);
  auto pixel = [&](int x, int y) {
    const unsigned char* q = &px[(static_cast<size_t>(y) * spec.width + x) * 3];
    return rad::io::Colour8{q[0], q[1], q[2]};
  };
  const rad::io::FalseColourScale scale = rad::io::grid_scale(f.result);
  // Seen from above (+y) with x to the right, +z points down the picture: row 0 (least z)
  // is at the top.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(pixel(c * block + block / 2, r * block + block / 2),
                rad::io::false_colour(f.result.values[static_cast<size_t>(r) * 4 + c].illuminance_lx, scale))
          << r << " " << c;
  // The legend: its colour bar shows the top and bottom bands' colours, and there is text
  // (dark pixels) in the panel.
  bool top = false, bottom = false;
  int dark = 0;
  const rad::io::Colour8 top_colour = rad::io::false_colour(scale.max, scale);
  const rad::io::Colour8 bottom_colour = rad::io::false_colour(scale.min, scale);
  for (int y = 0; y < spec.height; ++y)
    for (int x = map_w; x < spec.width; ++x) {
      const rad::io::Colour8 c = pixel(x, y);
      top = top || c == top_colour;
      bottom = bottom || c == bottom_colour;
      dark += c[0] < 60 && c[1] < 60 && c[2] < 60;
    }
  EXPECT_TRUE(top);
  EXPECT_TRUE(bottom);
  EXPECT_GT(dark, 50);
  // A point-file grid has no picture.
  rad::meshing::CalculationGrid list;
  list.name = "p";
  list.positions = {{0, 0, 0}};
  list.normals = {{0, 1, 0}};
  rad::solver::GridResult one;
  one.values.resize(1);
  EXPECT_THROW(rad::io::grid_picture(list, one), std::invalid_argument);
  fs::remove_all(dir);
}

}  // namespace
