// The only file that talks to OpenImageIO.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <OpenImageIO/imageio.h>

#include "image_write.h"
#include "rad/meshing/atomic_file.h"
#include "rad/viewer/render.h"
#include "rad/viewer/tone_map.h"

namespace rad::viewer {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

std::string format_scale(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string oiio_error(const std::string& fallback) {
  std::string e = OIIO::geterror();
  return e.empty() ? fallback : e;
}

// Writes one image of `spec` from `pixels` (tightly packed, row 0 at the top) to `tmp`,
// a temporary path with the real extension, so OpenImageIO picks the format from it.
void write_with_oiio(const std::filesystem::path& tmp, const std::filesystem::path& shown,
                     const OIIO::ImageSpec& spec, const void* pixels) {
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) {
    throw std::runtime_error(shown.string() + ": cannot write image: " +
                             oiio_error("no OpenImageIO writer for this format"));
  }
  if (!out->open(tmp.string(), spec)) {
    throw std::runtime_error(shown.string() + ": cannot write image: " + out->geterror());
  }
  if (!out->write_image(spec.format, pixels)) {
    const std::string e = out->geterror();
    out->close();
    throw std::runtime_error(shown.string() + ": cannot write image: " + e);
  }
  if (!out->close()) {
    throw std::runtime_error(shown.string() + ": cannot write image: " + out->geterror());
  }
}

}  // namespace

namespace detail {

void write_srgb8_png(const std::vector<std::uint8_t>& rgb, int width, int height,
                     const std::filesystem::path& path, const std::string& description) {
  if (width < 1 || height < 1 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    throw std::runtime_error(path.string() + ": cannot write image: bad pixel buffer size");
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (!description.empty()) spec.attribute("ImageDescription", description);
  meshing::write_atomically(path, [&](const std::filesystem::path& tmp) {
    write_with_oiio(tmp, path, spec, rgb.data());
  });
}

}  // namespace detail

void check_image_format(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".png") {
    throw std::runtime_error("unsupported image format '" + path.extension().string() +
                             "' (use .png or .exr)");
  }
}

void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev) {
  write_image(image, path, scale, ev, "exposure scale=" + format_scale(scale * std::exp2(ev)));
}

void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev,
                 const std::string& description) {
  // Decide the format before anything touches the disk, so that a typo in the
  // extension leaves no file (not even a temporary) behind.
  check_image_format(path);
  const std::string ext = lower_extension(path);
  const std::size_t n = static_cast<std::size_t>(std::max(image.width, 0)) *
                        static_cast<std::size_t>(std::max(image.height, 0));
  if (image.width < 1 || image.height < 1 || image.rgb.size() != n * 3) {
    throw std::runtime_error(path.string() + ": cannot write image: it is " +
                             std::to_string(image.width) + "x" + std::to_string(image.height) +
                             " with " + std::to_string(image.rgb.size()) + " values");
  }

  if (ext == ".exr") {
    // Linear float radiance as rendered: the HDR master that any later tone mapping
    // (or a measurement) starts from.
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
    meshing::write_atomically(path, [&](const std::filesystem::path& tmp) {
      write_with_oiio(tmp, path, spec, image.rgb.data());
    });
    return;
  }

  std::vector<std::uint8_t> rgb8(n * 3);
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = to_srgb8({image.rgb[p * 3], image.rgb[p * 3 + 1], image.rgb[p * 3 + 2]},
                            scale, ev);
    std::copy(c.begin(), c.end(), rgb8.begin() + static_cast<std::ptrdiff_t>(p * 3));
  }
  detail::write_srgb8_png(rgb8, image.width, image.height, path, description);
}

}  // namespace rad::viewer
