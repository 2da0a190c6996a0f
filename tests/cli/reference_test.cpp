// End-to-end: `radiosity reference` on the bundled Cornell box and on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {

using rad::test::run_radiosity;
using rad::test::slurp;

const std::string kCornell = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

// Rows of a CSV without quoted fields, keyed by the first column.
std::map<std::string, std::vector<std::string>> rows_by_name(const std::string& text, std::string* header) {
  std::map<std::string, std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (header) *header = line;
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    rows[f.at(0)] = f;
  }
  return rows;
}

class ReferenceCli : public rad::test::TempDirTest {};

TEST_F(ReferenceCli, CornellSurfacesAgreeBetweenSeeds) {
  const fs::path a = dir_ / "a.csv", b = dir_ / "b.csv";
  auto r = run_radiosity(dir_, "reference '" + kCornell + "' --surfaces '" + a.string() + "' --rel-error 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("reference summary"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped: rel-error"), std::string::npos) << r.out;
  r = run_radiosity(dir_, "reference '" + kCornell + "' --surfaces '" + b.string() + "' --rel-error 0.02 --seed 2 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string header;
  const auto ra = rows_by_name(slurp(a), &header);
  const auto rb = rows_by_name(slurp(b), nullptr);
  EXPECT_EQ(header, "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,se_r,se_g,se_b");
  ASSERT_EQ(ra.size(), 20u);
  ASSERT_EQ(rb.size(), 20u);
  for (const auto& [name, f] : ra) {
    ASSERT_EQ(f.size(), 14u) << name;
    const auto& g = rb.at(name);
    double sum = 0, se2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double ba = std::stod(f[8 + c]), bb = std::stod(g[8 + c]);
      const double sa = std::stod(f[11 + c]), sb = std::stod(g[11 + c]);
      // Two seeds: independent estimates of the same mean.
      EXPECT_LE(std::abs(ba - bb), 3 * std::hypot(sa, sb)) << name << " channel " << c;
      sum += ba;
      se2 += sa * sa;
    }
    EXPECT_GT(sum, 0) << name;
    // The rule is on r+g+b: its relative standard error at most the target. The
    // channels' errors are correlated (one path carries all three), so the sum's error
    // is at most the channels' errors added, at least their root sum of squares.
    EXPECT_LE(std::sqrt(se2) / sum, 0.02 * 1.001) << name;
  }
  // The lamp's own radiosity: its exitance E (pi Ke) plus what it reflects.
  const auto& light = ra.at("light");
  EXPECT_NEAR(std::stod(light[5]), 65.12095257, 1e-6);
  EXPECT_GT(std::stod(light[8]), std::stod(light[5]));
}

TEST_F(ReferenceCli, PointsAndImage) {
  const fs::path pts = dir_ / "pts.csv", vals = dir_ / "vals.csv", img = dir_ / "ref.exr";
  {
    std::ofstream o(pts);
    o << "x,y,z,nx,ny,nz\n"
      << "# floor centre, facing up\n"
      << "278, 0, 279.6, 0, 1, 0\n"
      << "\n"
      << "278, 300, 279.6, 0, 2, 0\n";  // in mid-air: irradiance only (normal not unit)
  }
  const auto r = run_radiosity(dir_, "reference '" + kCornell + "' --points '" + pts.string() + "' --out '" +
                                          vals.string() + "' --image '" + img.string() +
                                          "' --width 24 --height 16 --samples 64");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(slurp(vals));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,z,nx,ny,nz,surface,H_r,H_g,H_b,se_H_r,se_H_g,se_H_b,B_r,B_g,B_b,se_B_r,se_B_g,se_B_b,samples");
  std::getline(in, line);
  auto f = split(line, ',');
  ASSERT_EQ(f.size(), 20u) << line;
  EXPECT_EQ(f[6], "floor");
  // B = rho H on the (non-emitting) floor.
  EXPECT_NEAR(std::stod(f[13]), 0.738486 * std::stod(f[7]), 1e-6 * std::stod(f[13]));
  EXPECT_EQ(f[19], "64");
  std::getline(in, line);
  f = split(line, ',');
  ASSERT_EQ(f.size(), 20u) << line;
  EXPECT_EQ(f[6], "");
  EXPECT_GT(std::stod(f[7]), 0);
  EXPECT_EQ(f[13], "");  // no surface: no radiosity
  EXPECT_GT(fs::file_size(img), 24u * 16u * 3u);
  EXPECT_NE(r.out.find("image 24x16 from camera 'front', 64 paths per pixel"), std::string::npos) << r.out;
}

TEST_F(ReferenceCli, BadInputExitsTwoNamingTheProblemAndWritesNothing) {
  const fs::path out = dir_ / "ref.csv", img = dir_ / "ref.exr", vals = dir_ / "vals.csv";
  auto expect_bad = [&](const std::string& args, const std::string& message) {
    const auto r = run_radiosity(dir_, "reference '" + kCornell + "' " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_FALSE(fs::exists(img)) << args;
    EXPECT_FALSE(fs::exists(vals)) << args;
  };
  const std::string both = "--surfaces '" + out.string() + "' --image '" + img.string() + "' ";
  expect_bad(both + "--camera nowhere --samples 4", "no camera named 'nowhere'");
  expect_bad(both + "--samples 0", "--samples");
  expect_bad(both + "--samples -3", "--samples");
  expect_bad(both + "--samples 2.5", "--samples");
  expect_bad(both + "--samples lots", "--samples");
  expect_bad(both + "--rel-error nan", "--rel-error");
  expect_bad(both + "--rel-error 0", "--rel-error");
  expect_bad(both + "--max-seconds -1", "--max-seconds");
  expect_bad("--image '" + (dir_ / "ref.png").string() + "' --samples 4", ".exr");
  expect_bad("--samples 4", "nothing to compute");
  expect_bad("--points '" + (dir_ / "missing.csv").string() + "' --out '" + vals.string() + "' --samples 4",
             "missing.csv: not found");
  const fs::path bad = dir_ / "bad.csv";
  auto points_file = [&](const std::string& text) {
    std::ofstream o(bad);
    o << text;
  };
  const std::string pts = "--points '" + bad.string() + "' --out '" + vals.string() + "' --surfaces '" +
                          out.string() + "' --samples 4";
  points_file("x,y,z,nx,ny,nz\n1,2,3,0,1,0\n1,2,3,0,1\n");
  expect_bad(pts, "bad.csv:3: expected 6 comma-separated numbers");
  points_file("1,2,3,0,1,0\n1,2,3,nan,1,0\n");
  expect_bad(pts, "bad.csv:2: nx = 'nan' is not a finite number");
  points_file("1,2,3,0,1,0\n\n1,2,3,0,0,0\n");
  expect_bad(pts, "bad.csv:3: the normal (nx,ny,nz) must be non-zero");
  points_file("1,2,3,0,inf,0\n");
  expect_bad(pts, "bad.csv:1: ny = 'inf' is not a finite number");
  points_file("# nothing\n");
  expect_bad(pts, "bad.csv: no points");
  // A bad scene file is reported as bake reports it.
  const auto r = run_radiosity(dir_, "reference '" + (dir_ / "nope.toml").string() + "' --surfaces '" +
                                          out.string() + "' --samples 4");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ReferenceCli, TimeLimitStopsAndWritesWhatItHas) {
  const fs::path out = dir_ / "ref.csv";
  const auto r = run_radiosity(dir_, "reference '" + kCornell + "' --surfaces '" + out.string() +
                                         "' --rel-error 0.0001 --max-seconds 2 --threads 1");
  ASSERT_EQ(r.exit_code, 1) << r.err;  // stopped before its --rel-error: "stopped early"
  EXPECT_NE(r.out.find("stopped: time limit"), std::string::npos) << r.out;
  std::string header;
  const auto rows = rows_by_name(slurp(out), &header);
  ASSERT_EQ(rows.size(), 20u);
  for (const auto& [name, f] : rows) {
    EXPECT_GT(std::stod(f[8]) + std::stod(f[9]) + std::stod(f[10]), 0) << name;
    EXPECT_GT(std::stod(f[11]), 0) << name;  // a standard error, far above 1e-4 of the mean
  }
}

TEST_F(ReferenceCli, AnExistingOutputIsKeptWhenTheRunFails) {
  const fs::path out = dir_ / "ref.csv";
  {
    std::ofstream o(out);
    o << "previous\n";
  }
  const auto r = run_radiosity(dir_, "reference '" + kCornell + "' --surfaces '" + out.string() +
                                          "' --image '" + (dir_ / "x.exr").string() + "' --camera nowhere");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(slurp(out), "previous\n");
}

}  // namespace
