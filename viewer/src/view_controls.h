#pragma once
// Private: the VTK-free parts of the interactive viewer (camera walking, colours,
// screenshot names), kept apart so that tests can check them without a window.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rad/viewer/baked_solution.h"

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

}  // namespace rad::viewer::detail
