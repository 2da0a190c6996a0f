#include "rad/solver/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace rad::solver {

FormFactorDiagnostics form_factor_diagnostics(const meshing::Hierarchy& hierarchy,
                                              const std::vector<std::vector<FormFactorEntry>>& rows,
                                              const std::vector<bool>& stored) {
  const size_t np = std::min(rows.size(), hierarchy.patches.size());
  auto is_stored = [&](size_t p) { return p < np && (stored.empty() || (p < stored.size() && stored[p])); };
  FormFactorDiagnostics d;
  // Patch-to-patch sums A_p F_pq of each stored row, sorted by q, for reciprocity.
  std::vector<std::vector<std::pair<int, double>>> af(np);
  double dev_sum = 0;
  for (size_t p = 0; p < np; ++p) {
    if (!is_stored(p)) continue;
    ++d.rows;
    d.form_factors_stored += rows[p].size();
    double s = 0;
    auto& out = af[p];
    for (const FormFactorEntry& f : rows[p]) {
      if (f.element < 0 || f.element >= static_cast<int>(hierarchy.elements.size()))
        throw std::out_of_range("form_factor_diagnostics: element index out of range");
      s += f.value;
      const int q = hierarchy.elements[static_cast<size_t>(f.element)].patch;
      if (!out.empty() && out.back().first == q)
        out.back().second += f.value;
      else
        out.push_back({q, f.value});
    }
    // Rows are sorted by element and a patch's elements are contiguous, so `out` is
    // sorted by patch already; merge any repeats in case a row is not.
    std::sort(out.begin(), out.end());
    size_t w = 0;
    for (size_t k = 0; k < out.size(); ++k) {
      if (w > 0 && out[w - 1].first == out[k].first)
        out[w - 1].second += out[k].second;
      else
        out[w++] = out[k];
    }
    out.resize(w);
    for (auto& e : out) e.second *= hierarchy.patches[p].area;
    d.max_row_sum = std::max(d.max_row_sum, s);
    const double dev = std::abs(1.0 - s);
    d.max_row_sum_deviation = std::max(d.max_row_sum_deviation, dev);
    dev_sum += dev;
  }
  if (d.rows > 0) d.mean_row_sum_deviation = dev_sum / d.rows;

  double diff_sum = 0, big_sum = 0;  // for weighted_reciprocity_error
  auto lookup = [&](size_t p, int q) {
    const auto& v = af[p];
    auto it = std::lower_bound(v.begin(), v.end(), std::make_pair(q, -1e300));
    return (it != v.end() && it->first == q) ? it->second : 0.0;
  };
  for (size_t p = 0; p < np; ++p) {
    if (!is_stored(p)) continue;
    for (const auto& [q, a] : af[p]) {
      if (q <= static_cast<int>(p) || !is_stored(static_cast<size_t>(q))) continue;
      const double b = lookup(static_cast<size_t>(q), static_cast<int>(p));
      const double big = std::max(a, b);
      const double floor = 1e-7 * std::min(hierarchy.patches[p].area,
                                           hierarchy.patches[static_cast<size_t>(q)].area);
      if (!(big > floor)) continue;
      ++d.reciprocity_pairs;
      diff_sum += std::abs(a - b);
      big_sum += big;
      const double err = std::abs(a - b) / big;
      if (err > d.max_reciprocity_error) {
        d.max_reciprocity_error = err;
        d.worst_reciprocity_patch[0] = static_cast<int>(p);
        d.worst_reciprocity_patch[1] = q;
      }
    }
  }
  // Pairs where p stores nothing for q but q stores something for p.
  for (size_t q = 0; q < np; ++q) {
    if (!is_stored(q)) continue;
    for (const auto& [p, b] : af[q]) {
      if (p >= static_cast<int>(q) || !is_stored(static_cast<size_t>(p))) continue;
      if (lookup(static_cast<size_t>(p), static_cast<int>(q)) != 0.0) continue;  // counted
      const double floor = 1e-7 * std::min(hierarchy.patches[q].area,
                                           hierarchy.patches[static_cast<size_t>(p)].area);
      if (!(b > floor)) continue;
      ++d.reciprocity_pairs;
      diff_sum += b;
      big_sum += b;
      if (1.0 > d.max_reciprocity_error) {
        d.max_reciprocity_error = 1.0;
        d.worst_reciprocity_patch[0] = p;
        d.worst_reciprocity_patch[1] = static_cast<int>(q);
      }
    }
  }
  if (big_sum > 0) d.weighted_reciprocity_error = diff_sum / big_sum;
  return d;
}

}  // namespace rad::solver
