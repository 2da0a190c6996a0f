// Gauss-Seidel, Jacobi and the direct reference, all on the stored gather matrix
// G_jp = F_jp (system.h) of the two-level system
//   B_j = E_j + rho_j (E_direct_j + sum_p F_jp Bbar_p).
// The iterations start from B = E + rho E_direct (the first bounce of nothing), which is
// below the solution, and stop on the error estimate of system.h.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "system.h"

namespace rad::solver::detail {
namespace {

std::vector<Rgb> first_iterate(const Problem& pb) {
  std::vector<Rgb> B(pb.elements());
  for (size_t j = 0; j < B.size(); ++j) B[j] = pb.emission[j] + pb.rho[j] * pb.direct[j];
  return B;
}

// A solve stopped while the rows were computed: the first iterate is still a valid
// (if poor) solution, and the report says so.
Solution stopped_before_matrix(const Problem& pb, const GatherMatrix& G) {
  SolveReport r;
  r.converged = false;
  r.stop_reason = to_string(early_stop(pb, 0));
  r.error_estimate = kNaN;
  Solution sol = finish_matrix_solution(pb, G, first_iterate(pb), r);
  sol.report.history.push_back({0, sol.report.unshot_fraction, sol.report.residual, kNaN,
                                seconds_since(pb.start)});
  return sol;
}

double residual_power(const Problem& pb, const std::vector<Rgb>& res) {
  double s = 0;
  for (size_t j = 0; j < res.size(); ++j) s += res[j].sum() * pb.area[j];
  return pb.injected > 0 ? s / pb.injected : 0.0;
}

// Shared by Gauss-Seidel and Jacobi: the loop, the stopping rule and the history. `step`
// advances B by one sweep and returns the power of its change; `res` holds the residual
// of B when `have_res` (the ambient correction and the history need it).
template <class Step>
Solution iterate(Problem& pb, const GatherMatrix& G, bool residual_every_iteration, Step&& step,
                 const std::vector<Rgb>* start = nullptr) {
  const SolverSettings& st = pb.settings;
  std::vector<Rgb> B = start && !start->empty() ? *start : first_iterate(pb), res;
  const AmbientCorrection ambient(pb, G);
  ErrorEstimator estimator;
  ProgressThrottle progress;
  SolveReport r;
  const int every = std::max(1, st.residual_every);
  double change = kNaN, est = kNaN;
  bool converged = !(pb.injected > 0);  // nothing to distribute: B = 0 is exact
  Stop stop = Stop::none;
  int k = 0;
  for (;; ++k) {
    const bool with_residual = residual_every_iteration || k % every == 0;
    double resid = kNaN;
    if (with_residual) {
      residual_vector(pb, G, B, res, nullptr);
      resid = relative_residual(pb, res, B);
    }
    if (k > 0) est = estimator.update(change, power_norm(pb, B));
    const double unshot = k > 0 ? change / std::max(pb.injected, 1e-300) : residual_power(pb, res);
    r.history.push_back({k, unshot, resid, est, seconds_since(pb.start)});
    progress(pb, k, unshot, false);
    if (converged || est < kStopSafety * st.tolerance) {
      converged = true;
      break;
    }
    stop = early_stop(pb, k);
    if (stop != Stop::none) break;
    // The ambient correction needs the residual, so it runs where the residual is known;
    // its change is left out of the estimate, which measures the sweeps' contraction.
    if (with_residual) ambient.apply(pb, B, res);
    change = step(B, res);
  }
  r.iterations = k;
  r.converged = converged;
  r.stop_reason = converged ? (pb.injected > 0 ? "tolerance" : "dark") : to_string(stop);
  r.error_estimate = converged && !(pb.injected > 0) ? 0.0 : est;
  Solution sol = finish_matrix_solution(pb, G, std::move(B), r);
  // The last row gets the final residual (always computed by finish_matrix_solution).
  sol.report.history.back().residual = sol.report.residual;
  progress(pb, k, sol.report.history.back().unshot_fraction, true);
  return sol;
}

// One Gauss-Seidel sweep: in element order, each element gathering the newest patch
// means (the mean of the receiving element's own patch is updated as soon as the element
// changes). Returns the power of the change.
double gauss_seidel_sweep(const Problem& pb, const GatherMatrix& G, std::vector<Rgb>& B) {
  std::vector<Rgb> mean = patch_means(pb, B), nodes = G.node_values(B);
  // The hierarchical links above the elements gathered once per sweep (each node's once,
  // not once per element under it); the elements' own links with the newest values.
  const std::vector<Rgb> pushed = G.node_gathers(nodes, true);
  double change = 0;
  for (size_t j = 0; j < pb.elements(); ++j) {
    const Rgb gathered = G.gather_pushed(j, mean, pushed) + (G.tree ? G.node_links(j, nodes) : Rgb{});
    const Rgb b = pb.emission[j] + pb.rho[j] * (pb.direct[j] + gathered);
    const Rgb d = b - B[j];
    B[j] = b;
    const size_t p = static_cast<size_t>(pb.patch_of[j]);
    const double Ap = pb.h.patches[p].area;
    if (Ap > 0) mean[p] += d * (pb.area[j] / Ap);
    if (G.tree) {  // the means of the element's node and its ancestors
      const NodeTree& t = *G.tree;
      nodes[j] = b;
      for (int k = t[static_cast<int>(j)].parent; k >= 0; k = t[k].parent)
        if (t[k].area > 0) nodes[static_cast<size_t>(k)] += d * (t[static_cast<int>(j)].area / t[k].area);
    }
    change += pb.area[j] * (std::abs(d.r) + std::abs(d.g) + std::abs(d.b));
  }
  return change;
}

}  // namespace

Solution solve_gauss_seidel(Problem& pb) {
  const GatherMatrix G = build_gather_matrix(pb, "gauss-seidel");
  if (!G.complete) return stopped_before_matrix(pb, G);
  return iterate(pb, G, false, [&](std::vector<Rgb>& B, std::vector<Rgb>&) { return gauss_seidel_sweep(pb, G, B); });
}

// Links, solve, refine with the solved B, solve again from there, until no link changes
// (at most kMaxRefineRounds refinements). A receiving patch's coarse links are refined,
// largest first, until the sum of what those left may get wrong at its elements,
// rho_q Bbar_p (half the kernel's spread + the estimate's error), is within
// kLinkTolerance x tolerance x the area-weighted mean radiosity x (1 - the mean
// reflectance): the solver's own tolerance on B, per receiver.
Solution solve_hierarchical(Problem& pb) {
  constexpr int kMaxRefineRounds = 4;
  LinkState links;
  links.quadrature_tolerance = link_quadrature_tolerance(pb);
  auto count_links = [&](SolveReport& r, size_t refined) {
    r.links_coarse = r.links_fine = r.links_element = 0;
    const NodeTree& t = links.tree;
    const int leaves = t.leaves, roots = t.leaves + static_cast<int>(pb.patches());
    for (const auto& q : links.links)
      for (const LinkState::Link& l : q) {
        const bool root = l.receiver >= leaves && l.receiver < roots && l.shooter >= leaves && l.shooter < roots;
        (root ? r.links_coarse : t.is_leaf(l.receiver) && t.is_leaf(l.shooter) ? r.links_element : r.links_fine) += 1;
      }
    r.links_refined = refined;
    r.nodes = t.nodes.size();
    r.links_capped = links.capped;
    r.quadrature_tolerance = links.quadrature_tolerance;  // every link's, whatever the method
  };
  link_patches(pb, links);
  if (links.stopped) {
    Solution stopped = stopped_before_matrix(pb, links_matrix(pb, links));
    count_links(stopped.report, 0);
    return stopped;
  }
  std::vector<Rgb> B;
  Solution sol;
  std::vector<HistoryRow> history;
  int iterations = 0;
  size_t refined_total = 0;
  bool reestimated = false;
  for (int round = 0;; ++round) {
    const GatherMatrix G = links_matrix(pb, links);
    sol = iterate(pb, G, false, [&](std::vector<Rgb>& b, std::vector<Rgb>&) { return gauss_seidel_sweep(pb, G, b); },
                  &B);
    for (HistoryRow row : sol.report.history) {
      row.iteration += iterations;
      history.push_back(row);
    }
    iterations += sol.report.iterations;
    if (!sol.report.converged || reestimated) break;
    // The budget is for B's error: what a receiver gets wrong is reflected again and
    // again, 1 / (1 - rho) times in all (rho the scene's area-weighted mean reflectance),
    // so the first bounce's share is (1 - rho) of it.
    double power = 0, area = 0, rho = 0;
    for (size_t j = 0; j < pb.elements(); ++j) {
      power += sol.radiosity[j].sum() / 3 * pb.area[j];
      rho += pb.rho[j].sum() / 3 * pb.area[j];
      area += pb.area[j];
    }
    const double mean_b = area > 0 ? power / area : 0.0, mean_rho = area > 0 ? rho / area : 0.0;
    const double threshold = kLinkBoundScale * pb.settings.tolerance * mean_b * (1 - mean_rho);
    size_t refined = 0;
    if (round < kMaxRefineRounds) {
      refined = refine_links(pb, sol.radiosity, threshold, links);
      refined_total += refined;
    }
    // Refinement done: the kept links' visibility from rays independent of the choice
    // (reestimate_visibility), and one more solve.
    if (refined == 0 && !links.stopped) {
      reestimate_visibility(pb, links);
      reestimated = true;
    }
    if (links.stopped) {
      // The last solve stands (its links are what it solved); it is not the answer the
      // tolerance asked for.
      sol.report.converged = false;
      sol.report.stop_reason = to_string(early_stop(pb, 0));
      break;
    }
    B = sol.radiosity;
  }
  sol.report.iterations = iterations;
  sol.report.history = std::move(history);
  count_links(sol.report, refined_total);
  return sol;
}

Solution solve_jacobi(Problem& pb) {
  const GatherMatrix G = build_gather_matrix(pb, "jacobi");
  if (!G.complete) return stopped_before_matrix(pb, G);
  // The Jacobi update is B + res (res: the residual just computed, after the ambient
  // correction), so the residual of every iterate comes free.
  return iterate(pb, G, true, [&](std::vector<Rgb>& B, std::vector<Rgb>& res) {
    double change = 0;
    for (size_t j = 0; j < B.size(); ++j) {
      B[j] += res[j];
      change += pb.area[j] * (std::abs(res[j].r) + std::abs(res[j].g) + std::abs(res[j].b));
    }
    return change;
  });
}

// The patch-level system, one channel at a time: with b = E + rho E_direct and P the
// area-weighted mean over each patch's elements, Bbar = P B satisfies
//   (I - P rho G) Bbar = P b,
// np x np instead of elements x elements; then B = b + rho G Bbar is the element
// solution, exact for the element equations (its patch means are Bbar again).
Solution solve_direct(Problem& pb) {
  const GatherMatrix G = build_gather_matrix(pb, "direct");
  if (!G.complete) return stopped_before_matrix(pb, G);
  const size_t n = pb.elements(), np = pb.patches();
  const std::vector<Rgb> b = first_iterate(pb);
  const std::vector<Rgb> pb_mean = patch_means(pb, b);
  std::vector<Rgb> mean(np, Rgb{});
  // Channels with the same reflectance everywhere share one factorisation.
  bool grey = true;
  for (const Rgb& r : pb.rho) grey = grey && r.r == r.g && r.g == r.b;
  for (int c = 0; c < 3; ++c) {
    const int fc = grey ? 0 : c;
    if (grey && c > 0) break;
    // Entries (p, q) -= A_j rho_j G_jq / A_p for every element j of patch p.
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(G.col.size() + np);
    for (size_t p = 0; p < np; ++p) trip.emplace_back(int(p), int(p), 1.0);
    for (size_t j = 0; j < n; ++j) {
      const size_t p = static_cast<size_t>(pb.patch_of[j]);
      const double Ap = pb.h.patches[p].area;
      if (!(Ap > 0)) continue;
      const double w = pb.area[j] * pb.rho[j][fc] / Ap;
      for (int64_t k = G.row_ptr[j]; k < G.row_ptr[j + 1]; ++k)
        trip.emplace_back(int(p), G.col[size_t(k)], -w * double(G.val[size_t(k)]));
    }
    // The sparse LU of a patch system this full would take longer than iterating to
    // rounding; the direct solver is the reference for small scenes.
    constexpr size_t kMaxEntries = 30'000'000;
    if (np > static_cast<size_t>(kDirectDenseMaxPatches) && trip.size() > kMaxEntries)
      throw std::invalid_argument("direct: the patch system has " + std::to_string(trip.size()) +
                                  " entries, more than " + std::to_string(kMaxEntries) +
                                  " (use a coarser patch size or an iterative solver)");
    const int channels = grey ? 3 : 1;
    Eigen::MatrixXd rhs(static_cast<Eigen::Index>(np), channels);
    for (size_t p = 0; p < np; ++p)
      for (int k = 0; k < channels; ++k) rhs(Eigen::Index(p), k) = pb_mean[p][grey ? k : c];
    Eigen::MatrixXd x;
    if (np <= static_cast<size_t>(kDirectDenseMaxPatches)) {
      const auto size = static_cast<Eigen::Index>(np);
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
      for (const auto& t : trip) M(t.row(), t.col()) += t.value();
      x = M.partialPivLu().solve(rhs);
    } else {
      const auto size = static_cast<Eigen::Index>(np);
      Eigen::SparseMatrix<double> M(size, size);
      M.setFromTriplets(trip.begin(), trip.end());
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(M);
      if (lu.info() != Eigen::Success)
        throw std::runtime_error("direct: sparse LU failed: " + lu.lastErrorMessage());
      x = lu.solve(rhs);
    }
    for (size_t p = 0; p < np; ++p)
      for (int k = 0; k < channels; ++k) mean[p][grey ? k : c] = x(Eigen::Index(p), k);
  }
  std::vector<Rgb> B(n);
  for (size_t j = 0; j < n; ++j) B[j] = b[j] + pb.rho[j] * G.row_entries(j, mean);
  SolveReport r;
  r.iterations = 1;
  r.converged = true;
  r.stop_reason = "exact";
  Solution sol = finish_matrix_solution(pb, G, std::move(B), r);
  // Exact up to rounding (double LU of float entries): the residual is the estimate.
  sol.report.error_estimate = sol.report.residual;
  sol.report.history.push_back({1, sol.report.unshot_fraction, sol.report.residual,
                                sol.report.residual, seconds_since(pb.start)});
  return sol;
}

}  // namespace rad::solver::detail
