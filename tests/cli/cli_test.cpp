// End-to-end tests: the `radiosity` binary as a user runs it.
#include <gtest/gtest.h>

#include "cli_support.h"

#include <OpenImageIO/imageio.h>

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

using rad::test::CliResult;
using rad::test::slurp;
using Result = CliResult;

class Cli : public rad::test::TempDirTest {
 protected:
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  // Files in the test folder other than the inputs the test wrote.
  std::vector<std::string> files_except(const std::vector<std::string>& inputs) {
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (std::find(inputs.begin(), inputs.end(), n) == inputs.end()) left.push_back(n);
    }
    return left;
  }

};

const std::string kMtl =
    "newmtl white\nKd 0.5 0.5 0.5\n"
    "newmtl lamp\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

// A 1 x 1 floor lit by a lamp square 1 above it, facing down: small and quick to bake.
const std::string kTwoSquares =
    "mtllib s.mtl\n"
    "o floor\nusemtl white\n"
    "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\n"
    "f 1 4 3 2\n"
    "o lamp\nusemtl lamp\n"
    "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
    "f 5 6 7 8\n";

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p, std::vector<std::string>* header) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(in, line)) return rows;
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  if (header) *header = cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string c;
    std::map<std::string, std::string> row;
    for (const auto& name : cols) {
      std::getline(ss, c, ',');
      row[name] = c;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_F(Cli, HelpListsSubcommands) {
  Result r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* sub : {"bake", "render", "export", "view"}) EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  const std::vector<std::pair<std::string, std::string>> flag_of = {
      {"bake", "--patch-size"}, {"render", "--camera"}, {"export", "--exposure"}, {"view", "--camera"}};
  for (const auto& [sub, flag] : flag_of) {
    Result s = run(sub + " --help");
    EXPECT_EQ(s.exit_code, 0) << sub;
    EXPECT_NE(s.out.find(flag), std::string::npos) << sub << ": " << s.out;
  }
}

TEST_F(Cli, BakeTwoSquaresSummaryAndSurfaceReport) {
  write("s.mtl", kMtl);
  const fs::path obj = write("s.obj", kTwoSquares);
  Result r = run("bake '" + obj.string() + "' -o '" + (dir_ / "s.vtp").string() + "' --surfaces '" +
                 (dir_ / "s.csv").string() + "' --patch-size 0.25 --element-size 0.125 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* field : {"input polygons", "patches", "elements", "rays cast", "form-factor time", "solve time",
                            "iterations", "unshot fraction", "residual"}) {
    EXPECT_NE(r.out.find(field), std::string::npos) << field << "\n" << r.out;
  }
  EXPECT_TRUE(fs::exists(dir_ / "s.vtp"));
  std::vector<std::string> header;
  auto rows = read_csv(dir_ / "s.csv", &header);
  // The original columns first, by name (the bench reads them), then irradiance and the
  // photometric values (docs/conventions.md, "Photometry").
  const std::vector<std::string> expected = {"surface", "area", "rho_r", "rho_g", "rho_b", "E_r",
                                             "E_g",     "E_b",  "B_r",   "B_g",   "B_b",
                                             "H_r",     "H_g",  "H_b",   "illuminance_lx",
                                             "luminous_exitance_lm_m2", "luminance_cd_m2"};
  EXPECT_EQ(header, expected);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["surface"], "floor");
  EXPECT_EQ(rows[1]["surface"], "lamp");
  EXPECT_NEAR(std::stod(rows[0]["area"]), 1.0, 1e-12);
  EXPECT_NEAR(std::stod(rows[1]["E_r"]), M_PI, 1e-9);  // Ke is radiance: E = pi * Ke
  // Floor: B = rho * E_lamp * F(floor -> lamp), F = 0.199825 (Howell C-11) plus the
  // lamp's own reflection of the floor (second order, rho^2 F^2 ~ 1%). Meshing error
  // at 8x8 elements is well under 1%; allow 3% for the second-order term's bound.
  const double b_floor = std::stod(rows[0]["B_r"]);
  const double first_order = 0.5 * M_PI * 0.199825;
  EXPECT_GT(b_floor, first_order * 0.99);
  EXPECT_LT(b_floor, first_order * 1.03);
}

TEST_F(Cli, CornellBoxEndToEnd) {
  const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";
  const fs::path vtp = dir_ / "cb.vtp", csv = dir_ / "cb.csv", png = dir_ / "cb.png", exr = dir_ / "cb.exr",
                 ply = dir_ / "cb.ply";
  // Coarser than the defaults so that the sanitizer build stays quick; the defaults are
  // exercised by the README's first command.
  Result r = run("bake '" + scene + "' -o '" + vtp.string() + "' --surfaces '" + csv.string() +
                 "' --patch-size 140 --element-size 70 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  auto rows = read_csv(csv, nullptr);
  ASSERT_EQ(rows.size(), 20u);  // the OBJ's o-groups
  std::map<std::string, std::map<std::string, std::string>> by_name;
  double total_area = 0;
  for (auto& row : rows) {
    by_name[row["surface"]] = row;
    total_area += std::stod(row["area"]);
    for (const char* c : {"B_r", "B_g", "B_b"}) {
      const double b = std::stod(row[c]);
      EXPECT_TRUE(std::isfinite(b)) << row["surface"];
      EXPECT_GT(b, 0) << row["surface"] << " " << c;  // every surface sees the lamp or a lit wall
    }
  }
  // Areas in m^2: floor 552.8..549.6 x 559.2 mm.
  EXPECT_NEAR(std::stod(by_name["floor"]["area"]), 0.5 * (0.5528 + 0.5496) * 0.5592, 1e-6);
  EXPECT_NEAR(std::stod(by_name["light"]["area"]), 0.130 * 0.105, 1e-9);
  // Colour bleeding and the light's own exitance.
  auto B = [&](const std::string& s, const char* c) { return std::stod(by_name[s][c]); };
  EXPECT_GT(B("light", "B_r"), B("light", "E_r"));
  EXPECT_GT(B("left_wall_red_t0", "B_r"), 3 * B("left_wall_red_t0", "B_g"));
  EXPECT_GT(B("right_wall_green", "B_g"), 2 * B("right_wall_green", "B_r"));
  EXPECT_GT(B("ceiling_0", "B_r"), 0.0);
  // The floor under the light is brighter than the ceiling beside it (direct light).
  EXPECT_GT(B("floor", "B_g"), B("ceiling_0", "B_g"));

  r = run("export '" + vtp.string() + "' -o '" + ply.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(ply).rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);

  r = run("render '" + vtp.string() + "' --camera front --width 128 --height 128 -o '" + png.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("render '" + vtp.string() + "' --camera front --width 128 --height 128 -o '" + exr.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  const auto& spec = in->spec();
  EXPECT_EQ(spec.width, 128);
  EXPECT_EQ(spec.height, 128);
  std::vector<unsigned char> px(size_t(spec.width) * spec.height * spec.nchannels);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
  double mean = 0;
  for (unsigned char v : px) mean += v;
  mean /= px.size();
  EXPECT_GT(mean, 20.0) << "PNG is (nearly) black";
  EXPECT_LT(mean, 250.0) << "PNG is blown out";
  in->close();

  // The EXR holds radiance L = B/pi: the middle of the back wall is a white surface.
  auto ein = OIIO::ImageInput::open(exr.string());
  ASSERT_TRUE(ein) << OIIO::geterror();
  std::vector<float> f(size_t(128) * 128 * 3);
  ASSERT_TRUE(ein->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, f.data()));
  const size_t centre = (64 * 128 + 64) * 3;
  const double back_wall_L = B("back_wall", "B_g") / M_PI;
  // The centre pixel lies on the back wall; its value is an interpolation of nearby
  // vertex radiosities, which varies over the wall by less than a factor 2 from its mean.
  EXPECT_GT(f[centre + 1], 0.5 * back_wall_L);
  EXPECT_LT(f[centre + 1], 2.0 * back_wall_L);
}

TEST_F(Cli, ExistingOutputIsKeptWhenTheBakeFails) {
  write("s.mtl", kMtl);
  const fs::path obj = write("bad.obj", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 zero 1\nf 1 2 3\n");
  const fs::path out = write("old.vtp", "previous solution");
  Result r = run("bake '" + obj.string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.obj:5"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out), "previous solution");
  EXPECT_EQ(files_except({"s.mtl", "bad.obj", "old.vtp"}), std::vector<std::string>{});
}

struct BadInput {
  const char* name;
  const char* obj;        // written as bad.obj
  const char* mtl_extra;  // appended to kMtl, written as s.mtl beside it
  const char* file;       // the file the message must name
  int line;               // and its line
  const char* expect;     // a substring of the message
};

// Keeps CTest's test names readable (gtest would print the struct's bytes).
void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

class CliBadInput : public Cli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInput, ClearErrorNoOutput) {
  const BadInput& p = GetParam();
  write("s.mtl", kMtl + p.mtl_extra);
  const fs::path obj = write("bad.obj", p.obj);
  Result r = run("bake '" + obj.string() + "' -o '" + (dir_ / "out.vtp").string() + "' --surfaces '" +
                 (dir_ / "out.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::string prefix = std::string(p.file) + ":" + std::to_string(p.line) + ":";
  EXPECT_NE(r.err.find(prefix), std::string::npos) << "expected " << prefix << " in: " << r.err;
  EXPECT_NE(r.err.find(p.expect), std::string::npos) << "expected '" << p.expect << "' in: " << r.err;
  EXPECT_EQ(files_except({"s.mtl", "bad.obj"}), std::vector<std::string>{});
}


INSTANTIATE_TEST_SUITE_P(
    Obj, CliBadInput,
    ::testing::Values(
        BadInput{"UnknownKeyword", "mtllib s.mtl\nusemtl white\nvertex 0 0 0\n", "", "bad.obj", 3, "unknown keyword"},
        BadInput{"MalformedNumber", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1e 0\nf 1 2 3\n", "",
                 "bad.obj", 5, "malformed"},
        BadInput{"NaNCoordinate", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv nan 0 0\nv 1 1 0\nf 1 2 3\n", "",
                 "bad.obj", 4, "NaN"},
        BadInput{"InfCoordinate", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv 1 inf 0\nv 1 1 0\nf 1 2 3\n", "",
                 "bad.obj", 4, "inf"},
        BadInput{"IndexOutOfRange", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n", "",
                 "bad.obj", 6, "out of range"},
        BadInput{"ReflectanceOne", "mtllib s.mtl\nusemtl white\n", "newmtl mirror\nKd 1.0 0.5 0.5\n", "s.mtl", 7,
                 "outside [0,1)"},
        BadInput{"NegativeEmission", "mtllib s.mtl\nusemtl white\n", "newmtl dark\nKd 0.5 0.5 0.5\nKe -1 0 0\n",
                 "s.mtl", 8, "negative"},
        BadInput{"UndefinedMaterial", "mtllib s.mtl\nusemtl nosuch\nv 0 0 0\n", "", "bad.obj", 2, "nosuch"},
        BadInput{"TwoVertexFace", "mtllib s.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nf 1 2\n", "", "bad.obj", 5,
                 "2 vertices"},
        BadInput{"MissingMtl", "mtllib other.mtl\n", "", "bad.obj", 1, "other.mtl"}),
    [](const ::testing::TestParamInfo<BadInput>& i) { return std::string(i.param.name); });

TEST_F(Cli, MissingSceneFile) {
  Result r = run("bake '" + (dir_ / "nope.obj").string() + "' -o '" + (dir_ / "o.vtp").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o.vtp"));
}

TEST_F(Cli, DegenerateFaceIsDroppedWithAWarning) {
  write("s.mtl", kMtl);
  const fs::path obj = write("s.obj", std::string(kTwoSquares) + "o sliver\nusemtl white\nv 0 0.5 0\nv 1 0.5 0\nv 2 0.5 0\nf 9 10 11\n");
  Result r = run("bake '" + obj.string() + "' -o '" + (dir_ / "s.vtp").string() + "' --surfaces '" +
                 (dir_ / "s.csv").string() + "' --patch-size 0.5 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("s.obj:21"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("degenerate"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("input polygons    2"), r.out.find("input polygons")) << r.out;
}

TEST_F(Cli, RenderRejectsUnknownFormatAndMissingSolution) {
  Result r = run("render '" + (dir_ / "none.vtp").string() + "' -o '" + (dir_ / "x.png").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.vtp"), std::string::npos) << r.err;
  r = run("render '" + (dir_ / "none.vtp").string() + "' -o '" + (dir_ / "x.bmp").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unsupported image format"), std::string::npos) << r.err;
  EXPECT_EQ(files_except({}), std::vector<std::string>{});
}

TEST_F(Cli, MalformedNumbersInFlagsAreInputErrors) {
  write("s.mtl", kMtl);
  const fs::path obj = write("s.obj", kTwoSquares);
  Result r = run("bake '" + obj.string() + "' -o '" + (dir_ / "s.vtp").string() + "' --patch-size 0.5 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run("render '" + (dir_ / "s.vtp").string() + "' -o '" + (dir_ / "x.png").string() +
          "' --eye 1,2,x --look-at 0,0,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'1,2,x' is not three finite numbers"), std::string::npos) << r.err;
  const std::string scene = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml";
  r = run("bench '" + scene + "' --element-sizes 40,abc --out '" + (dir_ / "b").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'abc' is not a positive number"), std::string::npos) << r.err;
  // A visibility method that does not exist: named, exit 2, nothing written.
  r = run("bake '" + obj.string() + "' -o '" + (dir_ / "v.vtp").string() + "' --visibility fast -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--visibility"), std::string::npos) << r.err;
  EXPECT_EQ(files_except({"s.mtl", "s.obj", "s.vtp"}), std::vector<std::string>{});
}
