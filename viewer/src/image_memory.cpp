// PNG encoding into memory (for images embedded in a .glb), through OpenImageIO's I/O
// proxy; the same encoding as write_image's .png (image_io.cpp).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "export_support.h"
#include "rad/viewer/lightmap.h"
#include "rad/viewer/tone_map.h"

namespace rad::viewer::detail {

std::vector<std::uint8_t> lightmap_png(const Lightmap& lightmap, double scale) {
  const Image& image = lightmap.image;
  const std::size_t n = static_cast<std::size_t>(std::max(image.width, 0)) *
                        static_cast<std::size_t>(std::max(image.height, 0));
  if (image.width < 1 || image.height < 1 || image.rgb.size() != n * 3)
    throw std::runtime_error("lightmap: the image is " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " with " +
                             std::to_string(image.rgb.size()) + " values");
  std::vector<std::uint8_t> rgb8(n * 3);
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = to_srgb8({image.rgb[p * 3], image.rgb[p * 3 + 1], image.rgb[p * 3 + 2]}, scale, 0);
    for (int k = 0; k < 3; ++k) rgb8[p * 3 + static_cast<std::size_t>(k)] = c[static_cast<std::size_t>(k)];
  }
  OIIO::Filesystem::IOVecOutput memory;
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  void* proxy = &memory;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  auto out = OIIO::ImageOutput::create("lightmap.png");
  if (!out || !out->supports("ioproxy"))
    throw std::runtime_error("lightmap: this OpenImageIO cannot write PNG into memory");
  if (!out->open("lightmap.png", spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb8.data()) ||
      !out->close())
    throw std::runtime_error("lightmap: cannot encode PNG: " + out->geterror());
  const std::vector<unsigned char>& bytes = memory.buffer();
  return {bytes.begin(), bytes.end()};
}

}  // namespace rad::viewer::detail
