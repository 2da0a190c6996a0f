#include "vtk_support.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include "display_mesh.h"

namespace rad::io::detail {

vtkSmartPointer<vtkPolyData> make_geometry(const BakedSolution& solution, CellShape shape) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(solution.points.size()));
  for (std::size_t i = 0; i < solution.points.size(); ++i) {
    const Vec3& p = solution.points[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x, p.y, p.z);
  }

  for (std::size_t c = 0; c < solution.cells.size(); ++c) {
    for (int v : solution.cells[c]) {
      if (v < 0 || static_cast<std::size_t>(v) >= solution.points.size()) {
        throw std::runtime_error("cell " + std::to_string(c) + " refers to point " +
                                 std::to_string(v) + " of " +
                                 std::to_string(solution.points.size()));
      }
    }
  }
  // Build offsets/connectivity directly: InsertNextCell per cell is slow for the
  // million-element meshes a fine bake produces.
  std::vector<vtkIdType> offset_values{0}, connectivity_values;
  if (shape == CellShape::outlines) {
    for (const auto& c : solution.cells) {
      connectivity_values.insert(connectivity_values.end(), c.begin(), c.end());
      offset_values.push_back(static_cast<vtkIdType>(connectivity_values.size()));
    }
  } else {
    for (const auto& c : solution.cells) {
      for (const auto& t : display_triangles(solution.points, c)) {
        connectivity_values.insert(connectivity_values.end(), t.begin(), t.end());
        offset_values.push_back(static_cast<vtkIdType>(connectivity_values.size()));
      }
    }
  }
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(offset_values.size()));
  for (std::size_t i = 0; i < offset_values.size(); ++i) offsets->SetValue(static_cast<vtkIdType>(i), offset_values[i]);
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(connectivity_values.size()));
  for (std::size_t i = 0; i < connectivity_values.size(); ++i)
    connectivity->SetValue(static_cast<vtkIdType>(i), connectivity_values[i]);
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  polys->SetData(offsets, connectivity);

  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

void add_point_rgb(vtkPolyData& poly, const char* name, const std::vector<Rgb>& values,
                   double factor) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double t[3] = {values[i].r * factor, values[i].g * factor, values[i].b * factor};
    array->SetTypedTuple(static_cast<vtkIdType>(i), t);
  }
  poly.GetPointData()->AddArray(array);
}

void VtkMessages::watch(vtkObject* object) {
  object->AddObserver(vtkCommand::ErrorEvent, this);
  object->AddObserver(vtkCommand::WarningEvent, this);
}

void VtkMessages::Execute(vtkObject*, unsigned long event, void* call_data) {
  add(event == vtkCommand::ErrorEvent, static_cast<const char*>(call_data));
}

void VtkMessages::add(bool error, const char* message) {
  std::string text = message ? message : "(no message)";
  // "ERROR: In ./IO/XMLParser/vtkXMLParser.cxx, line 375\nvtkXMLDataParser (0x55..): msg"
  if (text.rfind("ERROR: In ", 0) == 0 || text.rfind("Warning: In ", 0) == 0) {
    const auto nl = text.find('\n');
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  }
  const auto colon = text.find("): ");
  if (colon != std::string::npos && text.find(" (0x") < colon) text = text.substr(colon + 3);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (echo || std::getenv("RAD_DEBUG_VTK"))
    std::fprintf(stderr, "VTK %s: %s\n", error ? "error" : "warning", text.c_str());
  (error ? errors : warnings).push_back(text);
}

namespace {

class CapturingOutputWindow : public vtkOutputWindow {
 public:
  static CapturingOutputWindow* New();
  vtkTypeMacro(CapturingOutputWindow, vtkOutputWindow)
  VtkMessages* sink = nullptr;
  void DisplayErrorText(const char* t) override { sink->add(true, t); }
  void DisplayWarningText(const char* t) override { sink->add(false, t); }
  void DisplayGenericWarningText(const char* t) override { sink->add(false, t); }
  void DisplayText(const char*) override {}  // plain/debug text: not ours to show
  void DisplayDebugText(const char*) override {}
};
vtkStandardNewMacro(CapturingOutputWindow);

std::recursive_mutex& output_window_mutex() {
  static std::recursive_mutex m;
  return m;
}

}  // namespace

ScopedVtkOutputCapture::ScopedVtkOutputCapture(VtkMessages& sink) {
  output_window_mutex().lock();
  previous_ = vtkOutputWindow::GetInstance();
  vtkNew<CapturingOutputWindow> capture;
  capture->sink = &sink;
  vtkOutputWindow::SetInstance(capture);
  // vtkLogger has no getter for the stderr level; the overall cutoff equals it unless
  // someone added log files or callbacks, which then keep working as before.
  previous_verbosity_ = static_cast<int>(vtkLogger::GetCurrentVerbosityCutoff());
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
}

ScopedVtkOutputCapture::~ScopedVtkOutputCapture() {
  vtkLogger::SetStderrVerbosity(static_cast<vtkLogger::Verbosity>(previous_verbosity_));
  vtkOutputWindow::SetInstance(static_cast<vtkOutputWindow*>(previous_.GetPointer()));
  output_window_mutex().unlock();
}

}  // namespace rad::io::detail
