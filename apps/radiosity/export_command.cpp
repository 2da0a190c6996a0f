// `radiosity export`: a baked solution as a mesh for other tools (io/export.h): glTF 2.0
// (.glb/.gltf), OBJ with vertex colours, PLY; onto the radiosity mesh or the user's own;
// optionally with a lightmap (io/lightmap.h) as a linear EXR beside it and as the texture.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"
#include "rad/io/image.h"
#include "rad/io/lightmap.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

struct ExportArgs {
  std::string solution;
  std::string output;
  ExposureFlags exposure;
  std::string to_unit;
  std::string up = "y", output_up;
  bool triangulate = false;
  std::string onto = "solution";
  bool lightmap = false;
  io::LightmapOptions lightmap_options;
  bool quiet = false;
  bool json = false;
};

int run_export(const ExportArgs& a) {
  io::ExportOptions o;
  o.exposure = exposure_from_flags(a.exposure);
  o.to_unit = a.to_unit;
  o.up = a.up[0];
  o.output_up = a.output_up.empty() ? 0 : a.output_up[0];
  o.triangulate = a.triangulate;
  o.onto = a.onto == "input" ? io::ExportOptions::Onto::input : io::ExportOptions::Onto::solution;
  try {
    io::check_export(a.output, o);
  } catch (const std::exception& e) {
    throw CLI::ValidationError("-o", "'" + a.output + "': " + e.what());
  }
  const io::BakedSolution s = io::read_solution(a.solution);
  double scale = 0;
  try {
    scale = io::exposure_scale(s, o.exposure);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--exposure", e.what());
  }
  fs::path out(a.output);
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
  std::optional<io::Lightmap> lightmap;
  fs::path exr;
  if (a.lightmap) {
    if (s.input_polygons.empty())
      throw CLI::ValidationError("--lightmap", "'" + a.solution + "' has no input mesh (baked before it was recorded): bake it again");
    lightmap = io::build_lightmap(s, a.lightmap_options);
    exr = out.parent_path() / (out.stem().string() + "_lightmap.exr");
    io::write_lightmap(*lightmap, exr, 1.0);  // linear radiance: no exposure
    o.lightmap = &*lightmap;
    o.lightmap_exr = exr.filename();
  }
  io::export_mesh(s, out, o);
  if (a.json) {
    nlohmann::json j = {{"command", "export"},
                        {"solution", a.solution},
                        {"output", a.output},
                        {"onto", a.onto},
                        {"cells", s.cells.size()},
                        {"points", s.points.size()},
                        {"exposure_mode", io::exposure_mode_name(o.exposure.mode)},
                        {"exposure_value", o.exposure.value},
                        {"exposure_scale", scale},
                        {"exit_code", kExitOk}};
    if (lightmap) {
      j["lightmap_exr"] = exr.string();
      j["lightmap_size"] = {lightmap->image.width, lightmap->image.height};
      j["lightmap_texel_size"] = lightmap->texel_size;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "exported " << (a.onto == "input" ? std::to_string(s.input_polygons.size()) + " input polygons"
                                                   : std::to_string(s.cells.size()) + " elements")
              << " to " << a.output << " (" << io::exposure_record(o.exposure, scale) << ")";
    if (lightmap)
      std::cout << "; lightmap " << lightmap->image.width << "x" << lightmap->image.height << " texels of "
                << lightmap->texel_size << " " << s.unit << " in " << exr.string();
    std::cout << "\n";
  }
  return kExitOk;
}

}  // namespace

Command add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* c = app.add_subcommand("export", "Export a baked solution as a mesh: .glb/.gltf (glTF 2.0), .obj, .ply");
  c->add_option("solution", a->solution, "Solution file (.vtp)")->required();
  c->add_option("-o,--output", a->output, "Mesh to write: .glb, .gltf (+ .bin), .obj (+ .mtl) or .ply")->required();
  add_exposure_flags(*c, a->exposure);
  c->add_option("--to-unit", a->to_unit, "Output length unit (m, cm, mm, km, in, ft; glTF: m only; default: glTF m, else the scene's)");
  c->add_option("--up", a->up, "The scene's up axis (y: the bundled scenes; glTF output is always Y-up)")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  c->add_option("--output-up", a->output_up, "PLY/OBJ: convert to this up axis (default: keep the scene's)")
      ->check(CLI::IsMember({"y", "z"}));
  c->add_flag("--triangulate", a->triangulate, "PLY: triangles only (for readers such as trimesh)");
  c->add_option("--onto", a->onto, "solution: the radiosity mesh; input: the scene's own polygons")
      ->check(CLI::IsMember({"solution", "input"}))
      ->capture_default_str();
  c->add_flag("--lightmap", a->lightmap,
              "Also bake a lightmap atlas (one chart per input polygon): <stem>_lightmap.exr (linear) beside the "
              "output, and as the texture with UVs (PNG: beside .obj/.gltf, inside .glb)");
  c->add_option("--lightmap-resolution", a->lightmap_options.resolution, "Lightmap atlas width in texels")
      ->check(CLI::Range(8, 16384))
      ->capture_default_str();
  c->add_option("--lightmap-texel-size", a->lightmap_options.texel_size,
                "Lightmap texel size, scene units (default: from --lightmap-resolution)")
      ->check(rad::app::positive_number());
  c->add_option("--lightmap-padding", a->lightmap_options.padding, "Gutter texels around each chart")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  c->add_flag("-q,--quiet", a->quiet, "No progress or notes on stderr (the result line stays on stdout)");
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  return {c, [a] { return run_export(*a); }};
}

}  // namespace rad::app
