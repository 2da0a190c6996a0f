#pragma once
// Private to the viewer: the one place where BakedSolution meets VTK types.
#include <string>

#include <vtkCommand.h>
#include <vtkSmartPointer.h>

#include "rad/viewer/baked_solution.h"

class vtkObject;
class vtkPolyData;

namespace rad::viewer::detail {

/// Points (double precision, so a .vtp round trip is exact) and one polygon per cell.
vtkSmartPointer<vtkPolyData> make_geometry(const BakedSolution& solution);

/// Adds a 3-component double point array `name` holding point_radiosity * factor.
void add_point_rgb(vtkPolyData& poly, const char* name, const std::vector<Rgb>& values,
                   double factor);

/// Collects the ErrorEvent / WarningEvent messages of the VTK objects it observes.
/// Observing also stops VTK from printing them itself, so a bad input file ends in one
/// exception with the reason instead of a spray of "vtkXMLParser (0x...)" lines.
class VtkMessages : public vtkCommand {
 public:
  static VtkMessages* New() { return new VtkMessages; }
  void watch(vtkObject* object);
  void Execute(vtkObject* caller, unsigned long event, void* call_data) override;
  bool has_errors() const { return !errors.empty(); }
  /// The first error, without VTK's "in file ..., line ..." prefix; empty when none.
  std::string first_error() const;
  std::string errors;
  std::string warnings;
};

}  // namespace rad::viewer::detail
