#pragma once
// Pictures of a baked solution: offscreen float renders, image files, PLY export and
// the interactive window. VTK and OpenImageIO stay behind this interface.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rad/viewer/baked_solution.h"

namespace rad::viewer {

struct RenderOptions {
  meshing::Camera camera;
  int width = 512;
  int height = 512;
};

/// A linear float RGB image, row 0 at the top. Pixels that see no surface hold 0.
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  ///< width*height*3, radiance L = B/pi (W/m^2/sr)
  std::vector<unsigned char> coverage;  ///< 1 where a surface was hit
};

/// Offscreen VTK render of the per-vertex radiosity as radiance L = B/pi, unlit,
/// interpolated across elements. Needs an X display (Xvfb is fine).
Image render(const BakedSolution& solution, const RenderOptions& options);

/// Writes `image` with OpenImageIO: .exr as linear float RGB (no tone mapping),
/// .png as 8-bit sRGB of L * scale * 2^ev (tone_map.h). Atomic (temporary file + rename).
void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev);

/// write_image with the PNG's ImageDescription text given (e.g. exposure_record() of the
/// Exposure used, export.h); the four-argument form records "exposure scale=<scale x 2^ev>".
/// Ignored for .exr (linear: no exposure applied).
void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev,
                 const std::string& description);

/// Throws the std::runtime_error write_image() would throw for an unsupported
/// extension ("unsupported image format '.bmp' (use .png or .exr)"), so that a caller
/// can refuse a bad output path before spending time on a render.
void check_image_format(const std::filesystem::path& path);

/// Exposure scale at EV 0 for a solution: auto_exposure_scale over the element radiances,
/// so that the PNG, the PLY colours and the window agree for one solution.
double solution_exposure_scale(const BakedSolution& solution);

/// The camera named `name` in the solution; throws std::runtime_error listing the names.
meshing::Camera find_camera(const BakedSolution& solution, const std::string& name);

/// A camera that frames the whole solution, for when it has none.
meshing::Camera default_camera(const BakedSolution& solution, double aspect);

/// Vertex-coloured PLY (binary little endian): x y z, float radiosity_r/g/b (W/m^2)
/// and uchar red/green/blue (sRGB after exposure). Atomic.
void export_ply(const BakedSolution& solution, const std::filesystem::path& path,
                double exposure_ev);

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
