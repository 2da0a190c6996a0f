#pragma once
// Internal: what every solver shares. The per-element inputs of the two-level system
//   B_j = E_j + rho_j (E_direct_j + sum_p F_jp Bbar_p),  F_jp = A_p F_pj / A_j,
//   Bbar_p = sum_{j in p} A_j B_j / A_p,
// the stopping checks (iteration cap, time budget, cancel flag), the error estimate, and
// the stored gather matrix of Gauss-Seidel, Jacobi and direct.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rad/solver/form_factors.h"
#include "rad/solver/pair_estimator.h"
#include "rad/solver/solve.h"

namespace rad::solver::detail {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The iterative solvers stop when the error estimate is below kStopSafety * tolerance.
/// The estimate is a mean over the scene (power norm); the error of single elements is
/// larger where the leftover is uneven (measured up to 1.5x the mean with Southwell in a
/// furnace), and the tolerance is read as a bound on every element's relative error.
constexpr double kStopSafety = 0.5;

/// Throws std::invalid_argument for an inconsistent scene/hierarchy pair or a material
/// outside rho in [0,1), E >= 0.
void check_inputs(const meshing::Scene& scene, const meshing::Hierarchy& h);

struct Problem {
  const meshing::Scene& scene;
  const meshing::Hierarchy& h;
  const SolverSettings& settings;
  const FormFactorEngine& engine;
  const ProgressCallback& progress;
  Clock::time_point start;

  std::vector<Rgb> rho, emission, direct;  // per element; direct = point-light irradiance
  std::vector<double> area;
  std::vector<int> patch_of;
  double injected = 0;  // sum_j A_j sum_c (E + rho E_direct), scene units

  size_t elements() const { return area.size(); }
  size_t patches() const { return h.patches.size(); }
};

/// Fills the per-element arrays and shoots the point lights (one shadow ray each).
void prepare(Problem& pb);

enum class Stop { none, max_iterations, max_seconds, cancelled };
/// The early stops, in this order: cancel flag, time budget, iteration cap.
Stop early_stop(const Problem& pb, int iterations);
std::string to_string(Stop stop);

/// The a-posteriori estimate of a linear iteration that contracts by q per step: after
/// a correction of size c the error left is about c (q + q^2 + ...) = c q / (1 - q).
/// q is the largest of the last three ratios of consecutive corrections (one noisy ratio
/// must not stop the solve early). NaN until two ratios are known; infinite while the
/// corrections do not shrink.
class ErrorEstimator {
 public:
  /// `correction`: size of the last change of B (power norm); `size`: size of B.
  double update(double correction, double size);
  double contraction() const { return q_; }

 private:
  double prev_ = -1, q_ = kNaN;
  double ratios_[3] = {0, 0, 0};
  int count_ = 0;
};

/// Power norm sum_j A_j sum_c |x_jc|.
double power_norm(const Problem& pb, const std::vector<Rgb>& x);

/// Area-weighted means per patch.
std::vector<Rgb> patch_means(const Problem& pb, const std::vector<Rgb>& x);

/// The gather matrix G_jp = F_jp = A_p F_pj / A_j, element rows x patch columns, CSR,
/// float values (8 bytes per entry with the int column index, plus 8 per row pointer).
struct GatherMatrix {
  std::vector<int64_t> row_ptr;  // elements + 1
  std::vector<int> col;          // patch
  std::vector<float> val;        // F_jp
  std::vector<double> shoot_sum; // per patch: sum_j F_pj (escaped power)
  double ff_seconds = 0;         // wall time of the rows (parallel over patches)
  bool complete = false;         // false: stopped (cancel / time) before every row was in
  FormFactorDiagnostics diagnostics;  // of the rows, before they were transposed

  /// The hierarchical solver's coarse links (hierarchical.cpp): links from a whole
  /// receiving patch q to a shooting patch, F(q -> p), which every element of q gathers
  /// alike. Empty for the two-level matrix. coarse_ptr: patches + 1.
  std::vector<int64_t> coarse_ptr;
  std::vector<int> coarse_col;
  std::vector<float> coarse_val;
  const std::vector<int>* patch_of = nullptr;  // element -> patch, with the coarse links
  /// The hierarchical solver's links from single shooting elements (shooter refinement):
  /// per receiving element j, F(j -> element i), gathered over B_i itself; and per
  /// element i, sum_j A_j F(j -> i) / A_i (what of its power they deliver). Empty
  /// otherwise. elem_ptr: elements + 1.
  std::vector<int64_t> elem_ptr;
  std::vector<int> elem_col;
  std::vector<float> elem_val;
  std::vector<double> elem_shoot_sum;

  uint64_t bytes() const {
    return row_ptr.size() * sizeof(int64_t) + col.size() * (sizeof(int) + sizeof(float)) +
           coarse_ptr.size() * sizeof(int64_t) + coarse_col.size() * (sizeof(int) + sizeof(float)) +
           elem_ptr.size() * sizeof(int64_t) + elem_col.size() * (sizeof(int) + sizeof(float));
  }
  uint64_t entries() const { return col.size() + coarse_col.size() + elem_col.size(); }
  /// sum_p F_jp x_p: the element's own entries, and its patch's coarse links; plus
  /// sum_i F_ji x_elem_i over the element links (x_elem must be given when there are any).
  Rgb gather(size_t j, const std::vector<Rgb>& x_patch, const std::vector<Rgb>* x_elem = nullptr) const {
    Rgb s{};
    if (!elem_ptr.empty() && x_elem)
      for (int64_t k = elem_ptr[j]; k < elem_ptr[j + 1]; ++k)
        s += (*x_elem)[static_cast<size_t>(elem_col[static_cast<size_t>(k)])] *
             static_cast<double>(elem_val[static_cast<size_t>(k)]);
    for (int64_t k = row_ptr[j]; k < row_ptr[j + 1]; ++k)
      s += x_patch[static_cast<size_t>(col[static_cast<size_t>(k)])] *
           static_cast<double>(val[static_cast<size_t>(k)]);
    if (!coarse_ptr.empty()) {
      const size_t q = static_cast<size_t>((*patch_of)[j]);
      for (int64_t k = coarse_ptr[q]; k < coarse_ptr[q + 1]; ++k)
        s += x_patch[static_cast<size_t>(coarse_col[static_cast<size_t>(k)])] *
             static_cast<double>(coarse_val[static_cast<size_t>(k)]);
    }
    return s;
  }
};

/// Every patch's row from the engine (in parallel over patches), transposed into the
/// gather matrix. Throws std::runtime_error when it needs more than max_matrix_MiB
/// (`who` names the solver in the message). Returns complete = false when an early stop
/// hit while the rows were computed.
GatherMatrix build_gather_matrix(const Problem& pb, const std::string& who);

/// The hierarchical solver's links (hierarchical.cpp), per receiving patch q: coarse
/// links F(q -> p) that all of q's elements gather alike, each with what it may get wrong
/// per unit of Bbar_p (half the kernel's spread across q, plus the estimate's error), and
/// fine ones F(j -> p) for single elements j of q.
struct LinkState {
  struct Coarse {
    int patch;
    float f;
    float uncertainty;
    float shooter_variation;  // the kernel's (max - min) / mean across the shooter
    bool clear;               // nothing can block the pair (nor any part of it)
  };
  struct Fine {
    int element, patch;  // patch: the shooting patch, or -1 - i for the shooting element i
    float f;
  };
  /// A pair refined on the receiving side: kept to judge it for the shooting side.
  struct Refined {
    int patch;
    float f;
    float shooter_variation;
    bool clear;
    bool elementwise = false;  // refined on the shooting side too: element to element
  };
  std::vector<std::vector<Coarse>> coarse;
  std::vector<std::vector<Fine>> fine;
  std::vector<std::vector<Refined>> refined;
  double ff_seconds = 0;  // time spent making links so far
  std::vector<NodeShape> element_shape;  // built on the first shooting-side refinement
  /// A cancel or the time budget hit while links were made: link_patches then left the
  /// patches not reached without links, refine_links left the links it had not finished
  /// coarse (the state stays consistent either way).
  bool stopped = false;
};

/// Every facing patch pair as one coarse link (rad/solver/pair_estimator.h).
void link_patches(const Problem& pb, LinkState& links);

/// Refines coarse links into fine links of q's elements, per receiving patch q the ones
/// with the largest bound on what they may get wrong there, rho_q Bbar_p uncertainty,
/// until the bounds left sum to at most `threshold` (radiosity units). Returns how many
/// links were refined.
size_t refine_links(const Problem& pb, const std::vector<Rgb>& B, double threshold, LinkState& links);

/// The gather matrix of the links: fine entries per element, coarse ones per patch.
GatherMatrix links_matrix(const Problem& pb, const LinkState& links);

/// res_j = E_j + rho_j (E_direct_j + sum_p F_jp Bbar_p) - B_j (the negative of the
/// residual of the conventions: positive where B is too low); also H_j.
void residual_vector(const Problem& pb, const GatherMatrix& G, const std::vector<Rgb>& B,
                     std::vector<Rgb>& res, std::vector<Rgb>* H);

/// ||res|| / ||B||, area-weighted L2 over elements and channels (0 when B = 0).
double relative_residual(const Problem& pb, const std::vector<Rgb>& res, const std::vector<Rgb>& B);

/// The ambient (one-dimensional coarse-space) correction of the matrix solvers: add
/// alpha_c rho_j to B_j, alpha chosen so that the area-weighted sum of the residual
/// vanishes (a Galerkin projection on the direction v = rho, the shape of the ambient
/// term of Cohen et al. 1988). In a closed uniform scene the slowest error mode is this
/// direction, so the correction removes what makes rho -> 1 stall; at the solution the
/// residual is zero and so is alpha. `w` = (I - rho F) v is precomputed.
class AmbientCorrection {
 public:
  AmbientCorrection(const Problem& pb, const GatherMatrix& G);
  /// Updates B and res (res -= alpha w) and returns the power of the change of B.
  double apply(const Problem& pb, std::vector<Rgb>& B, std::vector<Rgb>& res) const;

 private:
  std::vector<Rgb> w_;
  Rgb denominator_{};
};

/// Report and Solution for a matrix solver's final B: H, powers, residual, escaped power
/// (sum_p A_p Bbar_p (1 - sum_j F_pj)), unshot fraction = residual power (so that
/// emitted = absorbed + unshot + escaped holds exactly), timings.
Solution finish_matrix_solution(const Problem& pb, const GatherMatrix& G, std::vector<Rgb> B,
                                SolveReport report);

/// Fills the fields every solver reports the same way (sizes, tolerance, emitted and
/// injected power, rays).
void fill_common_report(const Problem& pb, SolveReport& r);

/// A Progress with the rays so far and the elapsed time filled in.
Progress progress_now(const Problem& pb);

/// Calls pb.progress (when set) at most every 0.25 s, or always when `force`.
class ProgressThrottle {
 public:
  void operator()(const Problem& pb, int iteration, double unshot_fraction, bool force);

 private:
  Clock::time_point last_{};
  bool first_ = true;
};

Solution solve_progressive(Problem& pb);
Solution solve_gauss_seidel(Problem& pb);
Solution solve_hierarchical(Problem& pb);
Solution solve_jacobi(Problem& pb);
Solution solve_direct(Problem& pb);

}  // namespace rad::solver::detail
