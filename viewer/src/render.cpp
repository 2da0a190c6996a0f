// Offscreen float rendering of a baked solution.
//
// vtkValuePass draws one component of a point array into a 32-bit float framebuffer,
// interpolated by the rasteriser like any vertex attribute (perspective-correct, hence
// exactly linear across a planar triangle) with no colour map in the way. One pass per
// channel gives linear radiance with float precision; pixels that no primitive touches
// keep the pass's NaN clear value, which is how coverage is read back.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCameraPass.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderPassCollection.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSequencePass.h>
#include <vtkValuePass.h>

#include "rad/viewer/render.h"
#include "rad/io/tone_map.h"
#include "render_support.h"
#include "vtk_support.h"

namespace rad::viewer {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxImageSide = 16384;  // beyond what GL drivers give a framebuffer

}  // namespace

namespace detail {

void apply_camera(vtkRenderer& renderer, const meshing::Camera& c) {
  check_camera(c);
  vtkCamera* cam = renderer.GetActiveCamera();
  cam->SetPosition(c.eye.x, c.eye.y, c.eye.z);
  cam->SetFocalPoint(c.look_at.x, c.look_at.y, c.look_at.z);
  cam->SetViewUp(c.up.x, c.up.y, c.up.z);
  cam->OrthogonalizeViewUp();
  cam->SetUseHorizontalViewAngle(0);  // fov_deg is vertical, as in the scene format
  cam->SetViewAngle(c.fov_deg);
  // Near/far from the geometry actually in view: a fixed range either clips rooms
  // measured in mm or wastes depth precision on ones in km.
  renderer.ResetCameraClippingRange();
}

double scene_diagonal(const BakedSolution& s) {
  if (s.points.empty()) return 0;
  Vec3 lo = s.points.front(), hi = lo;
  for (const Vec3& p : s.points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  return length(hi - lo);
}

}  // namespace detail

Image render(const BakedSolution& solution, const RenderOptions& options) {
  const int w = options.width, h = options.height;
  if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide) {
    throw std::runtime_error("render: image size " + std::to_string(w) + "x" + std::to_string(h) +
                             " is outside 1.." + std::to_string(kMaxImageSide));
  }
  if (solution.point_radiosity.size() != solution.points.size())
    throw std::runtime_error("render: point_radiosity does not match points");

  Image image;
  image.width = w;
  image.height = h;
  image.rgb.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0.0f);
  image.coverage.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  if (solution.cells.empty()) return image;  // nothing to see: no display needed

  io::check_camera(options.camera);  // before the (slow) window
  void* display = detail::x_display();

  vtkSmartPointer<vtkPolyData> poly = io::detail::make_geometry(solution, io::detail::CellShape::triangles);
  // Radiance, not radiosity, goes to the GPU so the read-back needs no rescaling.
  io::detail::add_point_rgb(*poly, "radiance", solution.point_radiosity, 1.0 / kPi);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOn();
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray("radiance");
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->LightingOff();

  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  vtkNew<vtkRenderWindow> window;
  window->SetDisplayId(display);
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // multisampling would blend values across edges
  window->SetSize(w, h);
  window->AddRenderer(renderer);
  vtkNew<io::detail::VtkMessages> messages;
  messages->watch(window);
  messages->watch(renderer);
  // Shader and framebuffer objects are created inside VTK; catch their messages too.
  io::detail::ScopedVtkOutputCapture capture(*messages);

  detail::apply_camera(*renderer, options.camera);

  vtkNew<vtkValuePass> value_pass;
  value_pass->SetInputArrayToProcess(VTK_SCALAR_MODE_USE_POINT_FIELD_DATA, "radiance");
  vtkNew<vtkRenderPassCollection> passes;
  passes->AddItem(value_pass);
  vtkNew<vtkSequencePass> sequence;
  sequence->SetPasses(passes);
  // The camera pass sets up the view/projection the value pass draws with.
  vtkNew<vtkCameraPass> camera_pass;
  camera_pass->SetDelegatePass(sequence);
  renderer->SetPass(camera_pass);

  // A throw-away first frame: in VTK 9.1 (seen with Mesa llvmpipe) the frame in which
  // the value pass creates its float framebuffer draws without a working depth test, so
  // farther surfaces drawn later show through. From the second frame on it is right
  // (test ViewerRender.NearerSurfaceHidesFartherInEveryChannel).
  value_pass->SetInputComponentToProcess(0);
  window->Render();

  const std::size_t n_pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  for (int c = 0; c < 3; ++c) {
    value_pass->SetInputComponentToProcess(c);
    window->Render();
    vtkFloatArray* values = value_pass->GetFloatImageDataArray(renderer);
    const int* ext = value_pass->GetFloatImageExtents();
    if (messages->has_errors() || values == nullptr || ext == nullptr) {
      throw std::runtime_error("render: VTK could not render the float image: " +
                               messages->first_error());
    }
    if (ext[1] - ext[0] + 1 != w || ext[3] - ext[2] + 1 != h ||
        static_cast<std::size_t>(values->GetNumberOfTuples()) != n_pixels) {
      throw std::runtime_error("render: float image is " + std::to_string(ext[1] - ext[0] + 1) +
                               "x" + std::to_string(ext[3] - ext[2] + 1) + ", asked for " +
                               std::to_string(w) + "x" + std::to_string(h));
    }
    const float* src = values->GetPointer(0);
    for (int y = 0; y < h; ++y) {
      // GL rows run bottom-up; Image rows top-down.
      const float* row = src + static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w);
      for (int x = 0; x < w; ++x) {
        const float v = row[x];
        const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                              static_cast<std::size_t>(x);
        if (std::isnan(v)) continue;  // background
        image.coverage[p] = 1;
        image.rgb[p * 3 + static_cast<std::size_t>(c)] = v;
      }
    }
  }
  value_pass->ReleaseGraphicsResources(window);
  renderer->SetPass(nullptr);
  return image;
}

}  // namespace rad::viewer
