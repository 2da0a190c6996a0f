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
#include "node_tree.h"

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

  /// The hierarchical solver's links (hierarchical.cpp) on the node tree of node_tree.h:
  /// per receiving node k, F(k -> s) for shooting nodes s, gathered over the shooter's
  /// area-weighted mean x_node[s] (node_values: the pull); every element gathers its own
  /// links and every ancestor's (the push). node_shoot_sum[s] = sum over its links of
  /// A_k F(k -> s) / A_s: what of its power they deliver. Empty for the two-level matrix.
  const NodeTree* tree = nullptr;
  std::vector<int64_t> node_ptr;  // nodes + 1
  std::vector<int> node_col;
  std::vector<float> node_val;
  std::vector<double> node_shoot_sum;

  uint64_t bytes() const {
    return row_ptr.size() * sizeof(int64_t) + col.size() * (sizeof(int) + sizeof(float)) +
           node_ptr.size() * sizeof(int64_t) + node_col.size() * (sizeof(int) + sizeof(float));
  }
  uint64_t entries() const { return col.size() + node_col.size(); }
  /// Every node's area-weighted mean of x (leaves: x itself); empty without a tree.
  std::vector<Rgb> node_values(const std::vector<Rgb>& x) const;
  /// Per node, what its own links gather from x_node (node_values): sum F x_node[s];
  /// empty without a tree. `inner_only`: leaves left 0.
  std::vector<Rgb> node_gathers(const std::vector<Rgb>& x_node, bool inner_only = false) const;
  /// What node k's own links gather from x_node: sum F x_node[s].
  Rgb node_links(size_t k, const std::vector<Rgb>& x_node) const {
    Rgb s{};
    for (int64_t l = node_ptr[k]; l < node_ptr[k + 1]; ++l)
      s += x_node[static_cast<size_t>(node_col[static_cast<size_t>(l)])] *
           static_cast<double>(node_val[static_cast<size_t>(l)]);
    return s;
  }
  /// The element's two-level entries, sum_p F_jp x_patch_p.
  Rgb row_entries(size_t j, const std::vector<Rgb>& x_patch) const {
    Rgb s{};
    for (int64_t k = row_ptr[j]; k < row_ptr[j + 1]; ++k)
      s += x_patch[static_cast<size_t>(col[static_cast<size_t>(k)])] *
           static_cast<double>(val[static_cast<size_t>(k)]);
    return s;
  }
  /// What element j gathers: its two-level entries and, with a tree, every value of
  /// node_gathers on its path (the push: its own node's links and its ancestors'), each
  /// link read once per node instead of once per element.
  Rgb gather_pushed(size_t j, const std::vector<Rgb>& x_patch, const std::vector<Rgb>& node_h) const {
    Rgb s = row_entries(j, x_patch);
    if (tree)
      for (int k = static_cast<int>(j); k >= 0; k = (*tree)[k].parent) s += node_h[static_cast<size_t>(k)];
    return s;
  }
};

/// Every patch's row from the engine (in parallel over patches), transposed into the
/// gather matrix. Throws std::runtime_error when it needs more than max_matrix_MiB
/// (`who` names the solver in the message). Returns complete = false when an early stop
/// hit while the rows were computed.
GatherMatrix build_gather_matrix(const Problem& pb, const std::string& who);

/// The hierarchical solver's links (hierarchical.cpp): per receiving patch q, the links
/// whose receiver is a node of q's tree, each with what it may get wrong per unit of the
/// shooter's B, by the side a split would reduce it on.
struct LinkState {
  struct Link {
    int receiver, shooter;  // node ids (node_tree.h)
    double fu;              // F(receiver -> shooter) with V = 1
    float f;                // F(receiver -> shooter)
    float dev[kProfileCorners];       // f x the receiver profile (pair_estimator.h): F at its points minus f
    float sdev[kProfileCorners + 1];  // f x the shooter profile at its points (the centroid's first)
    float u_shooter;        // a quarter of the kernel's spread across the shooter, times f
    float u_visibility;     // partial visibility by rays: f_unoccluded min(V, 1 - V)
    bool clear;             // nothing can block the pair (nor any part of it)
    bool rays;              // its visibility is the shadow rays' estimate
  };
  NodeTree tree;
  std::vector<std::vector<Link>> links;
  /// Every link's quadrature budget (link_quadrature_tolerance).
  double quadrature_tolerance = kDefaultQuadratureTolerance;
  double ff_seconds = 0;  // time spent making links so far
  /// A cancel or the time budget hit while links were made: link_patches then left the
  /// patches not reached without links, refine_links left the links it had not finished
  /// as they were (the state stays consistent either way).
  bool stopped = false;
  /// Refinement stopped at the memory budget (SolverSettings::max_matrix_MiB).
  bool capped = false;
};

/// Refinement's bound per element is kLinkBoundScale x tolerance x mean B x (1 - mean
/// rho). The bound is a worst case (its unsigned parts add up, the profiles sample 9
/// points): measured against the path-traced reference, the bundled scenes' area-weighted
/// error is 1/20 to 1/6 of the bound's relative size (docs/performance.md), so at this
/// scale `tolerance` reads as it does for the two-level solvers: about the relative
/// error of B.
constexpr double kLinkBoundScale = 20;

/// The links' quadrature budget: FormFactorSettings::quadrature_tolerance when set, else
/// what the tolerance needs (docs/conventions.md): a link's F is off by at most 10x its
/// budget, a receiver's row sum by as much, and a row-sum error d moves B by about
/// d rho / (1 - rho), so kLinkQuadratureShare x kLinkBoundScale x tolerance x (1 - mean
/// rho), within
/// [kDefaultQuadratureTolerance, kMaxLinkQuadratureTolerance].
double link_quadrature_tolerance(const Problem& pb);

/// The node trees and every facing patch pair as one link between the roots
/// (rad/solver/pair_estimator.h).
void link_patches(const Problem& pb, LinkState& links);

/// Refines links, per receiving patch q, until at every element of q the bounds of the
/// links it gathers (its own and its ancestors') that a split could reduce sum to at most
/// `threshold` (radiosity units): the link on the worst element's path with the largest
/// bound first, split on the side whose bound is larger (the receiver: its children
/// gather alone; the shooter: the receiver gathers from each child). Bounds:
/// rho_max(receiver) x (Bbar_s u_receiver + spread(B over s) u_shooter + Bbar_s
/// u_visibility). Returns how many links were split.
size_t refine_links(const Problem& pb, const std::vector<Rgb>& B, double threshold, LinkState& links);

/// Every link whose visibility the rays estimated gets it again from fresh rays (another
/// sample pattern; its unoccluded F kept): refinement splits the links whose rays saw
/// them partly visible and keeps those whose rays all agreed, so the kept estimates are
/// selected by their own noise -- a link that looked clear by chance stays too bright.
/// Fresh rays are independent of that choice.
void reestimate_visibility(const Problem& pb, LinkState& links);

/// The gather matrix of the links (node part only; it points into links.tree).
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
