#include "vtk_support.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

namespace rad::viewer::detail {

vtkSmartPointer<vtkPolyData> make_geometry(const BakedSolution& solution) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(solution.points.size()));
  for (std::size_t i = 0; i < solution.points.size(); ++i) {
    const Vec3& p = solution.points[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x, p.y, p.z);
  }

  // Build offsets/connectivity directly: InsertNextCell per cell is slow for the
  // million-element meshes a fine bake produces.
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(solution.cells.size() + 1));
  std::size_t total = 0;
  for (const auto& c : solution.cells) total += c.size();
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(total));
  vtkIdType at = 0;
  offsets->SetValue(0, 0);
  for (std::size_t c = 0; c < solution.cells.size(); ++c) {
    for (int v : solution.cells[c]) {
      if (v < 0 || static_cast<std::size_t>(v) >= solution.points.size()) {
        throw std::runtime_error("cell " + std::to_string(c) + " refers to point " +
                                 std::to_string(v) + " of " +
                                 std::to_string(solution.points.size()));
      }
      connectivity->SetValue(at++, v);
    }
    offsets->SetValue(static_cast<vtkIdType>(c + 1), at);
  }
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
  const char* text = static_cast<const char*>(call_data);
  std::string& into = event == vtkCommand::ErrorEvent ? errors : warnings;
  if (!into.empty()) into += '\n';
  into += text ? text : "(no message)";
}

std::string VtkMessages::first_error() const {
  std::string e = errors.substr(0, errors.find('\n'));
  // VTK prefixes "ClassName (0x55...): "; the address means nothing to a user.
  const auto colon = e.find("): ");
  if (colon != std::string::npos) e = e.substr(colon + 3);
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
  return e;
}

}  // namespace rad::viewer::detail
