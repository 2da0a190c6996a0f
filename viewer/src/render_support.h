#pragma once
// Private helpers shared by render.cpp and view.cpp.
#include "rad/viewer/baked_solution.h"

class vtkRenderer;

namespace rad::viewer::detail {

/// Throws std::runtime_error unless an X display is available to VTK.
void require_display();

/// Puts `camera` on the renderer's active camera and fits the clipping range to the
/// visible geometry. Throws std::runtime_error for a degenerate camera.
void apply_camera(vtkRenderer& renderer, const meshing::Camera& camera);

/// Length of the bounding-box diagonal of the points, 0 when there are none.
double scene_diagonal(const BakedSolution& solution);

}  // namespace rad::viewer::detail
