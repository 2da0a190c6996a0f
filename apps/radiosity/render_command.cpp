// `radiosity render`: a picture of a baked solution, traced headless with Embree
// (render/trace.h: no X server, no GL), as linear .exr or exposed sRGB .png.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"
#include "rad/io/image.h"
#include "rad/render/trace.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

struct RenderArgs {
  std::string solution;
  std::string output;
  CameraFlags camera;
  int width = 512;
  int height = 512;
  ExposureFlags exposure;
  int samples = 3;
  int threads = 0;
  bool quiet = false;
  bool json = false;
};

int run_render(const RenderArgs& a) {
  try {
    io::check_image_format(a.output);
  } catch (const std::runtime_error& e) {
    throw CLI::ValidationError("-o", "'" + a.output + "': " + e.what());
  }
  const io::BakedSolution s = io::read_solution(a.solution);
  io::RenderOptions ro;
  ro.camera = pick_camera(a.camera, s, double(a.width) / a.height);
  ro.width = a.width;
  ro.height = a.height;
  render::TraceOptions to;
  to.samples_per_axis = a.samples;
  to.threads = a.threads;
  const io::Image img = render::trace_render(s, ro, to);
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  const io::Exposure exposure = exposure_from_flags(a.exposure);
  const double scale = io::exposure_scale(s, exposure);
  io::write_image(img, out, scale, 0, io::exposure_record(exposure, scale));
  if (a.json) {
    nlohmann::json j = {{"command", "render"}, {"solution", a.solution}, {"output", a.output},
                        {"camera", ro.camera.name}, {"width", a.width}, {"height", a.height},
                        {"samples_per_axis", a.samples}, {"exposure_mode", io::exposure_mode_name(exposure.mode)}, {"exposure_value", exposure.value},
                        {"exposure_scale", scale},
                        {"exit_code", kExitOk}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "rendered " << a.solution << " from camera '" << ro.camera.name << "' (" << a.width << "x"
              << a.height << ", " << a.samples << "x" << a.samples << " samples a pixel) to " << a.output << "\n";
  }
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand("render", "Render a baked solution to .png or .exr (headless: no display needed)");
  c->add_option("solution", a->solution, "Solution file (.vtp)")->required();
  c->add_option("-o,--output", a->output, "Image to write: .exr (linear radiance) or .png (sRGB)")->required();
  add_camera_flags(*c, a->camera);
  c->add_option("--width", a->width, "Image width in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  c->add_option("--height", a->height, "Image height in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  add_exposure_flags(*c, a->exposure);
  c->add_option("--samples", a->samples,
                "Rays per pixel along each axis (n x n, averaged: antialiased edges, no value blended across them)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  c->add_option("--threads", a->threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", a->quiet, "No progress or notes on stderr (the result line stays on stdout)");
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  return {c, [a] { return run_render(*a); }};
}

}  // namespace rad::app
