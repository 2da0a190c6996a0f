// The process's one X connection for VTK windows. Kept apart: Xlib's macros (None,
// Status, Bool, ...) must not meet VTK's headers.
//
// Why share and keep one: VTK 9.1 opens and closes a connection per window, and an X
// server with no clients left resets itself; a window created during that reset gets
// "bad X server connection" and VTK calls abort(). Under xvfb-run, where our process is
// the only client, that happens between two renders about one time in ten. Holding one
// connection for the process's lifetime keeps the server from ever resetting under us,
// and opening it ourselves first turns an unreachable display into an exception
// instead of VTK's abort().
#include <X11/Xlib.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

#include "render_support.h"

namespace rad::viewer::detail {

void* x_display() {
  static std::mutex mutex;
  static Display* display = nullptr;  // never closed: process lifetime on purpose
  const std::lock_guard<std::mutex> lock(mutex);
  if (display != nullptr) return display;
  const char* name = std::getenv("DISPLAY");
  if (name == nullptr || *name == '\0') {
    throw std::runtime_error(
        "rendering needs an X display and DISPLAY is not set (this VTK build has no "
        "EGL/OSMesa); run under `xvfb-run -a`");
  }
  display = XOpenDisplay(nullptr);
  if (display == nullptr) {
    throw std::runtime_error(std::string("cannot open the X display '") + name +
                             "' for rendering; run under `xvfb-run -a`");
  }
  return display;
}

}  // namespace rad::viewer::detail
