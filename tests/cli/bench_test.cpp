// Smoke test of `radiosity bench --quick`: it runs, writes its files, its numbers are finite,
// the error falls as the mesh is refined, and a rerun reuses the cached reference. Never
// timed: the figures themselves are recorded in docs/performance.md, not checked here.
#include <gtest/gtest.h>

#include "cli_support.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using rad::test::slurp;
using Result = rad::test::CliResult;
Result run(const fs::path& dir, const std::string& args) { return rad::test::run_radiosity(dir, args); }

// RFC 4180 fields of one CSV line (quoted fields may hold commas and doubled quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        f.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        f.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  const auto header = csv_fields(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = csv_fields(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

double number(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  if (it == row.end() || it->second.empty()) return std::nan("");
  return std::stod(it->second);
}

TEST(CliBench, QuickCornellBoxWritesFiniteResultsAndErrorFallsWithRefinement) {
  const fs::path dir = fs::temp_directory_path() / "rad_cli_bench_quick";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "bench";
  const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";

  const Result r = run(dir, "bench '" + scene + "' --quick --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("[1/"), std::string::npos) << "a progress line per run: " << r.err;

  // The default reference is the path tracer's.
  for (const char* f : {"results.csv", "results.md", "reference_path/settings.txt", "reference_path/samples.csv",
                        "reference_path/reference.txt"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_FALSE(fs::exists(out / "runs")) << "per-run solutions are temporary";
  const std::string md = slurp(out / "results.md");
  EXPECT_NE(md.find("| element"), std::string::npos) << md;
  // The plot (SVG) and the render metric (traced headless) need no display.
  EXPECT_EQ(md.find("render metric skipped"), std::string::npos) << md;
  ASSERT_TRUE(fs::exists(out / "speed_vs_error.svg"));
  const std::string svg = slurp(out / "speed_vs_error.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << svg.substr(0, 100);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "reference_path/image.f32"));
  EXPECT_TRUE(fs::exists(out / "reference_path/reference.exr"));
  EXPECT_NE(md.find("Reference: path-traced"), std::string::npos) << md;
  EXPECT_NE(md.find("noise floors"), std::string::npos) << md;

  const auto rows = read_csv(out / "results.csv");
  ASSERT_GE(rows.size(), 2u);
  double last_size = 1e300, last_point = 1e300, last_render = 1e300, first_surface = std::nan(""), last_surface = std::nan("");
  for (const auto& row : rows) {
    ASSERT_EQ(row.at("status"), "ok");
    EXPECT_GT(number(row, "elements"), 0);
    EXPECT_GT(number(row, "rays"), 0);
    EXPECT_TRUE(std::isfinite(number(row, "seconds_median")) && number(row, "seconds_median") > 0);
    EXPECT_TRUE(std::isfinite(number(row, "peak_MiB")));
    const double surface = number(row, "surface_error"), point = number(row, "point_error");
    EXPECT_TRUE(std::isfinite(surface) && surface >= 0) << surface;
    EXPECT_EQ(row.at("reference"), "path");
    // The worst surface bounds the area-weighted mean of the surfaces' relative errors.
    EXPECT_GE(number(row, "worst_surface_error"), 0.999 * surface);
    EXPECT_FALSE(row.at("worst_surface").empty());
    // The reference's noise floors: present, and below the errors they sit under at these
    // coarse sizes (so the figures are resolved).
    EXPECT_LT(number(row, "surface_noise"), surface);
    EXPECT_LT(number(row, "worst_surface_noise"), number(row, "worst_surface_error"));
    EXPECT_LT(number(row, "point_noise"), point);
    // Beside contacts (the floor under the blocks included): finite, above its floor.
    EXPECT_TRUE(std::isfinite(number(row, "contact_error")));
    EXPECT_LT(number(row, "contact_noise"), number(row, "contact_error"));
    EXPECT_TRUE(std::isfinite(point) && point >= 0) << point;
    {
      const double render = number(row, "render_error");
      EXPECT_TRUE(std::isfinite(render));
      EXPECT_LT(render, last_render) << "element size " << number(row, "element_size");
      last_render = render;
    }
    // Rows come coarse to fine: the resampled error must fall with every refinement.
    const double size = number(row, "element_size");
    EXPECT_LT(size, last_size);
    EXPECT_LT(point, last_point) << "element size " << size;
    last_size = size;
    last_point = point;
    if (std::isnan(first_surface)) first_surface = surface;
    last_surface = surface;
  }
  // The surface means are not checked for monotony: at these coarse sizes they are within
  // ~2% and move either way with the solver's quadrature (docs/performance.md, the room).
  EXPECT_LT(last_surface, 0.1);
  EXPECT_LT(first_surface, 0.1);

  // Same settings again, the bakes with another seed: the reference comes from the cache
  // (its own seed is fixed), the bakes' sample patterns change, and the table says so.
  const Result again = run(dir, "bench '" + scene + "' --quick --no-render --seed 7 --out '" + out.string() + "'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("reusing the reference"), std::string::npos) << again.err;
  EXPECT_NE(slurp(out / "results.md").find("Bakes with --seed 7"), std::string::npos);
  const auto seeded = read_csv(out / "results.csv");
  ASSERT_EQ(seeded.size(), rows.size());
  int moved = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(seeded[i].at("elements"), rows[i].at("elements"));
    moved += seeded[i].at("surface_error") != rows[i].at("surface_error");
  }
  EXPECT_GT(moved, 0) << "another seed, other rays: the errors move";
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(CliBench, SelfConvergenceReferenceStaysAnOption) {
  const fs::path dir = fs::temp_directory_path() / "rad_cli_bench_self";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "bench";
  const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";
  const Result r = run(dir, "bench '" + scene + "' --quick --no-render --reference self --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"reference/reference.vtp", "reference/settings.txt", "reference/samples.csv",
                        "reference/reference.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto rows = read_csv(out / "results.csv");
  ASSERT_GE(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("reference"), "self");
    EXPECT_TRUE(std::isfinite(number(row, "surface_error")));
    EXPECT_TRUE(std::isnan(number(row, "surface_noise")));  // a bake has no standard error
  }
  const Result bad = run(dir, "bench '" + scene + "' --quick --reference fine --out '" + out.string() + "'");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  for (const char* flags : {"--patch-sizes 40,x", "--patch-sizes 0", "--reference-rel-error 0",
                            "--reference-point-samples 0"}) {
    const Result b = run(dir, "bench '" + scene + "' --quick " + flags + " --out '" + out.string() + "'");
    EXPECT_EQ(b.exit_code, 2) << flags << "\n" << b.err;
  }
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace

// A malformed --seed: a clear error naming the flag, exit 2, no output folder.
TEST(CliBench, MalformedSeedIsRefusedBeforeAnyWork) {
  const fs::path dir = fs::temp_directory_path() / "rad_cli_bench_seed";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "bench";
  const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";
  const Result r = run(dir, "bench '" + scene + "' --quick --seed abc --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  if (!HasFailure()) fs::remove_all(dir);
}
