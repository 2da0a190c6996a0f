// `radiosity reference SCENE`: flags in, the path tracer (rad/solver/reference.h) run,
// files out. Every output is computed before the first is written, and each is written
// atomically, so bad input or a failed run leaves no partial file.
#include "reference_command.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "commands.h"
#include "rad/core/format.h"
#include "rad/meshing/atomic_file.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/input_error.h"
#include "rad/meshing/probe_points.h"
#include "rad/meshing/scene.h"
#include "rad/solver/reference.h"
#include "rad/io/image.h"

namespace fs = std::filesystem;

namespace rad::app {
namespace {

struct Args {
  std::string scene, unit = "m";
  std::string surfaces_csv, points_csv, values_csv, image;
  CameraFlags view;  // --camera, --eye/--look-at/--up/--fov (options added below, for --image)
  int width = 256, height = 256;
  bool no_antialias = false;
  std::string samples, rel_error, max_seconds;  // parsed here: exit 2 with a clear message
  std::uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;
};
Args g_args;

std::atomic<bool>& g_cancel = cancel_flag();  // Ctrl-C: stop, write what was computed

std::string g(double v, int digits = 4) { return format_g(v, digits); }
std::string g10(double v) { return format_g(v, 10); }

std::string seconds_text(double s) {
  if (s < 0) return "?";
  if (s < 120) return g(s, 3) + " s";
  if (s < 7200) return g(s / 60, 3) + " min";
  return g(s / 3600, 3) + " h";
}

double parse_number(const std::string& flag, const std::string& text, bool positive) {
  const std::optional<double> v = parse_finite(text);
  if (!v || (positive ? !(*v > 0) : !(*v >= 0)))
    throw CLI::ValidationError(flag, "'" + text + "' is not a " + (positive ? "positive" : "non-negative") +
                                         " finite number");
  return *v;
}



void write_text(const fs::path& path, const std::string& text) {
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  meshing::write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out << text;
    out.close();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

void triple(std::ostream& o, const meshing::Rgb& c) { o << ',' << g10(c.r) << ',' << g10(c.g) << ',' << g10(c.b); }

meshing::Camera pick_camera(const Args& a, const meshing::Scene& scene) {
  if (std::optional<meshing::Camera> given = command_line_camera(a.view)) return *given;
  if (scene.cameras.empty())
    throw meshing::InputError(a.scene, 0, "has no cameras: give --camera NAME or --eye X,Y,Z --look-at X,Y,Z");
  meshing::Camera c = scene.cameras.front();
  if (!a.view.camera.empty()) {
    bool found = false;
    for (const auto& k : scene.cameras)
      if (k.name == a.view.camera) c = k, found = true;
    if (!found) {
      std::string names;
      for (const auto& k : scene.cameras) names += (names.empty() ? "'" : ", '") + k.name + "'";
      throw CLI::ValidationError("--camera", "no camera named '" + a.view.camera + "' in " + a.scene + " (cameras: " +
                                                 names + ")");
    }
  }
  if (a.view.fov > 0) c.fov_deg = a.view.fov;
  return c;
}

int run(const Args& a) {
  // Every flag is checked before the (long) work starts.
  if (a.surfaces_csv.empty() && a.points_csv.empty() && a.image.empty())
    throw CLI::ValidationError("reference", "nothing to compute: give --surfaces, --points with --out, or --image");
  if (a.points_csv.empty() != a.values_csv.empty())
    throw CLI::ValidationError("--points/--out", "give both --points PTS.csv and --out VALUES.csv");
  if (!a.image.empty() && fs::path(a.image).extension() != ".exr")
    throw CLI::ValidationError("--image", "'" + a.image + "': the reference image is written as .exr (linear radiance)");
  solver::ReferenceStop stop;
  if (!a.samples.empty()) {
    const double s = parse_number("--samples", a.samples, true);
    if (s != std::floor(s) || s > 1e15) throw CLI::ValidationError("--samples", "'" + a.samples + "' is not a whole number >= 1");
    stop.samples = static_cast<std::uint64_t>(s);
  }
  if (!a.rel_error.empty()) {
    stop.rel_error = parse_number("--rel-error", a.rel_error, true);
    if (stop.rel_error >= 1) throw CLI::ValidationError("--rel-error", "'" + a.rel_error + "' must be below 1");
  }
  if (!a.max_seconds.empty()) stop.max_seconds = parse_number("--max-seconds", a.max_seconds, false);
  if (stop.samples == 0 && stop.rel_error == 0) stop.rel_error = 0.01;

  meshing::Scene scene = meshing::load_scene(a.scene, a.unit);
  meshing::validate_scene(scene);
  for (const auto& w : scene.warnings) std::cerr << "warning: " << w << "\n";
  std::optional<meshing::Camera> camera;
  if (!a.image.empty()) camera = pick_camera(a, scene);
  std::vector<meshing::ProbePointRow> rows;
  if (!a.points_csv.empty()) rows = meshing::read_probe_points(a.points_csv);

  const meshing::Hierarchy tri = meshing::build_input_triangulation(scene);
  const solver::ReferenceTracer tracer(scene, tri);

  solver::ReferenceSettings settings;
  settings.seed = a.seed;
  settings.threads = a.threads;
  settings.cancel = &g_cancel;
  const bool tty = ::isatty(fileno(stderr)) != 0;
  double last = -1e9;
  auto progress = [&](const solver::ReferenceProgress& p) {
    if (a.quiet) return;
    if (!tty && p.elapsed_seconds - last < 2.0) return;
    last = p.elapsed_seconds;
    std::ostringstream line;
    line << "  " << p.stage << "  " << p.samples << " paths, " << p.items_done << "/" << p.items << " done";
    if (p.worst_rel_error > 0 && std::isfinite(p.worst_rel_error)) line << ", worst rel. s.e. " << g(p.worst_rel_error, 3);
    line << "  " << seconds_text(p.elapsed_seconds);
    if (p.eta_seconds >= 0) line << ", ~" << seconds_text(p.eta_seconds) << " left";
    if (tty) std::cerr << "\r" << line.str() << "\033[K" << std::flush;
    else std::cerr << line.str() << "\n";
  };
  auto end_stage = [&] {
    if (tty && !a.quiet) std::cerr << "\n";
  };
  std::ostringstream summary;
  summary << "reference summary: " << a.scene << " (seed " << a.seed << ")\n";
  bool time_limit = false;  // a stage stopped before its --samples / --rel-error: exit 1
  auto report = [&](const std::string& what, const solver::ReferenceRun& r) {
    time_limit |= r.stop_reason == "time limit";
    summary << "  " << what << ": " << r.paths << " paths, " << r.rays << " rays, " << seconds_text(r.seconds)
            << ", worst relative standard error " << g(r.worst_rel_error, 3) << " (stopped: " << r.stop_reason << ")\n";
  };

  std::optional<CancelScope> cancel_scope;
  cancel_scope.emplace();
  std::string surfaces_text, values_text;
  std::optional<io::Image> image;

  if (!a.surfaces_csv.empty()) {
    solver::ReferenceRun run;
    const auto surf = tracer.surfaces(stop, settings, progress, &run);
    end_stage();
    std::ostringstream o;
    o << "surface,area,rho_r,rho_g,rho_b,E_r,E_g,E_b,B_r,B_g,B_b,se_r,se_g,se_b\n";
    for (const auto& s : surf) {
      o << csv_field(s.name) << ',' << g10(s.area_m2);
      triple(o, s.rho);
      triple(o, s.emission);
      triple(o, s.radiosity.mean);
      triple(o, s.radiosity.se);
      o << '\n';
    }
    surfaces_text = o.str();
    report("surfaces (" + std::to_string(surf.size()) + ")", run);
  }
  if (!rows.empty() && !g_cancel.load()) {
    std::vector<solver::ProbePoint> pts;
    for (const auto& r : rows) pts.push_back({r.position, r.normal});
    solver::ReferenceRun run;
    const auto vals = tracer.points(pts, stop, settings, progress, &run);
    end_stage();
    std::ostringstream o;
    o << "x,y,z,nx,ny,nz,surface,H_r,H_g,H_b,se_H_r,se_H_g,se_H_b,B_r,B_g,B_b,se_B_r,se_B_g,se_B_b,samples\n";
    for (std::size_t i = 0; i < vals.size(); ++i) {
      const auto& p = rows[i];
      o << g10(p.position.x) << ',' << g10(p.position.y) << ',' << g10(p.position.z) << ',' << g10(p.normal.x) << ','
        << g10(p.normal.y) << ',' << g10(p.normal.z) << ','
        << (vals[i].surface >= 0 ? csv_field(scene.surfaces[static_cast<std::size_t>(vals[i].surface)].name) : "");
      triple(o, vals[i].irradiance.mean);
      triple(o, vals[i].irradiance.se);
      if (vals[i].surface >= 0) {
        triple(o, vals[i].radiosity.mean);
        triple(o, vals[i].radiosity.se);
      } else {
        o << ",,,,,,";  // on no surface: B is not defined
      }
      o << ',' << vals[i].irradiance.samples << '\n';
    }
    values_text = o.str();
    report("points (" + std::to_string(vals.size()) + ")", run);
  }
  if (camera && !g_cancel.load()) {
    solver::ImageOptions io;
    io.camera = *camera;
    io.width = a.width;
    io.height = a.height;
    io.antialias = !a.no_antialias;
    solver::ReferenceRun run;
    const solver::ImageReference ir = tracer.image(io, stop, settings, progress, &run);
    end_stage();
    io::Image im;
    im.width = ir.width;
    im.height = ir.height;
    im.rgb = ir.rgb;
    im.coverage = ir.coverage;
    image = im;
    report("image " + std::to_string(a.width) + "x" + std::to_string(a.height) + " from camera '" + camera->name +
               "', " + std::to_string(ir.samples_per_pixel) + " paths per pixel",
           run);
  }
  cancel_scope.reset();

  if (!surfaces_text.empty()) write_text(a.surfaces_csv, surfaces_text);
  if (!values_text.empty()) write_text(a.values_csv, values_text);
  if (image) {
    const fs::path out(a.image);
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    io::write_image(*image, out, 1.0, 0.0);
  }
  std::cout << summary.str() << "  wrote            ";
  bool first = true;
  for (const std::string* f : {&a.surfaces_csv, &a.values_csv, &a.image}) {
    if (f->empty()) continue;
    if (f == &a.values_csv && values_text.empty()) continue;
    if (f == &a.image && !image) continue;
    if (f == &a.surfaces_csv && surfaces_text.empty()) continue;
    std::cout << (first ? "" : ", ") << *f;
    first = false;
  }
  std::cout << "\n";
  if (g_cancel.load()) {
    std::cerr << "warning: stopped by Ctrl-C; what was written holds the samples taken so far\n";
    return kExitInterrupted;
  }
  return time_limit ? kExitNotConverged : kExitOk;
}

}  // namespace

int ReferenceCommand::run() const { return rad::app::run(g_args); }

ReferenceCommand add_reference_command(CLI::App& app) {
  Args& a = g_args;
  auto* c = app.add_subcommand(
      "reference", "Path-trace an independent reference: per-surface means, values at points, an EXR image");
  c->add_option("scene", a.scene, "Scene file: .toml or .obj with .mtl")->required();
  c->add_option("--unit", a.unit, "Length unit of a bare .obj (m, cm, mm, km, in, ft)")->capture_default_str();
  c->add_option("--surfaces", a.surfaces_csv, "Per-surface means: the CSV of `bake --surfaces` plus se_r,se_g,se_b");
  c->add_option("--points", a.points_csv, "Points to evaluate: CSV x,y,z,nx,ny,nz (scene units)");
  c->add_option("--out", a.values_csv, "Values at --points: irradiance H, radiosity B and their standard errors");
  c->add_option("--image", a.image, "Image of radiance L = B/pi to write (.exr, linear float)");
  auto* cam = c->add_option("--camera", a.view.camera, "--image: a camera of the scene, by name (default: its first)");
  auto* eye = c->add_option("--eye", a.view.eye, "--image: camera position X,Y,Z (scene units)");
  auto* look = c->add_option("--look-at", a.view.look_at, "--image: point looked at X,Y,Z");
  cam->excludes(eye)->excludes(look);
  c->add_option("--up", a.view.up, "--image: up vector X,Y,Z")->capture_default_str();
  c->add_option("--fov", a.view.fov, "--image: vertical field of view, degrees")->check(CLI::Range(0.01, 179.0));
  c->add_option("--width", a.width, "--image: width in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  c->add_option("--height", a.height, "--image: height in pixels")->check(CLI::Range(1, 16384))->capture_default_str();
  c->add_flag("--pixel-centers", a.no_antialias,
              "--image: every path through the pixel centre (as `render` samples), not spread over the pixel");
  auto* samples = c->add_option("--samples", a.samples,
                                "Paths per item: per surface (one point each), per point, per pixel");
  auto* rel = c->add_option("--rel-error", a.rel_error,
                            "Stop each item at this relative standard error (default 0.01; image: its L2 noise)");
  samples->excludes(rel);
  c->add_option("--max-seconds", a.max_seconds, "Stop each stage after this many seconds (results say so)");
  c->add_option("--seed", a.seed, "Seed: the same seed gives the same numbers at any thread count")->capture_default_str();
  c->add_option("--threads", a.threads, "Worker threads (0: all cores)")->check(rad::app::non_negative_number());
  c->add_flag("-q,--quiet", a.quiet, "No progress output");
  return {c};
}

}  // namespace rad::app
