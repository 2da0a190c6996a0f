// The Cornell box read from its glTF version (data/cornell_box/cornell_box.glb, made by
// scripts/make-cornell-gltf.py) bakes to the same per-surface radiosity as the OBJ.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/solve.h"

using namespace rad;

namespace {

std::vector<solver::SurfaceSummary> bake(const meshing::Scene& scene, double patch, double element) {
  meshing::MeshingOptions opt;
  opt.patch_size = patch;
  opt.element_size = element;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
  // The two-level system (its rows depend on the geometry alone, not on refinement
  // decisions taken against thresholds), converged well below the comparison's tolerance.
  solver::SolverSettings st;
  st.solver = solver::SolverKind::gauss_seidel;
  st.tolerance = 1e-7;
  const solver::Solution sol = solver::solve(scene, h, st);
  EXPECT_TRUE(sol.report.converged);
  return solver::summarize_surfaces(scene, h, sol);
}

}  // namespace

TEST(IntegrationGltf, CornellBoxGlbBakesLikeTheObj) {
  const std::string dir = std::string(RAD_SOURCE_DIR) + "/data/cornell_box/";
  const meshing::Scene obj = meshing::load_scene(dir + "cornell_box.toml");   // mm
  const meshing::Scene glb = meshing::load_scene(dir + "cornell_box_gltf.toml");  // m
  ASSERT_EQ(glb.unit, "m");
  ASSERT_EQ(obj.surfaces.size(), glb.surfaces.size());
  for (size_t i = 0; i < obj.surfaces.size(); ++i) EXPECT_EQ(obj.surfaces[i].name, glb.surfaces[i].name);
  // Materials: baseColorFactor = Kd, emission pi Ke through KHR_materials_emissive_strength.
  ASSERT_EQ(obj.materials.size(), glb.materials.size());
  for (size_t m = 0; m < obj.materials.size(); ++m) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(glb.materials[m].rho[c], obj.materials[m].rho[c], 1e-15);
      EXPECT_NEAR(glb.materials[m].emission[c], obj.materials[m].emission[c],
                  1e-14 * obj.materials[m].emission[c]);
    }
  }

  // glTF holds triangles: the reader joins each fan back into the face it was cut from,
  // so the glTF has the OBJ's polygons (same corners, same order) and meshes like it.
  ASSERT_EQ(glb.polygons.size(), obj.polygons.size());
  for (size_t k = 0; k < obj.polygons.size(); ++k) {
    ASSERT_EQ(glb.polygons[k].vertices.size(), obj.polygons[k].vertices.size()) << k;
    for (size_t v = 0; v < obj.polygons[k].vertices.size(); ++v) {
      const meshing::Vec3 d = glb.polygons[k].vertices[v] * 1000.0 - obj.polygons[k].vertices[v];
      EXPECT_LT(meshing::length(d), 1e-4) << "polygon " << k << " corner " << v;  // float32 of ~0.5 m
    }
  }
  // The same geometry up to the unit and float32 (relative rounding <= 6e-8), baked on
  // the same 160 mm / 40 mm mesh.
  const auto t0 = std::chrono::steady_clock::now();
  const auto a = bake(obj, 160, 40);
  const auto t1 = std::chrono::steady_clock::now();
  const auto b = bake(glb, 0.16, 0.04);
  std::printf("bakes: OBJ %.2f s, glTF %.2f s\n", std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].area_m2, b[i].area_m2, 1e-6 * a[i].area_m2) << a[i].name;
    for (int c = 0; c < 3; ++c) {
      const double ref = a[i].radiosity[c];
      if (ref == 0) continue;
      worst = std::max(worst, std::abs(b[i].radiosity[c] - ref) / ref);
    }
  }
  std::printf("glTF vs OBJ: worst relative difference %.3g\n", worst);
  // float32 rounding moves each corner by up to 6e-8 of its coordinate, which changes
  // areas and form factors by a few 1e-8 each; measured 1.9e-7 in B (the solve converged
  // to 1e-7). 1e-6 leaves a factor 5; a wrong unit, winding or material is >= 1e-3.
  EXPECT_LT(worst, 1e-6);
}
