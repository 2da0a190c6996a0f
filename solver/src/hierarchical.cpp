// The hierarchical solver's links (issue 13) on the patches' node trees (node_tree.h):
// every facing patch pair (q receives, p shoots) starts as one link between the roots --
// the patch-to-patch interaction of Hanrahan, Salzman and Aupperle -- and the oracle
// splits the links whose bound is large, on the receiving side (each child of the
// receiver gets its own link to the shooter) or on the shooting side (the receiver gets a
// link to each child of the shooter), down to element-to-element links where the light
// asks. Each link is one estimate (pair_estimator.h); a pair that stays coarse costs one
// link, not one per element pair.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "rad/solver/pair_estimator.h"
#include "kernels.h"
#include "sampling.h"
#include "system.h"

namespace rad::solver::detail {
namespace {

EstimateSettings estimate_settings(const Problem& pb, const LinkState& links, uint64_t pair_id) {
  const FormFactorSettings& fs = pb.settings.form_factors;
  EstimateSettings es;
  es.rays = fs.visibility_rays > 0 ? fs.visibility_rays : 16;
  es.quadrature_tolerance = links.quadrature_tolerance;
  es.seed = fs.seed;
  es.pair_id = pair_id;
  es.exact = fs.visibility == VisibilityMethod::exact;
  return es;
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

// The visibility uncertainty of an unproved hidden pair, times its unoccluded F.
constexpr double kUnprovedHidden = 0.5;

// The link of the pair (r receives, s shoots) from one estimate; false when there is
// none (F = 0, proved or not splittable). `fu`: the pair's F with V = 1 when known
// (>= 0), and on return the estimate's.
bool make_link(const Problem& pb, const LinkState& links, int r, int s, bool known_clear, LinkState::Link& out,
               double& fu, bool skip_hidden = false) {
  const NodeTree& t = links.tree;
  EstimateSettings es = estimate_settings(pb, links, (static_cast<uint64_t>(r) << 32) ^ static_cast<uint64_t>(s));
  es.receiver_side = !t.is_leaf(r);  // a leaf is never split: its side needs no profile
  es.shooter_side = !t.is_leaf(s);
  es.known_clear = known_clear;
  es.f_unoccluded = fu;
  es.skip_hidden = skip_hidden;
  const PairEstimate e = estimate(t.shape[static_cast<size_t>(r)], t.shape[static_cast<size_t>(s)],
                                  pb.engine.visibility(), es);
  fu = e.f_unoccluded;
  // Hidden by the exact integration is not proved hidden: a thin visible wedge of a large
  // receiver can fall between the quadrature's points (measured: an L room's ceiling
  // node saw a wall node through a sliver its children found, 1.4e-4 of the wall's row).
  // Kept (F = 0, uncertain) while a split can tell, so that refinement looks closer.
  // (Hidden by every ray is kept dropped: on the Cornell box keeping those made the
  // block faces worse, 1.2% -> 3.8%, through rays that slip past contact lines.)
  const bool unproved = e.f_unoccluded > 0 && e.kind == PairVisibility::exact && !(t.is_leaf(r) && t.is_leaf(s));
  if (!(e.f > 0) && !unproved) return false;
  out.fu = e.f_unoccluded;
  out.receiver = r;
  out.shooter = s;
  out.f = static_cast<float>(e.f);
  double centre = 0;
  for (int k = 0; k < kProfileCorners; ++k) {
    out.dev[k] = static_cast<float>(e.receiver_profile[k] * e.f);
    out.sdev[k + 1] = static_cast<float>(e.shooter_profile[k] * e.f);
    centre -= e.shooter_profile[k];
  }
  out.sdev[0] = static_cast<float>(centre * e.f);
  out.u_shooter = static_cast<float>(0.25 * e.shooter_variation * e.f);
  out.u_visibility = e.kind == PairVisibility::rays || e.kind == PairVisibility::exact
                         ? static_cast<float>(e.f_unoccluded * (e.f > 0 ? std::min(e.visibility, 1 - e.visibility) : kUnprovedHidden))
                         : 0.0f;
  out.clear = e.kind == PairVisibility::clear;
  out.rays = e.kind == PairVisibility::rays;
  return true;
}

// A link as refinement judges it (refine_links, per receiving patch).
struct Judged {
  double es = 0;       // its shooter-side error, signed (0 for a leaf shooter)
  double fixed_r = 0;  // its unsigned bound a receiver split reduces (visibility)
  double fixed_s = 0;  // and a shooter split (the worst case, visibility)
  double rdev[kProfileCorners] = {};  // Bbar_s x its receiver deviations: its share of D
  int local = 0;       // its receiver, numbered within the patch (NodeTree::local)
  bool leaf_shooter = false;
  bool dead = false;
};

// Bytes a link costs while refining (its record and how it is judged) and stored (its
// matrix entry).
constexpr double kBytesPerLink = sizeof(LinkState::Link) + sizeof(Judged) + sizeof(int) + sizeof(float);

}  // namespace

double link_quadrature_tolerance(const Problem& pb) {
  const double given = pb.settings.form_factors.quadrature_tolerance;
  if (given > 0) return given;
  double rho = 0, area = 0;
  for (size_t j = 0; j < pb.elements(); ++j) {
    rho += pb.rho[j].sum() / 3 * pb.area[j];
    area += pb.area[j];
  }
  const double mean_rho = area > 0 ? rho / area : 0.0;
  return std::clamp(kLinkQuadratureShare * kLinkBoundScale * pb.settings.tolerance * (1 - mean_rho), kDefaultQuadratureTolerance,
                    kMaxLinkQuadratureTolerance);
}

void link_patches(const Problem& pb, LinkState& links) {
  const auto t0 = Clock::now();
  const size_t np = pb.patches();
  links.tree = build_node_tree(pb.h);
  const NodeTree& t = links.tree;
  links.links.assign(np, {});
  LinkProgress progress(pb, static_cast<int>(np));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (progress.should_stop()) return;
      for (size_t p = 0; p < np; ++p) {
        if (p == q) continue;
        LinkState::Link l;
        double fu = -1;
        // A pair hidden to every ray is dropped here (no sibling needs its F).
        if (make_link(pb, links, t.root(static_cast<int>(q)), t.root(static_cast<int>(p)), false, l, fu, true))
          links.links[q].push_back(l);
      }
      progress.tick();
    }
  });
  links.ff_seconds += seconds_since(t0);
  links.stopped = progress.stop.load();
}

size_t refine_links(const Problem& pb, const std::vector<Rgb>& B, double threshold, LinkState& links) {
  const auto t0 = Clock::now();
  const NodeTree& t = links.tree;
  const size_t np = pb.patches(), nn = t.nodes.size();
  // Per node: the mean B (the shooter's), the spread of B over it, the largest reflectance.
  const std::vector<Rgb> means = t.means(B);
  std::vector<double> mean(nn, 0.0), spread(nn, 0.0), rho(nn, 0.0);
  for (size_t k = 0; k < nn; ++k) {
    const NodeTree::Node& K = t.nodes[k];
    double lo = 1e300, hi = -1e300;
    for (int i = K.first; i < K.first + K.count; ++i) {
      const size_t e = static_cast<size_t>(t.order[static_cast<size_t>(i)]);
      const double b = B[e].sum() / 3;
      lo = std::min(lo, b);
      hi = std::max(hi, b);
      rho[k] = std::max({rho[k], pb.rho[e].r, pb.rho[e].g, pb.rho[e].b});
    }
    mean[k] = means[k].sum() / 3;
    spread[k] = K.count > 0 ? hi - lo : 0.0;
  }
  // B under each node's profile points, for the shooters' signed error.
  std::vector<std::array<double, kProfileCorners + 1>> sampled(nn);
  for (size_t k = 0; k < nn; ++k)
    for (size_t i = 0; i <= static_cast<size_t>(kProfileCorners); ++i) {
      const int e = t.sample_element[k][i];
      sampled[k][i] = e >= 0 ? B[static_cast<size_t>(e)].sum() / 3 : mean[k];
    }
  const double max_links = pb.settings.max_matrix_MiB * 1048576.0 / kBytesPerLink;
  std::atomic<uint64_t> total{0};
  for (const auto& q : links.links) total += q.size();
  std::atomic<size_t> refined{0};
  std::atomic<bool> capped{false};
  LinkProgress progress(pb, static_cast<int>(np));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    std::vector<int> kids;
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (progress.should_stop()) return;
      std::vector<LinkState::Link>& L = links.links[q];
      const int patch = static_cast<int>(q);
      const int m = t.local_size(patch, pb.h);
      // Local nodes: parents before children (node_tree.h), so path sums run forwards.
      std::vector<int> parent(static_cast<size_t>(m), -1), global(static_cast<size_t>(m), -1);
      global[0] = t.root(patch);
      for (int i = 0; i < t.inner_count[q]; ++i) global[static_cast<size_t>(1 + i)] = t.inner_begin[q] + i;
      const int first_leaf = 1 + t.inner_count[q];
      for (int i = 0; i < pb.h.patches[q].element_count; ++i)
        global[static_cast<size_t>(first_leaf + i)] = pb.h.patches[q].first_element + i;
      for (int i = 1; i < m; ++i)
        parent[static_cast<size_t>(i)] = t.local(t[global[static_cast<size_t>(i)]].parent, pb.h);
      // What each node's links may get wrong at its elements, in three parts:
      //  - the irradiance they push down uniformly while it differs across the node:
      //    D[k][c] = sum over its links of Bbar_s (F at the node's profile point c - F),
      //    signed, so that the shooters' deviations cancel where they do (in a closed
      //    room of one radiosity, exactly); rho x half the largest |D|, where the node can
      //    be split;
      //  - the shooters' B against their kernel profile (the Bbar_s they are gathered
      //    over misses B's covariance with the kernel across them), signed: S[k];
      //  - the unsigned parts, per link: the worst case of the shooter's kernel spread
      //    against its B spread (what its profile points may miss) and partial
      //    visibility, added in quadrature (independent links, errors of either sign).
      std::vector<std::array<double, kProfileCorners>> D(static_cast<size_t>(m));
      for (auto& d : D) d.fill(0.0);
      std::vector<double> unsigned_sq(static_cast<size_t>(m), 0.0), acc(static_cast<size_t>(m), 0.0);
      std::vector<std::vector<int>> at(static_cast<size_t>(m));
      std::vector<Judged> J;
      std::vector<double> S(static_cast<size_t>(m), 0.0);
      std::vector<uint32_t> version(static_cast<size_t>(m), 0);  // bumped when a node's links change
      std::vector<double> rho_local(static_cast<size_t>(m));
      for (int k = 0; k < m; ++k) rho_local[static_cast<size_t>(k)] = rho[static_cast<size_t>(global[static_cast<size_t>(k)])];
      auto receiver_error = [&](size_t k) {
        if (static_cast<int>(k) >= first_leaf) return 0.0;
        double w = 0;
        for (double d : D[k]) w = std::max(w, std::abs(d));
        return 0.5 * rho_local[k] * w;
      };
      auto value = [&](size_t k) { return receiver_error(k) + std::abs(S[k]) + std::sqrt(std::max(0.0, unsigned_sq[k])); };
      auto add = [&](size_t i) {
        const LinkState::Link& l = L[i];
        const size_t r = static_cast<size_t>(l.receiver), s = static_cast<size_t>(l.shooter);
        const bool can_r = !t.is_leaf(l.receiver), can_s = !t.is_leaf(l.shooter);
        const double w = rho[r];
        // The shooter side: f x the mean over its points of the kernel's deviation times B
        // there (the covariance of the two across the shooter, signed), and the worst
        // case (kernel spread x B spread / 4) for what the points miss.
        double es = 0;
        for (size_t c = 0; c <= static_cast<size_t>(kProfileCorners); ++c)
          es += static_cast<double>(l.sdev[c]) * sampled[s][c];
        const int points = 1 + std::min(static_cast<int>(t.shape[s].corners.size()), kProfileCorners);
        es *= w / points;
        const double safety = w * spread[s] * l.u_shooter, b_v = w * mean[s] * l.u_visibility;
        // Partial visibility is resolved by splitting the larger node.
        const bool v_to_r = can_r && (!can_s || t.nodes[r].area >= t.nodes[s].area);
        Judged j;
        j.local = t.local(l.receiver, pb.h);
        if (can_s) {
          j.es = es;
          j.fixed_s = safety + (v_to_r ? 0.0 : b_v);
        }
        if (v_to_r) j.fixed_r = b_v;
        for (int c = 0; c < kProfileCorners; ++c) j.rdev[c] = mean[s] * l.dev[c];
        j.leaf_shooter = !can_s;
        J.push_back(j);
        const size_t k = static_cast<size_t>(j.local);
        ++version[k];
        at[k].push_back(static_cast<int>(i));
        unsigned_sq[k] += (j.fixed_r + j.fixed_s) * (j.fixed_r + j.fixed_s);
        S[k] += j.es;
        for (int c = 0; c < kProfileCorners; ++c) D[k][static_cast<size_t>(c)] += j.rdev[c];
      };
      // The corner where node k's receiver deviation is largest.
      auto worst_corner = [&](size_t k) {
        size_t c = 0;
        for (size_t x = 1; x < static_cast<size_t>(kProfileCorners); ++x)
          if (std::abs(D[k][x]) > std::abs(D[k][c])) c = x;
        return c;
      };
      // How much splitting link i on either side would reduce its node's error now: its
      // share of the largest receiver deviation (at corner c) / of the shooter error,
      // when of the same sign, plus its unsigned parts on that side.
      auto receiver_gain_at = [&](size_t i, size_t c) {
        const Judged& j = J[i];
        const size_t k = static_cast<size_t>(j.local);
        if (static_cast<int>(k) >= first_leaf) return 0.0;
        const double same = D[k][c] > 0 ? j.rdev[c] : -j.rdev[c];
        return 0.5 * rho_local[k] * std::max(0.0, same) + j.fixed_r;
      };
      auto receiver_gain = [&](size_t i) {
        return receiver_gain_at(i, worst_corner(static_cast<size_t>(J[i].local)));
      };
      auto shooter_gain = [&](size_t i) {
        const Judged& j = J[i];
        if (j.leaf_shooter) return 0.0;
        const double same = S[static_cast<size_t>(j.local)] > 0 ? j.es : -j.es;
        return std::max(0.0, same) + j.fixed_s;
      };
      for (size_t i = 0; i < L.size(); ++i) add(i);
      auto path_sum = [&](int leaf) {
        double x = 0;
        for (int k = leaf; k >= 0; k = parent[static_cast<size_t>(k)]) x += value(static_cast<size_t>(k));
        return x;
      };
      size_t made = 0;
      bool done = false;
      std::vector<char> on_path(static_cast<size_t>(m), 0);
      std::vector<int> path_nodes;
      std::vector<std::pair<double, int>> cand;
      constexpr size_t kBatch = 16;
      const auto larger = [](const auto& x, const auto& y) { return x.first > y.first; };
      struct NodeTop {
        uint32_t version = ~0u;
        std::vector<std::pair<double, int>> best;
      };
      std::vector<NodeTop> tops(static_cast<size_t>(m));
      std::vector<std::pair<double, int>> over;
      while (!done) {
        // The elements whose links (their own and their ancestors') may get too much
        // wrong, worst first; each path split until within the threshold, then again.
        acc[0] = value(0);
        for (int k = 1; k < m; ++k)
          acc[static_cast<size_t>(k)] = acc[static_cast<size_t>(parent[static_cast<size_t>(k)])] + value(static_cast<size_t>(k));
        over.clear();
        for (int k = first_leaf; k < m; ++k)
          if (acc[static_cast<size_t>(k)] > threshold) over.push_back({acc[static_cast<size_t>(k)], k});
        if (over.empty()) break;
        std::sort(over.begin(), over.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
        bool progressed = false;
        for (const auto& [a0, leaf] : over) {
          if (done) break;
          for (;;) {
            if (!(path_sum(leaf) > threshold)) break;
            // Its path's links, largest gain first, split until the path is within the limit.
            cand.clear();
            for (int k : path_nodes) on_path[static_cast<size_t>(k)] = 0;
            path_nodes.clear();
            for (int k = leaf; k >= 0; k = parent[static_cast<size_t>(k)]) {
              path_nodes.push_back(k);
              on_path[static_cast<size_t>(k)] = 1;
            }
            // Per node, its links' largest kBatch gains, kept while the node's links are
            // unchanged (a gain depends only on its node's D and S): the top of the path is
            // the top of its nodes' tops, and the upper nodes, whose links every element
            // below shares, are scanned again only when one of their links changed.
            for (int k = leaf; k >= 0; k = parent[static_cast<size_t>(k)]) {
              NodeTop& top = tops[static_cast<size_t>(k)];
              if (top.version != version[static_cast<size_t>(k)]) {
                top.version = version[static_cast<size_t>(k)];
                top.best.clear();
                const size_t c = worst_corner(static_cast<size_t>(k));
                for (int i : at[static_cast<size_t>(k)]) {
                  const double g =
                      std::max(receiver_gain_at(static_cast<size_t>(i), c), shooter_gain(static_cast<size_t>(i)));
                  if (g > 0) top.best.emplace_back(g, i);
                }
                if (top.best.size() > kBatch) {
                  std::nth_element(top.best.begin(), top.best.begin() + kBatch, top.best.end(), larger);
                  top.best.resize(kBatch);
                }
              }
              cand.insert(cand.end(), top.best.begin(), top.best.end());
            }
            if (cand.empty()) break;
            // The largest kBatch (a batch rarely gets further before a new link outgrows the rest).
            if (cand.size() > kBatch) {
              std::nth_element(cand.begin(), cand.begin() + kBatch, cand.end(), larger);
              cand.resize(kBatch);
            }
            std::sort(cand.begin(), cand.end(), larger);
            double made_gain = 0;  // the largest gain a split of this batch made
            bool any = false;
            for (const auto& [g0, pick] : cand) {
              if (!(path_sum(leaf) > threshold)) break;
              // A new link larger than the next candidate: look again from the worst element.
              if (made_gain > g0) break;
              if (static_cast<double>(total.load(std::memory_order_relaxed)) > max_links) {
                capped = true;
                done = true;
                break;
              }
              if (progress.should_stop()) {
                done = true;
                break;
              }
              // Gains change as the node's deviations do: judged again now.
              const double gr = receiver_gain(static_cast<size_t>(pick));
              const double gs = shooter_gain(static_cast<size_t>(pick));
              if (!(std::max(gr, gs) > 0)) continue;
              const bool split_receiver = gr >= gs;
              const LinkState::Link l = L[static_cast<size_t>(pick)];
              Judged& jp = J[static_cast<size_t>(pick)];
              jp.dead = true;
              const size_t k0 = static_cast<size_t>(jp.local);
              ++version[k0];
              unsigned_sq[k0] -= (jp.fixed_r + jp.fixed_s) * (jp.fixed_r + jp.fixed_s);
              S[k0] -= jp.es;
              for (int c = 0; c < kProfileCorners; ++c) D[k0][static_cast<size_t>(c)] -= jp.rdev[c];
              std::vector<int>& v = at[k0];
              v.erase(std::find(v.begin(), v.end(), pick));
              linkable_children(t, split_receiver ? l.receiver : l.shooter, kids);
              // Unoccluded, the children's factors add up to the parent's (receiver: area-
              // weighted), so the last child's is what the others leave: one quadrature fewer,
              // and the split conserves the pair's F exactly. Only while that is at least a
              // quarter of the parent's: the siblings' quadrature errors all land on it, so
              // its relative error is theirs times parent / left (with a 1e-3 floor, an
              // awkward room's floor element got 0.0216 for 0.0142 from a wall element).
              const double whole =
                  l.fu * (split_receiver ? t.shape[static_cast<size_t>(l.receiver)].area : 1.0);
              double left = whole;
              for (size_t ci = 0; ci < kids.size(); ++ci) {
                const int c = kids[ci];
                const double ca = split_receiver ? t.shape[static_cast<size_t>(c)].area : 1.0;
                double fu = -1;
                if (ci + 1 == kids.size() && left > 0.25 * whole) fu = left / ca;
                LinkState::Link nl;
                const bool linked =
                    make_link(pb, links, split_receiver ? c : l.receiver, split_receiver ? l.shooter : c, l.clear, nl, fu);
                left -= fu * ca;
                if (!linked) continue;
                L.push_back(nl);
                add(L.size() - 1);
                // Only a link on this element's path can outgrow its candidates.
                if (on_path[static_cast<size_t>(J.back().local)])
                  made_gain = std::max({made_gain, shooter_gain(L.size() - 1), receiver_gain(L.size() - 1)});
                ++total;
              }
              --total;
              ++made;
              any = true;
            }
            if (!any) break;
            progressed = true;
          }
        }
        if (!progressed) break;
      }
      if (made > 0) {
        std::vector<LinkState::Link> keep;
        keep.reserve(L.size());
        for (size_t i = 0; i < L.size(); ++i)
          if (!J[i].dead) keep.push_back(L[i]);
        L.swap(keep);
        refined += made;
      }
      progress.tick();
    }
  });
  links.stopped = progress.stop.load();
  links.capped = links.capped || capped.load();
  links.ff_seconds += seconds_since(t0);
  return refined.load();
}

void reestimate_visibility(const Problem& pb, LinkState& links) {
  const auto t0 = Clock::now();
  const NodeTree& t = links.tree;
  const size_t np = pb.patches();
  LinkProgress progress(pb, static_cast<int>(np));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, np, 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t q = range.begin(); q != range.end(); ++q) {
      if (progress.should_stop()) return;
      for (LinkState::Link& l : links.links[q]) {
        if (!l.rays) continue;
        EstimateSettings es = estimate_settings(
            pb, links, detail::mix64((static_cast<uint64_t>(l.receiver) << 32) ^ static_cast<uint64_t>(l.shooter)) ^ 0x7e5a11u);
        es.variations = false;
        es.f_unoccluded = l.fu;
        es.known_blockable = true;
        const PairEstimate e = estimate(t.shape[static_cast<size_t>(l.receiver)], t.shape[static_cast<size_t>(l.shooter)],
                                        pb.engine.visibility(), es);
        l.f = static_cast<float>(e.f);
      }
      progress.tick();
    }
  });
  links.stopped = links.stopped || progress.stop.load();
  links.ff_seconds += seconds_since(t0);
}

GatherMatrix links_matrix(const Problem& pb, const LinkState& links) {
  const size_t np = pb.patches();
  const NodeTree& t = links.tree;
  const size_t nn = t.nodes.size();
  GatherMatrix G;
  G.row_ptr.assign(pb.elements() + 1, 0);  // no two-level entries
  G.shoot_sum.assign(np, 0.0);
  G.tree = &t;
  G.node_ptr.assign(nn + 1, 0);
  for (const auto& q : links.links)
    for (const LinkState::Link& l : q) ++G.node_ptr[static_cast<size_t>(l.receiver) + 1];
  for (size_t k = 0; k < nn; ++k) G.node_ptr[k + 1] += G.node_ptr[k];
  G.node_col.resize(static_cast<size_t>(G.node_ptr[nn]));
  G.node_val.resize(G.node_col.size());
  G.node_shoot_sum.assign(nn, 0.0);
  std::vector<int64_t> fill(G.node_ptr.begin(), G.node_ptr.end() - 1);
  for (const auto& q : links.links)
    for (const LinkState::Link& l : q) {
      const size_t r = static_cast<size_t>(l.receiver), s = static_cast<size_t>(l.shooter);
      const size_t k = static_cast<size_t>(fill[r]++);
      G.node_col[k] = l.shooter;
      G.node_val[k] = l.f;
      // A_r F(r -> s) / A_s = F(s -> r) (reciprocity), with the float stored.
      if (t.nodes[s].area > 0) G.node_shoot_sum[s] += static_cast<double>(l.f) * t.nodes[r].area / t.nodes[s].area;
    }
  // Row sums: what each patch's nodes deliver, area-weighted to the patch.
  std::vector<double> row_sum(np, 0.0);
  for (size_t k = 0; k < nn; ++k) {
    const size_t p = static_cast<size_t>(t.nodes[k].patch);
    if (pb.h.patches[p].area > 0) row_sum[p] += G.node_shoot_sum[k] * t.nodes[k].area / pb.h.patches[p].area;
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
