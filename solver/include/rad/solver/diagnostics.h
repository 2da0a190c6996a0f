#pragma once
// Checks of a set of stored form-factor rows that need no reference solution: how far the
// row sums are from 1 (meaningful for a closed scene) and how well reciprocity holds.
#include <cstdint>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/form_factor.h"

namespace rad::solver {

/// What a bake summary reports about its form factors. The SolveReport does not carry it
/// (yet): the caller computes it from the rows it stored.
struct FormFactorDiagnostics {
  int rows = 0;                       ///< stored rows examined
  uint64_t form_factors_stored = 0;   ///< entries in those rows
  /// Bytes per stored entry: element index (int) + value (float) = 8.
  int bytes_per_form_factor = static_cast<int>(sizeof(FormFactorEntry));
  double max_row_sum = 0;             ///< max over rows of sum_j F_pj
  double max_row_sum_deviation = 0;   ///< max over rows of |1 - sum_j F_pj|
  double mean_row_sum_deviation = 0;  ///< mean over rows of |1 - sum_j F_pj|
  /// max over patch pairs (p, q) with both rows stored of
  /// |A_p F_pq - A_q F_qp| / max(A_p F_pq, A_q F_qp), where F_pq sums row p over q's
  /// elements. Pairs whose larger side is below 1e-7 * min(A_p, A_q) (float storage level
  /// of a row) are not counted.
  double max_reciprocity_error = 0;
  int reciprocity_pairs = 0;          ///< pairs counted in max_reciprocity_error
  /// sum |A_p F_pq - A_q F_qp| / sum max(A_p F_pq, A_q F_qp) over the same pairs: the
  /// error weighted by how much the pairs exchange. The max is set by the weakest pairs
  /// -- with shadow rays a barely visible pair can come out hidden one way and seen the
  /// other, error 1 -- which carry next to nothing of the energy; this is what moves
  /// light.
  double weighted_reciprocity_error = 0;
  int worst_reciprocity_patch[2] = {-1, -1};  ///< the pair that gave it
  /// Filled by the caller (engine.visibility_stats()): pairs by how their visibility was
  /// found, and the largest bound over rows on the error visibility adds to a row sum.
  RowVisibilityStats visibility;
  uint64_t rays_cast = 0;             ///< filled by the caller (engine.rays_cast())
  double rays_per_second = 0;         ///< filled by the caller (rays / form-factor seconds)
};

/// Diagnostics over `rows[p]` for every patch p with `stored[p]` true (`stored` empty:
/// every row in `rows` is stored; rows.size() may be less than the patch count).
FormFactorDiagnostics form_factor_diagnostics(const meshing::Hierarchy& hierarchy,
                                              const std::vector<std::vector<FormFactorEntry>>& rows,
                                              const std::vector<bool>& stored = {});

}  // namespace rad::solver
