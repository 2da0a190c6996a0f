// The only file that talks to OpenImageIO: built as a module (librad_oiio.so) that
// image_io.cpp opens with dlopen the first time an image is written. Debian's OpenImageIO
// loads ~260 shared libraries (ffmpeg, GDAL, DCMTK, OpenVDB, ...): linked into the binary,
// they cost every run 0.3-0.8 s before main(), although most runs write no image.
//
// C ABI, so that nothing of C++'s ABI crosses the dlopen boundary:
//   const char* rad_oiio_write(path, width, height, is_float, pixels, description)
// writes width x height RGB pixels (float or uint8, row 0 at the top) to `path`, the format
// from its extension (a non-empty description becomes the ImageDescription text);
//   const char* rad_oiio_encode_png(width, height, pixels, description, sink, context)
// encodes uint8 RGB pixels as a PNG in memory and hands the bytes to sink(context, data, n).
// Both return nullptr on success, else an error message that stays valid until the next
// call on the same thread.
#include <cstddef>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>

#include <OpenImageIO/imageio.h>

namespace {

thread_local std::string g_error;

const char* fail(const std::string& message) {
  g_error = message.empty() ? std::string("OpenImageIO gave no reason") : message;
  return g_error.c_str();
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const char* rad_oiio_write(
    const char* path, int width, int height, int is_float, const void* pixels, const char* description) {
  OIIO::ImageSpec spec(width, height, 3, is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (is_float) {
    // Linear float radiance as rendered: the HDR master that any later tone mapping
    // (or a measurement) starts from.
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
  } else {
    spec.attribute("oiio:ColorSpace", "sRGB");
  }
  if (description && *description) spec.attribute("ImageDescription", description);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    const std::string e = OIIO::geterror();
    return fail(e.empty() ? "no OpenImageIO writer for this format" : e);
  }
  if (!out->open(path, spec)) return fail(out->geterror());
  if (!out->write_image(spec.format, pixels)) {
    const std::string e = out->geterror();
    out->close();
    return fail(e);
  }
  if (!out->close()) return fail(out->geterror());
  return nullptr;
}

extern "C" __attribute__((visibility("default"))) const char* rad_oiio_encode_png(
    int width, int height, const void* pixels, const char* description,
    void (*sink)(void*, const void*, std::size_t), void* context) {
  OIIO::Filesystem::IOVecOutput memory;
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (description && *description) spec.attribute("ImageDescription", description);
  void* proxy = &memory;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  auto out = OIIO::ImageOutput::create("memory.png");
  if (!out || !out->supports("ioproxy")) return fail("this OpenImageIO cannot write PNG into memory");
  if (!out->open("memory.png", spec) || !out->write_image(OIIO::TypeDesc::UINT8, pixels) || !out->close())
    return fail(out->geterror());
  const std::vector<unsigned char>& bytes = memory.buffer();
  sink(context, bytes.data(), bytes.size());
  return nullptr;
}
