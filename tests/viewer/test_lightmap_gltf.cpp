// A lightmapped glTF of the room (export onto the input mesh, the lightmap as its texture)
// opened by an independent reader and renderer -- VTK's glTF importer -- and drawn unlit
// with its texture, against the picture `radiosity render` makes of the solution (the
// headless trace, exposed the same way). Needs an X display (VTK), so ViewerRender.*.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <vtkActor.h>
#include <vtkActorCollection.h>
#include <vtkCamera.h>
#include <vtkGLTFImporter.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkWindowToImageFilter.h>

#include "rad/io/export.h"
#include "rad/io/lightmap.h"
#include "rad/io/tone_map.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/render/trace.h"
#include "rad/solver/solve.h"
#include "render_support.h"
#include "trace_test_util.h"

using namespace rad;

namespace {

#define LIGHTMAP_GLTF_TEST(name)                                                              \
  void name();                                                                                \
  [[maybe_unused]] const bool name##_registered =                                             \
      viewer::test::register_viewer_render_test(#name, &name, __FILE__, __LINE__);            \
  void name()

LIGHTMAP_GLTF_TEST(LightmappedRoomGltfRendersLikeTheSolution) {
  const meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/room/room.toml");
  meshing::MeshingOptions mo;
  mo.patch_size = 0.5;
  mo.element_size = 0.25;
  const meshing::Hierarchy h = meshing::build_hierarchy(scene, mo);
  solver::SolverSettings ss;
  ss.tolerance = 1e-2;
  const io::BakedSolution baked = io::make_baked_solution(scene, h, solver::solve(scene, h, ss), {});
  io::LightmapOptions lo;
  lo.resolution = 2048;
  const io::Lightmap lm = io::build_lightmap(baked, lo);
  io::ExportOptions eo;
  eo.onto = io::ExportOptions::Onto::input;
  eo.lightmap = &lm;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rad_lightmap_gltf";
  std::filesystem::create_directories(dir);
  const std::filesystem::path glb = dir / "room.glb";
  io::export_mesh(baked, glb, eo);
  const double scale = io::exposure_scale(baked, eo.exposure);

  const int W = 320, H = 240;
  const meshing::Camera cam = scene.cameras.at(0);  // "door"; the room is in metres, as glTF
  // VTK: import, then draw each actor unlit with its base-colour texture as a plain
  // texture (the glTF's colour space: the PNG's sRGB values shown as they are, like an
  // unlit material on a display).
  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(viewer::detail::x_display());  // the viewer's one X connection, as every render
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(W, H);
  vtkNew<vtkRenderer> renderer;
  window->AddRenderer(renderer);
  vtkNew<vtkGLTFImporter> importer;
  importer->SetFileName(glb.c_str());
  importer->SetRenderWindow(window);
  importer->Update();
  vtkActorCollection* actors = renderer->GetActors();
  actors->InitTraversal();
  int textured = 0, n_actors = 0;
  while (vtkActor* a = actors->GetNextActor()) {
    ++n_actors;
    vtkProperty* p = a->GetProperty();
    vtkTexture* t = p->GetTexture("albedoTex");
    if (t) {
      t->UseSRGBColorSpaceOff();
      t->InterpolateOn();
      t->MipmapOff();
      p->RemoveAllTextures();
      a->SetTexture(t);
      ++textured;
    }
    p->SetInterpolationToFlat();
    p->LightingOff();
    p->SetColor(1, 1, 1);
    p->SetOpacity(1);
  }
  ASSERT_GT(n_actors, 0);
  EXPECT_EQ(textured, n_actors) << "every mesh carries the lightmap";
  vtkCamera* vc = renderer->GetActiveCamera();
  vc->SetPosition(cam.eye.x, cam.eye.y, cam.eye.z);
  vc->SetFocalPoint(cam.look_at.x, cam.look_at.y, cam.look_at.z);
  vc->SetViewUp(cam.up.x, cam.up.y, cam.up.z);
  vc->OrthogonalizeViewUp();
  vc->SetUseHorizontalViewAngle(0);
  vc->SetViewAngle(cam.fov_deg);
  renderer->SetBackground(0, 0, 0);
  renderer->ResetCameraClippingRange();
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkUnsignedCharArray* px = vtkUnsignedCharArray::SafeDownCast(grab->GetOutput()->GetPointData()->GetScalars());
  ASSERT_TRUE(px);
  ASSERT_EQ(px->GetNumberOfTuples(), W * H);
  window->Finalize();  // GL resources go now, on the shared connection

  // `radiosity render`: the trace at pixel centres (as the rasteriser samples), to 8 bits.
  io::RenderOptions ro;
  ro.camera = cam;
  ro.width = W;
  ro.height = H;
  render::TraceOptions to;
  to.samples_per_axis = 1;
  const io::Image traced = render::trace_render(baked, ro, to);
  const std::vector<int> cells = render::trace_cell_ids(baked, ro);

  // Compare away from silhouettes (a pixel whose 3x3 neighbourhood sees different input
  // polygons or background): there the rasteriser's and the trace's coverage rules differ.
  std::vector<double> diff;
  double sum_level = 0;
  for (int y = 1; y + 1 < H; ++y)
    for (int x = 1; x + 1 < W; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      bool edge = false;
      const int c0 = cells[p];
      for (int dy = -1; dy <= 1 && !edge; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int c = cells[static_cast<std::size_t>(y + dy) * W + (x + dx)];
          if (c < 0 || c0 < 0 || baked.cell_input_polygon[static_cast<std::size_t>(c)] !=
                                     baked.cell_input_polygon[static_cast<std::size_t>(c0)]) {
            edge = true;
            break;
          }
        }
      if (edge) continue;
      const auto want = io::to_srgb8({traced.rgb[p * 3], traced.rgb[p * 3 + 1], traced.rgb[p * 3 + 2]}, scale, 0);
      // vtkWindowToImageFilter's rows run bottom to top.
      const vtkIdType q = static_cast<vtkIdType>(H - 1 - y) * W + x;
      double d = 0;
      for (int k = 0; k < 3; ++k) {
        d = std::max(d, std::abs(double(px->GetValue(q * 3 + k)) - double(want[static_cast<std::size_t>(k)])));
        sum_level += want[static_cast<std::size_t>(k)];
      }
      diff.push_back(d);
    }
  ASSERT_GT(diff.size(), static_cast<std::size_t>(W * H / 2)) << "most of the picture is compared";
  std::sort(diff.begin(), diff.end());
  const double median = diff[diff.size() / 2], p95 = diff[diff.size() * 95 / 100], p99 = diff[diff.size() * 99 / 100];
  double mean = 0;
  for (double d : diff) mean += d;
  mean /= double(diff.size());
  std::printf("lightmapped glTF (VTK) vs trace, %zu pixels, mean level %.1f: |difference| in 8-bit levels "
              "median %.0f, mean %.2f, p95 %.0f, p99 %.0f, max %.0f\n",
              diff.size(), sum_level / (3.0 * double(diff.size())), median, mean, p95, p99, diff.back());
  // Tolerance: the texture is bilinear over texels of a few mm (2048 wide), the trace
  // linear over elements of 250 mm, both from the same display values: they differ by
  // the texel interpolation (a field linear within a triangle is reproduced within a
  // texel's change, << 1 level here) and by 8-bit rounding (the lightmap PNG's and the
  // comparison's: <= 1 level). Measured: median 0, p99 1, max 1 level.
  EXPECT_LE(median, 0.0);
  EXPECT_LE(p99, 1.0);
  EXPECT_LE(diff.back(), 2.0);
}

}  // namespace
