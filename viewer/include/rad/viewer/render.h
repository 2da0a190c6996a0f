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
#include "rad/io/false_colour.h"
#include "rad/io/image.h"
#include "rad/io/quantity.h"

namespace rad::viewer {

using namespace rad::io;  // BakedSolution, Image, RenderOptions, cameras, exports

/// Offscreen VTK render of the per-vertex radiosity as radiance L = B/pi, unlit,
/// interpolated across elements. Needs an X display (Xvfb is fine).
Image render(const BakedSolution& solution, const RenderOptions& options);

/// What the window colours its surfaces by (keys 1-5, f, l, i).
struct ShowState {
  bool false_colour = false;  ///< false: the exposed radiance picture
  io::Quantity quantity = io::Quantity::radiosity;
  bool log = false;           ///< log10 lookup table
  bool flat = false;          ///< cell values (no interpolation) instead of smooth
};

/// Interactive window: orbit / walk through, key 'k' saves a screenshot. Returns when
/// the window is closed.
/// Mouse: left drag orbits about the focal point, wheel / right drag zooms, middle drag
/// (or shift+left) pans. Keys: w/s forward/back, a/d strafe, q/e down/up (steps of 2% of
/// the scene diagonal), +/- exposure by 0.5 EV, r back to the starting camera, k saves
/// radiosity_screenshot_<N>.png in the current folder, h prints help, Esc closes.
/// Measuring: 1-5 false colour of radiosity / irradiance / illuminance / luminance /
/// reflectance with a scalar bar legend (quantity and unit), f false colour on/off, l log
/// scale, i flat / smooth, p (or a left click without dragging) picks the surface under
/// the mouse (surface, cell, point and every quantity with units, printed and shown in
/// the window), c prints the camera as render flags, S (shift+s) saves it as a camera
/// file radiosity_camera_<N>.toml (io/camera_path.h).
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

/// What the window shows after the keys of render_view_frame_state.
struct ViewState {
  ShowState show;
  io::FalseColourScale scale;      ///< the legend's range and title (when false colour)
  bool legend_visible = false;     ///< the scalar bar is shown
  io::PointReport pick;            ///< the last pick (cell -1: none, or a miss)
  std::string pick_text;           ///< what the pick printed and shows in the window
};

struct ViewFrame {
  Srgb8Image image;
  ViewState state;
};

/// render_view_frame with the mouse at pixel (mouse_x, mouse_y) (row 0 at the top) for
/// the keys that use it ('p'), returning the frame and what the window shows.
ViewFrame render_view_frame_state(const BakedSolution& solution, const std::optional<meshing::Camera>& camera,
                                  const ViewOptions& options, const std::string& keys, int mouse_x = -1,
                                  int mouse_y = -1);

}  // namespace rad::viewer
