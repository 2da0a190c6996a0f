// End-to-end: `radiosity viewfactors` on OBJ scenes whose view factors are known exactly.
#include <gtest/gtest.h>

#include "cli_support.h"

#include <sys/wait.h>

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

// Howell C-11 for opposed unit squares at distance 1.
constexpr double kC11 = 0.19982445;

using rad::test::slurp;

struct Matrix {
  std::vector<std::string> names;
  std::map<std::string, std::map<std::string, double>> F;
  std::map<std::string, double> area;
};

Matrix parse_csv(const std::string& text) {
  Matrix m;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream head(line);
  std::string cell;
  std::getline(head, cell, ',');
  EXPECT_EQ(cell, "surface");
  std::getline(head, cell, ',');
  EXPECT_EQ(cell, "area");
  while (std::getline(head, cell, ',')) m.names.push_back(cell);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string name;
    std::getline(row, name, ',');
    std::getline(row, cell, ',');
    m.area[name] = std::stod(cell);
    for (const auto& col : m.names) {
      std::getline(row, cell, ',');
      m.F[name][col] = std::stod(cell);
    }
  }
  return m;
}

class ViewFactors : public rad::test::TempDirTest {
 protected:
  // Exit code of `radiosity ARGS`; stdout and stderr together in *out.
  int run_vf(const std::string& args, std::string* out = nullptr) {
    const rad::test::CliResult r = run(args);
    if (out) *out = r.out + r.err;
    return r.exit_code;
  }
  // The inward-facing unit cube, one OBJ group per face, plus `extra` OBJ text.
  fs::path write_box(const std::string& extra) {
    std::ofstream(dir_ / "box.mtl") << "newmtl white\nKd 0.5 0.5 0.5\n";
    std::ofstream obj(dir_ / "box.obj");
    obj << "mtllib box.mtl\nusemtl white\n"
           "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
           "g floor\nf 1 2 3 4\n"
           "g ceiling\nf 5 8 7 6\n"
           "g wall_x0\nf 1 4 8 5\n"
           "g wall_x1\nf 2 6 7 3\n"
           "g wall_y0\nf 1 5 6 2\n"
           "g wall_y1\nf 4 3 7 8\n"
        << extra;
    return dir_ / "box.obj";
  }
};

// Closed box: every row sums to 1, opposite faces see each other by C-11. The default
// meshing is ~6 x 6 patches of 4 x 4 elements per face; the receiver quadrature is exact
// to ~1e-7 per element, float storage adds ~1e-7 per entry, so 1e-5 leaves 10x margin
// on both (measured ~1e-6). The hemicube: see the next test.
TEST_F(ViewFactors, ClosedBoxRowsSumToOneAndMatchHowell) {
  const fs::path scene = write_box("");
  std::string out;
  ASSERT_EQ(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() + "'", &out), 0)
      << out;
  const Matrix m = parse_csv(slurp(dir_ / "F.csv"));
  ASSERT_EQ(m.names.size(), 6u);
  for (const auto& i : m.names) {
    double sum = 0;
    for (const auto& j : m.names) {
      EXPECT_GE(m.F.at(i).at(j), 0.0);
      sum += m.F.at(i).at(j);
    }
    EXPECT_NEAR(sum, 1.0, 1e-5) << i;
    EXPECT_EQ(m.F.at(i).at(i), 0.0);
  }
  EXPECT_NEAR(m.F.at("floor").at("ceiling"), kC11, 1e-5);
  EXPECT_NEAR(m.F.at("wall_x0").at("wall_x1"), kC11, 1e-5);
  EXPECT_NEAR(m.F.at("floor").at("ceiling"), m.F.at("ceiling").at("floor"), 1e-6);  // equal areas
}

// The partly hidden box: a two-sided plate across the middle (z = 1/2, x in [0,1],
// y in [0,1/2]) between floor and ceiling. A floor-to-ceiling segment crosses z = 1/2 at
// its midpoint, which lies on the plate iff y1 + y2 < 1; the map y -> 1 - y on both ends
// swaps blocked and open pairs and keeps the kernel, so exactly half of C-11 is hidden:
// F(floor -> ceiling) = C-11 / 2. A centroid-to-centroid test gets each element pair
// all or nothing. Ray cast (16 stratified rays per pair): the visibility fraction's
// error averages over ~10^4 element pairs to ~1e-3 relative (measured 6e-4 at 10 x 10
// elements a face): bound 3e-3.
// Hemicube (resolution 64, 8 x 8 placements a face, set below): pixel aliasing plus the
// midpoint rule over the shooter, measured 1e-3; bound 1% (the hemicube bound).
TEST_F(ViewFactors, PartlyHiddenBoxHidesExactlyHalf) {
  const fs::path scene = write_box(
      "v 0 0 0.5\nv 1 0 0.5\nv 1 0.5 0.5\nv 0 0.5 0.5\n"
      "g plate_top\nf 9 10 11 12\n"
      "g plate_bottom\nf 9 12 11 10\n");
  for (const std::string method : {"raycast", "hemicube"}) {
    std::string out;
    // Hemicube: 8 x 8 placements per face (midpoint rule over the shooter: 2.4e-3 on C-11,
    // docs/performance.md) at resolution 64 (aliasing ~3e-3), to keep the test short.
    const std::string extra =
        method == "hemicube" ? " --form-factors hemicube --element-size 0.125 --hemicube-res 64"
                             : " --element-size 0.1 --visibility exact";
    ASSERT_EQ(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() + "'" + extra, &out), 0)
        << out;
    const Matrix m = parse_csv(slurp(dir_ / "F.csv"));
    ASSERT_EQ(m.names.size(), 8u);
    const double tol = method == "raycast" ? 3e-3 : 1e-2;
    std::printf("%s: F(floor -> ceiling) = %.6f (exact %.6f)\n", method.c_str(),
                m.F.at("floor").at("ceiling"), kC11 / 2);
    EXPECT_NEAR(m.F.at("floor").at("ceiling"), kC11 / 2, tol * kC11 / 2) << method;
    // Closed: rows sum to 1 (the plate's two sides see the two halves of the box). The
    // ray cast's partly hidden pairs are integrated exactly past the plate (--visibility
    // exact), so its rows are 1 to the quadrature (measured 1e-7; with 16 rays a
    // pair they were -2e-4 .. -4e-4); the hemicube's are 1 by construction up to float
    // sums (every pixel hits a front face).
    for (const auto& i : m.names) {
      double sum = 0;
      for (const auto& j : m.names) sum += m.F.at(i).at(j);
      EXPECT_NEAR(sum, 1.0, 1e-5) << method << " " << i;
    }
    // The area column: the box's faces are 1 x 1, the plate's sides 1 x 0.5.
    EXPECT_NEAR(m.area.at("floor"), 1.0, 1e-12);
    EXPECT_NEAR(m.area.at("plate_top"), 0.5, 1e-12);
    // The bottom of the plate faces the floor, its top the ceiling.
    EXPECT_GT(m.F.at("floor").at("plate_bottom"), 0.1);
    EXPECT_EQ(m.F.at("floor").at("plate_top"), 0.0);
  }
}

TEST_F(ViewFactors, BadMethodIsAnInputError) {
  const fs::path scene = write_box("");
  EXPECT_NE(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() +
                "' --form-factors radiance"),
            0);
  EXPECT_FALSE(fs::exists(dir_ / "F.csv"));
  // A visibility method that does not exist, or a negative thread count: exit 2, no file.
  for (const std::string bad : {" --visibility fast", " --threads -1", " --ff-tolerance 0"}) {
    std::string out;
    EXPECT_EQ(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() + "'" + bad, &out),
              2)
        << bad << ": " << out;
    EXPECT_FALSE(fs::exists(dir_ / "F.csv")) << bad;
  }
}

}  // namespace

namespace {

TEST_F(ViewFactors, EnclosureCorrectionWritesAClosedReciprocalMatrix) {
  const fs::path scene = write_box("");
  std::string out;
  ASSERT_EQ(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() +
                       "' --visibility-rays 4 --enclosure-correction -q",
                   &out),
            0)
      << out;
  EXPECT_NE(out.find("enclosure correction"), std::string::npos) << out;
  const Matrix m = parse_csv(slurp(dir_ / "F.csv"));
  for (const auto& i : m.names) {
    double sum = 0;
    for (const auto& j : m.names) {
      sum += m.F.at(i).at(j);
      // 9 significant digits in the file.
      EXPECT_NEAR(m.area.at(i) * m.F.at(i).at(j), m.area.at(j) * m.F.at(j).at(i), 1e-8);
    }
    EXPECT_NEAR(sum, 1.0, 1e-8) << i;
  }
}

}  // namespace

// viewfactors keeps every surface whole where other surfaces stand on it (a block on the
// floor): view factors are geometry, the visibility handles the contact, and a thermal
// user's F row and area are the whole surface's -- not cut and not reduced by the hidden
// foot the bake drops (docs/conventions.md, "Contacts and hidden parts").
TEST_F(ViewFactors, SurfacesStayWholeUnderABlock) {
  // A block 0.4 x 0.4 x 0.3 without a bottom, standing on the floor.
  const fs::path scene = write_box(
      "v 0.3 0.3 0\nv 0.7 0.3 0\nv 0.7 0.7 0\nv 0.3 0.7 0\nv 0.3 0.3 0.3\nv 0.7 0.3 0.3\nv 0.7 0.7 0.3\nv 0.3 0.7 0.3\n"
      "g block\nf 13 14 15 16\nf 9 10 14 13\nf 10 11 15 14\nf 11 12 16 15\nf 12 9 13 16\n");
  std::string out;
  ASSERT_EQ(run_vf("viewfactors '" + scene.string() + "' -o '" + (dir_ / "F.csv").string() + "'", &out), 0) << out;
  const Matrix m = parse_csv(slurp(dir_ / "F.csv"));
  EXPECT_NEAR(m.area.at("floor"), 1.0, 1e-12);
  EXPECT_EQ(out.find("hidden area"), std::string::npos) << out;
  // The floor's foot under the block sees nothing: its row sums to 1 - 0.16 (+- the rays).
  double sum = 0;
  for (const auto& j : m.names) sum += m.F.at("floor").at(j);
  EXPECT_NEAR(sum, 1.0 - 0.16, 2e-3);
}
