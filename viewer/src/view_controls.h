#pragma once
// Private: the VTK-free parts of the interactive viewer (camera walking, colours,
// screenshot names), kept apart so that tests can check them without a window.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rad/io/false_colour.h"
#include "rad/io/quantity.h"
#include "rad/viewer/baked_solution.h"
#include "rad/viewer/render.h"

namespace rad::viewer::detail {

enum class Walk { forward, back, left, right, up, down };

/// Moves eye and look_at together by `step` scene units: forward/back along the view
/// direction, left/right along the view's right vector, up/down along the camera's
/// (orthogonalised) up vector. The view direction and fov are unchanged.
meshing::Camera walk(const meshing::Camera& camera, Walk direction, double step);

/// The walk step: 2% of the scene's bounding-box diagonal (1 for an empty scene).
double walk_step(const BakedSolution& solution);

/// 8-bit sRGB per point, width points.size()*3: to_srgb8(B/pi, scale, ev), the same tone
/// map as the PNG so the window and the files agree.
std::vector<std::uint8_t> point_colors(const BakedSolution& solution, double scale, double ev);

/// `folder`/radiosity_screenshot_<N>.png with the smallest N >= 1 not already taken, so
/// that screenshots of earlier sessions are never overwritten.
std::filesystem::path next_screenshot_path(const std::filesystem::path& folder);

/// `camera` as the flags `radiosity render` takes ("--eye X,Y,Z --look-at X,Y,Z --up X,Y,Z
/// --fov F", 9 digits): what key 'c' prints, so a view found in the window can be rendered.
std::string camera_flags(const meshing::Camera& camera);

/// The key and mouse help that 'h' prints.
std::string view_help();

// --- measuring (view_measure.cpp) -------------------------------------------------------

/// Applies a display key to `state` (ShowState, render.h): '1'..'5' show radiosity,
/// irradiance, illuminance, luminance, reflectance in false colour; 'f' false colour
/// on/off; 'l' log scale on/off; 'i' flat (cell values) / smooth. Returns whether the key
/// was one of these. A quantity the solution lacks (irradiance, illuminance without
/// cell_irradiance) is refused: std::runtime_error, the state unchanged.
bool apply_show_key(ShowState& state, char key, const BakedSolution& solution);

/// The legend's scale for `state`: io::auto_false_colour_scale over every cell's value of
/// the quantity (the default range of `radiosity render --false-colour`), titled
/// io::quantity_title.
io::FalseColourScale show_scale(const BakedSolution& solution, const ShowState& state);

/// Per point, the quantity at the point's B (point_radiosity) on the first cell that uses
/// it (io::quantity_at; the cells sharing a point share its shading class: one material).
/// Points no cell uses get 0.
std::vector<double> point_quantity(const BakedSolution& solution, io::Quantity quantity);

/// The solution cell of each triangle the window draws (make_geometry's triangles order).
std::vector<int> triangle_cells(const BakedSolution& solution);

/// The window's lookup table: n colours io::colour_map((i + 0.5) / n), i = 0..n-1.
std::vector<io::Colour8> lookup_colours(int n);

/// `folder`/radiosity_camera_<N>.toml with the smallest N >= 1 not taken (key 'S').
std::filesystem::path next_camera_path(const std::filesystem::path& folder);

}  // namespace rad::viewer::detail
