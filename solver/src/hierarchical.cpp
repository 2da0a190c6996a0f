// The hierarchical solver's links (issue 13, first step: the tree of each patch is the
// patch over its elements, depth 2). Every facing patch pair (q receives, p shoots) is
// one estimate (pair_estimator.h) and one coarse link F(q -> p) that all of q's elements
// gather alike -- the patch-to-patch interaction of Hanrahan, Salzman and Aupperle --
// unless the oracle refines it: on the receiving side every element j of q gets its own
// F(j -> p) (the two-level system's entry), and then, on the shooting side, F(j -> i)
// for every element i of p. A pair that stays coarse costs one link, not one per element.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "kernels.h"
#include "rad/solver/pair_estimator.h"
#include "system.h"

namespace rad::solver::detail {
namespace {

EstimateSettings estimate_settings(const Problem& pb, uint64_t pair_id) {
  const FormFactorSettings& fs = pb.settings.form_factors;
  EstimateSettings es;
  es.rays = fs.visibility_rays > 0 ? fs.visibility_rays : 16;
  es.quadrature_tolerance = fs.quadrature_tolerance;
  es.seed = fs.seed;
  es.pair_id = pair_id;
  es.exact = fs.visibility == VisibilityMethod::exact;
  return es;
}

std::vector<NodeShape> patch_shapes(const Problem& pb) {
  std::vector<NodeShape> s(pb.patches());
  for (size_t p = 0; p < s.size(); ++p) s[p] = make_node_shape(pb.h.patches[p].corners);
  return s;
}

/// The most element-to-element links one pair refined on the shooting side may make
/// (16 x 16: the Cornell box's 4 x 4 patches). A pair of larger patches needs the nodes
/// between a patch and its elements that the depth-2 tree does not have.
constexpr int kMaxElementwisePairs = 256;

// Which of a receiver's links to refine: the largest bounds first, until those left sum
// to at most `threshold` (their errors add up at each of its elements). Flags per link.
std::vector<char> over_budget(const std::vector<double>& bound, double threshold) {
  double total = 0;
  for (double b : bound) total += b;
  std::vector<size_t> order(bound.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return bound[x] > bound[y]; });
  std::vector<char> out(bound.size(), 0);
  for (size_t i : order) {
    if (!(total > threshold) || !(bound[i] > 0)) break;
    out[i] = 1;
    total -= bound[i];
  }
  return out;
}

// The early stops that end link making (a cancel, the time budget; not the iteration
// cap, which counts sweeps), and progress from the solving thread only (the callback need
// not be thread-safe), as build_gather_matrix does for rows.
struct LinkProgress {
  const Problem& pb;
  std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> done{0};
  int total;
  Clock::time_point last = Clock::now();
  std::atomic<bool> stop{false};

  LinkProgress(const Problem& p, int n) : pb(p), total(n) {}
  bool should_stop() {
    if (stop.load(std::memory_order_relaxed)) return true;
    const Stop s = early_stop(pb, 0);
    if (s == Stop::cancelled || s == Stop::max_seconds) stop = true;
    return stop.load();
  }
  void tick() {
    const int d = ++done;
    if (!pb.progress || std::this_thread::get_id() != caller) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last).count() < 0.25) return;
    last = now;
    Progress pr = progress_now(pb);
    pr.rows_done = d;
    pr.rows_total = total;
    pb.progress(pr);
  }
};

}  // namespace

void link_patches(const Problem& pb, LinkState& links) {
  const auto t0 = Clock::now();
  const size_t np = pb.patches();
  const std::vector<NodeShape> shape = patch_shapes(pb);
  links.coarse.assign(np, {});
  links.fine.assign(np, {});
  links.refined.assign(np, {});
  const Visibility& vis = pb.engine.visibility();
  LinkProgress progress(pb, static_cast<int>(np));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (progress.should_stop()) return;
      for (size_t p = 0; p < np; ++p) {
        if (p == q) continue;
        const PairEstimate e = estimate(shape[q], shape[p], vis, estimate_settings(pb, q * np + p));
        if (!(e.f > 0)) continue;
        // What the coarse link may get wrong at q's elements, per unit of Bbar_p: their F
        // differ from the mean by about half the kernel's spread across q, plus the
        // estimate's own error.
        const double u = 0.5 * e.receiver_variation * e.f + e.error;
        links.coarse[q].push_back({static_cast<int>(p), static_cast<float>(e.f), static_cast<float>(u),
                                   static_cast<float>(e.shooter_variation), e.kind == PairVisibility::clear});
      }
      progress.tick();
    }
  });
  links.ff_seconds += seconds_since(t0);
  links.stopped = progress.stop.load();
}

size_t refine_links(const Problem& pb, const std::vector<Rgb>& B, double threshold, LinkState& links) {
  const auto t0 = Clock::now();
  const size_t np = pb.patches();
  const std::vector<Rgb> mean = patch_means(pb, B);
  std::vector<double> max_rho(np, 0.0);
  for (size_t j = 0; j < pb.elements(); ++j) {
    const size_t q = static_cast<size_t>(pb.patch_of[j]);
    max_rho[q] = std::max({max_rho[q], pb.rho[j].r, pb.rho[j].g, pb.rho[j].b});
  }
  // 1. Per receiving patch, which coarse links to refine: the errors of q's coarse links
  //    add up at each of its elements, so the largest bounds go first until the sum of
  //    those left is within the threshold.
  std::vector<std::vector<LinkState::Coarse>> split(np);  // per q, the links to refine
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (pb.h.patches[q].element_count < 2) continue;  // one element: the coarse link is exact
      std::vector<LinkState::Coarse>& cl = links.coarse[q];
      std::vector<double> bound(cl.size());
      for (size_t i = 0; i < cl.size(); ++i)
        bound[i] = max_rho[q] * mean[static_cast<size_t>(cl[i].patch)].sum() / 3 * cl[i].uncertainty;
      const std::vector<char> out = over_budget(bound, threshold);
      std::vector<LinkState::Coarse> keep;
      for (size_t i = 0; i < cl.size(); ++i) {
        if (out[i]) split[q].push_back(cl[i]);
        else keep.push_back(cl[i]);
      }
      cl.swap(keep);
    }
  });
  // 2. The fine links of each shooter p to the receiving patches it was refined for: its
  //    two-level row (patch_row, with its shared candidate occluders, batched rays and
  //    vectorised kernel) over those patches' elements only, F_jp = A_p F_pj / A_j.
  std::vector<std::vector<char>> wanted(np);
  size_t refined = 0;
  int shooters = 0;
  for (size_t q = 0; q < np; ++q)
    for (const LinkState::Coarse& c : split[q]) {
      std::vector<char>& w = wanted[static_cast<size_t>(c.patch)];
      if (w.empty()) {
        w.assign(np, 0);
        ++shooters;
      }
      w[q] = 1;
    }
  const FormFactorSettings& fs = pb.settings.form_factors;
  std::vector<std::vector<FormFactorEntry>> rows(np);
  std::vector<char> computed(np, 0);
  LinkProgress progress(pb, shooters);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t p = range.begin(); p != range.end(); ++p) {
      if (wanted[p].empty() || progress.should_stop()) continue;
      rows[p] = detail::patch_row(pb.h, pb.engine.visibility(), static_cast<int>(p), fs.visibility_rays, fs.seed,
                                  fs.quadrature_tolerance, fs.visibility, nullptr, true, kFullRayShare, &wanted[p]);
      computed[p] = 1;
      progress.tick();
    }
  });
  // A shooter whose row was not computed (stopped) keeps its coarse links.
  for (size_t q = 0; q < np; ++q)
    for (const LinkState::Coarse& c : split[q]) {
      if (computed[static_cast<size_t>(c.patch)]) {
        ++refined;
        links.refined[q].push_back({c.patch, c.f, c.shooter_variation, c.clear});
      } else {
        links.coarse[q].push_back(c);
      }
    }
  links.stopped = progress.stop.load();
  for (size_t p = 0; p < np; ++p) {
    if (!computed[p]) continue;
    const double Ap = pb.h.patches[p].area;
    for (const FormFactorEntry& f : rows[p]) {
      const size_t j = static_cast<size_t>(f.element);
      if (!(pb.area[j] > 0)) continue;
      const size_t q = static_cast<size_t>(pb.patch_of[j]);
      links.fine[q].push_back({f.element, static_cast<int>(p), static_cast<float>(f.value * Ap / pb.area[j])});
    }
  }
  if (links.stopped) {
    links.ff_seconds += seconds_since(t0);
    return refined;
  }

  // 3. The shooting side: a pair refined on the receiving side uses the shooter's mean B,
  //    which is off where B varies across the shooter and the kernel with it: about
  //    F x (variation / 2) x (spread of B / 2) at each receiving element. Per receiving
  //    patch, the largest of those bounds go element to element until the rest sum
  //    within the threshold.
  std::vector<double> b_lo(np, 1e300), b_hi(np, -1e300);
  for (size_t j = 0; j < pb.elements(); ++j) {
    const size_t p = static_cast<size_t>(pb.patch_of[j]);
    const double b = B[j].sum() / 3;
    b_lo[p] = std::min(b_lo[p], b);
    b_hi[p] = std::max(b_hi[p], b);
  }
  if (links.element_shape.empty()) {  // once per solve, not per round
    links.element_shape.resize(pb.elements());
    for (size_t j = 0; j < pb.elements(); ++j) {
      const meshing::Element& el = pb.h.elements[j];
      std::vector<Vec3> v;
      for (int i : el.vertices) v.push_back(pb.h.vertices[static_cast<size_t>(i)]);
      links.element_shape[j] = make_node_shape(std::move(v));
    }
  }
  const std::vector<NodeShape>& element_shape = links.element_shape;
  const Visibility& vis = pb.engine.visibility();
  std::atomic<size_t> elementwise{0};
  LinkProgress progress2(pb, static_cast<int>(np));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (progress2.should_stop()) return;
      std::vector<LinkState::Refined>& rl = links.refined[q];
      std::vector<double> bound(rl.size(), 0.0);
      for (size_t i = 0; i < rl.size(); ++i) {
        if (rl[i].elementwise) continue;
        const size_t p = static_cast<size_t>(rl[i].patch);
        if (pb.h.patches[p].element_count < 2) continue;
        // Element to element costs |q| x |p| links: without nodes between a patch and its
        // elements, only for patches of a few elements each.
        if (pb.h.patches[q].element_count * pb.h.patches[p].element_count > kMaxElementwisePairs) continue;
        bound[i] = max_rho[q] * rl[i].f * 0.25 * rl[i].shooter_variation * (b_hi[p] - b_lo[p]);
      }
      const std::vector<char> out = over_budget(bound, threshold);
      std::vector<const LinkState::Refined*> go;
      for (size_t i = 0; i < rl.size(); ++i) {
        if (!out[i]) continue;
        go.push_back(&rl[i]);
        rl[i].elementwise = true;
      }
      if (go.empty()) {
        progress2.tick();
        continue;
      }
      std::sort(go.begin(), go.end(),
                [](const LinkState::Refined* x, const LinkState::Refined* y) { return x->patch < y->patch; });
      auto going = [&](int p) {
        const auto it = std::lower_bound(go.begin(), go.end(), p,
                                         [](const LinkState::Refined* r, int x) { return r->patch < x; });
        return it != go.end() && (*it)->patch == p;
      };
      std::vector<LinkState::Fine>& fl = links.fine[q];
      std::vector<LinkState::Fine> keep;
      for (const LinkState::Fine& f : fl)
        if (f.patch < 0 || !going(f.patch)) keep.push_back(f);
      const meshing::Patch& Q = pb.h.patches[q];
      for (const LinkState::Refined* r : go) {
        const int p = r->patch;
        const meshing::Patch& P = pb.h.patches[static_cast<size_t>(p)];
        for (int j = Q.first_element; j < Q.first_element + Q.element_count; ++j)
          for (int i = P.first_element; i < P.first_element + P.element_count; ++i) {
            EstimateSettings es = estimate_settings(
                pb, (static_cast<uint64_t>(j) << 32) ^ static_cast<uint64_t>(i) ^ 0x8000000000000000ull);
            es.variations = false;                               // element links are not refined further
            es.known_clear = r->clear;                          // inside the patch pair's clear shaft
            const PairEstimate e =
                estimate(element_shape[static_cast<size_t>(j)], element_shape[static_cast<size_t>(i)], vis, es);
            if (e.f > 0) keep.push_back({j, -1 - i, static_cast<float>(e.f)});
          }
        ++elementwise;
      }
      fl.swap(keep);
      progress2.tick();
    }
  });
  links.stopped = progress2.stop.load();
  links.ff_seconds += seconds_since(t0);
  return refined + elementwise.load();
}

GatherMatrix links_matrix(const Problem& pb, const LinkState& links) {
  const size_t np = pb.patches(), n = pb.elements();
  GatherMatrix G;
  G.patch_of = &pb.patch_of;
  G.coarse_ptr.assign(np + 1, 0);
  for (size_t q = 0; q < np; ++q)
    G.coarse_ptr[q + 1] = G.coarse_ptr[q] + static_cast<int64_t>(links.coarse[q].size());
  G.coarse_col.reserve(static_cast<size_t>(G.coarse_ptr[np]));
  G.coarse_val.reserve(static_cast<size_t>(G.coarse_ptr[np]));
  G.shoot_sum.assign(np, 0.0);
  for (size_t q = 0; q < np; ++q)
    for (const LinkState::Coarse& c : links.coarse[q]) {
      G.coarse_col.push_back(c.patch);
      G.coarse_val.push_back(c.f);
      // sum_{j in q} F_pj = A_q F(q -> p) / A_p (reciprocity), with the float stored.
      G.shoot_sum[static_cast<size_t>(c.patch)] +=
          static_cast<double>(c.f) * pb.h.patches[q].area / pb.h.patches[static_cast<size_t>(c.patch)].area;
    }
  G.row_ptr.assign(n + 1, 0);
  bool any_elementwise = false;
  for (size_t q = 0; q < np; ++q)
    for (const LinkState::Fine& e : links.fine[q]) {
      if (e.patch < 0) {
        any_elementwise = true;
        continue;
      }
      ++G.row_ptr[static_cast<size_t>(e.element) + 1];
    }
  if (any_elementwise) {
    G.elem_ptr.assign(n + 1, 0);
    G.elem_shoot_sum.assign(n, 0.0);
    for (size_t q = 0; q < np; ++q)
      for (const LinkState::Fine& e : links.fine[q])
        if (e.patch < 0) ++G.elem_ptr[static_cast<size_t>(e.element) + 1];
    for (size_t j = 0; j < n; ++j) G.elem_ptr[j + 1] += G.elem_ptr[j];
    G.elem_col.resize(static_cast<size_t>(G.elem_ptr[n]));
    G.elem_val.resize(G.elem_col.size());
    std::vector<int64_t> at(G.elem_ptr.begin(), G.elem_ptr.end() - 1);
    for (size_t q = 0; q < np; ++q)
      for (const LinkState::Fine& e : links.fine[q]) {
        if (e.patch >= 0) continue;
        const size_t i = static_cast<size_t>(-1 - e.patch), j = static_cast<size_t>(e.element);
        const size_t k = static_cast<size_t>(at[j]++);
        G.elem_col[k] = static_cast<int>(i);
        G.elem_val[k] = e.f;
        if (pb.area[i] > 0) G.elem_shoot_sum[i] += static_cast<double>(e.f) * pb.area[j] / pb.area[i];
      }
  }
  for (size_t j = 0; j < n; ++j) G.row_ptr[j + 1] += G.row_ptr[j];
  G.col.resize(static_cast<size_t>(G.row_ptr[n]));
  G.val.resize(G.col.size());
  std::vector<int64_t> fill(G.row_ptr.begin(), G.row_ptr.end() - 1);
  for (size_t q = 0; q < np; ++q)
    for (const LinkState::Fine& e : links.fine[q]) {
      if (e.patch < 0) continue;
      const size_t k = static_cast<size_t>(fill[static_cast<size_t>(e.element)]++);
      G.col[k] = e.patch;
      G.val[k] = e.f;
      G.shoot_sum[static_cast<size_t>(e.patch)] += static_cast<double>(e.f) * pb.area[static_cast<size_t>(e.element)] /
                                                   pb.h.patches[static_cast<size_t>(e.patch)].area;
    }
  // Row sums from the links: sum_j F_pj = shoot_sum[p] (reciprocity, as stored), plus
  // what a patch's elements deliver through element links (area-weighted: the row sum of
  // a uniform patch). The links hold each pair once: no reciprocity to check.
  std::vector<double> row_sum = G.shoot_sum;
  for (size_t i = 0; i < G.elem_shoot_sum.size(); ++i) {
    const size_t p = static_cast<size_t>(pb.patch_of[i]);
    row_sum[p] += G.elem_shoot_sum[i] * pb.area[i] / pb.h.patches[p].area;
  }
  FormFactorDiagnostics& d = G.diagnostics;
  d.rows = static_cast<int>(np);
  d.form_factors_stored = G.entries();
  double dev = 0;
  for (size_t p = 0; p < np; ++p) {
    d.max_row_sum = std::max(d.max_row_sum, row_sum[p]);
    d.max_row_sum_deviation = std::max(d.max_row_sum_deviation, std::abs(1 - row_sum[p]));
    dev += std::abs(1 - row_sum[p]);
  }
  d.mean_row_sum_deviation = np > 0 ? dev / static_cast<double>(np) : 0.0;
  G.ff_seconds = links.ff_seconds;
  G.complete = true;
  return G;
}

}  // namespace rad::solver::detail
