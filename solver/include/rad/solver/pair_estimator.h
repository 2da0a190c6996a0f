#pragma once
// The unit of transport work (issue 13): one estimate of the form factor between two
// convex planar nodes -- a hierarchy node, a patch, an element -- with its visibility and
// an error bound, built from the exact point-to-polygon kernel, the adaptive receiver
// quadrature and plane-aware shadow rays. Refinement oracles read its bound and the
// kernel's variation across either node; the solvers read its F.
#include <cstdint>
#include <vector>

#include "rad/solver/form_factor.h"

namespace rad::solver {

/// A convex planar polygon as transport sees it.
struct NodeShape {
  std::vector<Vec3> corners;  ///< counter-clockwise about `normal`, 3..32 of them
  Vec3 normal;                ///< unit (Newell)
  Vec3 centroid;              ///< of the area
  double area = 0;
  double radius = 0;          ///< largest corner distance from the centroid
};

/// The shape of `corners` (convex, planar, counter-clockwise seen from its front). Throws
/// std::invalid_argument for fewer than 3 or more than 32 corners or a zero area.
NodeShape make_node_shape(std::vector<Vec3> corners);

struct EstimateSettings {
  int rays = 16;                      ///< shadow rays for a pair something may block (1..4096)
  double quadrature_tolerance = 1e-5; ///< relative budget of the receiver quadrature
  uint64_t seed = 1;                  ///< the rays' pattern (results are reproducible)
  uint64_t pair_id = 0;               ///< mixed into the pattern: distinct pairs, distinct rays
  /// A pair that something may block is integrated exactly past its candidate occluders
  /// (the occluded point kernel, as `--visibility exact`) instead of by rays, when there
  /// are at most 24 of them and the visible region stays followable; else rays.
  bool exact = false;
  /// Compute receiver_/shooter_variation (10 point kernels); off when no refinement will
  /// read them.
  bool variations = true;
  /// With variations: which sides' (a side no refinement will split needs none).
  bool receiver_side = true, shooter_side = true;
  /// The caller knows nothing can block the pair (a part of a pair proved clear: its
  /// segments lie in that pair's clear shaft): skip the occluder search.
  bool known_clear = false;
  /// The caller knows something may block the pair (rays, not exact: an earlier estimate
  /// of it took rays): skip the occluder search and go to the rays.
  bool known_blockable = false;
  /// The pair's F with V = 1 when the caller knows it (>= 0; a split pair's last child:
  /// the parent's minus its siblings', which keeps the split conservative): the
  /// receiver quadrature is skipped.
  double f_unoccluded = -1;
  /// The caller drops a pair every ray finds blocked (rays, not exact): those return F = 0,
  /// f_unoccluded 0 and no variations, at the cost of their rays alone.
  bool skip_hidden = false;
};

/// How the visibility of a pair was decided.
enum class PairVisibility {
  clear,    ///< nothing can block a segment between the two: V = 1, no rays
  facing,   ///< the two do not face each other: F = 0, no rays
  rays,     ///< shadow rays (kernel-weighted fraction)
  exact,    ///< integrated past the candidate occluders (EstimateSettings::exact)
};

/// How many corners of a node the profiles sample (profile_points).
constexpr int kProfileCorners = 8;

struct PairEstimate {
  /// F(receiver -> shooter) = (1/A_r) int_r int_s cos cos V / (pi r^2): the receiver's
  /// area-mean of the point factor to the shooter, times the visibility. By reciprocity
  /// A_r F(r -> s) = A_s F(s -> r).
  double f = 0;
  double f_unoccluded = 0;  ///< the same with V = 1 (exact up to the quadrature's budget)
  double visibility = 1;    ///< f / f_unoccluded: the fraction of the pair's energy that gets through
  /// A bound on |f - F|: the quadrature's acceptance threshold (10 x tolerance x
  /// f_unoccluded) plus, for rays,
  /// 3 standard errors of the visibility (at least 3 / rays when every ray agrees: the
  /// rule of three, since agreeing rays prove nothing) times f_unoccluded.
  double error = 0;
  /// (max - min) / mean of the point factor at the receiver's profile_points to the
  /// shooter, and the same at the shooter's profile_points to the receiver: how much the kernel varies across either node --
  /// which of the two a refinement should split. 0 when the factor is 0 at every point.
  double receiver_variation = 0;
  double shooter_variation = 0;
  /// The point factor at the receiver's profile_points past its centroid (up to 8; 0 past
  /// its corners) over F unoccluded, minus 1: where across the receiver the pair
  /// delivers more (> 0) or less than its mean, for oracles that sum it over a
  /// receiver's links (in a closed room the sum is 0 at every point). 0 without variations.
  double receiver_profile[kProfileCorners] = {};
  /// The same across the shooter: the point factor from the shooter's profile_points past
  /// its centroid to the receiver, relative to all its points' mean, minus 1 (the
  /// centroid's is minus their sum).
  double shooter_profile[kProfileCorners] = {};
  int rays = 0;  ///< shadow rays traced
  PairVisibility kind = PairVisibility::clear;
};

/// The points the variations and profiles are taken at: the centroid, then up to
/// kProfileCorners corners (every (corners / 8)-th when there are more) pulled 1/8
/// towards it. Returns how many: 1 + min(corners, 8).
int profile_points(const NodeShape& node, Vec3 out[kProfileCorners + 1]);

/// Estimates the pair (receiver, shooter) over the scene `vis` was built from. Thread-safe.
PairEstimate estimate(const NodeShape& receiver, const NodeShape& shooter, const Visibility& vis,
                      const EstimateSettings& settings = {});

}  // namespace rad::solver
