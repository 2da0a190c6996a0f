// `radiosity view`: the interactive window. The window is a separate program,
// radiosity-view (apps/radiosity-view), which links VTK's rendering and X11: the
// `radiosity` binary itself never loads them, so every other subcommand starts at once.
// This command checks for a display, then hands its arguments to that program.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "commands.h"

#ifndef RAD_VIEW_BINARY
#define RAD_VIEW_BINARY ""
#endif

namespace fs = std::filesystem;

namespace rad::app {
namespace {

fs::path view_binary() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path() / "radiosity-view";
    if (fs::exists(beside, ec)) return beside;
  }
  if (*RAD_VIEW_BINARY && fs::exists(RAD_VIEW_BINARY, ec)) return RAD_VIEW_BINARY;
  throw std::runtime_error("view: the window program radiosity-view is not installed beside " +
                           (ec ? std::string("radiosity") : exe.string()));
}

}  // namespace

Command add_view_command(CLI::App& app, int argc, char** argv) {
  struct ViewArgs {
    std::string solution;
    CameraFlags camera;
    int width = 1024, height = 768;
    double exposure = 0;
    bool quiet = false;
  };
  auto a = std::make_shared<ViewArgs>();
  auto* c = app.add_subcommand("view", "Walk through a baked solution in a window (needs a display)");
  c->add_option("solution", a->solution, "Solution file (.vtp)")->required();
  add_camera_flags(*c, a->camera);
  c->add_option("--width", a->width, "Window width in pixels")->check(CLI::Range(64, 16384))->capture_default_str();
  c->add_option("--height", a->height, "Window height in pixels")->check(CLI::Range(64, 16384))->capture_default_str();
  c->add_option("--exposure", a->exposure, "Starting exposure, EV stops on top of the automatic one")
      ->capture_default_str();
  c->add_flag("-q,--quiet", a->quiet, "Print nothing but what the keys ask for (h, c)");
  return {c, [a, argc, argv]() -> int {
            const char* display = std::getenv("DISPLAY");
            if (!display || !*display)
              throw std::runtime_error(
                  "view needs a display and DISPLAY is unset: run it on a desktop (or over ssh -X); "
                  "for pictures without one use `radiosity render`");
            const fs::path bin = view_binary();
            // radiosity-view takes the same arguments as `radiosity view` (after "view").
            std::vector<char*> args;
            args.push_back(const_cast<char*>(bin.c_str()));
            bool after = false;
            for (int i = 1; i < argc; ++i) {
              if (after) args.push_back(argv[i]);
              else if (std::string(argv[i]) == "view") after = true;
            }
            args.push_back(nullptr);
            ::execv(bin.c_str(), args.data());
            throw std::runtime_error("view: cannot start " + bin.string());
          }};
}

}  // namespace rad::app
