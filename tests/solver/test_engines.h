#pragma once
// Test-only form-factor engines: exact factors from a formula (TableEngine), and the
// ray-cast engine with memoised rows (CachedEngine) so that several solves of one scene
// pay for the rows once.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/form_factors.h"

namespace rad::test {

using solver::FormFactorEngine;
using solver::FormFactorEntry;

// Form factors given as a function F(patch, element) of the hierarchy. The visibility
// object is only there because the interface returns one (no point lights here).
class TableEngine final : public FormFactorEngine {
 public:
  using Fn = std::function<double(int patch, int element)>;
  TableEngine(const rad::meshing::Hierarchy& h, Fn f) : h_(h), f_(std::move(f)), vis_(h) {}
  std::vector<FormFactorEntry> row(int patch) const override {
    std::vector<FormFactorEntry> r;
    for (int j = 0; j < static_cast<int>(h_.elements.size()); ++j) {
      const double v = f_(patch, j);
      if (v != 0) r.push_back({j, static_cast<float>(v)});
    }
    return r;
  }
  uint64_t rays_cast() const override { return 0; }
  const rad::solver::Visibility& visibility() const override { return vis_; }
  rad::solver::FormFactorMethod method() const override { return rad::solver::FormFactorMethod::raycast; }

 private:
  const rad::meshing::Hierarchy& h_;
  Fn f_;
  rad::solver::Visibility vis_;
};

// The ray-cast engine with its rows memoised, so that several solves of one scene pay
// for the rows once (the rows are deterministic, so this changes no result).
class CachedEngine final : public FormFactorEngine {
 public:
  CachedEngine(const rad::meshing::Hierarchy& h, const rad::solver::FormFactorSettings& s)
      : inner_(rad::solver::make_form_factor_engine(h, s)) {}
  std::vector<FormFactorEntry> row(int patch) const override {
    {
      std::lock_guard<std::mutex> lock(m_);
      auto it = rows_.find(patch);
      if (it != rows_.end()) return it->second;
    }
    std::vector<FormFactorEntry> r = inner_->row(patch);
    std::lock_guard<std::mutex> lock(m_);
    rows_[patch] = r;
    return r;
  }
  uint64_t rays_cast() const override { return inner_->rays_cast(); }
  rad::solver::RowVisibilityStats visibility_stats() const override { return inner_->visibility_stats(); }
  const rad::solver::Visibility& visibility() const override { return inner_->visibility(); }
  rad::solver::FormFactorMethod method() const override { return inner_->method(); }

 private:
  std::unique_ptr<FormFactorEngine> inner_;
  mutable std::mutex m_;
  mutable std::map<int, std::vector<FormFactorEntry>> rows_;
};

}  // namespace rad::test
