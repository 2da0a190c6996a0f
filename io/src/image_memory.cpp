// The lightmap's PNG in memory (for images embedded in a .glb): exposed like write_image's
// .png and encoded by the image module (image_io.cpp).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/io/image.h"

#include "export_support.h"
#include "rad/io/lightmap.h"
#include "rad/io/tone_map.h"

namespace rad::io::detail {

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
  return encode_png8(rgb8, image.width, image.height);
}

}  // namespace rad::io::detail
