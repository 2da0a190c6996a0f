// The only file that talks to OpenImageIO: built as a module (librad_oiio.so) that
// image_io.cpp opens with dlopen the first time an image is written. Debian's OpenImageIO
// loads ~260 shared libraries (ffmpeg, GDAL, DCMTK, OpenVDB, ...): linked into the binary,
// they cost every run 0.3-0.8 s before main(), although most runs write no image.
//
// C ABI, so that nothing of C++'s ABI crosses the dlopen boundary:
//   const char* rad_oiio_write(path, width, height, is_float, pixels)
// writes width x height RGB pixels (float or uint8, row 0 at the top) to `path`, the format
// from its extension; returns nullptr on success, else an error message that stays valid
// until the next call on the same thread.
#include <string>

#include <OpenImageIO/imageio.h>

namespace {

thread_local std::string g_error;

const char* fail(const std::string& message) {
  g_error = message.empty() ? std::string("OpenImageIO gave no reason") : message;
  return g_error.c_str();
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const char* rad_oiio_write(
    const char* path, int width, int height, int is_float, const void* pixels) {
  OIIO::ImageSpec spec(width, height, 3, is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (is_float) {
    // Linear float radiance as rendered: the HDR master that any later tone mapping
    // (or a measurement) starts from.
    spec.attribute("oiio:ColorSpace", "Linear");
    spec.attribute("compression", "zip");
  } else {
    spec.attribute("oiio:ColorSpace", "sRGB");
  }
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
