// The .toml scene file: every key, units, transforms, and errors with their lines.
#include <gtest/gtest.h>

#include "meshing_test_util.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;

using test::data_dir;
using test::expect_input_error;
using test::ScratchDir;

const char* kBoxObj =
    "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0 1 0\nv 1 1 0\n"
    "g floor\nf 1 4 3 2\n"
    "g wall\nf 1 2 6 5\n";

void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(MeshingToml, ReadsEveryKey) {
  const fs::path path = data_dir() / "all_keys.toml";
  const Scene s = load_scene(path);
  EXPECT_EQ(s.source, path.string());
  EXPECT_EQ(s.unit, "mm");
  EXPECT_DOUBLE_EQ(s.meters_per_unit, 0.001);

  ASSERT_EQ(s.polygons.size(), 5u);  // box.obj twice, tri.ply
  ASSERT_EQ(s.surfaces.size(), 5u);
  EXPECT_EQ(s.surfaces[0].name, "floor");
  EXPECT_EQ(s.surfaces[1].name, "wall");
  // The second mesh's names clash with the first's: prefixed with its file stem.
  EXPECT_EQ(s.surfaces[2].name, "box/floor");
  EXPECT_EQ(s.surfaces[3].name, "box/wall");
  // The same material from the same library is shared, not duplicated.
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "grey");
  // tri.ply: its material and surface from the TOML, its centimetres in millimetres.
  EXPECT_EQ(s.surfaces[4].name, "tri");
  EXPECT_EQ(s.materials[1].name, "tri");
  EXPECT_DOUBLE_EQ(s.materials[1].rho.b, 0.4);
  EXPECT_DOUBLE_EQ(s.materials[1].emission.b, 3);
  expect_vec(s.polygons[4].vertices[1], {10, 0, 0});

  // First mesh untransformed.
  EXPECT_EQ(s.polygons[0].vertices[2], (Vec3{1, 0, 1}));
  // Second: x' = T + Rz(90) S x with S = (2,3,4), T = (10,20,30):
  // (1,0,1) -> S (2,0,4) -> Rz (0,2,4) -> (10,22,34).
  expect_vec(s.polygons[2].vertices[2], {10, 22, 34});
  EXPECT_EQ(s.polygons[2].file, (data_dir() / "box.obj").lexically_normal().string());
  EXPECT_EQ(s.polygons[2].line, 11);

  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].position, (Vec3{0.5, 2, 0.5}));
  EXPECT_DOUBLE_EQ(s.lights[0].power_W, 10.0);
  EXPECT_DOUBLE_EQ(s.lights[0].color.r, 1.0);
  EXPECT_DOUBLE_EQ(s.lights[0].color.g, 0.5);
  EXPECT_DOUBLE_EQ(s.lights[0].color.b, 0.25);
  EXPECT_EQ(s.lights[0].spot_direction, (Vec3{0, -1, 0}));  // normalised
  EXPECT_NEAR(s.lights[0].spot_outer_rad, 40 * 3.14159265358979323846 / 180, 1e-15);
  EXPECT_NEAR(s.lights[0].spot_inner_rad, 30 * 3.14159265358979323846 / 180, 1e-15);

  ASSERT_EQ(s.cameras.size(), 1u);
  const Camera& c = s.cameras[0];
  EXPECT_EQ(c.name, "front");
  EXPECT_EQ(c.eye, (Vec3{0.5, 0.5, 5}));
  EXPECT_EQ(c.look_at, (Vec3{0.5, 0.5, 0}));
  EXPECT_EQ(c.up, (Vec3{0, 1, 0}));
  EXPECT_DOUBLE_EQ(c.fov_deg, 39.3077);

  EXPECT_DOUBLE_EQ(*s.settings.patch_size, 0.5);
  EXPECT_DOUBLE_EQ(*s.settings.element_size, 0.125);
  EXPECT_DOUBLE_EQ(*s.settings.tolerance, 1e-3);
  EXPECT_EQ(*s.settings.max_iterations, 100000);
  EXPECT_EQ(*s.settings.visibility_rays, 16);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(MeshingToml, DefaultsForOptionalKeys) {
  ScratchDir dir;
  dir.write("box.obj", kBoxObj);
  const fs::path p = dir.write("s.toml",
                               "[[mesh]]\nfile = \"box.obj\"\n"
                               "[[light]]\nposition = [0, 1, 0]\npower_W = 5\n"
                               "[[camera]]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n");
  const Scene s = load_scene(p);
  EXPECT_EQ(s.unit, "m");
  EXPECT_DOUBLE_EQ(s.meters_per_unit, 1.0);
  EXPECT_DOUBLE_EQ(s.lights[0].power_W, 5.0);  // an integer is a number too
  EXPECT_DOUBLE_EQ(s.lights[0].color.g, 1.0);
  EXPECT_EQ(s.cameras[0].name, "camera_0");
  EXPECT_EQ(s.cameras[0].up, (Vec3{0, 1, 0}));
  EXPECT_DOUBLE_EQ(s.cameras[0].fov_deg, 45.0);
  EXPECT_FALSE(s.settings.patch_size.has_value());
  EXPECT_FALSE(s.settings.max_iterations.has_value());
  // Without a material library every face gets the default material.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
}

TEST(MeshingToml, EveryUnit) {
  ScratchDir dir;
  dir.write("box.obj", kBoxObj);
  const std::pair<const char*, double> units[] = {
      {"m", 1}, {"cm", 0.01}, {"mm", 0.001}, {"km", 1000}, {"in", 0.0254}, {"ft", 0.3048}};
  for (const auto& [unit, mpu] : units) {
    const std::string text = "unit = \"" + std::string(unit) + "\"\n[[mesh]]\nfile = \"box.obj\"\n";
    const fs::path p = dir.write(std::string("s_") + unit + ".toml", text);
    const Scene s = load_scene(p);
    EXPECT_EQ(s.unit, unit);
    EXPECT_DOUBLE_EQ(s.meters_per_unit, mpu) << unit;
    // Coordinates stay in scene units: the unit only says what one unit is.
    EXPECT_EQ(s.polygons[0].vertices[2], (Vec3{1, 0, 1}));
  }
}

TEST(MeshingToml, ScaleNumberAndRotationOrder) {
  ScratchDir dir;
  dir.write("t.obj", "v 0 1 0\nv 0 0 0\nv 1 0 0\nf 1 2 3\n");
  const fs::path p = dir.write("s.toml",
                               "[[mesh]]\nfile = \"t.obj\"\nscale = 2\nrotate_deg = [90, 90, 0]\n");
  const Scene s = load_scene(p);
  // (0,1,0) * 2 = (0,2,0); about x by 90: (0,0,2); then about y by 90: (2,0,0).
  expect_vec(s.polygons[0].vertices[0], {2, 0, 0});
  // (1,0,0) * 2 = (2,0,0); x leaves it; y by 90: (0,0,-2).
  expect_vec(s.polygons[0].vertices[2], {0, 0, -2});
}

TEST(MeshingToml, MeshPathsAreRelativeToTheSceneFile) {
  ScratchDir dir;
  fs::create_directories(dir.path() / "meshes");
  dir.write("meshes/box.obj", kBoxObj);
  fs::create_directories(dir.path() / "scenes");
  const fs::path p = dir.write("scenes/s.toml", "[[mesh]]\nfile = \"../meshes/box.obj\"\n");
  EXPECT_EQ(load_scene(p).polygons.size(), 2u);
}

TEST(MeshingToml, NameClashesAcrossDifferentFiles) {
  ScratchDir dir;
  dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ng wall\nf 1 2 3\n");
  // (Faces apart, and the second copy of b.obj moved: a face modelled twice in one place
  // would be dropped as a duplicate.)
  dir.write("b.obj", "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 0 0 2\nv 1 0 2\nv 0 1 2\ng wall\nf 1 2 3\ng wall\nf 4 5 6\n");
  const fs::path p = dir.write("s.toml",
                               "[[mesh]]\nfile = \"a.obj\"\n[[mesh]]\nfile = \"b.obj\"\n"
                               "[[mesh]]\nfile = \"b.obj\"\ntranslate = [0, 0, 5]\n");
  const Scene s = load_scene(p);
  ASSERT_EQ(s.surfaces.size(), 3u);
  EXPECT_EQ(s.surfaces[0].name, "wall");
  EXPECT_EQ(s.surfaces[1].name, "b/wall");
  EXPECT_EQ(s.surfaces[2].name, "b/wall#2");
  EXPECT_EQ(s.polygons[1].surface, 1);
  EXPECT_EQ(s.polygons[2].surface, 1);  // the same name within one file: one surface
  EXPECT_EQ(s.polygons[3].surface, 2);
}

// A face modelled twice (the same mesh placed twice in one place, or a face repeated in
// a file) would z-fight and double the surface: the later copy is dropped with a warning
// naming both lines. The same face turned over (a two-sided plate) is kept.
TEST(MeshingToml, DuplicateFacesAreDroppedWithAWarning) {
  ScratchDir dir;
  dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng top\nf 1 2 3 4\ng bottom\nf 1 4 3 2\ng again\nf 2 3 4 1\n");
  const fs::path p = dir.write("s.toml", "[[mesh]]\nfile = \"a.obj\"\n[[mesh]]\nfile = \"a.obj\"\n");
  const Scene s = load_scene(p);
  ASSERT_EQ(s.polygons.size(), 2u);  // top and bottom of the first copy
  EXPECT_EQ(s.polygons[0].line, 6);
  EXPECT_EQ(s.polygons[1].line, 8);
  ASSERT_EQ(s.warnings.size(), 4u);  // line 10 of the first copy, all three of the second
  const std::string a = (dir.path() / "a.obj").string();
  EXPECT_EQ(s.warnings[0], a + ":10: face duplicates the one at " + a +
                               ":6 (same corners, same side: the two would z-fight); dropped");
  EXPECT_NE(s.warnings[1].find(":6: face duplicates the one at "), std::string::npos) << s.warnings[1];
  // Within 1e-6 of the scene's size counts as the same corner; 1e-4 does not.
  dir.write("b.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1e-4\nv 1 0 1e-4\nv 1 1 1e-4\nv 0 1 1e-4\n"
                     "f 1 2 3 4\nf 5 6 7 8\n");
  const Scene t = load_scene(dir.write("t.toml", "[[mesh]]\nfile = \"b.obj\"\n"));
  EXPECT_EQ(t.polygons.size(), 2u);
  EXPECT_TRUE(t.warnings.empty());
}

TEST(MeshingToml, DifferentMaterialsOfTheSameNameStayApart) {
  ScratchDir dir;
  dir.write("a.mtl", "newmtl paint\nKd 0.2 0.2 0.2\n");
  dir.write("b.mtl", "newmtl paint\nKd 0.7 0.7 0.7\n");
  dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\nf 1 2 3\n");
  dir.write("b.obj", "mtllib b.mtl\nv 0 0 1\nv 1 0 1\nv 0 1 1\nusemtl paint\nf 1 2 3\n");
  const fs::path p =
      dir.write("s.toml", "[[mesh]]\nfile = \"a.obj\"\n[[mesh]]\nfile = \"b.obj\"\n");
  const Scene s = load_scene(p);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "paint");
  EXPECT_EQ(s.materials[1].name, "b/paint");
  EXPECT_DOUBLE_EQ(s.materials[s.polygons[1].material].rho.r, 0.7);
}

// --- errors -------------------------------------------------------------------------

class MeshingTomlErrors : public ::testing::Test {
 protected:
  void SetUp() override { dir_.write("box.obj", kBoxObj); }
  fs::path scene(const std::string& text) { return dir_.write("s.toml", text); }
  /// A valid mesh section followed by `rest`; `rest` starts on line 3.
  fs::path with_mesh(const std::string& rest) {
    return scene("[[mesh]]\nfile = \"box.obj\"\n" + rest);
  }
  ScratchDir dir_;
};

TEST_F(MeshingTomlErrors, UnknownTopLevelKey) {
  const fs::path p = with_mesh("\nlights = 3\n");
  expect_input_error([&] { load_scene(p); }, p, 4, "unknown key 'lights'");
}

TEST_F(MeshingTomlErrors, UnknownKeyInATable) {
  const fs::path p = with_mesh("[meshing]\npatch_size = 1\npach_size = 2\n");
  const std::string what =
      expect_input_error([&] { load_scene(p); }, p, 5, "unknown key 'pach_size' in [meshing]");
  EXPECT_NE(what.find("expected patch_size, element_size"), std::string::npos) << what;
  const fs::path q = scene("[[mesh]]\nfile = \"box.obj\"\nrotate = [0, 0, 0]\n");
  expect_input_error([&] { load_scene(q); }, q, 3, "unknown key 'rotate' in [[mesh]]");
}

TEST_F(MeshingTomlErrors, UnknownTable) {
  const fs::path p = with_mesh("[render]\nwidth = 3\n");
  expect_input_error([&] { load_scene(p); }, p, 3, "unknown key 'render'");
}

TEST_F(MeshingTomlErrors, MissingMeshFile) {
  const fs::path p = scene("unit = \"m\"\n[[mesh]]\nfile = \"gone.obj\"\n");
  expect_input_error([&] { load_scene(p); }, p, 3, "cannot open mesh file 'gone.obj'");
}

TEST_F(MeshingTomlErrors, MissingRequiredKeys) {
  const fs::path p = scene("[[mesh]]\nscale = 2\n");
  expect_input_error([&] { load_scene(p); }, p, 1, "[[mesh]] needs 'file'");
  const fs::path q = with_mesh("[[light]]\nposition = [0, 0, 0]\n");
  expect_input_error([&] { load_scene(q); }, q, 3, "[[light]] needs exactly one of 'power_W', 'lumens' or 'candela'");
  const fs::path r = scene("unit = \"m\"\n");
  expect_input_error([&] { load_scene(r); }, r, 0, "no [[mesh]]");
}

TEST_F(MeshingTomlErrors, WrongTypes) {
  const fs::path a = with_mesh("[[light]]\nposition = [0, 0, 0]\npower_W = \"ten\"\n");
  expect_input_error([&] { load_scene(a); }, a, 5, "'power_W' must be a number, not a string");
  const fs::path b = with_mesh("[[light]]\nposition = [0, 0]\npower_W = 1\n");
  expect_input_error([&] { load_scene(b); }, b, 4, "'position' must be an array of 3 numbers");
  const fs::path c = scene("[[mesh]]\nfile = \"box.obj\"\ntranslate = [0, \"a\", 0]\n");
  expect_input_error([&] { load_scene(c); }, c, 3, "'translate' must be a number, not a string");
  const fs::path d = scene("[[mesh]]\nfile = 3\n");
  expect_input_error([&] { load_scene(d); }, d, 2, "'file' must be a string, not an integer");
  const fs::path e = with_mesh("[solver]\nmax_iterations = 1.5\n");
  expect_input_error([&] { load_scene(e); }, e, 4, "'max_iterations' must be an integer");
  const fs::path f = scene("mesh = 3\n");
  expect_input_error([&] { load_scene(f); }, f, 1, "'mesh' must be written as [[mesh]]");
  const fs::path g = scene("unit = \"mm\"\n[mesh]\nfile = \"box.obj\"\n");
  expect_input_error([&] { load_scene(g); }, g, 2, "'mesh' must be written as [[mesh]]");
}

TEST_F(MeshingTomlErrors, ValuesOutOfRange) {
  const fs::path a = with_mesh("[[light]]\nposition = [0, 0, 0]\npower_W = -1\n");
  expect_input_error([&] { load_scene(a); }, a, 5, "'power_W' must be >= 0, got -1");
  const fs::path b = with_mesh("[meshing]\npatch_size = 0\n");
  expect_input_error([&] { load_scene(b); }, b, 4, "'patch_size' must be > 0, got 0");
  const fs::path c = with_mesh("[meshing]\nelement_size = -0.5\n");
  expect_input_error([&] { load_scene(c); }, c, 4, "'element_size' must be > 0, got -0.5");
  const fs::path d = with_mesh("[[camera]]\neye = [0, 0, 1]\nlook_at = [0, 0, 0]\nfov_deg = 180\n");
  expect_input_error([&] { load_scene(d); }, d, 6, "'fov_deg' must be inside (0, 180), got 180");
  const fs::path e = with_mesh("[[camera]]\neye = [0, 0, 1]\nlook_at = [0, 0, 0]\nfov_deg = 0\n");
  expect_input_error([&] { load_scene(e); }, e, 6, "'fov_deg' must be inside (0, 180)");
  const fs::path f = scene("unit = \"furlong\"\n[[mesh]]\nfile = \"box.obj\"\n");
  expect_input_error([&] { load_scene(f); }, f, 1, "unknown unit 'furlong'");
  const fs::path g = scene("[[mesh]]\nfile = \"box.obj\"\nscale = [1, 0, 1]\n");
  expect_input_error([&] { load_scene(g); }, g, 3, "'scale' must not be zero");
  const fs::path h = with_mesh("[solver]\nvisibility_rays = 0\n");
  expect_input_error([&] { load_scene(h); }, h, 4, "'visibility_rays' must be between 1 and");
  const fs::path i = with_mesh("[[light]]\nposition = [0, 0, nan]\npower_W = 1\n");
  expect_input_error([&] { load_scene(i); }, i, 4, "'position' must be finite");
}

TEST_F(MeshingTomlErrors, CameraGeometry) {
  const fs::path a = with_mesh("[[camera]]\neye = [0, 0, 1]\nlook_at = [0, 0, 1]\n");
  expect_input_error([&] { load_scene(a); }, a, 5, "'look_at' must differ from 'eye'");
  const fs::path b =
      with_mesh("[[camera]]\neye = [0, 0, 0]\nlook_at = [0, 1, 0]\nup = [0, 2, 0]\n");
  expect_input_error([&] { load_scene(b); }, b, 6, "'up' must not be zero or parallel");
  const fs::path c = with_mesh("[[camera]]\nname = \"a\"\neye = [0, 0, 1]\nlook_at = [0, 0, 0]\n"
                               "[[camera]]\nname = \"a\"\neye = [0, 0, 1]\nlook_at = [0, 0, 0]\n");
  expect_input_error([&] { load_scene(c); }, c, 8, "a camera named 'a' already exists");
}

TEST_F(MeshingTomlErrors, SyntaxErrorHasItsLine) {
  const fs::path p = scene("[[mesh]]\nfile = \"box.obj\"\nscale = = 2\n");
  expect_input_error([&] { load_scene(p); }, p, 3, "TOML syntax error");
}

TEST_F(MeshingTomlErrors, ErrorInsideTheObjNamesTheObjAndItsLine) {
  dir_.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
  const fs::path p = scene("unit = \"m\"\n[[mesh]]\nfile = \"bad.obj\"\n");
  const std::string what = expect_input_error([&] { load_scene(p); }, dir_.path() / "bad.obj", 4,
                                              "vertex index 7 is out of range");
  EXPECT_NE(what.find("(in the mesh included at " + p.string() + ":3)"), std::string::npos) << what;
}

TEST_F(MeshingTomlErrors, MissingSceneFile) {
  const fs::path p = dir_.path() / "none.toml";
  expect_input_error([&] { load_scene(p); }, p, 0, "cannot open file");
}

TEST_F(MeshingTomlErrors, UnsupportedMeshFormat) {
  dir_.write("m.3ds", "ply\n");
  const fs::path p = scene("[[mesh]]\nfile = \"m.3ds\"\n");
  expect_input_error([&] { load_scene(p); }, p, 2, "unsupported mesh format '.3ds'");
}

}  // namespace
}  // namespace rad::meshing
