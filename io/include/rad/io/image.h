#pragma once
// Pictures as plain values: the camera request, the linear float image, image files, and
// the exposure and cameras every picture of a solution shares (render, export, window).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rad/io/baked_solution.h"

namespace rad::io {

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

/// Writes `image`: .exr as linear float RGB (no tone mapping), .png as 8-bit sRGB of
/// L * scale * 2^ev (tone_map.h); the extension's case does not matter. Atomic (temporary
/// file + rename). The pixels go through OpenImageIO, in a module (librad_oiio.so) opened on
/// the first image written. Throws std::runtime_error.
/// The PNG records "exposure scale=<scale x 2^ev>" as its ImageDescription.
void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev);

/// write_image with the PNG's ImageDescription text given (e.g. exposure_record() of the
/// Exposure used, export.h). Ignored for .exr (linear: no exposure applied).
void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev,
                 const std::string& description);

/// Opens the image module now instead of at the first image written (a no-op once it is
/// open; throws what write_image would). For programs that also open GL through X (the
/// window, the VTK render tests): opened after Mesa's GLX driver, the module's
/// initialisation leaves allocations of X and the driver unreachable -- harmless, but
/// LeakSanitizer reports them; opened first, it does not.
void preload_image_module();

/// 8-bit sRGB RGB (row 0 at the top, width*height*3 bytes) as a PNG, atomically.
/// A non-empty `description` is stored as the PNG's ImageDescription text.
void write_png8(const std::vector<std::uint8_t>& rgb, int width, int height,
                const std::filesystem::path& path, const std::string& description = "");

/// The same PNG encoded into memory (an image embedded in a .glb).
std::vector<std::uint8_t> encode_png8(const std::vector<std::uint8_t>& rgb, int width, int height,
                                      const std::string& description = "");

/// Throws the std::runtime_error write_image() would throw for an unsupported
/// extension ("unsupported image format '.bmp' (use .png or .exr)"), so that a caller
/// can refuse a bad output path before spending time on a render.
void check_image_format(const std::filesystem::path& path);

/// Exposure scale at EV 0 for a solution: auto_exposure_scale over the element radiances,
/// so that the PNG, the exported colours and the window agree for one solution.
double solution_exposure_scale(const BakedSolution& solution);

/// The camera named `name` in the solution; throws std::runtime_error listing the names.
meshing::Camera find_camera(const BakedSolution& solution, const std::string& name);

/// A camera that frames the whole solution, for when it has none.
meshing::Camera default_camera(const BakedSolution& solution, double aspect);

/// Throws std::runtime_error for a camera no view can be made from: eye == look_at, up
/// parallel to the view direction, non-finite values, fov_deg outside (0, 180).
void check_camera(const meshing::Camera& camera);

}  // namespace rad::io
