// `radiosity render`: a picture of a baked solution, traced headless with Embree
// (render/trace.h: no X server, no GL), as linear .exr or exposed sRGB .png.
#include <filesystem>
#include <iostream>
#include <memory>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "rad/core/input_error.h"
#include "rad/core/path.h"
#include "commands.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"
#include "rad/io/camera_path.h"
#include "rad/io/image.h"
#include "rad/render/picture.h"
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
  // Measuring (issue 15): false colour, picking, tone curve, camera path.
  std::string false_colour, range, tone = "clamp", pick, path;
  bool log = false, flat = false, legend = true;
  CLI::Option* legend_flag = nullptr;
  int bands = 0;
};

// A bad value of a measuring flag: bad input (exit 2), naming the flag.
[[noreturn]] void bad_flag(const std::string& flag, const std::string& what) {
  throw CLI::ValidationError(flag, what);
}

// "MIN:MAX" -> the two numbers.
std::pair<double, double> parse_range(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) bad_flag("--range", "'" + text + "' is not MIN:MAX");
  const auto lo = parse_finite(text.substr(0, colon));
  const auto hi = parse_finite(text.substr(colon + 1));
  if (!lo || !hi) bad_flag("--range", "'" + text + "' is not MIN:MAX with two finite numbers");
  return {*lo, *hi};
}

// "X,Y" -> pixel (integers).
std::pair<int, int> parse_pick(const std::string& text) {
  const auto comma = text.find(',');
  const auto x = comma == std::string::npos ? std::nullopt : parse_finite(text.substr(0, comma));
  const auto y = comma == std::string::npos ? std::nullopt : parse_finite(text.substr(comma + 1));
  if (!x || !y || *x != std::floor(*x) || *y != std::floor(*y))
    bad_flag("--pick", "'" + text + "' is not X,Y (two whole pixel numbers)");
  return {static_cast<int>(*x), static_cast<int>(*y)};
}

nlohmann::json report_json(const io::PointReport& r, int x, int y) {
  nlohmann::json j = {{"x", x}, {"y", y}, {"hit", r.cell >= 0}};
  if (r.cell < 0) return j;
  j["surface"] = r.surface;
  j["cell"] = r.cell;
  j["point"] = {r.point.x, r.point.y, r.point.z};
  nlohmann::json values = nlohmann::json::object();
  for (const io::QuantityValue& v : r.values)
    values[io::quantity_name(v.quantity)] = {{"value", v.at_point}, {"cell_value", v.cell},
                                            {"unit", io::quantity_unit(v.quantity)}};
  j["values"] = values;
  return j;
}

int run_render(const RenderArgs& a) {
  if (a.output.empty() && a.pick.empty()) bad_flag("-o", "an output image is required (or --pick alone)");
  const bool exr = !a.output.empty() && core::lower_extension(a.output) == ".exr";
  if (!a.output.empty()) {
    try {
      io::check_image_format(a.output);
    } catch (const std::runtime_error& e) {
      throw CLI::ValidationError("-o", "'" + a.output + "': " + e.what());
    }
  }
  // Flag values checked before the solution is read (bad input: exit 2).
  render::PictureSettings ps;
  try {
    ps.tone = io::parse_tone_curve(a.tone);
  } catch (const std::invalid_argument& e) {
    bad_flag("--tone", e.what());
  }
  std::optional<io::Quantity> quantity;
  if (!a.false_colour.empty()) {
    try {
      quantity = io::parse_quantity(a.false_colour);
    } catch (const std::invalid_argument& e) {
      bad_flag("--false-colour", e.what());
    }
    if (exr) bad_flag("--false-colour", "a false-colour picture is 8-bit: write it as .png, not .exr");
  } else {
    for (const auto& [set, flag] : {std::pair{!a.range.empty(), "--range"}, {a.log, "--log"},
                                    {a.bands != 0, "--bands"}, {a.flat, "--flat"}, {a.legend_flag && a.legend_flag->count() > 0, "--legend/--no-legend"}})
      if (set) bad_flag(flag, std::string(flag) + " needs --false-colour QUANTITY");
  }
  if (exr && ps.tone != io::ToneCurve::clamp) bad_flag("--tone", ".exr is linear (no tone curve): use .png");
  std::optional<std::pair<double, double>> range;
  if (!a.range.empty()) range = parse_range(a.range);
  std::optional<std::pair<int, int>> pick;
  if (!a.pick.empty()) pick = parse_pick(a.pick);
  if (!a.path.empty() && a.output.empty()) bad_flag("--path", "--path needs -o (the frames' name pattern)");
  std::optional<io::CameraPath> path;
  if (!a.path.empty()) path = io::read_camera_path(a.path);  // file:line errors: exit 2

  const io::BakedSolution s = io::read_solution(a.solution);
  io::RenderOptions ro;
  ro.camera = pick_camera(a.camera, s, double(a.width) / a.height);
  ro.width = a.width;
  ro.height = a.height;
  ps.trace.samples_per_axis = a.samples;
  ps.trace.threads = a.threads;
  const io::Exposure exposure = exposure_from_flags(a.exposure);
  const double scale = io::exposure_scale(s, exposure);
  ps.exposure_scale = scale;
  ps.legend = a.legend;
  if (quantity && (*quantity == io::Quantity::irradiance || *quantity == io::Quantity::illuminance) &&
      s.cell_irradiance.size() != s.cells.size())
    throw core::InputError(a.solution, 0,
                           "has no irradiance per cell (written before it was stored): --false-colour " +
                               io::quantity_name(*quantity) + " needs it; bake the scene again");
  if (quantity) {
    render::FalseColourOptions fc;
    fc.quantity = *quantity;
    fc.flat = a.flat;
    fc.scale = render::auto_scale(s, *quantity, a.log, a.bands);
    if (range) {
      fc.scale.min = range->first;
      fc.scale.max = range->second;
    }
    try {
      io::check_false_colour_scale(fc.scale);
    } catch (const std::invalid_argument& e) {
      bad_flag(range ? "--range" : "--log", e.what());
    }
    ps.false_colour = fc;
  }

  nlohmann::json j = {{"command", "render"}, {"solution", a.solution}, {"output", a.output},
                      {"camera", ro.camera.name}, {"width", a.width}, {"height", a.height},
                      {"samples_per_axis", a.samples}, {"exposure_mode", io::exposure_mode_name(exposure.mode)},
                      {"exposure_value", exposure.value}, {"exposure_scale", scale},
                      {"tone", io::tone_curve_name(ps.tone)}};
  if (ps.false_colour) {
    j["false_colour"] = {{"quantity", io::quantity_name(*quantity)}, {"unit", io::quantity_unit(*quantity)},
                         {"min", ps.false_colour->scale.min}, {"max", ps.false_colour->scale.max},
                         {"log", a.log}, {"bands", a.bands}, {"flat", a.flat}, {"legend", ps.legend}};
  }
  if (pick) {
    io::PointReport r;
    try {
      r = render::pick_pixel(s, ro, pick->first, pick->second);
    } catch (const std::invalid_argument& e) {
      bad_flag("--pick", e.what());
    }
    j["pick"] = report_json(r, pick->first, pick->second);
    if (!a.json)
      std::cout << "pick " << pick->first << "," << pick->second << ": " << io::point_report_text(r, s.unit);
  }

  // One picture: io::write_image for .exr (linear) and the plain clamp, else the 8-bit
  // picture render_picture makes. A path: one per frame, named by io::frame_file.
  const std::string description = io::exposure_record(exposure, scale);
  auto write_frame = [&](const io::RenderOptions& opts, const fs::path& out) {
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    if (exr) {
      io::write_image(render::trace_render(s, opts, ps.trace), out, scale, 0, description);
      return;
    }
    const io::Picture8 p = render::render_picture(s, opts, ps);
    io::write_png8(p.rgb, p.width, p.height, out,
                   ps.false_colour ? "false colour " + io::quantity_title(*quantity) : description);
  };
  if (path) {
    const int first = path->keys.front().frame, last = path->keys.back().frame;
    nlohmann::json frames = nlohmann::json::array();
    for (int f = first; f <= last; ++f) {
      io::RenderOptions opts = ro;
      opts.camera = io::camera_at(*path, f);
      const fs::path out = io::frame_file(a.output, f);
      write_frame(opts, out);
      frames.push_back(out.string());
      if (!a.quiet && !a.json) std::cerr << "frame " << f << " of " << first << ".." << last << ": " << out.string() << "\n";
    }
    j["frames"] = frames;
    if (!a.json)
      std::cout << "rendered " << a.solution << " along " << a.path << " (" << frames.size() << " frames, "
                << a.width << "x" << a.height << ") to " << io::frame_file(a.output, first).string() << " .. "
                << io::frame_file(a.output, last).string() << "\n";
  } else if (!a.output.empty()) {
    write_frame(ro, a.output);
    if (!a.json)
      std::cout << "rendered " << a.solution << " from camera '" << ro.camera.name << "' (" << a.width << "x"
                << a.height << ", " << a.samples << "x" << a.samples << " samples a pixel"
                << (ps.false_colour ? ", false colour " + io::quantity_title(*quantity) : std::string())
                << ") to " << a.output << "\n";
  }
  j["exit_code"] = kExitOk;
  if (a.json) std::cout << j.dump(2) << "\n";
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand("render", "Render a baked solution to .png or .exr (headless: no display needed)");
  c->add_option("solution", a->solution, "Solution file (.vtp)")->required();
  c->add_option("-o,--output", a->output,
                "Image to write: .exr (linear radiance) or .png (sRGB); with --path the frames' pattern "
                "(out.png -> out_0000.png ...; a run of # is replaced by the frame number)");
  add_camera_flags(*c, a->camera);
  c->add_option("--width", a->width, "Image width in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  c->add_option("--height", a->height, "Image height in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  add_exposure_flags(*c, a->exposure);
  c->add_option("--samples", a->samples,
                "Rays per pixel along each axis (n x n, averaged: antialiased edges, no value blended across them)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  c->add_option("--threads", a->threads, "Worker threads (0: all cores)")->check(rad::app::non_negative_number());
  c->add_option("--false-colour", a->false_colour,
                "Picture of a quantity in false colour with a legend: radiosity, irradiance, illuminance, "
                "luminance or reflectance (.png)");
  c->add_option("--range", a->range, "False-colour range MIN:MAX (default: the values' range, rounded)");
  c->add_flag("--log", a->log, "False colour on a log10 scale");
  c->add_option("--bands", a->bands, "False colour in N flat bands (iso-lines at their edges; 0: continuous)")
      ->check(CLI::Range(0, 64));
  c->add_flag("--flat", a->flat, "False colour of each cell's own value (default smooth: interpolated within the cell)");
  a->legend_flag = c->add_flag("--legend,!--no-legend", a->legend,
              "With --false-colour: the legend panel (quantity, unit, range) on the right (default on)");
  c->add_option("--tone", a->tone, "Tone curve of the normal picture: clamp or filmic (ACES fit)")->capture_default_str();
  c->add_option("--pick", a->pick, "Print the surface, cell, point and every quantity under pixel X,Y");
  c->add_option("--path", a->path, "Camera path (TOML [[camera]] keyframes): writes a numbered image sequence");
  c->add_flag("-q,--quiet", a->quiet, "No progress or notes on stderr (the result line stays on stdout)");
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  return {c, [a] { return run_render(*a); }};
}

}  // namespace rad::app
