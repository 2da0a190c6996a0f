// The `_radiosity` extension module (pybind11): scenes, bakes, their arrays and outputs.
// python/radiosity/__init__.py is the package around it; docs/architecture.md, "Python".
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/core/input_error.h"
#include "rad/core/photometry.h"
#include "rad/io/bake.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"
#include "rad/io/image.h"
#include "rad/meshing/grid.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/scene.h"
#include "rad/render/trace.h"
#include "rad/solver/bake_settings.h"
#include "rad/solver/grid.h"
#include "rad/solver/reference.h"
#include "rad/solver/solve.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

using rad::core::Rgb;
using rad::core::Vec3;
using rad::meshing::Scene;

// Three finite numbers from a sequence (or one number, for all three channels).
std::array<double, 3> triple(const py::handle& value, const char* what) {
  std::array<double, 3> out{};
  if (!py::isinstance<py::sequence>(value) && !py::isinstance<py::array>(value)) {
    out.fill(value.cast<double>());  // a number (Python's or NumPy's): every channel
  } else {
    const auto seq = value.cast<std::vector<double>>();
    if (seq.size() != 3) {
      throw py::value_error(std::string(what) + ": expected 3 values, got " + std::to_string(seq.size()));
    }
    out = {seq[0], seq[1], seq[2]};
  }
  for (double v : out) {
    if (!std::isfinite(v)) throw py::value_error(std::string(what) + ": values must be finite");
  }
  return out;
}
Rgb to_rgb(const py::handle& value, const char* what) {
  const auto t = triple(value, what);
  return {t[0], t[1], t[2]};
}
Vec3 to_vec3(const py::handle& value, const char* what) {
  const auto t = triple(value, what);
  return {t[0], t[1], t[2]};
}
py::tuple rgb_tuple(const Rgb& c) { return py::make_tuple(c.r, c.g, c.b); }
py::tuple vec_tuple(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

// A material or light of a scene, by index: reads and writes go to the scene itself.
struct MaterialRef {
  std::shared_ptr<Scene> scene;
  std::size_t index;
  rad::meshing::Material& get() const {
    if (index >= scene->materials.size()) throw py::index_error("material no longer exists");
    return scene->materials[index];
  }
};
struct LightRef {
  std::shared_ptr<Scene> scene;
  std::size_t index;
  rad::meshing::PointLight& get() const {
    if (index >= scene->lights.size()) throw py::index_error("light no longer exists");
    return scene->lights[index];
  }
};

// N x 3 float64 array of per-element colours.
py::array_t<double> rgb_array(const std::vector<Rgb>& values) {
  py::array_t<double> a({static_cast<py::ssize_t>(values.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < values.size(); ++i) {
    m(i, 0) = values[i].r;
    m(i, 1) = values[i].g;
    m(i, 2) = values[i].b;
  }
  return a;
}

// (elements,) float64: core::photometric of each value (683 lm/W x CIE Y), times `scale`.
py::array_t<double> photometric_array(const std::vector<Rgb>& values, double scale) {
  py::array_t<double> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(values.size())});
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < values.size(); ++i) m(i) = rad::core::photometric(values[i]) * scale;
  return a;
}

// (n, 3) float64 array of points.
py::array_t<double> vec_array(const std::vector<Vec3>& values) {
  py::array_t<double> a({static_cast<py::ssize_t>(values.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < values.size(); ++i) {
    m(i, 0) = values[i].x;
    m(i, 1) = values[i].y;
    m(i, 2) = values[i].z;
  }
  return a;
}

// (n, 3) arrays of points and normals -> Vec3 lists (finite points, non-zero normals, normalised).
void points_and_normals(const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
                        const py::array_t<double, py::array::c_style | py::array::forcecast>& normals,
                        std::vector<Vec3>& p_out, std::vector<Vec3>& n_out) {
  if (points.ndim() != 2 || points.shape(1) != 3) throw py::value_error("points: expected shape (n, 3)");
  if (normals.ndim() != 2 || normals.shape(1) != 3 || normals.shape(0) != points.shape(0))
    throw py::value_error("normals: expected shape (n, 3), one per point");
  const auto n = static_cast<std::size_t>(points.shape(0));
  p_out.resize(n);
  n_out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = points.data() + 3 * i;
    const double* q = normals.data() + 3 * i;
    const Vec3 nn{q[0], q[1], q[2]};
    const double len = std::sqrt(nn.x * nn.x + nn.y * nn.y + nn.z * nn.z);
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) || !(len > 0 && std::isfinite(len)))
      throw py::value_error("point " + std::to_string(i) + ": position must be finite and the normal non-zero");
    p_out[i] = {p[0], p[1], p[2]};
    n_out[i] = nn / len;
  }
}

py::dict grid_dict(const rad::meshing::CalculationGrid& g) {
  return py::dict(py::arg("name") = g.name, py::arg("positions") = vec_array(g.positions),
                  py::arg("normals") = vec_array(g.normals), py::arg("columns") = g.columns,
                  py::arg("rows") = g.rows, py::arg("spacing") = g.spacing);
}

// One evaluated grid: its points, the irradiance split (n, 3) W/m^2, the illuminance (n,)
// lx and the statistics (lx).
py::dict grid_result_dict(const rad::meshing::CalculationGrid& g, const rad::solver::GridResult& r) {
  std::vector<Rgb> direct, indirect, total;
  py::array_t<double> lux(std::vector<py::ssize_t>{static_cast<py::ssize_t>(r.values.size())});
  auto l = lux.mutable_unchecked<1>();
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    direct.push_back(r.values[i].direct);
    indirect.push_back(r.values[i].indirect);
    total.push_back(r.values[i].total);
    l(i) = r.values[i].illuminance_lx;
  }
  const rad::solver::GridStatistics& st = r.statistics;
  py::dict d = grid_dict(g);
  d["direct"] = rgb_array(direct);
  d["indirect"] = rgb_array(indirect);
  d["irradiance"] = rgb_array(total);
  d["illuminance"] = lux;
  d["statistics"] = py::dict(py::arg("Emin") = st.min_lx, py::arg("Eavg") = st.avg_lx, py::arg("Emax") = st.max_lx,
                             py::arg("U0") = st.u0, py::arg("Emin_over_Emax") = st.min_over_max,
                             py::arg("points") = st.points);
  return d;
}

// A finished bake: the scene as it was baked (a copy: later edits do not change it), the
// result, and the display mesh built on first use (exports, .vtp, pictures).
struct Bake {
  std::shared_ptr<const Scene> scene;
  rad::io::BakeResult result;
  std::shared_ptr<rad::io::BakedSolution> baked_cache;

  // Called with the GIL held; built without it, kept by the first thread to finish (the
  // GIL orders the assignment), never replaced afterwards.
  const rad::io::BakedSolution& baked() {
    if (!baked_cache) {
      std::shared_ptr<rad::io::BakedSolution> made;
      {
        py::gil_scoped_release release;
        made = std::make_shared<rad::io::BakedSolution>(rad::io::baked_solution(*scene, result));
      }
      if (!baked_cache) baked_cache = std::move(made);
    }
    return *baked_cache;
  }
};

// A baked solution on its own: read from a .vtp, or a bake's display mesh (shared).
struct SolutionFile {
  std::shared_ptr<rad::io::BakedSolution> s;
};

// A 1-D array of one value per element of the bake.
template <typename T, typename F>
py::array_t<T> per_element(const Bake& b, const F& value) {
  const auto& el = b.result.hierarchy.elements;
  py::array_t<T> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(el.size())});
  auto m = a.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < el.size(); ++i) m(static_cast<py::ssize_t>(i)) = static_cast<T>(value(el[i]));
  return a;
}

std::shared_ptr<Bake> bake_scene(const std::shared_ptr<Scene>& scene, std::optional<double> element_size,
                                 std::optional<double> patch_size, std::optional<double> tolerance,
                                 std::optional<std::string> solver, std::optional<int> visibility_rays,
                                 std::uint64_t seed, int threads, std::optional<int> max_iterations,
                                 std::optional<double> max_seconds, std::string visibility,
                                 std::string form_factors, std::optional<int> hemicube_resolution,
                                 bool hemicube_jitter, std::optional<double> ff_tolerance, bool overshoot,
                                 std::optional<double> max_matrix_MiB, py::object progress) {
  rad::solver::BakeRequest q;
  // The CLI's checks of the same flags (bake_command.cpp), as ValueError.
  auto positive = [](std::optional<double> v, const char* name) {
    if (v && !(*v > 0 && std::isfinite(*v))) {
      throw py::value_error(std::string(name) + " must be a positive number, got " + std::to_string(*v));
    }
    return v.value_or(0.0);
  };
  q.element_size = positive(element_size, "element_size");
  q.patch_size = positive(patch_size, "patch_size");
  if (tolerance && !(*tolerance >= 1e-12 && *tolerance <= 1.0)) {
    throw py::value_error("tolerance must be in [1e-12, 1], got " + std::to_string(*tolerance));
  }
  q.tolerance = tolerance.value_or(0.0);
  if (visibility_rays && (*visibility_rays < 1 || *visibility_rays > 4096)) {
    throw py::value_error("visibility_rays must be in [1, 4096], got " + std::to_string(*visibility_rays));
  }
  q.visibility_rays = visibility_rays.value_or(0);
  if (max_iterations && *max_iterations < 1) throw py::value_error("max_iterations must be positive");
  q.max_iterations = max_iterations.value_or(0);
  if (max_seconds && !(*max_seconds >= 0)) throw py::value_error("max_seconds must be >= 0");
  q.max_seconds = max_seconds.value_or(0.0);
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  q.threads = threads;
  q.seed = seed;
  q.solver = solver.value_or("");
  q.visibility = visibility;
  q.form_factors = form_factors;
  q.hemicube_resolution = hemicube_resolution.value_or(0);
  q.hemicube_jitter = hemicube_jitter;
  q.ff_tolerance = ff_tolerance.value_or(0.0);
  q.overshoot = overshoot;
  if (max_matrix_MiB && !(*max_matrix_MiB >= 0)) throw py::value_error("max_matrix_MiB must be >= 0");
  q.max_matrix_MiB = max_matrix_MiB.value_or(0.0);
  if (q.visibility != "auto" && q.visibility != "exact" && q.visibility != "rays") {
    throw py::value_error("visibility must be 'auto', 'exact' or 'rays', got '" + q.visibility + "'");
  }
  if (q.form_factors != "raycast" && q.form_factors != "hemicube") {
    throw py::value_error("form_factors must be 'raycast' or 'hemicube', got '" + q.form_factors + "'");
  }

  auto out = std::make_shared<Bake>();
  out->scene = std::make_shared<const Scene>(*scene);
  const std::shared_ptr<const Scene> baked_scene = out->scene;

  // Ctrl-C: the progress callback (about every 0.25 s) checks Python's signals with the GIL
  // held and stops the solve; KeyboardInterrupt is raised once it has returned.
  std::atomic<bool> cancel{false};
  bool interrupted = false;
  rad::io::BakeOptions options;
  options.cancel = &cancel;
  options.progress = [&](const rad::solver::Progress& p) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) {
      if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) {
        PyErr_Clear();
        interrupted = true;
        cancel = true;
        return;
      }
      throw py::error_already_set();
    }
    if (!progress.is_none()) {
      py::dict d;
      d["iteration"] = p.iteration;
      d["unshot_fraction"] = p.unshot_fraction;
      d["rays_cast"] = p.rays_cast;
      d["elapsed_seconds"] = p.elapsed_seconds;
      d["rows_done"] = p.rows_done;
      d["rows_total"] = p.rows_total;
      progress(d);
    }
  };
  {
    py::gil_scoped_release release;
    out->result = rad::io::bake(*baked_scene, q, options);
  }
  out->result.settings.cancel = nullptr;  // the flag dies with this call
  if (interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return out;
}


// The reference path tracer's stopping rule from keywords, as `radiosity reference` reads
// its flags: neither samples nor rel_error -> rel_error 0.01.
rad::solver::ReferenceStop reference_stop(std::optional<std::uint64_t> samples, std::optional<double> rel_error,
                                          double max_seconds) {
  rad::solver::ReferenceStop stop;
  if (samples) {
    if (*samples < 1) throw py::value_error("samples must be >= 1");
    stop.samples = *samples;
  }
  if (rel_error) {
    if (!(*rel_error > 0 && *rel_error < 1)) throw py::value_error("rel_error must be in (0, 1)");
    stop.rel_error = *rel_error;
  }
  if (stop.samples == 0 && stop.rel_error == 0) stop.rel_error = 0.01;
  if (!(max_seconds >= 0)) throw py::value_error("max_seconds must be >= 0");
  stop.max_seconds = max_seconds;
  return stop;
}

// Runs `trace` (a reference stage) without the GIL; Ctrl-C through its progress callback.
template <class Fn>
void run_reference(Fn&& trace, std::atomic<bool>& cancel) {
  bool interrupted = false;
  rad::solver::ReferenceProgressFn progress = [&](const rad::solver::ReferenceProgress&) {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) {
      if (!PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) throw py::error_already_set();
      PyErr_Clear();
      interrupted = true;
      cancel = true;
    }
  };
  {
    py::gil_scoped_release release;
    trace(progress);
  }
  if (interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

py::dict run_dict(const rad::solver::ReferenceRun& run) {
  return py::dict(py::arg("paths") = run.paths, py::arg("rays") = run.rays, py::arg("seconds") = run.seconds,
                  py::arg("worst_rel_error") = run.worst_rel_error, py::arg("stop_reason") = run.stop_reason);
}

py::dict reference_surfaces(const Scene& scene, std::optional<std::uint64_t> samples, std::optional<double> rel_error,
                            std::uint64_t seed, int threads, double max_seconds) {
  const rad::solver::ReferenceStop stop = reference_stop(samples, rel_error, max_seconds);
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  const Scene copy = scene;
  std::atomic<bool> cancel{false};
  rad::solver::ReferenceSettings settings{seed, threads, &cancel};
  std::vector<rad::solver::SurfaceReference> rows;
  rad::solver::ReferenceRun run;
  run_reference(
      [&](const rad::solver::ReferenceProgressFn& progress) {
        rad::meshing::validate_scene(copy);
        const rad::meshing::Hierarchy triangles = rad::meshing::build_input_triangulation(copy);
        const rad::solver::ReferenceTracer tracer(copy, triangles);
        rows = tracer.surfaces(stop, settings, progress, &run);
      },
      cancel);
  py::dict surfaces;
  for (const auto& r : rows) {
    surfaces[py::str(r.name)] = py::dict(
        py::arg("area") = r.area_m2, py::arg("rho") = rgb_tuple(r.rho), py::arg("emission") = rgb_tuple(r.emission),
        py::arg("radiosity") = rgb_tuple(r.radiosity.mean), py::arg("radiosity_se") = rgb_tuple(r.radiosity.se),
        py::arg("samples") = r.radiosity.samples);
  }
  py::dict out = run_dict(run);
  out["surfaces"] = surfaces;
  return out;
}

py::dict reference_points(const Scene& scene, const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
                          const py::array_t<double, py::array::c_style | py::array::forcecast>& normals,
                          std::optional<std::uint64_t> samples, std::optional<double> rel_error, std::uint64_t seed,
                          int threads, double max_seconds) {
  std::vector<Vec3> positions, directions;
  points_and_normals(points, normals, positions, directions);
  const rad::solver::ReferenceStop stop = reference_stop(samples, rel_error, max_seconds);
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  std::vector<rad::solver::ProbePoint> probes(positions.size());
  for (std::size_t i = 0; i < probes.size(); ++i) probes[i] = {positions[i], directions[i]};
  const Scene copy = scene;
  std::atomic<bool> cancel{false};
  rad::solver::ReferenceSettings settings{seed, threads, &cancel};
  std::vector<rad::solver::PointReference> values;
  rad::solver::ReferenceRun run;
  run_reference(
      [&](const rad::solver::ReferenceProgressFn& progress) {
        rad::meshing::validate_scene(copy);
        const rad::meshing::Hierarchy triangles = rad::meshing::build_input_triangulation(copy);
        const rad::solver::ReferenceTracer tracer(copy, triangles);
        values = tracer.points(probes, stop, settings, progress, &run);
      },
      cancel);
  std::vector<Rgb> h, h_se, b, b_se;
  py::array_t<std::int32_t> surface(std::vector<py::ssize_t>{static_cast<py::ssize_t>(values.size())});
  py::array_t<std::int64_t> count(std::vector<py::ssize_t>{static_cast<py::ssize_t>(values.size())});
  for (std::size_t i = 0; i < values.size(); ++i) {
    h.push_back(values[i].irradiance.mean);
    h_se.push_back(values[i].irradiance.se);
    b.push_back(values[i].radiosity.mean);
    b_se.push_back(values[i].radiosity.se);
    surface.mutable_data()[i] = values[i].surface;
    count.mutable_data()[i] = static_cast<std::int64_t>(values[i].irradiance.samples);
  }
  py::dict out = run_dict(run);
  out["irradiance"] = rgb_array(h);
  out["irradiance_se"] = rgb_array(h_se);
  out["illuminance"] = photometric_array(h, 1.0);
  out["radiosity"] = rgb_array(b);
  out["radiosity_se"] = rgb_array(b_se);
  out["surface"] = surface;
  out["samples"] = count;
  return out;
}

py::dict report_dict(const Bake& b) {
  const auto& r = b.result.solution.report;
  py::dict d;
  d["solver"] = rad::solver::to_string(r.solver);
  d["converged"] = r.converged;
  d["stop_reason"] = r.stop_reason;
  d["iterations"] = r.iterations;
  d["tolerance"] = r.tolerance;
  d["error_estimate"] = r.error_estimate;
  d["unshot_fraction"] = r.unshot_fraction;
  d["residual"] = r.residual;
  d["input_polygons"] = r.input_polygons;
  d["patches"] = r.patches;
  d["elements"] = r.elements;
  d["rays_cast"] = r.rays_cast;
  d["form_factors_stored"] = r.form_factors_stored;
  d["matrix_bytes"] = r.matrix_bytes;
  d["quadrature_tolerance"] = r.quadrature_tolerance;
  d["patch_size"] = b.result.hierarchy.options.patch_size;
  d["element_size"] = b.result.hierarchy.options.element_size;
  d["links"] = py::dict(py::arg("coarse") = r.links_coarse, py::arg("fine") = r.links_fine,
                        py::arg("element") = r.links_element, py::arg("refined") = r.links_refined,
                        py::arg("nodes") = r.nodes, py::arg("capped") = r.links_capped);
  const double unshot_power = r.unshot_fraction * r.injected_power;
  d["energy_W_summed_over_channels"] =
      py::dict(py::arg("emitted") = r.emitted_power, py::arg("absorbed") = r.absorbed_power,
               py::arg("escaped") = r.escaped_power, py::arg("unshot") = unshot_power,
               py::arg("injected") = r.injected_power);
  d["seconds"] = py::dict(py::arg("mesh") = b.result.mesh_seconds, py::arg("form_factors") = r.form_factor_seconds,
                          py::arg("solve") = r.solve_seconds, py::arg("residual") = r.residual_seconds,
                          py::arg("total") = b.result.total_seconds);
  py::list history;
  for (const auto& h : r.history) {
    history.append(py::dict(py::arg("iteration") = h.iteration, py::arg("unshot_fraction") = h.unshot_fraction,
                            py::arg("residual") = h.residual, py::arg("error_estimate") = h.error_estimate,
                            py::arg("elapsed_seconds") = h.elapsed_seconds));
  }
  d["history"] = history;
  d["settings"] = b.result.metadata;
  std::vector<std::string> warnings = b.scene->warnings;
  warnings.insert(warnings.end(), b.result.warnings.begin(), b.result.warnings.end());
  d["warnings"] = warnings;
  d["fell_back_to_progressive"] = b.result.fell_back_to_progressive;
  return d;
}

rad::io::Exposure exposure_from(double exposure, std::optional<double> exposure_ev, std::optional<double> white,
                                std::optional<double> exposure_scale) {
  const int fixed = int(exposure_ev.has_value()) + int(white.has_value()) + int(exposure_scale.has_value());
  if (fixed > 1) throw py::value_error("give at most one of exposure_ev, white and exposure_scale");
  if (fixed == 1 && exposure != 0) {
    throw py::value_error("exposure (EV on top of the automatic exposure) cannot be combined with a fixed one");
  }
  rad::io::Exposure e;
  if (exposure_ev) {
    e = {rad::io::Exposure::Mode::ev, *exposure_ev};
  } else if (white) {
    e = {rad::io::Exposure::Mode::white, *white};
  } else if (exposure_scale) {
    e = {rad::io::Exposure::Mode::scale, *exposure_scale};
  } else {
    e = {rad::io::Exposure::Mode::automatic, exposure};
  }
  return e;
}

char axis(const std::string& s, const char* what, bool allow_keep) {
  if (s == "y" || s == "Y") return 'y';
  if (s == "z" || s == "Z") return 'z';
  if (allow_keep && s.empty()) return 0;
  throw py::value_error(std::string(what) + " must be 'y' or 'z', got '" + s + "'");
}

rad::meshing::Camera pick_camera(const rad::io::BakedSolution& s, const py::object& camera) {
  if (camera.is_none()) {
    if (s.cameras.empty()) throw py::value_error("the scene has no camera: pass camera={'eye':..., 'look_at':...}");
    return s.cameras.front();
  }
  if (py::isinstance<py::int_>(camera)) {
    const auto i = camera.cast<long>();
    if (i < 0 || static_cast<std::size_t>(i) >= s.cameras.size()) {
      throw py::index_error("camera " + std::to_string(i) + ": the scene has " + std::to_string(s.cameras.size()));
    }
    return s.cameras[static_cast<std::size_t>(i)];
  }
  if (py::isinstance<py::str>(camera)) {
    const auto name = camera.cast<std::string>();
    std::string names;
    for (const auto& c : s.cameras) {
      if (c.name == name) return c;
      names += (names.empty() ? "" : ", ") + c.name;
    }
    throw py::value_error("no camera named '" + name + "' (the scene has: " + (names.empty() ? "none" : names) + ")");
  }
  const auto d = camera.cast<py::dict>();
  rad::meshing::Camera c;
  c.name = "python";
  if (!d.contains("eye") || !d.contains("look_at")) throw py::value_error("camera dict needs 'eye' and 'look_at'");
  c.eye = to_vec3(d["eye"], "camera eye");
  c.look_at = to_vec3(d["look_at"], "camera look_at");
  if (d.contains("up")) c.up = to_vec3(d["up"], "camera up");
  if (d.contains("fov_deg")) c.fov_deg = d["fov_deg"].cast<double>();
  return c;
}

py::dict camera_dict(const rad::meshing::Camera& c) {
  return py::dict(py::arg("name") = c.name, py::arg("eye") = vec_tuple(c.eye), py::arg("look_at") = vec_tuple(c.look_at),
                  py::arg("up") = vec_tuple(c.up), py::arg("fov_deg") = c.fov_deg);
}

}  // namespace


// write / export / render, for a Bake and for a Solution read from a .vtp alike.
template <class T, class Get>
void add_outputs(py::class_<T, std::shared_ptr<T>>& cls, Get get) {
  cls.def(
          "write",
          [get](T& b, const fs::path& path) {
            const auto& s = get(b);
            py::gil_scoped_release release;
            if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
            rad::io::write_solution(s, path);
          },
          py::arg("path"), "Writes the solution as .vtp (what `radiosity bake -o` writes), atomically.")
      .def(
          "export",
          [get](T& b, const fs::path& path, double exposure, std::optional<double> exposure_ev,
             std::optional<double> white, std::optional<double> exposure_scale, const std::string& onto,
             const std::string& unit, const std::string& up, const std::string& output_up, bool triangulate) {
            rad::io::ExportOptions o;
            o.exposure = exposure_from(exposure, exposure_ev, white, exposure_scale);
            if (onto == "solution") {
              o.onto = rad::io::ExportOptions::Onto::solution;
            } else if (onto == "input") {
              o.onto = rad::io::ExportOptions::Onto::input;
            } else {
              throw py::value_error("onto must be 'solution' or 'input', got '" + onto + "'");
            }
            o.to_unit = unit;
            o.up = axis(up, "up", false);
            o.output_up = axis(output_up, "output_up", true);
            o.triangulate = triangulate;
            rad::io::check_export(path, o);
            const auto& s = get(b);
            py::gil_scoped_release release;
            if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
            rad::io::export_mesh(s, path, o);
          },
          py::arg("path"), py::kw_only(), py::arg("exposure") = 0.0, py::arg("exposure_ev") = py::none(),
          py::arg("white") = py::none(), py::arg("exposure_scale") = py::none(), py::arg("onto") = "solution",
          py::arg("unit") = "", py::arg("up") = "y", py::arg("output_up") = "", py::arg("triangulate") = false,
          "Exports a mesh (.glb, .gltf, .obj, .ply by extension), as `radiosity export`.")
      .def(
          "render",
          [get](T& b, const std::optional<fs::path>& path, const py::object& camera, int width, int height,
             int samples, int threads, double exposure, std::optional<double> exposure_ev,
             std::optional<double> white, std::optional<double> exposure_scale) {
            const auto& s = get(b);
            rad::io::RenderOptions ro;
            ro.camera = pick_camera(s, camera);
            ro.width = width;
            ro.height = height;
            rad::render::TraceOptions to;
            to.samples_per_axis = samples;
            to.threads = threads;
            const rad::io::Exposure e = exposure_from(exposure, exposure_ev, white, exposure_scale);
            const double scale = rad::io::exposure_scale(s, e);
            rad::io::Image img;
            {
              py::gil_scoped_release release;
              img = rad::render::trace_render(s, ro, to);
              if (path) {
                if (!path->parent_path().empty()) fs::create_directories(path->parent_path());
                rad::io::write_image(img, *path, scale, 0, rad::io::exposure_record(e, scale));
              }
            }
            py::array_t<float> a({static_cast<py::ssize_t>(img.height), static_cast<py::ssize_t>(img.width),
                                  py::ssize_t{3}});
            std::copy(img.rgb.begin(), img.rgb.end(), a.mutable_data());
            return a;
          },
          py::arg("path") = py::none(), py::kw_only(), py::arg("camera") = py::none(), py::arg("width") = 512,
          py::arg("height") = 512, py::arg("samples") = 3, py::arg("threads") = 0, py::arg("exposure") = 0.0,
          py::arg("exposure_ev") = py::none(), py::arg("white") = py::none(), py::arg("exposure_scale") = py::none(),
          "Renders the solution headless (`radiosity render`); writes `path` (.png / .exr) when given and "
          "returns the linear radiance L = B/pi as a height x width x 3 float32 array.");
}

PYBIND11_MODULE(_radiosity, m) {
  m.doc() = "The radiosity solver's C++ core (pybind11). Use the `radiosity` package around it.";

  // Bad input names the file and line: a ValueError with the C++ message as it is.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const rad::core::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def(
      "_load_scene",
      [](const std::string& path, const std::string& unit) {
        if (!rad::meshing::meters_per_unit(unit)) {
          throw py::value_error("unit '" + unit + "' is not one of m, cm, mm, km, in, ft");
        }
        py::gil_scoped_release release;
        return std::make_shared<Scene>(rad::meshing::load_scene(path, unit));
      },
      py::arg("path"), py::arg("unit") = "m", "meshing::load_scene (use radiosity.load_scene).");

  m.def(
      "photometric",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
        if (values.ndim() < 1 || values.shape(values.ndim() - 1) != 3) {
          throw py::value_error("photometric: expected an array of shape (..., 3) (r, g, b last)");
        }
        std::vector<py::ssize_t> shape(values.shape(), values.shape() + values.ndim() - 1);
        py::array_t<double> out(shape);
        const double* in = values.data();
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < out.size(); ++i) o[i] = rad::core::photometric({in[3 * i], in[3 * i + 1], in[3 * i + 2]});
        return out;
      },
      py::arg("values"),
      "683 lm/W x CIE Y (Rec.709 weights 0.2126, 0.7152, 0.0722) of per-channel radiometric values, "
      "last axis r, g, b: W -> lm, W/m^2 -> lx or lm/m^2, W/m^2/sr -> cd/m^2 (core/photometry.h).");

  m.def(
      "_read_solution",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return std::make_shared<SolutionFile>(
            SolutionFile{std::make_shared<rad::io::BakedSolution>(rad::io::read_solution(path))});
      },
      py::arg("path"), "io::read_solution (use radiosity.read_solution).");

  py::class_<MaterialRef>(m, "Material", "A diffuse material of a Scene (edits change the scene).")
      .def_property(
          "name", [](const MaterialRef& r) { return r.get().name; },
          [](const MaterialRef& r, const std::string& n) { r.get().name = n; })
      .def_property(
          "rho", [](const MaterialRef& r) { return rgb_tuple(r.get().rho); },
          [](const MaterialRef& r, const py::object& v) { r.get().rho = to_rgb(v, "rho"); },
          "Diffuse reflectance (r, g, b), each in [0, 1); a single number sets all three.")
      .def_property(
          "emission", [](const MaterialRef& r) { return rgb_tuple(r.get().emission); },
          [](const MaterialRef& r, const py::object& v) { r.get().emission = to_rgb(v, "emission"); },
          "Emitted exitance E (r, g, b) in W/m^2 per channel; a single number sets all three.")
      .def_property_readonly("index", [](const MaterialRef& r) { return r.index; })
      .def("__repr__", [](const MaterialRef& r) {
        const auto& mat = r.get();
        return "Material('" + mat.name + "', rho=" + py::repr(rgb_tuple(mat.rho)).cast<std::string>() +
               ", emission=" + py::repr(rgb_tuple(mat.emission)).cast<std::string>() + ")";
      });

  py::class_<LightRef>(m, "Light", "A point light of a Scene (edits change the scene).")
      .def_property(
          "position", [](const LightRef& r) { return vec_tuple(r.get().position); },
          [](const LightRef& r, const py::object& v) { r.get().position = to_vec3(v, "position"); },
          "Position (x, y, z) in scene units.")
      .def_property(
          "power", [](const LightRef& r) { return r.get().power_W; },
          [](const LightRef& r, double w) {
            if (!(w >= 0 && std::isfinite(w))) throw py::value_error("power must be finite and >= 0");
            r.get().power_W = w;
          },
          "Radiant power per channel, W: channel c carries power x colour[c].")
      .def_property(
          "colour", [](const LightRef& r) { return rgb_tuple(r.get().color); },
          [](const LightRef& r, const py::object& v) { r.get().color = to_rgb(v, "colour"); },
          "Colour (r, g, b), the factor on power per channel.")
      .def_property_readonly("index", [](const LightRef& r) { return r.index; })
      .def("__repr__", [](const LightRef& r) {
        const auto& l = r.get();
        return "Light(position=" + py::repr(vec_tuple(l.position)).cast<std::string>() +
               ", power=" + py::repr(py::float_(l.power_W)).cast<std::string>() +
               ", colour=" + py::repr(rgb_tuple(l.color)).cast<std::string>() + ")";
      });

  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene", "A scene as read from disk (load_scene).")
      .def_property_readonly("materials",
                             [](const std::shared_ptr<Scene>& s) {
                               std::vector<MaterialRef> out;
                               for (std::size_t i = 0; i < s->materials.size(); ++i) out.push_back({s, i});
                               return out;
                             },
                             "The materials, as views: setting name/rho/emission edits the scene.")
      .def_property_readonly("lights",
                             [](const std::shared_ptr<Scene>& s) {
                               std::vector<LightRef> out;
                               for (std::size_t i = 0; i < s->lights.size(); ++i) out.push_back({s, i});
                               return out;
                             },
                             "The point lights, as views: setting position/power/colour edits the scene.")
      .def_property_readonly("surfaces",
                             [](const Scene& s) {
                               std::vector<std::string> out;
                               for (const auto& x : s.surfaces) out.push_back(x.name);
                               return out;
                             },
                             "The surface names (an OBJ's o/g groups), in report order.")
      .def_property_readonly("cameras",
                             [](const Scene& s) {
                               py::list out;
                               for (const auto& c : s.cameras) out.append(camera_dict(c));
                               return out;
                             },
                             "The scene's cameras: dicts of name, eye, look_at, up, fov_deg.")
      .def_property_readonly("unit", [](const Scene& s) { return s.unit; }, "The length unit of every coordinate.")
      .def_property_readonly("meters_per_unit", [](const Scene& s) { return s.meters_per_unit; })
      .def_property_readonly("source", [](const Scene& s) { return s.source; })
      .def_property_readonly("warnings", [](const Scene& s) { return s.warnings; })
      .def_property_readonly("polygon_count", [](const Scene& s) { return s.polygons.size(); })
      .def("add_light",
           [](const std::shared_ptr<Scene>& s, const py::object& position, double power, const py::object& colour) {
             rad::meshing::PointLight l;
             l.position = to_vec3(position, "position");
             if (!(power >= 0 && std::isfinite(power))) throw py::value_error("power must be finite and >= 0");
             l.power_W = power;
             l.color = to_rgb(colour, "colour");
             s->lights.push_back(l);
             return LightRef{s, s->lights.size() - 1};
           },
           py::arg("position"), py::arg("power"), py::arg("colour") = py::make_tuple(1.0, 1.0, 1.0),
           "Adds an isotropic point light; returns it.")
      .def("add_luminaire",
           [](const std::shared_ptr<Scene>& s, const fs::path& file, const py::object& position, const py::object& aim,
              double rotate_deg, double tilt_deg, double multiplier, const py::object& colour) {
             rad::meshing::LuminairePlacement place;
             place.position = to_vec3(position, "position");
             place.aim = to_vec3(aim, "aim");
             if (!std::isfinite(rotate_deg) || !std::isfinite(tilt_deg))
               throw py::value_error("rotate_deg and tilt_deg must be finite");
             place.rotate_deg = rotate_deg;
             place.tilt_deg = tilt_deg;
             place.multiplier = multiplier;
             place.color = to_rgb(colour, "colour");
             auto table = std::make_shared<const rad::meshing::IntensityDistribution>(rad::meshing::read_luminaire(file));
             s->lights.push_back(rad::meshing::luminaire_light(std::move(table), place));
             return LightRef{s, s->lights.size() - 1};
           },
           py::arg("file"), py::arg("position"), py::kw_only(), py::arg("aim") = py::make_tuple(0.0, -1.0, 0.0),
           py::arg("rotate_deg") = 0.0, py::arg("tilt_deg") = 0.0, py::arg("multiplier") = 1.0,
           py::arg("colour") = py::make_tuple(1.0, 1.0, 1.0),
           "Adds a luminaire from an IES LM-63 (.ies) or EULUMDAT (.ldt) file, installed as a TOML "
           "[[luminaire]] is (docs/scene-format.md); returns its Light.")
      .def_property(
          "quantities", [](const Scene& s) { return rad::core::to_string(s.quantities); },
          [](Scene& s, const std::string& q) {
            if (q == "radiometric") s.quantities = rad::core::QuantitySystem::radiometric;
            else if (q == "photometric") s.quantities = rad::core::QuantitySystem::photometric;
            else throw py::value_error("quantities must be 'radiometric' or 'photometric', got '" + q + "'");
          },
          "The quantity system the CLI reports in: 'radiometric' or 'photometric' ([scene] quantities).")
      .def_property_readonly("grids",
                             [](const Scene& s) {
                               py::list out;
                               for (const auto& g : s.grids) out.append(grid_dict(g));
                               return out;
                             },
                             "The calculation grids ([[grid]]): name, positions and normals (n, 3), columns, "
                             "rows, spacing.")
      .def("add_grid",
           [](Scene& s, const std::string& name, const py::object& origin, const py::object& u, const py::object& v,
              double spacing, const py::object& normal) {
             for (const auto& g : s.grids)
               if (g.name == name) throw py::value_error("a grid named '" + name + "' already exists");
             s.grids.push_back(rad::meshing::make_rectangle_grid(name, to_vec3(origin, "origin"), to_vec3(u, "u"),
                                                                 to_vec3(v, "v"), spacing, to_vec3(normal, "normal")));
             return grid_dict(s.grids.back());
           },
           py::arg("name"), py::arg("origin"), py::arg("u"), py::arg("v"), py::arg("spacing"),
           py::arg("normal") = py::make_tuple(0.0, 1.0, 0.0),
           "Adds a rectangular calculation grid (a corner, two edge vectors, the cell size; points at the "
           "cell centres), as [[grid]] origin/u/v/spacing/normal does.")
      .def("add_grid_points",
           [](Scene& s, const std::string& name, const py::array_t<double, py::array::c_style | py::array::forcecast>& pts,
              const py::array_t<double, py::array::c_style | py::array::forcecast>& normals) {
             for (const auto& g : s.grids)
               if (g.name == name) throw py::value_error("a grid named '" + name + "' already exists");
             rad::meshing::CalculationGrid g;
             g.name = name;
             points_and_normals(pts, normals, g.positions, g.normals);
             s.grids.push_back(std::move(g));
             return grid_dict(s.grids.back());
           },
           py::arg("name"), py::arg("points"), py::arg("normals"),
           "Adds a calculation grid of given points (n, 3) facing normals (n, 3).")
      .def("validate", [](const Scene& s) { rad::meshing::validate_scene(s); },
           "Checks the scene as a bake would (ValueError naming the file and line).")
      .def("copy", [](const Scene& s) { return std::make_shared<Scene>(s); }, "An independent copy.")
      .def("reference_surfaces", &reference_surfaces, py::kw_only(), py::arg("samples") = py::none(),
           py::arg("rel_error") = py::none(), py::arg("seed") = 1, py::arg("threads") = 0, py::arg("max_seconds") = 0.0,
           "The independent reference (`radiosity reference --surfaces`): a path tracer over the input "
           "triangles, no mesh or form factors. Returns {paths, rays, seconds, worst_rel_error, stop_reason, "
           "surfaces: {name: {area, rho, emission, radiosity, radiosity_se, samples}}}. Neither samples nor "
           "rel_error: rel_error=0.01.")
      .def("reference_points", &reference_points, py::arg("points"), py::arg("normals"), py::kw_only(),
           py::arg("samples") = py::none(), py::arg("rel_error") = py::none(), py::arg("seed") = 1,
           py::arg("threads") = 0, py::arg("max_seconds") = 0.0,
           "The reference at points (n, 3) facing normals (n, 3) (`radiosity reference --points`): "
           "irradiance, irradiance_se, radiosity, radiosity_se (n, 3) W/m^2, illuminance (n,) lx, surface "
           "(n,) int32 (-1: on none), samples, and the run's paths/seconds/stop_reason.")
      .def("bake", &bake_scene, py::arg("element_size") = py::none(), py::arg("patch_size") = py::none(),
           py::arg("tolerance") = py::none(), py::arg("solver") = py::none(), py::arg("visibility_rays") = py::none(),
           py::arg("seed") = 1, py::arg("threads") = 0, py::arg("max_iterations") = py::none(),
           py::arg("max_seconds") = py::none(), py::arg("visibility") = "auto", py::arg("form_factors") = "raycast",
           py::arg("hemicube_resolution") = py::none(), py::arg("hemicube_jitter") = false,
           py::arg("ff_tolerance") = py::none(), py::arg("overshoot") = false, py::arg("max_matrix_MiB") = py::none(),
           py::arg("progress") = py::none(),
           "Bakes the scene as `radiosity bake` with the same flags would (None: the scene "
           "file's value, else the default). Returns a Bake. The GIL is released while it runs.");

  py::class_<Bake, std::shared_ptr<Bake>> bake_class(m, "Bake", "A finished bake (Scene.bake).");
  bake_class
      .def_property_readonly("radiosity", [](const Bake& b) { return rgb_array(b.result.solution.radiosity); },
                             "B per element: (elements, 3) float64, W/m^2 per channel.")
      .def_property_readonly("irradiance", [](const Bake& b) { return rgb_array(b.result.solution.irradiance); },
                             "H (incident) per element: (elements, 3) float64, W/m^2; B = E + rho H.")
      .def_property_readonly(
          "illuminance", [](const Bake& b) { return photometric_array(b.result.solution.irradiance, 1.0); },
          "Illuminance per element, (elements,) float64, lx: 683 lm/W x CIE Y of H (core/photometry.h).")
      .def_property_readonly(
          "luminous_exitance", [](const Bake& b) { return photometric_array(b.result.solution.radiosity, 1.0); },
          "Luminous exitance per element, (elements,) float64, lm/m^2: 683 lm/W x CIE Y of B.")
      .def_property_readonly(
          "luminance", [](const Bake& b) { return photometric_array(b.result.solution.radiosity, 1.0 / M_PI); },
          "Luminance per element (diffuse: L = B / pi), (elements,) float64, cd/m^2.")
      .def_property_readonly("unshot", [](const Bake& b) { return rgb_array(b.result.solution.unshot); },
                             "Radiosity not yet distributed per element (progressive), W/m^2.")
      .def_property_readonly("element_area",
                             [](const Bake& b) {
                               const double k = b.scene->meters_per_unit * b.scene->meters_per_unit;
                               return per_element<double>(b, [k](const rad::meshing::Element& e) { return e.area * k; });
                             },
                             "Element areas, (elements,) float64, m^2.")
      .def_property_readonly("element_surface",
                             [](const Bake& b) {
                               return per_element<std::int32_t>(b, [](const rad::meshing::Element& e) { return e.surface; });
                             },
                             "Element surface indices (into surface_names), (elements,) int32.")
      .def_property_readonly("element_material",
                             [](const Bake& b) {
                               return per_element<std::int32_t>(b, [](const rad::meshing::Element& e) { return e.material; });
                             },
                             "Element material indices (into Scene.materials), (elements,) int32.")
      .def_property_readonly("element_centroid",
                             [](const Bake& b) {
                               std::vector<Vec3> v;
                               for (const auto& e : b.result.hierarchy.elements) v.push_back(e.centroid);
                               return vec_array(v);
                             },
                             "Element centroids, (elements, 3) float64, scene units.")
      .def_property_readonly("element_normal",
                             [](const Bake& b) {
                               std::vector<Vec3> v;
                               for (const auto& e : b.result.hierarchy.elements) v.push_back(e.normal);
                               return vec_array(v);
                             },
                             "Element unit normals (the lit side), (elements, 3) float64.")
      .def_property_readonly("surface_names",
                             [](const Bake& b) {
                               std::vector<std::string> out;
                               for (const auto& x : b.scene->surfaces) out.push_back(x.name);
                               return out;
                             },
                             "Surface names, indexed by element_surface.")
      .def_property_readonly(
          "surface_hidden_area",
          [](const Bake& b) {
            // Parts facing into a solid: no elements, counted in the surface means with B = 0.
            const std::size_t n = b.scene->surfaces.size();
            const double k = b.scene->meters_per_unit * b.scene->meters_per_unit;
            py::array_t<double> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(n)});
            auto m2 = a.mutable_unchecked<1>();
            for (std::size_t s = 0; s < n; ++s) {
              m2(s) = s < b.result.hierarchy.hidden_area.size() ? b.result.hierarchy.hidden_area[s] * k : 0.0;
            }
            return a;
          },
          "Per surface, the area (m^2) of its hidden parts (docs/conventions.md, \"Contacts and hidden parts\").")
      .def("surface_summaries",
           [](const Bake& b) {
             py::list out;
             for (const auto& s :
                  rad::solver::summarize_surfaces(*b.scene, b.result.hierarchy, b.result.solution)) {
               out.append(py::dict(py::arg("name") = s.name, py::arg("area") = s.area_m2,
                                   py::arg("rho") = rgb_tuple(s.rho), py::arg("emission") = rgb_tuple(s.emission),
                                   py::arg("radiosity") = rgb_tuple(s.radiosity),
                                   py::arg("irradiance") = rgb_tuple(s.irradiance),
                                   py::arg("illuminance") = s.illuminance_lx,
                                   py::arg("luminous_exitance") = s.luminous_exitance_lm_m2,
                                   py::arg("luminance") = s.luminance_cd_m2));
             }
             return out;
           },
           "Per-surface area (m^2) and area-weighted means (solver::summarize_surfaces: surfaces.csv).")
      .def(
          "write_surfaces_csv",
          [](const Bake& b, const fs::path& path) {
            if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
            rad::io::write_surfaces_csv(
                path, rad::solver::summarize_surfaces(*b.scene, b.result.hierarchy, b.result.solution));
          },
          py::arg("path"), "Writes the per-surface CSV of `radiosity bake --surfaces`, byte for byte.")
      .def(
          "grids",
          [](Bake& b, int threads) {
            rad::io::BakeMeasures measured;
            {
              py::gil_scoped_release release;
              measured = rad::io::measure_bake(*b.scene, b.result.hierarchy, b.result.solution, threads);
            }
            py::list out;
            for (std::size_t i = 0; i < measured.grids.size(); ++i)
              out.append(grid_result_dict(b.scene->grids[i], measured.grids[i].result));
            return out;
          },
          py::kw_only(), py::arg("threads") = 0,
          "Evaluates the scene's calculation grids on the converged solution (what `radiosity bake` writes "
          "as <output>.grid-<name>.csv): per grid its points, direct / indirect / total irradiance (n, 3) "
          "W/m^2, illuminance (n,) lx and statistics (Emin, Eavg, Emax, U0 = Emin/Eavg, Emin_over_Emax).")
      .def(
          "evaluate_points",
          [](Bake& b, const py::array_t<double, py::array::c_style | py::array::forcecast>& pts,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& normals, int threads) {
            rad::meshing::CalculationGrid g;
            g.name = "points";
            points_and_normals(pts, normals, g.positions, g.normals);
            rad::solver::GridResult r;
            {
              py::gil_scoped_release release;
              rad::solver::GridSettings gs;
              gs.threads = threads;
              r = rad::solver::evaluate_grid(*b.scene, b.result.hierarchy, b.result.solution, g, gs);
            }
            return grid_result_dict(g, r);
          },
          py::arg("points"), py::arg("normals"), py::kw_only(), py::arg("threads") = 0,
          "The irradiance at any points (n, 3) facing normals (n, 3), as a grid: direct, indirect, "
          "irradiance (n, 3) W/m^2, illuminance (n,) lx, statistics.")
      .def(
          "write_grids",
          [](Bake& b, const fs::path& output, int threads) {
            rad::io::BakeMeasures measured;
            {
              py::gil_scoped_release release;
              measured = rad::io::measure_bake(*b.scene, b.result.hierarchy, b.result.solution, threads);
              rad::io::write_grid_outputs(*b.scene, output, measured);
            }
            py::list out;
            for (const auto& g : measured.grids) out.append(py::make_tuple(g.csv, g.png.empty() ? py::object(py::none()) : py::object(py::str(g.png))));
            return out;
          },
          py::arg("output"), py::kw_only(), py::arg("threads") = 0,
          "Writes each grid's CSV and PNG beside `output` (<stem>.grid-<name>.csv / .png), as the bake "
          "does; returns [(csv, png or None)].")
      .def_property_readonly(
          "luminous_flux",
          [](Bake& b) {
            rad::io::LuminousFlux f;
            {
              py::gil_scoped_release release;
              rad::meshing::Scene no_grids = *b.scene;
              no_grids.grids.clear();
              f = rad::io::measure_bake(no_grids, b.result.hierarchy, b.result.solution).flux;
            }
            return py::dict(py::arg("lamps") = f.lamps_lm, py::arg("emitted") = f.emitted_lm,
                            py::arg("absorbed") = f.absorbed_lm);
          },
          "Luminous flux, lm: what the point lights emit, what the surfaces emit or receive directly, and "
          "what they absorb (the bake summary's 'luminous flux' line).")
      .def_property_readonly("report", &report_dict,
                             "The solve report as a dict: solver, converged, stop_reason, iterations, "
                             "residual, error_estimate, unshot_fraction, elements, rays_cast, links, "
                             "energy_W_summed_over_channels, seconds, history, settings (the .vtp's "
                             "settings metadata), warnings.");
  add_outputs(bake_class, [](Bake& b) -> const rad::io::BakedSolution& { return b.baked(); });
  bake_class.def_property_readonly(
      "solution",
      [](Bake& b) {
        b.baked();
        return std::make_shared<SolutionFile>(SolutionFile{b.baked_cache});
      },
      "The baked solution (display mesh, cell values, metadata): what write() puts in a .vtp.");

  py::class_<SolutionFile, std::shared_ptr<SolutionFile>> solution_class(
      m, "Solution", "A baked solution: a .vtp read back (read_solution) or Bake.solution.");
  solution_class
      .def_property_readonly("radiosity", [](const SolutionFile& f) { return rgb_array(f.s->cell_radiosity); },
                             "B per cell (= element): (cells, 3) float64, W/m^2.")
      .def_property_readonly(
          "irradiance",
          [](const SolutionFile& f) -> py::object {
            if (f.s->cell_irradiance.empty()) return py::none();
            return rgb_array(f.s->cell_irradiance);
          },
          "H per cell, (cells, 3) float64, W/m^2; None for a .vtp written without it.")
      .def_property_readonly("reflectance", [](const SolutionFile& f) { return rgb_array(f.s->cell_reflectance); })
      .def_property_readonly("emission", [](const SolutionFile& f) { return rgb_array(f.s->cell_emission); })
      .def_property_readonly(
          "cell_surface",
          [](const SolutionFile& f) {
            py::array_t<std::int32_t> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(f.s->cell_surface.size())});
            std::copy(f.s->cell_surface.begin(), f.s->cell_surface.end(), a.mutable_data());
            return a;
          },
          "Surface index per cell (into surface_names), int32.")
      .def_property_readonly("surface_names", [](const SolutionFile& f) { return f.s->surface_names; })
      .def_property_readonly("unit", [](const SolutionFile& f) { return f.s->unit; })
      .def_property_readonly("meters_per_unit", [](const SolutionFile& f) { return f.s->meters_per_unit; })
      .def_property_readonly("metadata", [](const SolutionFile& f) { return f.s->metadata; },
                             "Settings, report fields and source, as the .vtp's field data (text).")
      .def_property_readonly("cameras",
                             [](const SolutionFile& f) {
                               py::list out;
                               for (const auto& c : f.s->cameras) out.append(camera_dict(c));
                               return out;
                             });
  add_outputs(solution_class, [](SolutionFile& f) -> const rad::io::BakedSolution& { return *f.s; });
}