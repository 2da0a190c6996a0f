#pragma once
// Private helpers shared by render.cpp and view.cpp.
#include "rad/viewer/render.h"

class vtkRenderer;

namespace rad::viewer::detail {

/// The X connection (an Xlib Display*) every VTK window of this process uses, opened on
/// first use and kept open. Throws std::runtime_error when DISPLAY is unset or the
/// server cannot be reached. VTK rendering is single-threaded: so is this connection.
void* x_display();

/// Puts `camera` on the renderer's active camera and fits the clipping range to the
/// visible geometry. Throws std::runtime_error for a degenerate camera.
void apply_camera(vtkRenderer& renderer, const meshing::Camera& camera);

/// Length of the bounding-box diagonal of the points, 0 when there are none.
double scene_diagonal(const BakedSolution& solution);

}  // namespace rad::viewer::detail
