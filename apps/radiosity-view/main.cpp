// radiosity-view: the interactive window of `radiosity view` (which checks for a display
// and runs this program with its arguments). A program of its own because it links VTK's
// rendering and X11, which the `radiosity` binary never loads.
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "rad/core/input_error.h"
#include "rad/viewer/render.h"
#include "../radiosity/cli_common.h"
#include "../radiosity/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"radiosity-view: walk through a baked solution in a window (started by `radiosity view`)"};
  std::string solution;
  rad::app::CameraFlags camera;
  rad::viewer::ViewOptions options;
  app.add_option("solution", solution, "Solution file (.vtp)")->required();
  rad::app::add_camera_flags(app, camera);
  app.add_option("--width", options.width, "Window width in pixels")->check(CLI::Range(64, 16384));
  app.add_option("--height", options.height, "Window height in pixels")->check(CLI::Range(64, 16384));
  app.add_option("--exposure", options.exposure_ev, "Starting exposure, EV stops on top of the automatic one");
  bool quiet = false;  // the window prints only what its keys ask for
  app.add_flag("-q,--quiet", quiet, "Print nothing but what the keys ask for (h, c)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return rad::app::kExitInput;
  }
  try {
    rad::io::preload_image_module();  // before GL opens (screenshots): io/image.h
    const rad::io::BakedSolution s = rad::io::read_solution(solution);
    const rad::meshing::Camera cam =
        rad::app::pick_camera(camera, s, double(options.width) / options.height);
    rad::viewer::view(s, cam, options);
    return rad::app::kExitOk;
  } catch (const rad::core::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return rad::app::kExitInput;
  } catch (const CLI::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return rad::app::kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return rad::app::kExitRuntime;
  }
}
