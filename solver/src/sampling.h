#pragma once
// Deterministic, stateless sample patterns for shadow rays. Every (seed, patch, element)
// triple hashes to its own scrambles, so rows are reproducible whatever the thread
// schedule and no RNG state is shared between threads.
//
// Points come from the 2-D Sobol' (0,2)-sequence, randomised (see sample_2d; the index
// shuffle is hash-based Owen scrambling after Burley 2020, "Practical Hash-based Owen
// Scrambling"). Its prefixes are stratified: the first 4 points fall one in each
// quadrant, the first 16 one in each cell of every 2^a x 2^b grid with a + b = 4, and so
// on. That is what lets patch_row cast 4 rays first and continue the same stratified
// pattern when they disagree.
#include <cmath>
#include <cstdint>

#include "kernels.h"
#include "rad/meshing/vec3.h"

namespace rad::solver::detail {

inline uint64_t mix64(uint64_t z) {  // splitmix64 finaliser: a bijection with full avalanche
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline uint64_t hash3(uint64_t a, uint64_t b, uint64_t c) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

inline uint32_t reverse_bits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

/// A permutation of 32-bit words in which output bit k depends only on input bits <= k
/// (adding a seed and xoring with multiples by even constants both have that property).
inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

/// Owen scramble of a binary fraction stored most significant digit first: each digit is
/// flipped by a hash of the digits above it. Applied to an index it is a shuffle that maps
/// every aligned block of 2^m indices onto an aligned block of 2^m indices, so shuffled
/// prefixes of a (0,2)-sequence stay stratified.
inline uint32_t nested_uniform_scramble(uint32_t x, uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

inline uint32_t sobol_dim0(uint32_t i) { return reverse_bits(i); }

/// Sobol's second dimension (primitive polynomial x + 1: direction numbers
/// v_{k+1} = v_k ^ (v_k >> 1), v_0 = 1/2) as a generator matrix applied byte by byte.
/// The shuffled indices below use all 32 bits, so the bit-serial loop would cost 32 steps.
struct SobolDim1Table {
  uint32_t t[4][256];
  SobolDim1Table() {
    uint32_t v[32];
    v[0] = 1u << 31;
    for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int k = 0; k < 8; ++k)
          if (x & (1 << k)) r ^= v[8 * b + k];
        t[b][x] = r;
      }
  }
};

inline uint32_t sobol_dim1(uint32_t i) {
  static const SobolDim1Table table;
  return table.t[0][i & 0xffu] ^ table.t[1][(i >> 8) & 0xffu] ^ table.t[2][(i >> 16) & 0xffu] ^
         table.t[3][i >> 24];
}

/// 32-bit integer hash (a variant of the murmur3 finaliser), for per-point jitter.
inline uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/// Randomisation of one 2-D stream of points.
struct Scramble2 {
  uint32_t shuffle, x, y, jitter;
};

inline Scramble2 make_scramble(uint64_t h) {
  const uint64_t h2 = mix64(h);
  return {static_cast<uint32_t>(h), static_cast<uint32_t>(h >> 32), static_cast<uint32_t>(h2),
          static_cast<uint32_t>(h2 >> 32)};
}

/// Number of leading digits that carry the net structure for n points: 2^m >= n.
inline int net_digits(int n) {
  int m = 2;  // at least the quadrants: the first 4 rays rely on them
  while ((1 << m) < n && m < 30) ++m;
  return m;
}

/// Point i of a randomised (0,2)-sequence, in [0,1)^2, for streams of at most 2^m points.
/// The leading m digits of each coordinate are Sobol's with a random digital shift (an
/// xor), which keeps every aligned block of 2^k points a stratified (0,k,2)-net; the
/// digits below get independent random bits per point, i.e. a uniform position inside its
/// elementary cell. That is Owen scrambling below level m and a digital shift above, at a
/// fraction of the cost of full Owen scrambling. With `shuffled`, point shuffle(i) is used
/// instead: a random permutation of [0, 2^m) that maps aligned blocks onto aligned blocks
/// (so prefixes stay stratified); one stream plain, the other shuffled pairs the two
/// surfaces' strata at random, so the ray ends cover cell pairs evenly rather than along
/// a fixed diagonal.
inline void sample_2d(uint32_t i, const Scramble2& s, int m, bool shuffled, double& u, double& v) {
  const uint32_t low = (1u << m) - 1u;
  const uint32_t j = shuffled ? (nested_uniform_scramble(i, s.shuffle) & low) : i;
  const uint32_t top = ~(0xffffffffu >> m);
  const uint32_t jitter_u = hash32(j ^ s.jitter), jitter_v = hash32(jitter_u ^ s.y);
  const uint32_t bu = ((sobol_dim0(j) ^ s.x) & top) | (jitter_u & ~top);
  const uint32_t bv = ((sobol_dim1(j) ^ s.y) & top) | (jitter_v & ~top);
  // +0.5 keeps u strictly inside (0,1), so the triangle map never takes sqrt(0).
  constexpr double k = 1.0 / 4294967296.0;
  u = (bu + 0.5) * k;
  v = (bv + 0.5) * k;
}

/// sample_2d for the 8 points first .. first + 7 of the two streams of one ray batch at
/// once -- `se` plain (the element's ends), `sp` shuffled (the patch's) -- into eu/ev and
/// pu/pv: the same values bit for bit (tested), for streams of m <= 8 digits (<= 256 rays,
/// every shadow-ray count in practice; longer streams use sample_2d).
/// Points past the stream's 2^m are computed but meaningless (callers drop them). A
/// fixed 8 lanes, so that the whole call is one pass of the vector units.
void sample_2d_pairs8(uint32_t first, const Scramble2& se, const Scramble2& sp, int m,
                      double* __restrict eu, double* __restrict ev, double* __restrict pu,
                      double* __restrict pv);

/// Maps the unit square onto a planar convex polygon: bilinearly for quads (uniform in
/// area for parallelograms, which is what the meshing produces), area-weighted triangle
/// fan otherwise, so that strata of the square map to compact pieces of the polygon.
class ConvexSampler {
 public:
  /// `count` in [3, 2*kMaxCorners]; returns false for a degenerate polygon (zero area).
  bool init(const Vec3* pts, int count) {
    n_ = count;
    for (int k = 0; k < count; ++k) v_[k] = pts[k];
    bilinear_ = false;
    if (count == 4) {
      // A parallelogram (c = 0): the bilinear map v0 + e1 u + e3 v + c u v, uniform in
      // area, fewer operations per sample. Any other quad -- a trapezoid cut from an
      // element by a plane, a general mesh quad -- takes the area-weighted fan below: the
      // bilinear map's density varies across it (by the ratio of its parallel sides for a
      // trapezoid), which would bias every estimate that takes the ray ends as uniform.
      e1_ = v_[1] - v_[0];
      e3_ = v_[3] - v_[0];
      c_ = v_[2] - v_[3] - v_[1] + v_[0];
      area_ = 0.5 * length(cross(v_[2] - v_[0], v_[3] - v_[1]));
      if (!(area_ > 0)) return false;
      if (dot(c_, c_) <= 1e-20 * (dot(e1_, e1_) + dot(e3_, e3_))) {
        bilinear_ = true;
        return true;
      }
    }
    double total = 0;
    for (int k = 1; k + 1 < count; ++k) {
      total += length(cross(v_[k] - v_[0], v_[k + 1] - v_[0]));
      cdf_[k] = total;
    }
    if (!(total > 0)) return false;
    area_ = 0.5 * total;
    for (int k = 1; k + 1 < count; ++k) cdf_[k] /= total;
    cdf_[count - 2] = 1.0;
    return true;
  }

  /// Uniform in area: a stratum of the square maps to a compact piece of the polygon.
  Vec3 sample(double u, double v) const {
    if (bilinear_) return v_[0] + e1_ * u + e3_ * v + c_ * (u * v);
    int k = 1;
    double lo = 0;
    while (k < n_ - 2 && u >= cdf_[k]) lo = cdf_[k++];
    const double w = cdf_[k] - lo;
    const double uu = w > 0 ? std::min(std::max((u - lo) / w, 0.0), 1.0) : 0.5;
    // Square -> triangle (v0, vk, vk+1) by the square-root map, which keeps strata compact.
    const double su = std::sqrt(uu);
    return v_[0] * (1 - su) + v_[k] * (su * (1 - v)) + v_[k + 1] * (su * v);
  }

  /// The polygon's area (valid after a successful init).
  double area() const { return area_; }

 private:
  Vec3 e1_, e3_, c_;
  Vec3 v_[2 * kMaxCorners];
  double cdf_[2 * kMaxCorners];  // [1, n_ - 2] set by init (no zeroing: built per pair)
  double area_ = 0;
  int n_ = 0;
  bool bilinear_ = false;
};

}  // namespace rad::solver::detail
