#pragma once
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
void view(const BakedSolution& solution, const std::optional<meshing::Camera>& camera);

}  // namespace rad::viewer
