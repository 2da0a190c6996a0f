// Image files: format checks and tone mapping here; the pixels are written by OpenImageIO
// in a module opened on first use (oiio_module.cpp), so that a run that writes no image
// never loads it.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

#include <dlfcn.h>
#include <unistd.h>

#include "rad/core/atomic_file.h"
#include "rad/core/format.h"
#include "rad/core/path.h"
#include "rad/io/image.h"
#include "rad/io/tone_map.h"

#ifndef RAD_OIIO_MODULE_PATH
#define RAD_OIIO_MODULE_PATH ""
#endif

namespace rad::io {
namespace {

using core::lower_extension;

using WriteFn = const char* (*)(const char*, int, int, int, const void*, const char*);
using EncodeFn = const char* (*)(int, int, const void*, const char*, void (*)(void*, const void*, std::size_t), void*);

struct Module {
  WriteFn write = nullptr;
  EncodeFn encode_png = nullptr;
};

std::filesystem::path executable_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

// The module: $RAD_OIIO_MODULE if set, else librad_oiio.so beside the executable, else
// where the build put it. Opened once, never closed.
const Module& oiio() {
  static std::once_flag once;
  static Module fn;
  static std::string why;
  std::call_once(once, [] {
    std::vector<std::filesystem::path> candidates;
    if (const char* env = std::getenv("RAD_OIIO_MODULE"); env && *env) candidates.emplace_back(env);
    if (const auto dir = executable_dir(); !dir.empty()) candidates.push_back(dir / "librad_oiio.so");
    if (*RAD_OIIO_MODULE_PATH) candidates.emplace_back(RAD_OIIO_MODULE_PATH);
    for (const auto& c : candidates) {
      std::error_code ec;
      if (!std::filesystem::exists(c, ec)) {
        why += "\n  " + c.string() + ": not found";
        continue;
      }
      void* handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        const char* e = dlerror();
        why += "\n  " + c.string() + ": " + (e ? e : "dlopen failed");
        continue;
      }
      fn.write = reinterpret_cast<WriteFn>(dlsym(handle, "rad_oiio_write"));
      fn.encode_png = reinterpret_cast<EncodeFn>(dlsym(handle, "rad_oiio_encode_png"));
      if (fn.write && fn.encode_png) return;
      fn = Module{};
      why += "\n  " + c.string() + ": not the image module of this version (no rad_oiio_write/rad_oiio_encode_png)";
    }
  });
  if (!fn.write) throw std::runtime_error("cannot load the image module (OpenImageIO):" + why);
  return fn;
}

// Writes RGB pixels to `tmp` (a temporary path with the real extension: the module picks
// the format from it); errors name `shown`, the path the user asked for.
void write_pixels(const std::filesystem::path& tmp, const std::filesystem::path& shown, int width,
                  int height, bool is_float, const void* pixels, const std::string& description = "") {
  if (const char* e = oiio().write(tmp.c_str(), width, height, is_float ? 1 : 0, pixels, description.c_str()))
    throw std::runtime_error(shown.string() + ": cannot write image: " + e);
}

}  // namespace

void preload_image_module() { oiio(); }

void write_png8(const std::vector<std::uint8_t>& rgb, int width, int height,
                     const std::filesystem::path& path, const std::string& description) {
  if (width < 1 || height < 1 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    throw std::runtime_error(path.string() + ": cannot write image: bad pixel buffer size");
  core::write_atomically(path, [&](const std::filesystem::path& tmp) {
    write_pixels(tmp, path, width, height, false, rgb.data(), description);
  });
}

void check_image_format(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".png") {
    throw std::runtime_error("unsupported image format '" + path.extension().string() +
                             "' (use .png or .exr)");
  }
}

std::vector<std::uint8_t> encode_png8(const std::vector<std::uint8_t>& rgb, int width, int height,
                                      const std::string& description) {
  if (width < 1 || height < 1 ||
      rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3)
    throw std::runtime_error("cannot encode PNG: bad pixel buffer size");
  std::vector<std::uint8_t> bytes;
  auto sink = [](void* ctx, const void* data, std::size_t n) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(ctx);
    const auto* p = static_cast<const std::uint8_t*>(data);
    out->assign(p, p + n);
  };
  if (const char* e = oiio().encode_png(width, height, rgb.data(), description.c_str(), sink, &bytes))
    throw std::runtime_error(std::string("cannot encode PNG: ") + e);
  return bytes;
}

void write_image(const Image& image, const std::filesystem::path& path, double scale, double ev) {
  write_image(image, path, scale, ev, "exposure scale=" + core::format_exact(scale * std::exp2(ev)));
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
    core::write_atomically(path, [&](const std::filesystem::path& tmp) {
      write_pixels(tmp, path, image.width, image.height, true, image.rgb.data());
    });
    return;
  }

  std::vector<std::uint8_t> rgb8(n * 3);
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = to_srgb8({image.rgb[p * 3], image.rgb[p * 3 + 1], image.rgb[p * 3 + 2]},
                            scale, ev);
    std::copy(c.begin(), c.end(), rgb8.begin() + static_cast<std::ptrdiff_t>(p * 3));
  }
  write_png8(rgb8, image.width, image.height, path, description);
}

}  // namespace rad::io
