// The interactive window. The pipeline is built by ViewPipeline so that tests can
// render a frame of it offscreen (render_view_frame) without an event loop.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <vtkActor.h>
#include <vtkCommand.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "rad/viewer/render.h"
#include "rad/core/format.h"
#include "rad/io/tone_map.h"
#include "render_support.h"
#include "view_controls.h"
#include "vtk_support.h"

namespace rad::viewer {
namespace detail {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExposureStep = 0.5;  // EV per '+'/'-' press

meshing::Camera walk(const meshing::Camera& c, Walk direction, double step) {
  const Vec3 forward = normalized(c.look_at - c.eye);
  const Vec3 right = normalized(cross(forward, c.up));
  const Vec3 up = cross(right, forward);  // orthogonal to the view, unlike c.up
  Vec3 d;
  switch (direction) {
    case Walk::forward: d = forward; break;
    case Walk::back: d = -forward; break;
    case Walk::right: d = right; break;
    case Walk::left: d = -right; break;
    case Walk::up: d = up; break;
    case Walk::down: d = -up; break;
  }
  meshing::Camera out = c;
  out.eye += d * step;
  out.look_at += d * step;
  return out;
}

double walk_step(const BakedSolution& solution) {
  const double diagonal = scene_diagonal(solution);
  return diagonal > 0 ? 0.02 * diagonal : 1.0;
}

std::vector<std::uint8_t> point_colors(const BakedSolution& solution, double scale, double ev) {
  std::vector<std::uint8_t> rgb(solution.point_radiosity.size() * 3);
  for (std::size_t i = 0; i < solution.point_radiosity.size(); ++i) {
    const auto c = to_srgb8(solution.point_radiosity[i] / kPi, scale, ev);
    rgb[i * 3] = c[0];
    rgb[i * 3 + 1] = c[1];
    rgb[i * 3 + 2] = c[2];
  }
  return rgb;
}

std::filesystem::path next_screenshot_path(const std::filesystem::path& folder) {
  std::error_code ec;
  for (unsigned n = 1;; ++n) {
    std::filesystem::path p = folder / ("radiosity_screenshot_" + std::to_string(n) + ".png");
    if (!std::filesystem::exists(p, ec)) return p;
  }
}

std::string camera_flags(const meshing::Camera& c) {
  auto v = [](const Vec3& p) {
    return core::format_g(p.x, 9) + "," + core::format_g(p.y, 9) + "," + core::format_g(p.z, 9);
  };
  return "--eye " + v(c.eye) + " --look-at " + v(c.look_at) + " --up " + v(c.up) + " --fov " +
         core::format_g(c.fov_deg, 9);
}

std::string view_help() {
  return "radiosity view controls\n"
         "  left drag         orbit about the focal point\n"
         "  shift+left drag   pan (also middle drag)\n"
         "  wheel, right drag zoom\n"
         "  w / s             walk forward / back\n"
         "  a / d             strafe left / right\n"
         "  q / e             move down / up\n"
         "  + / -             exposure up / down by 0.5 EV\n"
         "  r                 back to the starting camera\n"
         "  k                 save radiosity_screenshot_<N>.png in the current folder\n"
         "  c                 print the current camera as `radiosity render` flags\n"
         "  h                 this help\n"
         "  Esc               close the window\n";
}

namespace {

meshing::Camera read_camera(vtkCamera& cam, const std::string& name) {
  meshing::Camera c;
  c.name = name;
  double v[3];
  cam.GetPosition(v);
  c.eye = {v[0], v[1], v[2]};
  cam.GetFocalPoint(v);
  c.look_at = {v[0], v[1], v[2]};
  cam.GetViewUp(v);
  c.up = {v[0], v[1], v[2]};
  c.fov_deg = cam.GetViewAngle();
  return c;
}

std::string default_title(const BakedSolution& s) {
  const auto it = s.metadata.find("scene.source");
  if (it != s.metadata.end() && !it->second.empty())
    return "radiosity - " + std::filesystem::path(it->second).filename().string();
  return "radiosity";
}

// The render window's back buffer as 8-bit RGB, row 0 at the top.
Srgb8Image grab(vtkRenderWindow& window) {
  vtkNew<vtkWindowToImageFilter> grabber;
  grabber->SetInput(&window);
  grabber->SetInputBufferTypeToRGB();
  grabber->ReadFrontBufferOff();  // the front buffer is undefined when obscured/offscreen
  grabber->ShouldRerenderOff();
  grabber->Update();
  vtkImageData* img = grabber->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetScalars());
  if (scalars == nullptr || scalars->GetNumberOfComponents() != 3)
    throw std::runtime_error("cannot read back the window image");
  Srgb8Image out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) * 3);
  const std::size_t row = static_cast<std::size_t>(dims[0]) * 3;
  const unsigned char* src = scalars->GetPointer(0);
  for (int y = 0; y < dims[1]; ++y)
    std::copy_n(src + static_cast<std::size_t>(dims[1] - 1 - y) * row, row,
                out.rgb.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * row));
  return out;
}

}  // namespace

/// The window's render pipeline: unlit geometry coloured per vertex in 8-bit sRGB.
class ViewPipeline {
 public:
  ViewPipeline(const BakedSolution& solution, const std::optional<meshing::Camera>& camera,
               const ViewOptions& options, bool offscreen)
      : solution_(solution),
        scale_(solution_exposure_scale(solution)),
        ev_(options.exposure_ev),
        step_(walk_step(solution)) {
    if (solution.cells.empty()) throw std::runtime_error("view: the solution has no cells");
    if (solution.point_radiosity.size() != solution.points.size())
      throw std::runtime_error("view: point_radiosity does not match points");
    if (options.width < 1 || options.height < 1)
      throw std::runtime_error("view: window size must be positive");
    start_ = camera ? *camera
                    : default_camera(solution, static_cast<double>(options.width) /
                                                   static_cast<double>(options.height));
    check_camera(start_);
    void* display = x_display();

    poly_ = make_geometry(solution, io::detail::CellShape::triangles);
    colors_ = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colors_->SetName("display_srgb");
    colors_->SetNumberOfComponents(3);
    colors_->SetNumberOfTuples(static_cast<vtkIdType>(solution.points.size()));
    poly_->GetPointData()->AddArray(colors_);
    update_colors();

    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly_);
    mapper->ScalarVisibilityOn();
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectColorArray("display_srgb");
    // The bytes are already display colours: no lookup table in between.
    mapper->SetColorModeToDirectScalars();
    actor_ = vtkSmartPointer<vtkActor>::New();
    actor_->SetMapper(mapper);
    // Radiosity already is the light leaving the surface; VTK's headlight would shade
    // it a second time.
    actor_->GetProperty()->LightingOff();
    actor_->GetProperty()->SetAmbient(0.0);
    actor_->GetProperty()->SetDiffuse(1.0);

    renderer_ = vtkSmartPointer<vtkRenderer>::New();
    renderer_->AddActor(actor_);
    renderer_->SetBackground(0.0, 0.0, 0.0);
    window_ = vtkSmartPointer<vtkRenderWindow>::New();
    window_->SetDisplayId(display);
    window_->SetOffScreenRendering(offscreen ? 1 : 0);
    window_->SetMultiSamples(offscreen ? 0 : 4);
    window_->SetSize(options.width, options.height);
    window_->AddRenderer(renderer_);
    window_->SetWindowName((options.title.empty() ? default_title(solution) : options.title).c_str());
    messages_ = vtkSmartPointer<io::detail::VtkMessages>::New();
    messages_->echo = !offscreen;
    messages_->watch(window_);
    apply_camera(*renderer_, start_);
  }

  vtkRenderWindow& window() { return *window_; }
  vtkRenderer& renderer() { return *renderer_; }

  void render() {
    window_->Render();
    if (messages_->has_errors())
      throw std::runtime_error("view: VTK could not render: " + messages_->first_error());
  }

  void change_exposure(double delta_ev) {
    ev_ += delta_ev;
    update_colors();
    std::cout << "exposure " << (ev_ >= 0 ? "+" : "") << ev_ << " EV\n" << std::flush;
    window_->Render();
  }

  meshing::Camera camera() { return read_camera(*renderer_->GetActiveCamera(), "view"); }

  void reset_camera() {
    apply_camera(*renderer_, start_);
    window_->Render();
  }

  void move(Walk direction) {
    vtkCamera* cam = renderer_->GetActiveCamera();
    const meshing::Camera moved = walk(read_camera(*cam, start_.name), direction, step_);
    cam->SetPosition(moved.eye.x, moved.eye.y, moved.eye.z);
    cam->SetFocalPoint(moved.look_at.x, moved.look_at.y, moved.look_at.z);
    renderer_->ResetCameraClippingRange();
    window_->Render();
  }

  void screenshot() {
    const std::filesystem::path path = next_screenshot_path(std::filesystem::current_path());
    window_->Render();
    const Srgb8Image frame = grab(*window_);
    io::write_png8(frame.rgb, frame.width, frame.height, path);
    std::cout << "saved " << path.string() << "\n" << std::flush;
  }

 private:
  void update_colors() {
    const std::vector<std::uint8_t> rgb = point_colors(solution_, scale_, ev_);
    std::copy(rgb.begin(), rgb.end(), colors_->GetPointer(0));
    colors_->Modified();
  }

  const BakedSolution& solution_;
  double scale_, ev_, step_;
  meshing::Camera start_;
  vtkSmartPointer<vtkPolyData> poly_;
  vtkSmartPointer<vtkUnsignedCharArray> colors_;
  vtkSmartPointer<vtkActor> actor_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkRenderWindow> window_;
  vtkSmartPointer<io::detail::VtkMessages> messages_;
};

/// Trackball mouse handling from VTK plus walk-through keys. OnChar is replaced as a
/// whole: VTK's own keys (w wireframe, e/q quit, r reset to the bounds, ...) would fight
/// with the walk keys.
class WalkThroughStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static WalkThroughStyle* New();
  vtkTypeMacro(WalkThroughStyle, vtkInteractorStyleTrackballCamera)

  ViewPipeline* pipeline = nullptr;

  void OnChar() override {
    vtkRenderWindowInteractor* rwi = this->Interactor;
    if (rwi == nullptr || pipeline == nullptr) return;
    const std::string sym = rwi->GetKeySym() ? rwi->GetKeySym() : "";
    const char key = static_cast<char>(std::tolower(static_cast<unsigned char>(rwi->GetKeyCode())));
    try {
      if (key == '+' || key == '=' || sym == "KP_Add" || sym == "plus") {
        pipeline->change_exposure(+kExposureStep);
      } else if (key == '-' || sym == "KP_Subtract" || sym == "minus") {
        pipeline->change_exposure(-kExposureStep);
      } else if (sym == "Escape") {
        rwi->ExitCallback();
      } else {
        switch (key) {
          case 'w': pipeline->move(Walk::forward); break;
          case 's': pipeline->move(Walk::back); break;
          case 'a': pipeline->move(Walk::left); break;
          case 'd': pipeline->move(Walk::right); break;
          case 'q': pipeline->move(Walk::down); break;
          case 'e': pipeline->move(Walk::up); break;
          case 'r': pipeline->reset_camera(); break;
          case 'k': pipeline->screenshot(); break;
          case 'h': std::cout << view_help() << std::flush; break;
          case 'c': std::cout << camera_flags(pipeline->camera()) << std::endl; break;
          default: break;  // everything else is deliberately inert
        }
      }
    } catch (const std::exception& e) {
      // An exception must not unwind through VTK's C event loop; report and go on.
      std::cerr << "radiosity view: " << e.what() << "\n";
    }
  }
};
vtkStandardNewMacro(WalkThroughStyle);

}  // namespace detail

void view(const BakedSolution& solution, const std::optional<meshing::Camera>& camera) {
  view(solution, camera, ViewOptions{});
}

void view(const BakedSolution& solution, const std::optional<meshing::Camera>& camera,
          const ViewOptions& options) {
  detail::ViewPipeline pipeline(solution, camera, options, /*offscreen=*/false);
  vtkNew<vtkRenderWindowInteractor> interactor;
  vtkNew<detail::WalkThroughStyle> style;
  style->pipeline = &pipeline;
  interactor->SetInteractorStyle(style);
  interactor->SetRenderWindow(&pipeline.window());
  interactor->Initialize();
  pipeline.render();
  std::cout << "radiosity view: press h in the window for help\n" << std::flush;
  interactor->Start();
  // Release GL resources while the window still exists.
  pipeline.window().Finalize();
}

Srgb8Image render_view_frame(const BakedSolution& solution,
                             const std::optional<meshing::Camera>& camera,
                             const ViewOptions& options, const std::string& keys) {
  detail::ViewPipeline pipeline(solution, camera, options, /*offscreen=*/true);
  pipeline.render();
  if (!keys.empty()) {
    // The same style as view(), fed through the interactor's event path, but the
    // interactor is never initialised: no event loop, no visible window.
    vtkNew<vtkRenderWindowInteractor> interactor;
    vtkNew<detail::WalkThroughStyle> style;
    style->pipeline = &pipeline;
    interactor->SetInteractorStyle(style);
    for (const char key : keys) {
      std::string sym(1, key);
      if (key == '+') sym = "plus";
      if (key == '-') sym = "minus";
      interactor->SetKeyEventInformation(0, 0, key, 1, sym.c_str());
      interactor->InvokeEvent(vtkCommand::CharEvent, nullptr);
    }
  }
  return detail::grab(pipeline.window());
}

}  // namespace rad::viewer
