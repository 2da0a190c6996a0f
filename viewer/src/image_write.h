#pragma once
// Private: 8-bit image writing shared by write_image (.png) and the viewer's screenshots,
// so that OpenImageIO stays inside image_io.cpp.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rad::viewer::detail {

/// Writes 8-bit sRGB RGB (row 0 at the top, width*height*3 bytes) as a PNG, atomically.
/// A non-empty `description` is stored as the PNG's ImageDescription text.
void write_srgb8_png(const std::vector<std::uint8_t>& rgb, int width, int height,
                     const std::filesystem::path& path, const std::string& description = "");

}  // namespace rad::viewer::detail
