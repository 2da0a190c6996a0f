// `radiosity bake` with `[[grid]]` tables and `[scene] quantities = "photometric"`: the
// grid CSV and PNG beside the output, the direct part of a row against I cos / d^2 by hand,
// the statistics in the text summary, the JSON and the CSV's '#' block agreeing, and the
// photometric lines leading the summary.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;
using rad::test::CliResult;
using rad::test::slurp;

// A closed 2 m cube (Y up), every face inward, lit by a 50 W white point light.
const char* kCube =
    "mtllib cube.mtl\nusemtl grey\nv 0 0 0\nv 2 0 0\nv 2 0 2\nv 0 0 2\nv 0 2 0\nv 2 2 0\nv 2 2 2\nv 0 2 2\n"
    "g floor\nf 1 4 3 2\ng ceiling\nf 5 6 7 8\ng south\nf 1 2 6 5\ng north\nf 4 8 7 3\n"
    "g west\nf 1 5 8 4\ng east\nf 2 3 7 6\n";

const char* kScene =
    "[scene]\nquantities = \"photometric\"\n"
    "[[mesh]]\nfile = \"cube.obj\"\n"
    "[[light]]\nposition = [1.0, 1.8, 1.0]\npower_W = 50.0\n"
    "[meshing]\npatch_size = 0.5\nelement_size = 0.25\n"
    "[[grid]]\nname = \"desk\"\nsize = [2, 2]\nheight = 0.8\nspacing = 0.5\n"
    "[[grid]]\nname = \"floor\"\norigin = [0, 0, 0]\nu = [2, 0, 0]\nv = [0, 0, 2]\nspacing = 1\n";

class CliGrid : public rad::test::TempDirTest {
 protected:
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
};

struct GridCsv {
  std::vector<std::map<std::string, double>> rows;
  std::map<std::string, double> stats;
};

GridCsv read_grid_csv(const fs::path& p) {
  GridCsv out;
  std::stringstream in(slurp(p));
  std::string line;
  std::vector<std::string> cols;
  auto split = [](const std::string& s) {
    std::vector<std::string> f;
    std::stringstream ss(s);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    return f;
  };
  if (std::getline(in, line)) cols = split(line);
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      const auto kv = split(line.substr(2));
      if (kv.size() == 2 && kv[0] != "grid") out.stats[kv[0]] = std::stod(kv[1]);
      continue;
    }
    const auto f = split(line);
    std::map<std::string, double> row;
    for (size_t i = 0; i < cols.size() && i < f.size(); ++i) row[cols[i]] = std::stod(f[i]);
    out.rows.push_back(row);
  }
  return out;
}

TEST_F(CliGrid, BakeWritesGridFilesAndReportsThem) {
  write("cube.obj", kCube);
  write("cube.mtl", "newmtl grey\nKd 0.5 0.5 0.5\n");
  const fs::path scene = write("room.toml", kScene);
  const fs::path vtp = dir_ / "out" / "room.vtp";
  const CliResult r = run("bake '" + scene.string() + "' -o '" + vtp.string() + "' --surfaces '" +
                          (dir_ / "s.csv").string() + "' -q");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const fs::path csv = dir_ / "out" / "room.grid-desk.csv", png = dir_ / "out" / "room.grid-desk.png";
  const fs::path floor_csv = dir_ / "out" / "room.grid-floor.csv";
  ASSERT_TRUE(fs::exists(csv));
  EXPECT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 1000u);
  ASSERT_TRUE(fs::exists(floor_csv));

  const GridCsv desk = read_grid_csv(csv);
  ASSERT_EQ(desk.rows.size(), 16u);  // 4 x 4 cells of 0.5 m
  // Point 0 at the centre of the first cell, (0.25, 0.8, 0.25); the light at (1, 1.8, 1):
  // E_direct = 50 / (4 pi) x cos / d^2, d = (0.75, 1, 0.75), d^2 = 2.125, cos = 1 / sqrt(2.125).
  const auto& p0 = desk.rows[0];
  EXPECT_DOUBLE_EQ(p0.at("x"), 0.25);
  EXPECT_DOUBLE_EQ(p0.at("y"), 0.8);
  const double e0 = 50 / (4 * M_PI) / std::sqrt(2.125) / 2.125;
  EXPECT_NEAR(p0.at("E_direct_g"), e0, 1e-9 * e0);  // 10 digits written
  EXPECT_GT(p0.at("E_indirect_g"), 0.0);
  EXPECT_NEAR(p0.at("E_total_g"), p0.at("E_direct_g") + p0.at("E_indirect_g"), 1e-9 * p0.at("E_total_g"));
  // White light and grey walls: all channels equal, illuminance = 683 x E.
  EXPECT_NEAR(p0.at("illuminance_lx"), 683 * p0.at("E_total_r"), 1e-8 * p0.at("illuminance_lx"));
  double lo = 1e300, hi = 0, sum = 0;
  for (const auto& row : desk.rows) {
    lo = std::min(lo, row.at("illuminance_lx"));
    hi = std::max(hi, row.at("illuminance_lx"));
    sum += row.at("illuminance_lx");
  }
  EXPECT_NEAR(desk.stats.at("Emin_lx"), lo, 1e-8 * lo);
  EXPECT_NEAR(desk.stats.at("Emax_lx"), hi, 1e-8 * hi);
  EXPECT_NEAR(desk.stats.at("Eavg_lx"), sum / 16, 1e-8 * sum);
  EXPECT_NEAR(desk.stats.at("U0"), lo / (sum / 16), 1e-8);

  // The floor grid lies on the floor (y = 0): lit, not shadowed by the floor itself.
  const GridCsv floor = read_grid_csv(floor_csv);
  ASSERT_EQ(floor.rows.size(), 4u);
  // (0.5, 0, 0.5): d = (0.5, 1.8, 0.5), d^2 = 3.74.
  const double ef = 50 / (4 * M_PI) * (1.8 / std::sqrt(3.74)) / 3.74;
  EXPECT_NEAR(floor.rows[0].at("E_direct_r"), ef, 1e-9 * ef);

  // Text summary: photometric scene, so the photometric lines come first.
  const size_t q = r.out.find("quantities        photometric"), polys = r.out.find("input polygons");
  ASSERT_NE(q, std::string::npos) << r.out;
  EXPECT_LT(q, polys) << r.out;
  EXPECT_NE(r.out.find("luminous flux     lamps 34150 lm; on the surfaces: emitted"), std::string::npos)
      << r.out;  // 683 x 50 W
  EXPECT_NE(r.out.find("W summed over 3 channels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("grid desk         Emin"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(csv.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(png.string()), std::string::npos) << r.out;

  // The surfaces CSV keeps its columns and adds the photometric ones.
  std::stringstream s(slurp(dir_ / "s.csv"));
  std::string header;
  std::getline(s, header);
  EXPECT_EQ(header,
            "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,H_r,H_g,H_b,illuminance_lx,"
            "luminous_exitance_lm_m2,luminance_cd_m2");

  // JSON: the same statistics, the files, the quantity system, and the luminous flux:
  // a white light's lm = 683 x W per channel = 683 / 3 x the W summed over channels.
  const CliResult j = run("bake '" + scene.string() + "' -o '" + vtp.string() + "' -q --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["quantities"], "photometric");
  ASSERT_EQ(doc["grids"].size(), 2u);
  EXPECT_EQ(doc["grids"][0]["name"], "desk");
  EXPECT_EQ(doc["grids"][0]["csv"], csv.string());
  EXPECT_EQ(doc["grids"][0]["png"], png.string());
  EXPECT_EQ(doc["grids"][0]["points"], 16);
  EXPECT_NEAR(doc["grids"][0]["Emin_lx"].get<double>(), lo, 1e-8 * lo);
  EXPECT_NEAR(doc["grids"][0]["Eavg_lx"].get<double>(), sum / 16, 1e-8 * sum);
  EXPECT_NEAR(doc["luminous_flux_lm"]["lamps"].get<double>(), 683 * 50, 1e-9 * 683 * 50);
  const double emitted_w = doc["energy_W_summed_over_channels"]["emitted"].get<double>();
  EXPECT_NEAR(doc["luminous_flux_lm"]["emitted"].get<double>(), 683.0 / 3 * emitted_w, 1e-9 * 683 * emitted_w);
  // In a closed box nothing escapes: what is emitted is absorbed (to the solve's tolerance).
  EXPECT_NEAR(doc["luminous_flux_lm"]["absorbed"].get<double>(), doc["luminous_flux_lm"]["emitted"].get<double>(),
              0.01 * doc["luminous_flux_lm"]["emitted"].get<double>());
  EXPECT_NEAR(doc["surfaces"][0]["illuminance_lx"].get<double>(),
              683 * doc["surfaces"][0]["irradiance_W_m2"][1].get<double>(), 1e-6);
}

TEST_F(CliGrid, BadGridIsAnInputErrorWithItsLine) {
  write("cube.obj", kCube);
  write("cube.mtl", "newmtl grey\nKd 0.5 0.5 0.5\n");
  const fs::path scene =
      write("bad.toml", "[[mesh]]\nfile = \"cube.obj\"\n[[grid]]\nname = \"g\"\nsize = [2, 2]\nheight = 1\n"
                        "spacing = 0\n");
  const CliResult r = run("bake '" + scene.string() + "' -o '" + (dir_ / "x.vtp").string() + "' -q");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(scene.string() + ":7: 'spacing' must be > 0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.vtp"));
}

}  // namespace
