// Progressive refinement radiosity: Southwell iteration on the patch -> element system
// (Cohen, Chen, Wallace, Greenberg 1988), point lights first, rows cached for reshooting.
//
// Bookkeeping invariant, which the residual and the energy balance both rest on: every
// increment of an element's radiosity B_j is also added to its unshot radiosity U_j, and
// a shot of patch p removes the U of its elements, sending their area-weighted mean. So
// what patch p has sent in total is exactly Bbar_p - Ubar_p, and
//   B_j = E_j + rho_j (E_direct_j + sum_p F_jp (Bbar_p - Ubar_p))
// holds at every step: the residual of the converged system is -rho_j sum_p F_jp Ubar_p.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/solver/form_factor.h"
#include "rad/solver/solve.h"

namespace rad::solver {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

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

class Solver {
 public:
  Solver(const meshing::Scene& scene, const meshing::Hierarchy& h, const SolverSettings& s,
         const ProgressCallback& progress)
      : scene_(scene), h_(h), settings_(s), progress_(progress) {}

  Solution run() {
    start_ = Clock::now();
    const size_t n = h_.elements.size();
    const size_t np = h_.patches.size();
    rho_.resize(n);
    emission_.resize(n);
    area_.resize(n);
    patch_of_.resize(n);
    for (size_t j = 0; j < n; ++j) {
      const meshing::Element& e = h_.elements[j];
      rho_[j] = scene_.materials[static_cast<size_t>(e.material)].rho;
      emission_[j] = scene_.materials[static_cast<size_t>(e.material)].emission;
      area_[j] = e.area;
      patch_of_[j] = e.patch;
    }
    B_.assign(n, Rgb{});
    U_.assign(n, Rgb{});
    H_.assign(n, Rgb{});
    direct_.assign(n, Rgb{});
    rows_.assign(np, {});
    has_row_.assign(np, 0);
    row_sum_.assign(np, 0.0);

    const std::unique_ptr<FormFactorEngine> engine = make_form_factor_engine(h_, settings_.form_factors);
    engine_ = engine.get();
    vis_ = &engine->visibility();

    shoot_point_lights();
    // Emitters and reflected direct light are the initial unshot radiosity.
    for (size_t j = 0; j < n; ++j) {
      const Rgb reflected = rho_[j] * direct_[j];
      B_[j] = emission_[j] + reflected;
      U_[j] = B_[j];
      H_[j] = direct_[j];
    }
    patch_power_.assign(np, 0.0);
    for (size_t p = 0; p < np; ++p) patch_power_[p] = exact_patch_power(static_cast<int>(p));
    injected_ = sum_patch_power();

    iterate();

    Solution sol;
    SolveReport& r = sol.report;
    r.input_polygons = static_cast<int>(scene_.polygons.size());
    r.patches = static_cast<int>(np);
    r.elements = static_cast<int>(n);
    r.iterations = iterations_;
    r.tolerance = settings_.tolerance;
    r.converged = converged_;
    const double unshot = resync_unshot();
    r.unshot_fraction = injected_ > 0 ? unshot / injected_ : 0.0;

    const double m2 = scene_.meters_per_unit * scene_.meters_per_unit;
    double emitted = 0, absorbed = 0;
    for (size_t j = 0; j < n; ++j) {
      emitted += (emission_[j] + direct_[j]).sum() * area_[j];
      for (int c = 0; c < 3; ++c) absorbed += (1 - rho_[j][c]) * H_[j][c] * area_[j];
    }
    r.emitted_power = emitted * m2;
    r.absorbed_power = absorbed * m2;
    r.injected_power = injected_ * m2;
    r.escaped_power = escaped_ * m2;

    if (settings_.compute_residual) {
      const auto t0 = Clock::now();
      r.residual = residual();
      r.residual_seconds = seconds_since(t0);
    }

    uint64_t stored = 0;
    for (const auto& row : rows_) stored += row.size();
    r.form_factors_stored = stored;
    r.rays_cast = engine->rays_cast();
    r.form_factor_seconds = ff_seconds_;
    r.solve_seconds = std::max(0.0, seconds_since(start_) - ff_seconds_);
    report_progress(true);

    sol.radiosity = std::move(B_);
    sol.irradiance = std::move(H_);
    sol.unshot = std::move(U_);
    vis_ = nullptr;
    engine_ = nullptr;
    return sol;
  }

 private:
  // Direct irradiance from point lights at each element centroid, one shadow ray each.
  void shoot_point_lights() {
    const double mpu = scene_.meters_per_unit;
    const int n = static_cast<int>(h_.elements.size());
    for (const meshing::PointLight& light : scene_.lights) {
      if (!(light.power_W > 0)) continue;
      const Rgb phi = light.color * light.power_W;  // W per channel
      tbb::parallel_for(tbb::blocked_range<int>(0, n, 256), [&](const tbb::blocked_range<int>& r) {
        for (int j = r.begin(); j != r.end(); ++j) {
          const meshing::Element& e = h_.elements[static_cast<size_t>(j)];
          const Vec3 d = light.position - e.centroid;
          const double dist = length(d);
          if (!(dist > 0)) continue;
          const double cos_theta = dot(e.normal, d) / dist;
          if (!(cos_theta > 0)) continue;
          // From the element's plane: its own polygon (and coplanar ones) cannot shadow.
          const SurfacePlane plane{e.centroid, e.normal};
          if (vis_->count_visible_between(&e.centroid, &light.position, 1, &plane, nullptr) == 0)
            continue;
          const double r_m = dist * mpu;  // the one place where lengths carry a unit
          direct_[static_cast<size_t>(j)] += phi * (cos_theta / (4 * M_PI * r_m * r_m));
        }
      });
    }
  }

  double exact_patch_power(int p) const {
    const meshing::Patch& P = h_.patches[static_cast<size_t>(p)];
    double s = 0;
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      s += U_[static_cast<size_t>(j)].sum() * area_[static_cast<size_t>(j)];
    return s;
  }

  double sum_patch_power() const {
    double s = 0;
    for (double v : patch_power_) s += v;
    return s;
  }

  // Recomputes every patch's unshot power from the elements, discarding the rounding
  // drift of the incremental updates, and returns the total.
  double resync_unshot() {
    for (size_t p = 0; p < patch_power_.size(); ++p)
      patch_power_[p] = exact_patch_power(static_cast<int>(p));
    total_unshot_ = sum_patch_power();
    return total_unshot_;
  }

  const std::vector<FormFactorEntry>& row(int p) {
    if (!has_row_[static_cast<size_t>(p)]) {
      const auto t0 = Clock::now();
      rows_[static_cast<size_t>(p)] = engine_->row(p);
      ff_seconds_ += seconds_since(t0);
      has_row_[static_cast<size_t>(p)] = 1;
      double s = 0;
      for (const FormFactorEntry& f : rows_[static_cast<size_t>(p)]) s += f.value;
      row_sum_[static_cast<size_t>(p)] = s;
    }
    return rows_[static_cast<size_t>(p)];
  }

  void report_progress(bool force) {
    if (!progress_) return;
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - last_progress_).count() < 0.25) return;
    last_progress_ = now;
    Progress pr;
    pr.iteration = iterations_;
    pr.unshot_fraction = injected_ > 0 ? total_unshot_ / injected_ : 0.0;
    pr.rays_cast = engine_->rays_cast();
    pr.elapsed_seconds = std::chrono::duration<double>(now - start_).count();
    progress_(pr);
  }

  void iterate() {
    const int np = static_cast<int>(h_.patches.size());
    total_unshot_ = injected_;
    last_progress_ = Clock::now();
    const double goal = settings_.tolerance * injected_;
    converged_ = !(injected_ > 0);  // nothing to distribute: the zero solution is exact
    while (!converged_) {
      // The running total drifts by rounding; trust it only to decide when to look
      // closely, and recompute exactly before stopping and every so often (O(elements),
      // about the cost of one shot, so every 1024 shots is free).
      if (total_unshot_ < goal || iterations_ % 1024 == 0) {
        if (resync_unshot() < goal) {
          converged_ = true;
          break;
        }
      }
      if (iterations_ >= settings_.max_iterations) break;

      int best = -1;
      double best_power = 0;
      for (int p = 0; p < np; ++p)
        if (patch_power_[static_cast<size_t>(p)] > best_power) {
          best_power = patch_power_[static_cast<size_t>(p)];
          best = p;
        }
      if (best < 0) {  // nothing left anywhere (all unshot power already zero)
        converged_ = true;
        break;
      }
      shoot(best);
      ++iterations_;
      report_progress(false);
    }
  }

  void shoot(int p) {
    const meshing::Patch& P = h_.patches[static_cast<size_t>(p)];
    // Area-weighted mean unshot radiosity of the patch: what it sends as one shooter.
    Rgb sent{};
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j) {
      sent += U_[static_cast<size_t>(j)] * area_[static_cast<size_t>(j)];
      U_[static_cast<size_t>(j)] = Rgb{};
    }
    total_unshot_ -= patch_power_[static_cast<size_t>(p)];
    patch_power_[static_cast<size_t>(p)] = 0;
    sent = sent / P.area;
    const std::vector<FormFactorEntry>& entries = row(p);
    double gained = 0;
    for (const FormFactorEntry& f : entries) {
      const size_t j = static_cast<size_t>(f.element);
      // Irradiance added at j: dB_p F_pj A_p / A_j = dB_p F_jp (reciprocity).
      const Rgb dH = sent * (static_cast<double>(f.value) * P.area / area_[j]);
      const Rgb dB = rho_[j] * dH;
      H_[j] += dH;
      B_[j] += dB;
      U_[j] += dB;
      const double dP = dB.sum() * area_[j];
      patch_power_[static_cast<size_t>(patch_of_[j])] += dP;
      gained += dP;
    }
    total_unshot_ += gained;
    escaped_ += sent.sum() * P.area * (1.0 - row_sum_[static_cast<size_t>(p)]);
  }

  // ||B - E - rho (E_direct + sum_p F_jp Bbar_p)|| / ||B||, area-weighted L2.
  double residual() {
    const size_t n = h_.elements.size();
    const int np = static_cast<int>(h_.patches.size());
    std::vector<Rgb> gathered(n, Rgb{});
    for (int p = 0; p < np; ++p) {
      const meshing::Patch& P = h_.patches[static_cast<size_t>(p)];
      if (!(P.area > 0)) continue;
      Rgb mean{};
      for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
        mean += B_[static_cast<size_t>(j)] * area_[static_cast<size_t>(j)];
      mean = mean / P.area;
      // A patch with B = 0 adds nothing: its row (maybe never computed) is not needed.
      if (mean.max() <= 0) continue;
      for (const FormFactorEntry& f : row(p)) {
        const size_t j = static_cast<size_t>(f.element);
        gathered[j] += mean * (static_cast<double>(f.value) * P.area / area_[j]);
      }
    }
    double num = 0, den = 0;
    for (size_t j = 0; j < n; ++j) {
      const Rgb r = B_[j] - emission_[j] - rho_[j] * (direct_[j] + gathered[j]);
      for (int c = 0; c < 3; ++c) {
        num += area_[j] * r[c] * r[c];
        den += area_[j] * B_[j][c] * B_[j][c];
      }
    }
    return den > 0 ? std::sqrt(num / den) : 0.0;
  }

  const meshing::Scene& scene_;
  const meshing::Hierarchy& h_;
  const SolverSettings& settings_;
  const ProgressCallback& progress_;
  const Visibility* vis_ = nullptr;
  const FormFactorEngine* engine_ = nullptr;

  std::vector<Rgb> rho_, emission_, B_, U_, H_, direct_;
  std::vector<double> area_;
  std::vector<int> patch_of_;
  std::vector<double> patch_power_;  // sum over channels of U A per patch, scene units
  std::vector<std::vector<FormFactorEntry>> rows_;
  std::vector<char> has_row_;
  std::vector<double> row_sum_;

  double injected_ = 0, total_unshot_ = 0, escaped_ = 0, ff_seconds_ = 0;
  int iterations_ = 0;
  bool converged_ = false;
  Clock::time_point start_, last_progress_;
};

}  // namespace

Solution solve(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy,
               const SolverSettings& settings, const ProgressCallback& progress) {
  check_inputs(scene, hierarchy);
  // An arena rather than a global_control: it bounds this solve only, and nested
  // parallel_for calls (patch_row, the BVH build) inherit it.
  tbb::task_arena arena(settings.threads > 0 ? settings.threads
                                             : static_cast<int>(tbb::task_arena::automatic));
  Solution sol;
  arena.execute([&] { sol = Solver(scene, hierarchy, settings, progress).run(); });
  return sol;
}

}  // namespace rad::solver
