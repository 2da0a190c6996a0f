// What the solvers share (system.h), and solve(): input checks, point lights, the
// dispatch on SolverSettings::solver, the history CSV.
#include "system.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <thread>

#include "rad/solver/form_factor.h"

namespace rad::solver {
namespace detail {

void check_inputs(const meshing::Scene& scene, const meshing::Hierarchy& h) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("solve: inconsistent input: " + what);
  };
  if (!(scene.meters_per_unit > 0) || !std::isfinite(scene.meters_per_unit))
    fail("meters_per_unit must be positive and finite");
  const int materials = static_cast<int>(scene.materials.size());
  const int patches = static_cast<int>(h.patches.size());
  const int elements = static_cast<int>(h.elements.size());
  for (int j = 0; j < elements; ++j) {
    const meshing::Element& e = h.elements[static_cast<size_t>(j)];
    if (e.material < 0 || e.material >= materials)
      fail("element " + std::to_string(j) + " has material " + std::to_string(e.material));
    if (e.patch < 0 || e.patch >= patches)
      fail("element " + std::to_string(j) + " has patch " + std::to_string(e.patch));
    if (!(e.area >= 0) || !std::isfinite(e.area)) fail("element " + std::to_string(j) + " area");
    for (int v : e.vertices)
      if (v < 0 || v >= static_cast<int>(h.vertices.size()))
        fail("element " + std::to_string(j) + " vertex index " + std::to_string(v));
  }
  for (int p = 0; p < patches; ++p) {
    const meshing::Patch& P = h.patches[static_cast<size_t>(p)];
    if (P.first_element < 0 || P.element_count < 0 ||
        P.first_element + P.element_count > elements)
      fail("patch " + std::to_string(p) + " element range");
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      if (h.elements[static_cast<size_t>(j)].patch != p)
        fail("element " + std::to_string(j) + " is in the range of patch " + std::to_string(p) +
             " but names patch " + std::to_string(h.elements[static_cast<size_t>(j)].patch));
  }
  for (const meshing::Material& m : scene.materials)
    for (int c = 0; c < 3; ++c) {
      if (!(m.rho[c] >= 0 && m.rho[c] < 1)) fail("material '" + m.name + "' rho not in [0,1)");
      if (!(m.emission[c] >= 0) || !std::isfinite(m.emission[c]))
        fail("material '" + m.name + "' emission");
    }
}

void prepare(Problem& pb) {
  const size_t n = pb.h.elements.size();
  pb.rho.resize(n);
  pb.emission.resize(n);
  pb.area.resize(n);
  pb.patch_of.resize(n);
  pb.direct.assign(n, Rgb{});
  for (size_t j = 0; j < n; ++j) {
    const meshing::Element& e = pb.h.elements[j];
    pb.rho[j] = pb.scene.materials[static_cast<size_t>(e.material)].rho;
    pb.emission[j] = pb.scene.materials[static_cast<size_t>(e.material)].emission;
    pb.area[j] = e.area;
    pb.patch_of[j] = e.patch;
  }
  // Direct irradiance from point lights at each element centroid, one shadow ray each.
  const Visibility& vis = pb.engine.visibility();
  const double mpu = pb.scene.meters_per_unit;
  for (const meshing::PointLight& light : pb.scene.lights) {
    if (!(light.power_W > 0) && !light.distribution) continue;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t j = r.begin(); j != r.end(); ++j) {
        const meshing::Element& e = pb.h.elements[j];
        const Vec3 d = light.position - e.centroid;
        const double dist = length(d);
        if (!(dist > 0)) continue;
        const double cos_theta = dot(e.normal, d) / dist;
        if (!(cos_theta > 0)) continue;
        const Rgb I = meshing::light_intensity(light, d / -dist);  // W/sr per channel
        if (!(I.sum() > 0)) continue;
        // From the element's plane: its own polygon (and coplanar ones) cannot shadow.
        const SurfacePlane plane{e.centroid, e.normal};
        if (vis.count_visible_between(&e.centroid, &light.position, 1, &plane, nullptr) == 0)
          continue;
        const double r_m = dist * mpu;  // the one place where lengths carry a unit
        pb.direct[j] += I * (cos_theta / (r_m * r_m));
      }
    });
  }
  pb.injected = 0;
  for (size_t j = 0; j < n; ++j)
    pb.injected += (pb.emission[j] + pb.rho[j] * pb.direct[j]).sum() * pb.area[j];
}

Stop early_stop(const Problem& pb, int iterations) {
  const SolverSettings& s = pb.settings;
  if (s.cancel && s.cancel->load(std::memory_order_relaxed)) return Stop::cancelled;
  if (s.max_seconds > 0 && seconds_since(pb.start) >= s.max_seconds) return Stop::max_seconds;
  if (iterations >= s.max_iterations) return Stop::max_iterations;
  return Stop::none;
}

std::string to_string(Stop stop) {
  switch (stop) {
    case Stop::none: return "tolerance";
    case Stop::max_iterations: return "max_iterations";
    case Stop::max_seconds: return "max_seconds";
    case Stop::cancelled: return "cancelled";
  }
  return "unknown";
}

double ErrorEstimator::update(double correction, double size) {
  if (!(size > 0)) return 0;  // B = 0: nothing to be wrong about
  if (correction == 0) {
    prev_ = 0;
    return 0;
  }
  if (prev_ > 0) {
    ratios_[count_ % 3] = correction / prev_;
    ++count_;
  }
  prev_ = correction;
  // Corrections at double rounding of B no longer contract (their ratios are noise
  // around 1): B is as exact as the stored system allows.
  if (correction <= 1e-13 * size) return correction / size;
  if (count_ < 2) return kNaN;
  const int m = std::min(count_, 3);
  q_ = *std::max_element(ratios_, ratios_ + m);
  if (!(q_ < 1)) return std::numeric_limits<double>::infinity();
  return correction * q_ / (1 - q_) / size;
}

double power_norm(const Problem& pb, const std::vector<Rgb>& x) {
  double s = 0;
  for (size_t j = 0; j < x.size(); ++j)
    s += pb.area[j] * (std::abs(x[j].r) + std::abs(x[j].g) + std::abs(x[j].b));
  return s;
}

std::vector<Rgb> patch_means(const Problem& pb, const std::vector<Rgb>& x) {
  std::vector<Rgb> m(pb.patches(), Rgb{});
  for (size_t p = 0; p < m.size(); ++p) {
    const meshing::Patch& P = pb.h.patches[p];
    if (!(P.area > 0)) continue;
    Rgb s{};
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      s += x[static_cast<size_t>(j)] * pb.area[static_cast<size_t>(j)];
    m[p] = s / P.area;
  }
  return m;
}

std::vector<Rgb> GatherMatrix::node_values(const std::vector<Rgb>& x) const {
  return tree ? tree->means(x) : std::vector<Rgb>{};
}

std::vector<Rgb> GatherMatrix::node_gathers(const std::vector<Rgb>& x_node, bool inner_only) const {
  std::vector<Rgb> h;
  if (!tree) return h;
  const size_t nn = tree->nodes.size(), first = inner_only ? static_cast<size_t>(tree->leaves) : 0;
  h.assign(nn, Rgb{});
  tbb::parallel_for(tbb::blocked_range<size_t>(first, nn, 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) h[k] = node_links(k, x_node);
  });
  return h;
}

GatherMatrix build_gather_matrix(const Problem& pb, const std::string& who) {
  const size_t n = pb.elements(), np = pb.patches();
  GatherMatrix G;
  G.shoot_sum.assign(np, 0.0);
  std::vector<std::vector<FormFactorEntry>> rows(np);
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> entries{0};
  const double budget = pb.settings.max_matrix_MiB * 1024.0 * 1024.0;
  const auto t0 = Clock::now();
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> rows_done{0};
  Clock::time_point last_progress = t0;
  // One task per patch: rows are independent and the engine is thread-safe. The early
  // stops are polled per row, so a cancel waits for at most the rows in flight.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t p = r.begin(); p != r.end(); ++p) {
      if (stop.load(std::memory_order_relaxed)) return;
      if (early_stop(pb, 0) != Stop::none && early_stop(pb, 0) != Stop::max_iterations) {
        stop = true;
        return;
      }
      rows[p] = pb.engine.row(static_cast<int>(p));
      const int done = ++rows_done;
      // Progress from the solving thread only (it works in the arena too): the callback
      // is not required to be thread-safe.
      if (pb.progress && std::this_thread::get_id() == caller) {
        const auto now = Clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() >= 0.25) {
          last_progress = now;
          Progress pr = progress_now(pb);
          pr.rows_done = done;
          pr.rows_total = static_cast<int>(np);
          pb.progress(pr);
        }
      }
      const uint64_t total = entries += rows[p].size();
      // 8 bytes per stored entry; the temporary rows cost as much again while transposing.
      if (static_cast<double>(total) * 8.0 > budget) stop = true;
    }
  });
  G.ff_seconds = seconds_since(t0);
  if (static_cast<double>(entries.load()) * 8.0 > budget) {
    char mib[32];
    std::snprintf(mib, sizeof mib, "%.4g", pb.settings.max_matrix_MiB);
    throw MatrixBudgetExceeded(who + ": the form-factor matrix needs more than " + mib +
                               " MiB (--max-matrix-MiB; 8 bytes per entry); raise it or use the "
                               "progressive solver, which recomputes rows beyond its budget");
  }
  G.complete = !stop.load();
  G.diagnostics = form_factor_diagnostics(pb.h, rows);

  // Transpose to element rows: F_jp = A_p F_pj / A_j.
  G.row_ptr.assign(n + 1, 0);
  for (size_t p = 0; p < np; ++p)
    for (const FormFactorEntry& f : rows[p]) ++G.row_ptr[static_cast<size_t>(f.element) + 1];
  for (size_t j = 0; j < n; ++j) G.row_ptr[j + 1] += G.row_ptr[j];
  G.col.resize(static_cast<size_t>(G.row_ptr[n]));
  G.val.resize(G.col.size());
  std::vector<int64_t> fill(G.row_ptr.begin(), G.row_ptr.end() - 1);
  for (size_t p = 0; p < np; ++p) {
    const double Ap = pb.h.patches[p].area;
    double s = 0;
    for (const FormFactorEntry& f : rows[p]) {
      const size_t j = static_cast<size_t>(f.element);
      const size_t k = static_cast<size_t>(fill[j]++);
      G.col[k] = static_cast<int>(p);
      G.val[k] = pb.area[j] > 0 ? static_cast<float>(f.value * Ap / pb.area[j]) : 0.0f;
      // From the stored value, not f.value: the escaped power must use the very matrix
      // that is solved, or the energy balance is off by the float rounding of G.
      if (Ap > 0) s += static_cast<double>(G.val[k]) * pb.area[j] / Ap;
    }
    G.shoot_sum[p] = s;
    std::vector<FormFactorEntry>().swap(rows[p]);
  }
  return G;
}

void residual_vector(const Problem& pb, const GatherMatrix& G, const std::vector<Rgb>& B,
                     std::vector<Rgb>& res, std::vector<Rgb>* H) {
  const std::vector<Rgb> mean = patch_means(pb, B), pushed = G.node_gathers(G.node_values(B));
  const size_t n = pb.elements();
  res.resize(n);
  if (H) H->resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j != r.end(); ++j) {
      const Rgb h = pb.direct[j] + G.gather_pushed(j, mean, pushed);
      res[j] = pb.emission[j] + pb.rho[j] * h - B[j];
      if (H) (*H)[j] = h;
    }
  });
}

double relative_residual(const Problem& pb, const std::vector<Rgb>& res, const std::vector<Rgb>& B) {
  double num = 0, den = 0;
  for (size_t j = 0; j < B.size(); ++j)
    for (int c = 0; c < 3; ++c) {
      num += pb.area[j] * res[j][c] * res[j][c];
      den += pb.area[j] * B[j][c] * B[j][c];
    }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

AmbientCorrection::AmbientCorrection(const Problem& pb, const GatherMatrix& G) {
  const std::vector<Rgb> rho_mean = patch_means(pb, pb.rho), rho_pushed = G.node_gathers(G.node_values(pb.rho));
  const size_t n = pb.elements();
  w_.resize(n);
  for (size_t j = 0; j < n; ++j) {
    w_[j] = pb.rho[j] - pb.rho[j] * G.gather_pushed(j, rho_mean, rho_pushed);
    denominator_ += w_[j] * pb.area[j];
  }
}

double AmbientCorrection::apply(const Problem& pb, std::vector<Rgb>& B, std::vector<Rgb>& res) const {
  Rgb num{};
  for (size_t j = 0; j < B.size(); ++j) num += res[j] * pb.area[j];
  Rgb alpha{};
  // The denominator sum A rho (1 - F rho) is positive whenever some light can be
  // absorbed; a scene without reflection (rho = 0) has nothing to correct.
  for (int c = 0; c < 3; ++c)
    alpha[c] = denominator_[c] > 1e-300 ? num[c] / denominator_[c] : 0.0;
  double change = 0;
  for (size_t j = 0; j < B.size(); ++j) {
    const Rgb d = alpha * pb.rho[j];
    B[j] += d;
    res[j] -= alpha * w_[j];
    change += pb.area[j] * (std::abs(d.r) + std::abs(d.g) + std::abs(d.b));
  }
  return change;
}

void fill_common_report(const Problem& pb, SolveReport& r) {
  r.solver = pb.settings.solver;
  r.input_polygons = static_cast<int>(pb.scene.polygons.size());
  r.patches = static_cast<int>(pb.patches());
  r.elements = static_cast<int>(pb.elements());
  r.tolerance = pb.settings.tolerance;
  const double m2 = pb.scene.meters_per_unit * pb.scene.meters_per_unit;
  double emitted = 0;
  for (size_t j = 0; j < pb.elements(); ++j)
    emitted += (pb.emission[j] + pb.direct[j]).sum() * pb.area[j];
  r.emitted_power = emitted * m2;
  r.injected_power = pb.injected * m2;
  r.rays_cast = pb.engine.rays_cast();
}

Solution finish_matrix_solution(const Problem& pb, const GatherMatrix& G, std::vector<Rgb> B,
                                SolveReport r) {
  const auto t0 = Clock::now();
  fill_common_report(pb, r);
  std::vector<Rgb> res, H;
  residual_vector(pb, G, B, res, &H);
  const double m2 = pb.scene.meters_per_unit * pb.scene.meters_per_unit;
  double absorbed = 0, missing = 0;
  for (size_t j = 0; j < B.size(); ++j) {
    for (int c = 0; c < 3; ++c) absorbed += (1 - pb.rho[j][c]) * H[j][c] * pb.area[j];
    missing += res[j].sum() * pb.area[j];
  }
  const std::vector<Rgb> mean = patch_means(pb, B);
  double escaped = 0;
  for (size_t p = 0; p < pb.patches(); ++p)
    escaped += mean[p].sum() * pb.h.patches[p].area * (1.0 - G.shoot_sum[p]);
  // The hierarchical solver's links deliver part of their shooters' power.
  if (G.tree) {
    const std::vector<Rgb> nodes = G.node_values(B);
    for (size_t k = 0; k < G.node_shoot_sum.size(); ++k)
      escaped -= nodes[k].sum() * (*G.tree)[static_cast<int>(k)].area * G.node_shoot_sum[k];
  }
  r.absorbed_power = absorbed * m2;
  r.escaped_power = escaped * m2;
  // emitted = absorbed + escaped + sum_j A_j res_j exactly (up to summation rounding): the
  // residual power is what the iterate has not yet accounted for, the unshot of GS.
  r.unshot_fraction = pb.injected > 0 ? missing / pb.injected : 0.0;
  r.residual = relative_residual(pb, res, B);
  r.residual_seconds = seconds_since(t0);
  r.form_factors_stored = G.entries();
  r.matrix_bytes = G.bytes();
  r.form_factor_seconds = G.ff_seconds;
  r.solve_seconds = std::max(0.0, seconds_since(pb.start) - G.ff_seconds);
  r.form_factor_diagnostics = G.diagnostics;
  r.form_factor_diagnostics.rays_cast = r.rays_cast;
  r.form_factor_diagnostics.visibility = pb.engine.visibility_stats();
  r.form_factor_diagnostics.rays_per_second = G.ff_seconds > 0 ? double(r.rays_cast) / G.ff_seconds : 0.0;
  Solution sol;
  sol.radiosity = std::move(B);
  sol.irradiance = std::move(H);
  // What a shooting solver would still have to distribute: for display with the ambient
  // term, the residual, clamped at 0 (an iterate above the solution needs no ambient).
  sol.unshot.resize(res.size());
  for (size_t j = 0; j < res.size(); ++j)
    for (int c = 0; c < 3; ++c) sol.unshot[j][c] = std::max(0.0, res[j][c]);
  sol.report = std::move(r);
  return sol;
}

void ProgressThrottle::operator()(const Problem& pb, int iteration, double unshot_fraction, bool force) {
  if (!pb.progress) return;
  const auto now = Clock::now();
  if (!force && !first_ && std::chrono::duration<double>(now - last_).count() < 0.25) return;
  first_ = false;
  last_ = now;
  Progress pr = progress_now(pb);
  pr.iteration = iteration;
  pr.unshot_fraction = unshot_fraction;
  pb.progress(pr);
}

Progress progress_now(const Problem& pb) {
  Progress pr;
  pr.rays_cast = pb.engine.rays_cast();
  pr.elapsed_seconds = seconds_since(pb.start);
  return pr;
}

}  // namespace detail

SolverKind parse_solver_kind(const std::string& name) {
  if (name == "progressive") return SolverKind::progressive;
  if (name == "gauss-seidel" || name == "gauss_seidel") return SolverKind::gauss_seidel;
  if (name == "jacobi") return SolverKind::jacobi;
  if (name == "direct") return SolverKind::direct;
  if (name == "hierarchical") return SolverKind::hierarchical;
  throw std::invalid_argument("unknown solver '" + name +
                              "' (use progressive, gauss-seidel, jacobi, direct or hierarchical)");
}

std::string to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::progressive: return "progressive";
    case SolverKind::gauss_seidel: return "gauss-seidel";
    case SolverKind::jacobi: return "jacobi";
    case SolverKind::direct: return "direct";
    case SolverKind::hierarchical: return "hierarchical";
  }
  return "unknown";
}

std::string history_csv(const std::vector<HistoryRow>& history) {
  std::string out = "iteration,unshot_fraction,residual,error_estimate,elapsed_seconds\n";
  char buf[160];
  auto num = [](double v) {
    if (std::isnan(v)) return std::string("nan");
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  for (const HistoryRow& h : history) {
    std::snprintf(buf, sizeof buf, "%d,", h.iteration);
    out += buf + num(h.unshot_fraction) + "," + num(h.residual) + "," + num(h.error_estimate) +
           "," + num(h.elapsed_seconds) + "\n";
  }
  return out;
}

Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const FormFactorEngine& engine,
               const ProgressCallback& progress) {
  detail::check_inputs(scene, hierarchy);
  if (settings.solver == SolverKind::direct &&
      hierarchy.patches.size() > static_cast<size_t>(kDirectMaxPatches))
    throw std::invalid_argument("solve: the direct solver takes at most " +
                                std::to_string(kDirectMaxPatches) + " patches, this scene has " +
                                std::to_string(hierarchy.patches.size()) +
                                " (use a coarser patch size or an iterative solver)");
  // An arena rather than a global_control: it bounds this solve only, and nested
  // parallel_for calls (the rows, the BVH build) inherit it.
  tbb::task_arena arena(settings.threads > 0 ? settings.threads
                                             : static_cast<int>(tbb::task_arena::automatic));
  Solution sol;
  arena.execute([&] {
    detail::Problem pb{scene, hierarchy, settings, engine, progress, detail::Clock::now(), {}, {}, {}, {}, {}, 0};
    detail::prepare(pb);
    switch (settings.solver) {
      case SolverKind::progressive: sol = detail::solve_progressive(pb); break;
      case SolverKind::gauss_seidel: sol = detail::solve_gauss_seidel(pb); break;
      case SolverKind::jacobi: sol = detail::solve_jacobi(pb); break;
      case SolverKind::direct: sol = detail::solve_direct(pb); break;
      case SolverKind::hierarchical: sol = detail::solve_hierarchical(pb); break;
    }
    // The hierarchy reports its links' budget itself (solve_hierarchical).
    if (settings.solver != SolverKind::hierarchical && settings.form_factors.method == FormFactorMethod::raycast)
      sol.report.quadrature_tolerance = row_quadrature_tolerance(settings.form_factors);
  });
  return sol;
}

Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const ProgressCallback& progress) {
  detail::check_inputs(scene, hierarchy);
  std::unique_ptr<FormFactorEngine> engine;
  // The BVH build is parallel too: build it inside the same thread bound.
  tbb::task_arena arena(settings.threads > 0 ? settings.threads
                                             : static_cast<int>(tbb::task_arena::automatic));
  const auto t0 = detail::Clock::now();
  arena.execute([&] { engine = make_form_factor_engine(hierarchy, settings.form_factors); });
  const double bvh_seconds = detail::seconds_since(t0);
  Solution sol = solve(scene, hierarchy, settings, *engine, progress);
  sol.report.solve_seconds += bvh_seconds;  // the BVH build, as before
  for (HistoryRow& h : sol.report.history) h.elapsed_seconds += bvh_seconds;
  return sol;
}

}  // namespace rad::solver
