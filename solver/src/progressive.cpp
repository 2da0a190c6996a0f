// Progressive refinement radiosity: Southwell iteration on the patch -> element system
// (Cohen, Chen, Wallace, Greenberg 1988), point lights first, rows cached for reshooting
// within a memory budget, optional overshooting.
//
// Bookkeeping invariant, which the residual and the energy balance both rest on: every
// increment of an element's radiosity B_j is also added to its unshot radiosity U_j, and
// a shot of patch p removes the U of its elements, sending their area-weighted mean (plus
// the overshoot, which leaves U negative). So what patch p has sent in total is exactly
// Bbar_p - Ubar_p, and
//   B_j = E_j + rho_j (E_direct_j + sum_p F_jp (Bbar_p - Ubar_p))
// holds at every step: the residual of the converged system is -rho_j sum_p F_jp Ubar_p.
//
// Stopping rule: unshot fraction u = sum |U| A / P_in below the tolerance, and the error
// estimate below it too. The unshot power P_U will still be shot; a fraction q of what is
// shot comes back as new radiosity (q measured over the last window of shots: power
// gained / power shot), and so on, so B is still missing about P_U q / (1 - q) of power:
// estimate = P_U q / (1 - q) / sum_j A_j B_j, which must be below kStopSafety * tolerance.
// In a closed furnace q = rho and this is the exact (mean) relative error.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rad/solver/form_factor.h"
#include "system.h"

namespace rad::solver::detail {
namespace {

class Progressive {
 public:
  explicit Progressive(Problem& pb) : pb_(pb) {}

  Solution run() {
    const size_t n = pb_.elements();
    const size_t np = pb_.patches();
    B_.assign(n, Rgb{});
    U_.assign(n, Rgb{});
    H_.assign(n, Rgb{});
    rows_.assign(np, {});
    has_row_.assign(np, 0);
    row_sum_.assign(np, 0.0);
    row_sum_known_.assign(np, 0);
    budget_entries_ = pb_.settings.max_matrix_MiB * 1024.0 * 1024.0 / sizeof(FormFactorEntry);
    total_area_ = 0;
    rho_area_ = Rgb{};
    for (size_t j = 0; j < n; ++j) {
      total_area_ += pb_.area[j];
      rho_area_ += pb_.rho[j] * pb_.area[j];
    }

    // Emitters and reflected direct light are the initial unshot radiosity.
    for (size_t j = 0; j < n; ++j) {
      B_[j] = pb_.emission[j] + pb_.rho[j] * pb_.direct[j];
      U_[j] = B_[j];
      H_[j] = pb_.direct[j];
    }
    patch_power_.assign(np, 0.0);
    patch_unshot_.assign(np, Rgb{});
    resync_unshot();

    iterate();

    Solution sol;
    SolveReport& r = sol.report;
    fill_common_report(pb_, r);
    r.iterations = iterations_;
    r.converged = converged_;
    r.stop_reason = stop_reason_;
    r.error_estimate = error_estimate_;
    resync_unshot();
    // Signed here, unlike the stopping rule: the energy balance needs the signed sum.
    r.unshot_fraction = pb_.injected > 0 ? signed_unshot() / pb_.injected : 0.0;

    const double m2 = pb_.scene.meters_per_unit * pb_.scene.meters_per_unit;
    double absorbed = 0;
    for (size_t j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c) absorbed += (1 - pb_.rho[j][c]) * H_[j][c] * pb_.area[j];
    r.absorbed_power = absorbed * m2;
    r.escaped_power = escaped_ * m2;

    // Ctrl-C means stop now: the residual needs the row of every patch that has light
    // (seconds to minutes where rows are recomputed), so a cancelled solve reports none.
    const bool with_residual = pb_.settings.compute_residual && stop_reason_ != "cancelled";
    if (with_residual) {
      const auto t0 = Clock::now();
      r.residual = residual(true);
      r.residual_seconds = seconds_since(t0);
    } else {
      r.residual = kNaN;
    }
    history_.back().residual = r.residual;  // the last row gets the final residual

    uint64_t stored = 0;
    for (const auto& row : rows_) stored += row.size();
    r.form_factors_stored = stored;
    r.matrix_bytes = stored * sizeof(FormFactorEntry);
    r.rays_cast = pb_.engine.rays_cast();
    r.form_factor_seconds = ff_seconds_;
    r.solve_seconds = std::max(0.0, seconds_since(pb_.start) - ff_seconds_);
    {
      const std::vector<bool> stored(has_row_.begin(), has_row_.end());
      r.form_factor_diagnostics = form_factor_diagnostics(pb_.h, rows_, stored);
      r.form_factor_diagnostics.rays_cast = r.rays_cast;
      r.form_factor_diagnostics.visibility = pb_.engine.visibility_stats();
      r.form_factor_diagnostics.rays_per_second = ff_seconds_ > 0 ? double(r.rays_cast) / ff_seconds_ : 0.0;
    }
    r.history = std::move(history_);
    progress_(pb_, iterations_, r.unshot_fraction, true);

    sol.radiosity = std::move(B_);
    sol.irradiance = std::move(H_);
    sol.unshot = std::move(U_);
    return sol;
  }

 private:
  // sum_j U_j A_j over the patch's elements, per channel (signed).
  Rgb exact_patch_unshot(size_t p) const {
    const meshing::Patch& P = pb_.h.patches[p];
    Rgb s{};
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      s += U_[static_cast<size_t>(j)] * pb_.area[static_cast<size_t>(j)];
    return s;
  }

  double signed_unshot() const {
    double s = 0;
    for (size_t j = 0; j < U_.size(); ++j) s += U_[j].sum() * pb_.area[j];
    return s;
  }

  // Recomputes every patch's unshot power from the elements, discarding the rounding
  // drift of the incremental updates, and returns the total.
  double resync_unshot() {
    total_unshot_ = 0;
    unshot_rgb_ = Rgb{};
    for (size_t p = 0; p < patch_power_.size(); ++p) {
      // Southwell's priority: sum over channels of |sum_j U_j A_j|, per channel before
      // the absolute value (an overshot patch owes light in every channel at once).
      patch_unshot_[p] = exact_patch_unshot(p);
      patch_power_[p] = abs_sum(patch_unshot_[p]);
      total_unshot_ += patch_power_[p];
    }
    for (size_t j = 0; j < U_.size(); ++j) unshot_rgb_ += U_[j] * pb_.area[j];
    return total_unshot_;
  }

  // The row of patch p: from the cache, or from the engine. Rows are kept while the
  // cache holds at most max_matrix_MiB (8 bytes an entry), in the order they are first
  // needed: Southwell asks first for the brightest patches, which it also reshoots most.
  // A row beyond the budget is recomputed at every use.
  const std::vector<FormFactorEntry>& row(size_t p) {
    if (has_row_[p]) return rows_[p];
    const auto t0 = Clock::now();
    std::vector<FormFactorEntry> r = pb_.engine.row(static_cast<int>(p));
    ff_seconds_ += seconds_since(t0);
    if (!row_sum_known_[p]) {
      double s = 0;
      for (const FormFactorEntry& f : r) s += f.value;
      row_sum_[p] = s;
      row_sum_known_[p] = 1;
    }
    if (cached_entries_ + static_cast<double>(r.size()) <= budget_entries_) {
      cached_entries_ += static_cast<double>(r.size());
      rows_[p] = std::move(r);
      has_row_[p] = 1;
      return rows_[p];
    }
    scratch_ = std::move(r);
    return scratch_;
  }

  // Ambient estimate (Cohen et al. 1988) of the irradiance still to come, per channel:
  // the unshot power spread over the scene, times 1 / (1 - mean rho). Clamped at 0: an
  // overshoot never pulls a shot below the patch's own unshot radiosity.
  // `own`: the shooter's unshot power, left out: it is being shot now, and what comes
  // back of it is in the other patches' unshot after the shot.
  Rgb ambient(const Rgb& own) const {
    Rgb a{};
    if (!(total_area_ > 0)) return a;
    for (int c = 0; c < 3; ++c)
      a[c] = std::max(0.0, (unshot_rgb_[c] - own[c]) / total_area_) / (1.0 - rho_area_[c] / total_area_);
    return a;
  }

  void iterate() {
    const size_t np = pb_.patches();
    const SolverSettings& st = pb_.settings;
    const double goal = st.tolerance * pb_.injected;
    // A window of about one shot per patch between history rows (at least 16 shots, so
    // that the measured q of the stopping rule averages over several shooters).
    const int window = static_cast<int>(std::max<size_t>(16, np));
    const int every = std::max(1, st.residual_every);
    int rows_written = 0;
    converged_ = !(pb_.injected > 0);  // nothing to distribute: the zero solution is exact
    if (converged_) {
      stop_reason_ = "dark";
      error_estimate_ = 0;
      history_.push_back({0, 0, 0, 0, seconds_since(pb_.start)});
      return;
    }
    for (;;) {
      const bool row_due = iterations_ % window == 0;
      // The running total drifts by rounding; trust it only to decide when to look
      // closely, and recompute exactly before stopping and at every history row
      // (O(elements), about the cost of one shot).
      if (row_due || total_unshot_ < goal) {
        resync_unshot();
        if (row_due && window_shot_ > 0) {
          q_ = std::min(window_gained_ / window_shot_, 1 - 1e-12);
          window_gained_ = window_shot_ = 0;
        }
        const double b_power = [&] {
          double s = 0;
          for (size_t j = 0; j < B_.size(); ++j) s += B_[j].sum() * pb_.area[j];
          return s;
        }();
        error_estimate_ = std::isnan(q_) ? kNaN
                          : b_power > 0  ? total_unshot_ * q_ / (1 - q_) / b_power
                                         : 0.0;
        if (row_due) {
          // The residual needs the rows of every patch with light; compute it only when
          // they are all cached (no rows are computed for the history).
          const double resid = rows_written % every == 0 ? residual(false) : kNaN;
          ++rows_written;
          history_.push_back({iterations_, total_unshot_ / pb_.injected, resid, error_estimate_,
                              seconds_since(pb_.start)});
        }
        if (total_unshot_ < goal && error_estimate_ < kStopSafety * st.tolerance) {
          converged_ = true;
          stop_reason_ = "tolerance";
          break;
        }
      }
      const Stop stop = early_stop(pb_, iterations_);
      if (stop != Stop::none) {
        stop_reason_ = to_string(stop);
        break;
      }

      size_t best = np;
      double best_power = 0;
      if (st.overshoot) {
        // A debt (negative unshot, left by an overshoot) is mostly paid by the light the
        // other patches are about to send; shooting it back at once would undo the
        // overshoot. So the brightest patch with light to give goes first, unless all
        // light left is small against the largest debt (below kDebtRatio of it): then
        // Southwell's order, or tiny shots would go on while the debts never shrink.
        constexpr double kDebtRatio = 0.1;
        double largest_debt = 0;
        for (size_t p = 0; p < np; ++p) {
          const double signed_power = patch_unshot_[p].sum();
          if (signed_power > best_power) {
            best_power = signed_power;
            best = p;
          }
          largest_debt = std::max(largest_debt, -signed_power);
        }
        if (best_power < kDebtRatio * largest_debt) {
          best = np;
          best_power = 0;
        }
      }
      if (best == np)
        for (size_t p = 0; p < np; ++p)
          if (patch_power_[p] > best_power) {
            best_power = patch_power_[p];
            best = p;
          }
      if (best == np) {  // nothing left anywhere (all unshot power already zero)
        converged_ = true;
        stop_reason_ = "tolerance";
        error_estimate_ = 0;
        break;
      }
      shoot(best);
      ++iterations_;
      progress_(pb_, iterations_, total_unshot_ / pb_.injected, false);
    }
    if (history_.empty() || history_.back().iteration != iterations_) {
      resync_unshot();
      history_.push_back({iterations_, total_unshot_ / pb_.injected, kNaN, error_estimate_,
                          seconds_since(pb_.start)});
    }
  }

  static double abs_sum(const Rgb& v) { return std::abs(v.r) + std::abs(v.g) + std::abs(v.b); }

  // Sets patch p's signed unshot power (sum U A per channel) and its Southwell priority.
  void set_patch_unshot(size_t p, const Rgb& v) {
    total_unshot_ -= patch_power_[p];
    patch_unshot_[p] = v;
    patch_power_[p] = abs_sum(v);
    total_unshot_ += patch_power_[p];
  }

  void shoot(size_t p) {
    const meshing::Patch& P = pb_.h.patches[p];
    const Rgb rho_p = pb_.scene.materials[static_cast<size_t>(P.material)].rho;
    // Overshoot: also send what the patch is expected to receive later, rho_p * ambient;
    // its elements are left owing it (negative U), shot back when Southwell picks them.
    // Area-weighted mean unshot radiosity of the patch: what it sends as one shooter.
    Rgb had{};
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      had += U_[static_cast<size_t>(j)] * pb_.area[static_cast<size_t>(j)];
    // Only a channel with light to shoot overshoots: a patch paying back a debt
    // (negative U) that overshot again would send nothing and be picked forever.
    Rgb over{};
    if (pb_.settings.overshoot) {
      const Rgb amb = ambient(had);
      for (int c = 0; c < 3; ++c) over[c] = had[c] > 0 ? rho_p[c] * amb[c] : 0.0;
    }
    // The elements of a patch share its material, so U = -over on each leaves the
    // patch's mean U at exactly -over: it has sent Ubar + over.
    for (int j = P.first_element; j < P.first_element + P.element_count; ++j)
      U_[static_cast<size_t>(j)] = -1.0 * over;
    const Rgb sent = had / P.area + over;
    unshot_rgb_ += -1.0 * over * P.area - had;
    set_patch_unshot(p, -1.0 * over * P.area);
    const std::vector<FormFactorEntry>& entries = row(p);
    double gained = 0;
    for (const FormFactorEntry& f : entries) {
      const size_t j = static_cast<size_t>(f.element);
      // Irradiance added at j: dB_p F_pj A_p / A_j = dB_p F_jp (reciprocity).
      const Rgb dH = sent * (static_cast<double>(f.value) * P.area / pb_.area[j]);
      const Rgb dB = pb_.rho[j] * dH;
      H_[j] += dH;
      B_[j] += dB;
      U_[j] += dB;
      const Rgb dP = dB * pb_.area[j];
      unshot_rgb_ += dP;
      const size_t q = static_cast<size_t>(pb_.patch_of[j]);
      set_patch_unshot(q, patch_unshot_[q] + dP);
      gained += abs_sum(dP);
    }
    window_shot_ += abs_sum(sent) * P.area;
    window_gained_ += gained;
    escaped_ += sent.sum() * P.area * (1.0 - row_sum_[p]);
  }

  // ||B - E - rho (E_direct + sum_p F_jp Bbar_p)|| / ||B||, area-weighted L2. With
  // `compute_rows` false, NaN when a needed row is not cached.
  double residual(bool compute_rows) {
    const size_t n = pb_.elements();
    const size_t np = pb_.patches();
    std::vector<Rgb> gathered(n, Rgb{});
    const std::vector<Rgb> mean = patch_means(pb_, B_);
    for (size_t p = 0; p < np; ++p) {
      const meshing::Patch& P = pb_.h.patches[p];
      if (!(P.area > 0)) continue;
      // A patch with B = 0 adds nothing: its row (maybe never computed) is not needed.
      if (mean[p].max() <= 0) continue;
      if (!compute_rows && !has_row_[p]) return kNaN;
      for (const FormFactorEntry& f : row(p)) {
        const size_t j = static_cast<size_t>(f.element);
        gathered[j] += mean[p] * (static_cast<double>(f.value) * P.area / pb_.area[j]);
      }
    }
    double num = 0, den = 0;
    for (size_t j = 0; j < n; ++j) {
      const Rgb r = B_[j] - pb_.emission[j] - pb_.rho[j] * (pb_.direct[j] + gathered[j]);
      for (int c = 0; c < 3; ++c) {
        num += pb_.area[j] * r[c] * r[c];
        den += pb_.area[j] * B_[j][c] * B_[j][c];
      }
    }
    return den > 0 ? std::sqrt(num / den) : 0.0;
  }

  Problem& pb_;
  ProgressThrottle progress_;

  std::vector<Rgb> B_, U_, H_;
  std::vector<double> patch_power_;  // sum over channels of |U A| per patch, scene units
  std::vector<Rgb> patch_unshot_;    // signed sum U A per patch and channel
  std::vector<std::vector<FormFactorEntry>> rows_;
  std::vector<FormFactorEntry> scratch_;
  std::vector<char> has_row_, row_sum_known_;
  std::vector<double> row_sum_;
  std::vector<HistoryRow> history_;
  Rgb unshot_rgb_{}, rho_area_{};
  double total_area_ = 0, budget_entries_ = 0, cached_entries_ = 0;
  double total_unshot_ = 0, escaped_ = 0, ff_seconds_ = 0;
  double window_shot_ = 0, window_gained_ = 0, q_ = kNaN, error_estimate_ = kNaN;
  int iterations_ = 0;
  bool converged_ = false;
  std::string stop_reason_;
};

}  // namespace

Solution solve_progressive(Problem& pb) { return Progressive(pb).run(); }

}  // namespace rad::solver::detail
