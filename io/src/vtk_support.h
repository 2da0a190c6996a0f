#pragma once
// Private to the viewer: the one place where BakedSolution meets VTK types.
#include <string>
#include <vector>

#include <vtkCommand.h>
#include <vtkSmartPointer.h>

#include "rad/io/baked_solution.h"

class vtkObject;
class vtkPolyData;

namespace rad::io::detail {

/// How make_geometry gives the cells to VTK.
enum class CellShape {
  outlines,   ///< one polygon per cell: what the .vtp stores
  triangles,  ///< display_triangles() of each cell: what is drawn (VTK draws a polygon
              ///< as a fan, which would lose a corner inserted at a T-junction)
};

/// Points (double precision, so a .vtp round trip is exact) and the cells.
vtkSmartPointer<vtkPolyData> make_geometry(const BakedSolution& solution, CellShape shape = CellShape::outlines);

/// Adds a 3-component double point array `name` holding point_radiosity * factor.
void add_point_rgb(vtkPolyData& poly, const char* name, const std::vector<Rgb>& values,
                   double factor);

/// Collects the ErrorEvent / WarningEvent messages of the VTK objects it observes.
/// Observing also stops VTK from printing them itself, so a bad input file ends in one
/// exception with the reason instead of a spray of "vtkXMLParser (0x...)" lines.
/// Set RAD_DEBUG_VTK=1 in the environment to see every captured message on stderr.
class VtkMessages : public vtkCommand {
 public:
  static VtkMessages* New() { return new VtkMessages; }
  void watch(vtkObject* object);
  void Execute(vtkObject* caller, unsigned long event, void* call_data) override;
  void add(bool error, const char* text);
  bool has_errors() const { return !errors.empty(); }
  /// The first error; empty when none.
  std::string first_error() const { return errors.empty() ? std::string() : errors.front(); }
  /// Messages as a user should read them: VTK's "ERROR: In <source file>, line N" and
  /// "ClassName (0x...): " prefixes, which point into VTK's sources, are removed.
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
  /// Also print each message to stderr as it arrives (the interactive window, where no
  /// exception will report it).
  bool echo = false;
};

/// While alive, VTK messages that no observer catches (those of objects VTK creates
/// internally, such as the XML reader's zlib decompressor) go to `sink` instead of
/// stderr. VTK 9.1 prints those through two process-wide channels, the vtkOutputWindow
/// and vtkLogger's stderr sink: the first is swapped, the second muted. Scopes are
/// serialised by a mutex; use one around a read/write/render, not an event loop.
class ScopedVtkOutputCapture {
 public:
  explicit ScopedVtkOutputCapture(VtkMessages& sink);
  ~ScopedVtkOutputCapture();
  ScopedVtkOutputCapture(const ScopedVtkOutputCapture&) = delete;
  ScopedVtkOutputCapture& operator=(const ScopedVtkOutputCapture&) = delete;

 private:
  vtkSmartPointer<vtkObject> previous_;
  int previous_verbosity_ = 0;
};

}  // namespace rad::io::detail
