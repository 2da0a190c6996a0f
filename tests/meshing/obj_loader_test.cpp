// OBJ/MTL reading: what is read, how surfaces and materials are named, and that every
// bad input is reported with the exact file and line.
#include <gtest/gtest.h>

#include <cmath>

#include "meshing_test_util.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"

namespace rad::meshing {
namespace {

namespace fs = std::filesystem;

using test::data_dir;
using test::expect_input_error;
using test::ScratchDir;

constexpr double kPi = 3.14159265358979323846;

Scene load(const fs::path& path) {
  Scene scene;
  scene.source = path.string();
  load_obj(path, scene, nullptr);
  return scene;
}

Vec3 newell(const std::vector<Vec3>& v) {
  Vec3 n;
  for (size_t i = 0; i < v.size(); ++i) n += cross(v[i], v[(i + 1) % v.size()]);
  return n;
}

double area(const std::vector<Vec3>& v) { return 0.5 * length(newell(v)); }

// --- the good file ----------------------------------------------------------------

TEST(MeshingObj, ReadsEachPolygonKindWithFileAndLine) {
  const fs::path path = data_dir() / "shapes.obj";
  const Scene s = load(path);
  ASSERT_EQ(s.polygons.size(), 4u);
  const size_t sizes[4] = {4, 3, 6, 5};
  const int lines[4] = {14, 20, 29, 36};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(s.polygons[i].vertices.size(), sizes[i]) << i;
    EXPECT_EQ(s.polygons[i].file, path.string());
    EXPECT_EQ(s.polygons[i].line, lines[i]);
  }
  // The pentagon's negative indices refer to the last five vertices.
  EXPECT_EQ(s.polygons[3].vertices[0], (Vec3{0, 0, 3}));
  EXPECT_EQ(s.polygons[3].vertices[4], (Vec3{-1, 1.5, 3}));
  EXPECT_EQ(s.polygons[2].vertices[3], (Vec3{1, 1, 2}));
  EXPECT_NEAR(area(s.polygons[2].vertices), 3.0, 1e-15);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(MeshingObj, SurfacesFollowOAndG) {
  const Scene s = load(data_dir() / "shapes.obj");
  ASSERT_EQ(s.surfaces.size(), 4u);
  EXPECT_EQ(s.surfaces[0].name, "quad");
  EXPECT_EQ(s.surfaces[1].name, "triangle");  // first of "g triangle extra_group_name"
  EXPECT_EQ(s.surfaces[2].name, "l_shape");
  EXPECT_EQ(s.surfaces[3].name, "pentagon");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.polygons[i].surface, i);
}

TEST(MeshingObj, MaterialsFromMtl) {
  const Scene s = load(data_dir() / "shapes.obj");
  ASSERT_EQ(s.materials.size(), 2u);  // no "default": every face has a usemtl
  const Material& white = s.materials[s.polygons[0].material];
  EXPECT_EQ(white.name, "white");
  EXPECT_DOUBLE_EQ(white.rho.r, 0.8);
  EXPECT_DOUBLE_EQ(white.rho.g, 0.7);
  EXPECT_DOUBLE_EQ(white.rho.b, 0.6);
  EXPECT_EQ(white.emission.sum(), 0.0);
  const Material& light = s.materials[s.polygons[1].material];
  EXPECT_EQ(light.name, "light");
  EXPECT_DOUBLE_EQ(light.rho.g, 0.5);  // "Kd 0.5": one grey value
  // Ke is radiance: the exitance is pi times it.
  EXPECT_DOUBLE_EQ(light.emission.r, 2 * kPi);
  EXPECT_DOUBLE_EQ(light.emission.g, kPi);
  EXPECT_DOUBLE_EQ(light.emission.b, 0.5 * kPi);
  EXPECT_EQ(s.polygons[2].material, s.polygons[0].material);
  EXPECT_EQ(s.polygons[3].material, s.polygons[0].material);  // usemtl carries over a 'g'
}

TEST(MeshingObj, NonConvexHexagonTriangulatesExactlyAndCounterClockwise) {
  Scene s = load(data_dir() / "shapes.obj");
  const Hierarchy h = build_hierarchy(s, {10, 10});
  for (int p : {2, 3}) {  // the L-shaped hexagon and the pentagon
    const Vec3 n = normalized(newell(s.polygons[p].vertices));
    double sum = 0;
    int triangles = 0;
    for (size_t t = 0; t < h.triangle_polygon.size(); ++t) {
      if (h.triangle_polygon[t] != p) continue;
      const Vec3 &a = h.triangle_vertices[3 * t], &b = h.triangle_vertices[3 * t + 1],
                 &c = h.triangle_vertices[3 * t + 2];
      const double signed_area = 0.5 * dot(cross(b - a, c - a), n);
      EXPECT_GT(signed_area, 0) << "triangle " << t << " of polygon " << p << " is clockwise";
      sum += signed_area;
      ++triangles;
    }
    EXPECT_EQ(triangles, static_cast<int>(s.polygons[p].vertices.size()) - 2);
    const double expected = area(s.polygons[p].vertices);
    EXPECT_NEAR(sum, expected, 1e-12 * expected) << "polygon " << p;
  }
  // The quad stays two triangles, the triangle one.
  EXPECT_EQ(std::count(h.triangle_polygon.begin(), h.triangle_polygon.end(), 0), 2);
  EXPECT_EQ(std::count(h.triangle_polygon.begin(), h.triangle_polygon.end(), 1), 1);
}

// --- syntax details -------------------------------------------------------------------

TEST(MeshingObj, CommentsContinuationsCrlfAndBom) {
  ScratchDir dir;
  const fs::path p = dir.write(
      "a.obj",
      "\xEF\xBB\xBF# comment\r\n"
      "\r\n"
      "v 0 0 0 # trailing comment\r\n"
      "v 1 0 \\\r\n"
      "  0\r\n"
      "v\t0\t1\t0\r\n"
      "s off\n"
      "l 1 2\n"
      "p 1\n"
      "f 1 2 \\\n"
      "3\n");
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 1u);
  EXPECT_EQ(s.polygons[0].vertices[1], (Vec3{1, 0, 0}));
  EXPECT_EQ(s.polygons[0].line, 10);  // a joined line is numbered by its first line
}

TEST(MeshingObj, AcceptsWAndVertexColours) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nf 1 2 3\n");
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 1u);
  EXPECT_EQ(s.polygons[0].vertices[1], (Vec3{1, 0, 0}));
}

TEST(MeshingObj, FacesBeforeAnyGroupGoToANumberedSurface) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj",
                               "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "f 1 2 3\n"
                               "g wall\nf 1 2 3\n"
                               "g floor\nf 1 2 3\n"
                               "g wall\nf 1 2 3\n"  // the same name: the same surface
                               "g\nf 1 2 3\n");     // a bare g: back to the default group
  const Scene s = load(p);
  ASSERT_EQ(s.surfaces.size(), 3u);
  EXPECT_EQ(s.surfaces[0].name, "surface_0");
  EXPECT_EQ(s.surfaces[1].name, "wall");
  EXPECT_EQ(s.surfaces[2].name, "floor");
  const int expected[5] = {0, 1, 2, 1, 0};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(s.polygons[i].surface, expected[i]);
}

TEST(MeshingObj, DefaultSurfaceIndexIsItsPlaceInTheScene) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ng a\nf 1 2 3\ng\nf 1 2 3\n");
  const Scene s = load(p);
  ASSERT_EQ(s.surfaces.size(), 2u);
  EXPECT_EQ(s.surfaces[1].name, "surface_1");
}

TEST(MeshingObj, GroupsAndMaterialsWithoutFacesLeaveNoTrace) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl red\nKd 0.9 0.1 0.1\nnewmtl blue\nKd 0.1 0.1 0.9\n");
  // What Maya-style exporters write: a "default" group holding only vertices.
  const fs::path p = dir.write("a.obj",
                               "mtllib m.mtl\ng default\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "g cube\nusemtl blue\nf 1 2 3\n");
  const Scene s = load(p);
  ASSERT_EQ(s.surfaces.size(), 1u);
  EXPECT_EQ(s.surfaces[0].name, "cube");
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "blue");
}

TEST(MeshingObj, ObjectNamesKeepBlanks) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\no My Lamp\nf 1 2 3\n");
  EXPECT_EQ(load(p).surfaces[0].name, "My Lamp");
}

TEST(MeshingObj, DefaultMaterialIsAddedOnlyWhenNeeded) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl red\nKd 0.9 0.1 0.1\n");
  const fs::path p = dir.write("a.obj",
                               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "f 1 2 3\nusemtl red\nf 1 2 3\n");
  const Scene s = load(p);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "default");
  EXPECT_DOUBLE_EQ(s.materials[0].rho.g, 0.5);
  EXPECT_EQ(s.materials[0].emission.sum(), 0.0);
  EXPECT_EQ(s.polygons[0].material, 0);
  EXPECT_EQ(s.materials[1].name, "red");
  EXPECT_EQ(s.polygons[1].material, 1);
}

TEST(MeshingObj, SeveralMaterialLibraries) {
  ScratchDir dir;
  dir.write("a.mtl", "newmtl a\nKd 0.1 0.1 0.1\n");
  dir.write("b.mtl", "newmtl b\nKd 0.2 0.2 0.2\n");
  const fs::path p = dir.write("x.obj",
                               "mtllib a.mtl b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "usemtl b\nf 1 2 3\nusemtl a\nf 1 2 3\n");
  const Scene s = load(p);
  EXPECT_EQ(s.materials[s.polygons[0].material].name, "b");
  EXPECT_EQ(s.materials[s.polygons[1].material].name, "a");
}

TEST(MeshingObj, TransformIsAppliedToEveryVertex) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n");
  // x' = 2x + 10, y' = 3y + 20, z' = 4z + 30
  const double m[12] = {2, 0, 0, 10, 0, 3, 0, 20, 0, 0, 4, 30};
  Scene s;
  load_obj(p, s, m);
  ASSERT_EQ(s.polygons.size(), 1u);
  EXPECT_EQ(s.polygons[0].vertices[0], (Vec3{12, 20, 30}));
  EXPECT_EQ(s.polygons[0].vertices[1], (Vec3{10, 23, 30}));
  EXPECT_EQ(s.polygons[0].vertices[2], (Vec3{10, 20, 34}));
}

TEST(MeshingObj, MirroringTransformKeepsTheLitSide) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");  // normal +z
  const double mirror_x[12] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  Scene s;
  load_obj(p, s, mirror_x);
  const Vec3 n = normalized(newell(s.polygons[0].vertices));
  EXPECT_NEAR(n.z, 1.0, 1e-15);
}

TEST(MeshingObj, DegenerateFacesAreDroppedWithAWarning) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj",
                               "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\n"
                               "f 1 2 3\n"      // line 5: collinear
                               "f 1 1 2\n"      // line 6: repeated vertex
                               "f 1 2 4\n"      // line 7: fine
                               "f 1 2 2 4\n");  // line 8: repeated, still a triangle
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 2u);
  EXPECT_EQ(s.polygons[0].line, 7);
  EXPECT_EQ(s.polygons[1].line, 8);
  EXPECT_EQ(s.polygons[1].vertices.size(), 3u);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0], p.string() + ":5: degenerate (zero-area) face dropped");
  EXPECT_EQ(s.warnings[1], p.string() + ":6: degenerate (zero-area) face dropped");
}

// A face with a hole as one outline (outside, in along a bridge, round the hole the other
// way, back out), its repeated corners and doubled bridge kept: loaded as one polygon and
// meshed to the outside's area minus the hole's, with nothing inside the hole.
TEST(MeshingObj, KeyholeFaceIsAFaceWithAHole) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj",
                               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                               "v 0 0.3 0\nv 0.3 0.3 0\nv 0.3 0.6 0\nv 0.6 0.6 0\nv 0.6 0.3 0\n"
                               "f 1 2 3 4 5 6 7 8 9 6 5\n");
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 1u);
  EXPECT_TRUE(s.warnings.empty());
  for (const MeshingOptions opt : {MeshingOptions{10, 10}, MeshingOptions{0.2, 0.05}}) {
    const Hierarchy h = build_hierarchy(s, opt);
    double area = 0;
    for (const Element& e : h.elements) {
      area += e.area;
      const bool in_hole = e.centroid.x > 0.3 && e.centroid.x < 0.6 && e.centroid.y > 0.3 && e.centroid.y < 0.6;
      EXPECT_FALSE(in_hole) << "an element in the hole at " << e.centroid.x << " " << e.centroid.y;
      EXPECT_GT(e.normal.z, 0.999);
    }
    EXPECT_NEAR(area, 1 - 0.09, 1e-12);
  }
}

TEST(MeshingObj, NonPlanarFaceIsSplitIntoPlanarTriangles) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.3\nv 0 1 0\nf 1 2 3 4\n");
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 2u);
  for (const Polygon& poly : s.polygons) {
    EXPECT_EQ(poly.vertices.size(), 3u);
    EXPECT_EQ(poly.line, 5);
    EXPECT_GT(newell(poly.vertices).z, 0);  // still facing +z
  }
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find(p.string() + ":5: non-planar face"), std::string::npos);
}

TEST(MeshingObj, NearlyPlanarQuadStaysOnePolygon) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0.000001\nv 0 1 0\nf 1 2 3 4\n");
  const Scene s = load(p);
  ASSERT_EQ(s.polygons.size(), 1u);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(MeshingObj, LoadSceneReadsABareObj) {
  const fs::path path = data_dir() / "shapes.obj";
  const Scene s = load_scene(path, "cm");
  EXPECT_EQ(s.unit, "cm");
  EXPECT_DOUBLE_EQ(s.meters_per_unit, 0.01);
  EXPECT_EQ(s.source, path.string());
  EXPECT_EQ(s.polygons.size(), 4u);
}

// --- errors ---------------------------------------------------------------------------

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(MeshingObjErrors, MissingFile) {
  ScratchDir dir;
  const fs::path p = dir.path() / "nope.obj";
  expect_input_error([&] { load(p); }, p, 0, "cannot open file");
}

TEST(MeshingObjErrors, MissingMaterialLibrary) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "mtllib gone.mtl\n");
  expect_input_error([&] { load(p); }, p, 4, "cannot open file");
}

TEST(MeshingObjErrors, MalformedNumber) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 1 abc 0\n");
  expect_input_error([&] { load(p); }, p, 2,
      "malformed number 'abc' in 'v' (expected 3 coordinates)");
}

TEST(MeshingObjErrors, NumberWithTrailingGarbage) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0 1.5x\n");
  expect_input_error([&] { load(p); }, p, 1, "malformed number '1.5x'");
}

TEST(MeshingObjErrors, TooFewCoordinates) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", "v 0 0\n");
  expect_input_error([&] { load(p); }, p, 1, "'v' needs 3 coordinates");
}

TEST(MeshingObjErrors, NanAndInfiniteCoordinates) {
  ScratchDir dir;
  const fs::path a = dir.write("a.obj", "v 0 0 0\nv nan 0 0\n");
  expect_input_error([&] { load(a); }, a, 2, "vertex coordinate 'nan' is not finite");
  const fs::path b = dir.write("b.obj", "v 0 inf 0\n");
  expect_input_error([&] { load(b); }, b, 1, "vertex coordinate 'inf' is not finite");
  const fs::path c = dir.write("c.obj", "v 0 0 1e999\n");
  expect_input_error([&] { load(c); }, c, 1, "vertex coordinate '1e999' is not finite");
}

TEST(MeshingObjErrors, VertexIndexOutOfRange) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "f 1 2 9\n");
  expect_input_error([&] { load(p); }, p, 4, "vertex index 9 is out of range: 3 defined so far");
  const fs::path q = dir.write("b.obj", std::string(kTriangle) + "f -1 -2 -4\n");
  expect_input_error([&] { load(q); }, q, 4, "vertex index -4 is out of range: 3 defined so far");
  const fs::path r = dir.write("c.obj", std::string(kTriangle) + "f 0 1 2\n");
  expect_input_error([&] { load(r); }, r, 4, "vertex index 0 is invalid");
}

TEST(MeshingObjErrors, TextureAndNormalIndicesAreChecked) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "vt 0 0\nf 1/1 2/2 3/1\n");
  expect_input_error([&] { load(p); }, p, 5,
      "texture coordinate index 2 is out of range: 1 defined so far");
  const fs::path q = dir.write("b.obj", std::string(kTriangle) + "f 1//1 2//1 3//1\n");
  expect_input_error([&] { load(q); }, q, 4, "normal index 1 is out of range: 0 defined so far");
}

TEST(MeshingObjErrors, MalformedFaceVertex) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "f 1/1/1/1 2 3\n");
  expect_input_error([&] { load(p); }, p, 4, "malformed face vertex '1/1/1/1'");
  const fs::path q = dir.write("b.obj", std::string(kTriangle) + "f 1 x 3\n");
  expect_input_error([&] { load(q); }, q, 4, "vertex index 'x' is not an integer");
}

TEST(MeshingObjErrors, FaceWithTooFewVertices) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "f 1 2\n");
  expect_input_error([&] { load(p); }, p, 4, "face has 2 vertices; at least 3 are needed");
}

TEST(MeshingObjErrors, UnknownKeyword) {
  ScratchDir dir;
  const fs::path p = dir.write("a.obj", std::string(kTriangle) + "\nxyz 1 2\n");
  expect_input_error([&] { load(p); }, p, 5, "unknown keyword 'xyz'");
}

TEST(MeshingObjErrors, SelfIntersectingFace) {
  ScratchDir dir;
  // A bow tie whose lobes differ in size, so its signed area is not zero.
  const fs::path p = dir.write("a.obj", "v 0 0 0\nv 2 2 0\nv 2 0 0\nv 0 1 0\nf 1 2 3 4\n");
  expect_input_error([&] { load(p); }, p, 5, "self-intersecting");
}

TEST(MeshingObjErrors, ReflectanceOfOneOrMoreIsRejected) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl a\nKd 0.5 0.5 0.5\n\nnewmtl b\nKd 0.5 1.2 0.5\n");
  const fs::path p = dir.write("a.obj", "mtllib m.mtl\n");
  expect_input_error([&] { load(p); }, dir.path() / "m.mtl", 5,
                     "Kd component 1.2 is outside [0,1): a surface cannot reflect all the light "
                     "it receives");
  dir.write("one.mtl", "newmtl a\nKd 1 1 1\n");
  const fs::path q = dir.write("b.obj", "mtllib one.mtl\n");
  expect_input_error([&] { load(q); }, dir.path() / "one.mtl", 2,
      "Kd component 1 is outside [0,1)");
  dir.write("neg.mtl", "newmtl a\nKd -0.1\n");
  const fs::path r = dir.write("c.obj", "mtllib neg.mtl\n");
  expect_input_error([&] { load(r); }, dir.path() / "neg.mtl", 2,
      "Kd component -0.1 is outside [0,1)");
}

TEST(MeshingObjErrors, NegativeEmission) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl lamp\nKe 1 -2 1\n");
  const fs::path p = dir.write("a.obj", "mtllib m.mtl\n");
  expect_input_error([&] { load(p); }, dir.path() / "m.mtl", 2, "Ke component -2 is negative");
}

TEST(MeshingObjErrors, MalformedMtlNumberAndUnknownMtlKeyword) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl a\nKd 0.5 x 0.5\n");
  const fs::path p = dir.write("a.obj", "mtllib m.mtl\n");
  expect_input_error([&] { load(p); }, dir.path() / "m.mtl", 2, "malformed number 'x' in 'Kd'");
  dir.write("n.mtl", "newmtl a\nPr 0.5\nmap_Bump x.png\nfoo 1\n");
  const fs::path q = dir.write("b.obj", "mtllib n.mtl\n");
  expect_input_error([&] { load(q); }, dir.path() / "n.mtl", 4, "unknown keyword 'foo'");
}

TEST(MeshingObjErrors, MtlStatementBeforeNewmtlAndDuplicateMaterial) {
  ScratchDir dir;
  dir.write("m.mtl", "Kd 0.5 0.5 0.5\n");
  const fs::path p = dir.write("a.obj", "mtllib m.mtl\n");
  expect_input_error([&] { load(p); }, dir.path() / "m.mtl", 1, "'Kd' before any 'newmtl'");
  dir.write("d.mtl", "newmtl a\n\nnewmtl a\n");
  const fs::path q = dir.write("b.obj", "mtllib d.mtl\n");
  expect_input_error([&] { load(q); }, dir.path() / "d.mtl", 3, "material 'a' is defined twice");
}

TEST(MeshingObjErrors, UndefinedMaterial) {
  ScratchDir dir;
  dir.write("m.mtl", "newmtl white\nKd 0.5 0.5 0.5\n");
  const fs::path p =
      dir.write("a.obj", "mtllib m.mtl\n" + std::string(kTriangle) + "usemtl blue\n");
  const std::string what =
      expect_input_error([&] { load(p); }, p, 5, "usemtl 'blue': material not defined");
  EXPECT_NE(what.find("'white'"), std::string::npos) << what;
  const fs::path q = dir.write("b.obj", "usemtl white\n");
  expect_input_error([&] { load(q); }, q, 1, "no 'mtllib' before this line");
}

TEST(MeshingObjErrors, LoadSceneRejectsUnknownFormatAndEmptyScenes) {
  ScratchDir dir;
  const fs::path ply = dir.write("a.3ds", "3ds\n");  // .ply and .stl are read now (mesh_formats.h)
  expect_input_error([&] { load_scene(ply); }, ply, 0, "unsupported scene format '.3ds'");
  const fs::path empty = dir.write("empty.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  expect_input_error([&] { load_scene(empty); }, empty, 0, "no polygons");
  const fs::path ok = data_dir() / "shapes.obj";
  expect_input_error([&] { load_scene(ok, "furlong"); }, ok, 0, "unknown unit 'furlong'");
}

// --- validate_scene on scenes built by hand ----------------------------------------

Scene one_triangle() {
  Scene s;
  s.source = "hand";
  s.surfaces.push_back({"s"});
  s.materials.push_back({"m", {0.5, 0.5, 0.5}, {}});
  Polygon p;
  p.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  s.polygons.push_back(p);
  return s;
}

TEST(MeshingValidate, AcceptsAGoodScene) { EXPECT_NO_THROW(validate_scene(one_triangle())); }

TEST(MeshingValidate, RejectsWhatTheSolverCannotUse) {
  {
    Scene s = one_triangle();
    s.materials[0].rho.b = 1.0;
    expect_input_error([&] { validate_scene(s); }, "hand", 0, "reflectance 1 is outside [0,1)");
  }
  {
    Scene s = one_triangle();
    s.materials[0].emission.r = -1;
    expect_input_error([&] { validate_scene(s); }, "hand", 0, "emission -1");
  }
  {
    Scene s = one_triangle();
    s.polygons[0].vertices[1].y = std::nan("");
    expect_input_error([&] { validate_scene(s); }, "hand", 0,
        "polygon 0: vertex coordinate is not finite");
  }
  {
    Scene s = one_triangle();
    s.polygons[0].file = "f.obj";
    s.polygons[0].line = 7;
    s.polygons[0].material = 3;
    expect_input_error([&] { validate_scene(s); }, "f.obj", 7, "material index 3 is out of range");
  }
  {
    Scene s = one_triangle();
    s.polygons.clear();
    expect_input_error([&] { validate_scene(s); }, "hand", 0, "no polygons");
  }
  {
    Scene s = one_triangle();
    s.lights.push_back({{0, 0, 1}, -5, {1, 1, 1}});
    expect_input_error([&] { validate_scene(s); }, "hand", 0, "light 0: power_W -5");
  }
  {
    Scene s = one_triangle();
    s.lights.push_back({{0, 0, 1}, std::numeric_limits<double>::infinity(), {1, 1, 1}});
    expect_input_error([&] { validate_scene(s); }, "hand", 0, "light 0: power_W inf");
  }
}

TEST(MeshingUnits, MetersPerUnit) {
  EXPECT_DOUBLE_EQ(*meters_per_unit("m"), 1.0);
  EXPECT_DOUBLE_EQ(*meters_per_unit("cm"), 0.01);
  EXPECT_DOUBLE_EQ(*meters_per_unit("mm"), 0.001);
  EXPECT_DOUBLE_EQ(*meters_per_unit("km"), 1000.0);
  EXPECT_DOUBLE_EQ(*meters_per_unit("in"), 0.0254);
  EXPECT_DOUBLE_EQ(*meters_per_unit("ft"), 0.3048);
  EXPECT_FALSE(meters_per_unit("yd").has_value());
  EXPECT_FALSE(meters_per_unit("M").has_value());
}

TEST(MeshingScene, SurfaceIndexFindsOrCreates) {
  Scene s;
  EXPECT_EQ(s.surface_index("a"), 0);
  EXPECT_EQ(s.surface_index("b"), 1);
  EXPECT_EQ(s.surface_index("a"), 0);
  EXPECT_EQ(s.surfaces.size(), 2u);
}

}  // namespace
}  // namespace rad::meshing
