// The interactive window. The pipeline is built by ViewPipeline so that tests can
// render a frame of it offscreen (render_view_frame) without an event loop.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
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
#include "rad/io/camera_path.h"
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
         "  S (shift+s)       save the current camera as radiosity_camera_<N>.toml\n"
         "  1 2 3 4 5         false colour of radiosity, irradiance, illuminance,\n"
         "                    luminance, reflectance (with a legend)\n"
         "  f                 false colour on / off\n"
         "  l                 log scale on / off\n"
         "  i                 flat (cell values) / smooth\n"
         "  p, left click     pick the surface under the mouse: its values with units\n"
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
    triangle_cells_ = triangle_cells(solution);
    cell_colors_ = vtkSmartPointer<vtkUnsignedCharArray>::New();
    cell_colors_->SetName("display_srgb_cells");
    cell_colors_->SetNumberOfComponents(3);
    cell_colors_->SetNumberOfTuples(static_cast<vtkIdType>(triangle_cells_.size()));
    poly_->GetCellData()->AddArray(cell_colors_);
    point_values_ = vtkSmartPointer<vtkDoubleArray>::New();
    point_values_->SetName("quantity");
    point_values_->SetNumberOfTuples(static_cast<vtkIdType>(solution.points.size()));
    poly_->GetPointData()->AddArray(point_values_);
    cell_values_ = vtkSmartPointer<vtkDoubleArray>::New();
    cell_values_->SetName("quantity_cells");
    cell_values_->SetNumberOfTuples(static_cast<vtkIdType>(triangle_cells_.size()));
    poly_->GetCellData()->AddArray(cell_values_);
    update_colors();

    mapper_ = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper_->SetInputData(poly_);
    mapper_->ScalarVisibilityOn();
    lut_ = vtkSmartPointer<vtkLookupTable>::New();
    actor_ = vtkSmartPointer<vtkActor>::New();
    actor_->SetMapper(mapper_);
    // Radiosity already is the light leaving the surface; VTK's headlight would shade
    // it a second time.
    actor_->GetProperty()->LightingOff();
    actor_->GetProperty()->SetAmbient(0.0);
    actor_->GetProperty()->SetDiffuse(1.0);

    renderer_ = vtkSmartPointer<vtkRenderer>::New();
    renderer_->AddActor(actor_);
    // The legend: a scalar bar of the same lookup table, the quantity and unit as title.
    bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
    bar_->SetLookupTable(lut_);
    bar_->SetMaximumNumberOfColors(kLookupColours);
    bar_->SetNumberOfLabels(5);
    bar_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar_->GetPositionCoordinate()->SetValue(0.79, 0.08);
    bar_->SetWidth(0.2);
    bar_->SetHeight(0.84);
    // Readable at any window size: VTK would otherwise shrink the text to the bar's width.
    bar_->UnconstrainedFontSizeOn();
    bar_->GetTitleTextProperty()->SetFontSize(13);
    bar_->GetLabelTextProperty()->SetFontSize(12);
    bar_->SetVisibility(0);
    renderer_->AddViewProp(bar_);
    pick_actor_ = vtkSmartPointer<vtkTextActor>::New();
    pick_actor_->GetTextProperty()->SetFontSize(12);
    pick_actor_->GetTextProperty()->SetVerticalJustificationToTop();
    pick_actor_->GetTextProperty()->SetColor(1, 1, 1);
    pick_actor_->GetTextProperty()->SetBackgroundColor(0, 0, 0);
    pick_actor_->GetTextProperty()->SetBackgroundOpacity(0.7);
    // Top left, clear of the legend on the right.
    pick_actor_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    pick_actor_->GetPositionCoordinate()->SetValue(0.01, 0.99);
    pick_actor_->SetVisibility(0);
    renderer_->AddViewProp(pick_actor_);
    update_display();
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

  // A display key (1-5, f, l, i): the state, then the arrays and the legend.
  bool show_key(char key) {
    if (!apply_show_key(state_.show, key, solution_)) return false;
    update_display();
    const ShowState& sh = state_.show;
    std::cout << (sh.false_colour ? "false colour " + io::quantity_title(sh.quantity) +
                                        (sh.log ? ", log" : "") + " " + core::format_g(state_.scale.min, 6) +
                                        " .. " + core::format_g(state_.scale.max, 6)
                                  : std::string("radiance"))
              << (sh.flat ? ", flat" : ", smooth") << "\n"
              << std::flush;
    window_->Render();
    return true;
  }

  // Picks what is under display position (x, y) (VTK's: y from the bottom).
  void pick(int x, int y) {
    vtkNew<vtkCellPicker> picker;
    picker->SetTolerance(0.0);
    io::PointReport report;
    if (picker->Pick(x, y, 0, renderer_) && picker->GetCellId() >= 0 &&
        static_cast<std::size_t>(picker->GetCellId()) < triangle_cells_.size()) {
      const auto cell = static_cast<std::size_t>(triangle_cells_[static_cast<std::size_t>(picker->GetCellId())]);
      double p[3];
      picker->GetPickPosition(p);
      const Vec3 point{p[0], p[1], p[2]};
      report = io::point_report(solution_, cell, point, io::displayed_radiosity(solution_, cell, point));
    }
    state_.pick = report;
    state_.pick_text = io::point_report_text(report, solution_.unit);
    std::cout << "pick: " << state_.pick_text << std::flush;
    pick_actor_->SetInput(state_.pick_text.c_str());
    pick_actor_->SetVisibility(1);
    window_->Render();
  }

  void save_camera() {
    const std::filesystem::path path = next_camera_path(std::filesystem::current_path());
    io::write_camera_file(camera(), path);
    std::cout << "saved camera " << path.string() << "\n" << std::flush;
  }

  const ViewState& state() const { return state_; }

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
    // Flat: each triangle its cell's B, through the same tone map.
    for (std::size_t t = 0; t < triangle_cells_.size(); ++t) {
      const auto c = to_srgb8(solution_.cell_radiosity[static_cast<std::size_t>(triangle_cells_[t])] / kPi, scale_, ev_);
      std::copy(c.begin(), c.end(), cell_colors_->GetPointer(static_cast<vtkIdType>(t * 3)));
    }
    cell_colors_->Modified();
  }

  // The mapper's array, colour mode and lookup table for state_.show; the legend with it.
  void update_display() {
    const ShowState& sh = state_.show;
    if (!sh.false_colour) {
      // The bytes are already display colours: no lookup table in between.
      mapper_->SetColorModeToDirectScalars();
      mapper_->InterpolateScalarsBeforeMappingOff();
      if (sh.flat) {
        mapper_->SetScalarModeToUseCellFieldData();
        mapper_->SelectColorArray("display_srgb_cells");
      } else {
        mapper_->SetScalarModeToUsePointFieldData();
        mapper_->SelectColorArray("display_srgb");
      }
      bar_->SetVisibility(0);
      state_.legend_visible = false;
      return;
    }
    state_.scale = show_scale(solution_, sh);
    const std::vector<io::Colour8> colours = lookup_colours(kLookupColours);
    lut_->SetNumberOfTableValues(kLookupColours);
    for (int i = 0; i < kLookupColours; ++i) {
      const io::Colour8& c = colours[static_cast<std::size_t>(i)];
      lut_->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
    }
    lut_->SetNanColor(0.5, 0.5, 0.5, 1.0);
    if (sh.log) lut_->SetScaleToLog10();
    else lut_->SetScaleToLinear();
    lut_->SetRange(state_.scale.min, state_.scale.max);
    lut_->Modified();
    if (sh.flat) {
      const std::vector<double> v = io::cell_quantity(solution_, sh.quantity);
      for (std::size_t t = 0; t < triangle_cells_.size(); ++t)
        cell_values_->SetValue(static_cast<vtkIdType>(t), v[static_cast<std::size_t>(triangle_cells_[t])]);
      cell_values_->Modified();
      mapper_->SetScalarModeToUseCellFieldData();
      mapper_->SelectColorArray("quantity_cells");
    } else {
      const std::vector<double> v = point_quantity(solution_, sh.quantity);
      for (std::size_t p = 0; p < v.size(); ++p) point_values_->SetValue(static_cast<vtkIdType>(p), v[p]);
      point_values_->Modified();
      mapper_->SetScalarModeToUsePointFieldData();
      mapper_->SelectColorArray("quantity");
    }
    mapper_->SetColorModeToMapScalars();
    // Values interpolated, then mapped per fragment (a texture of the table): colours
    // are never blended between two values.
    mapper_->InterpolateScalarsBeforeMappingOn();
    mapper_->SetLookupTable(lut_);
    mapper_->UseLookupTableScalarRangeOn();
    bar_->SetTitle(state_.scale.title.c_str());
    bar_->SetVisibility(1);
    state_.legend_visible = true;
  }

  static constexpr int kLookupColours = 256;

  const BakedSolution& solution_;
  double scale_, ev_, step_;
  meshing::Camera start_;
  vtkSmartPointer<vtkPolyData> poly_;
  vtkSmartPointer<vtkUnsignedCharArray> colors_, cell_colors_;
  vtkSmartPointer<vtkDoubleArray> point_values_, cell_values_;
  std::vector<int> triangle_cells_;
  ViewState state_;
  vtkSmartPointer<vtkPolyDataMapper> mapper_;
  vtkSmartPointer<vtkLookupTable> lut_;
  vtkSmartPointer<vtkScalarBarActor> bar_;
  vtkSmartPointer<vtkTextActor> pick_actor_;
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
    const char raw = rwi->GetKeyCode();
    const char key = static_cast<char>(std::tolower(static_cast<unsigned char>(raw)));
    try {
      if (raw == 'S') {
        pipeline->save_camera();
      } else if (key == 'p') {
        int pos[2];
        rwi->GetEventPosition(pos);
        pipeline->pick(pos[0], pos[1]);
      } else if (pipeline->show_key(key)) {
        // handled: the shown array, scale or shading changed
      } else if (key == '+' || key == '=' || sym == "KP_Add" || sym == "plus") {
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

  // A left click that does not drag picks (orbiting stays a drag).
  void OnLeftButtonDown() override {
    if (this->Interactor) this->Interactor->GetEventPosition(down_);
    vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override {
    vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
    if (this->Interactor == nullptr || pipeline == nullptr) return;
    int up[2];
    this->Interactor->GetEventPosition(up);
    if (std::abs(up[0] - down_[0]) + std::abs(up[1] - down_[1]) > 2) return;
    try {
      pipeline->pick(up[0], up[1]);
    } catch (const std::exception& e) {
      std::cerr << "radiosity view: " << e.what() << "\n";
    }
  }

 private:
  int down_[2] = {0, 0};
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
  return render_view_frame_state(solution, camera, options, keys).image;
}

ViewFrame render_view_frame_state(const BakedSolution& solution, const std::optional<meshing::Camera>& camera,
                                  const ViewOptions& options, const std::string& keys, int mouse_x, int mouse_y) {
  detail::ViewPipeline pipeline(solution, camera, options, /*offscreen=*/true);
  pipeline.render();
  if (!keys.empty()) {
    // The same style as view(), fed through the interactor's event path, but the
    // interactor is never initialised: no event loop, no visible window.
    vtkNew<vtkRenderWindowInteractor> interactor;
    vtkNew<detail::WalkThroughStyle> style;
    style->pipeline = &pipeline;
    interactor->SetInteractorStyle(style);
    // The mouse in VTK's display coordinates (y from the bottom).
    interactor->SetEventPosition(mouse_x, options.height - 1 - mouse_y);
    for (const char key : keys) {
      std::string sym(1, key);
      if (key == '+') sym = "plus";
      if (key == '-') sym = "minus";
      interactor->SetKeyEventInformation(0, 0, key, 1, sym.c_str());
      interactor->InvokeEvent(vtkCommand::CharEvent, nullptr);
    }
  }
  pipeline.render();
  return {detail::grab(pipeline.window()), pipeline.state()};
}

}  // namespace rad::viewer
