#pragma once
// VTK pictures of a baked solution: the offscreen VTK render, the interactive window and
// its offscreen twin. VTK and X11 stay behind this interface; the headless parts (images,
// cameras, exports) are in io/ and named here too.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rad/io/export.h"
#include "rad/io/image.h"

namespace rad::viewer {

using namespace rad::io;  // BakedSolution, Image, RenderOptions, cameras, exports

/// Offscreen VTK render of the per-vertex radiosity as radiance L = B/pi, unlit,
/// interpolated across elements. Needs an X display (Xvfb is fine).
Image render(const BakedSolution& solution, const RenderOptions& options);

/// Interactive window: orbit / walk through, key 'k' saves a screenshot. Returns when
/// the window is closed.
/// Mouse: left drag orbits about the focal point, wheel / right drag zooms, middle drag
/// (or shift+left) pans. Keys: w/s forward/back, a/d strafe, q/e down/up (steps of 2% of
/// the scene diagonal), +/- exposure by 0.5 EV, r back to the starting camera, k saves
/// radiosity_screenshot_<N>.png in the current folder, h prints help, Esc closes.
/// Starts from `camera` when given, else default_camera(). Needs an X display.
void view(const BakedSolution& solution, const std::optional<meshing::Camera>& camera);

/// Options of the interactive window and of its offscreen twin render_view_frame().
struct ViewOptions {
  std::string title;         ///< window title; empty: "radiosity - " + scene name from metadata
  double exposure_ev = 0;    ///< starting exposure, EV on top of solution_exposure_scale()
  int width = 1024;          ///< window size in pixels
  int height = 768;
};

/// view() with explicit options (the two-argument form uses ViewOptions{}).
void view(const BakedSolution& solution, const std::optional<meshing::Camera>& camera,
          const ViewOptions& options);

/// An 8-bit sRGB RGB picture, row 0 at the top, width*height*3 bytes.
struct Srgb8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// One frame of exactly what view() shows (same pipeline, vertex colours, camera and
/// exposure), rendered offscreen without an event loop, after typing `keys` into it:
/// each character is handled as the key press in view() would be (e.g. "ww+" walks two
/// steps forward and raises the exposure by 0.5 EV; 'k' writes a screenshot). For tests
/// and scripted pictures of the window. Needs an X display.
Srgb8Image render_view_frame(const BakedSolution& solution,
                             const std::optional<meshing::Camera>& camera,
                             const ViewOptions& options, const std::string& keys = "");

}  // namespace rad::viewer
