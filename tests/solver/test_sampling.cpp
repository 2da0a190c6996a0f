// White-box checks of the shadow-ray sample pattern (solver/src/sampling.h): the
// stratification that the 4-rays-first rule of patch_row relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "sampling.h"

namespace {

using namespace rad::solver::detail;

// Cells of an a x b grid hit by points [first, first + n) of a stream.
std::set<int> cells(const Scramble2& s, int m, bool shuffled, int first, int n, int a, int b) {
  std::set<int> hit;
  for (int i = first; i < first + n; ++i) {
    double u, v;
    sample_2d(static_cast<uint32_t>(i), s, m, shuffled, u, v);
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 1.0);
    hit.insert(static_cast<int>(u * a) * b + static_cast<int>(v * b));
  }
  return hit;
}

TEST(SolverSampling, PrefixesAreStratifiedForBothStreams) {
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const Scramble2 s = make_scramble(hash3(seed, 3, 4));
    for (bool shuffled : {false, true}) {
      const int m = net_digits(16);
      // First 4: one per quadrant (and per 4 x 1 / 1 x 4 strip).
      EXPECT_EQ(cells(s, m, shuffled, 0, 4, 2, 2).size(), 4u);
      EXPECT_EQ(cells(s, m, shuffled, 0, 4, 4, 1).size(), 4u);
      EXPECT_EQ(cells(s, m, shuffled, 0, 4, 1, 4).size(), 4u);
      // First 16: one per cell of every 2^a x 2^(4-a) grid; the 12 after the first 4
      // fill the quadrants 3 each.
      for (int a : {1, 2, 4, 8, 16})
        EXPECT_EQ(cells(s, m, shuffled, 0, 16, a, 16 / a).size(), 16u) << a;
      for (int q = 0; q < 4; ++q) {
        int count = 0;
        for (int i = 4; i < 16; ++i) {
          double u, v;
          sample_2d(static_cast<uint32_t>(i), s, m, shuffled, u, v);
          count += (static_cast<int>(u * 2) * 2 + static_cast<int>(v * 2)) == q;
        }
        EXPECT_EQ(count, 3);
      }
    }
  }
}

TEST(SolverSampling, ShuffleIsAPermutationThatKeepsBlocks) {
  for (uint32_t seed : {0u, 1u, 12345u, 0xdeadbeefu}) {
    std::set<uint32_t> image;
    for (uint32_t i = 0; i < 64; ++i) image.insert(nested_uniform_scramble(i, seed) & 63u);
    EXPECT_EQ(image.size(), 64u);
    // Each aligned block of 4 indices maps into one aligned block of 4.
    for (uint32_t b = 0; b < 16; ++b) {
      std::set<uint32_t> blocks;
      for (uint32_t i = 4 * b; i < 4 * b + 4; ++i)
        blocks.insert((nested_uniform_scramble(i, seed) & 63u) / 4);
      EXPECT_EQ(blocks.size(), 1u);
    }
  }
}

TEST(SolverSampling, SobolSecondDimensionMatchesTheRecurrence) {
  for (uint32_t i : {0u, 1u, 2u, 3u, 255u, 256u, 65535u, 0x12345678u, 0xffffffffu}) {
    uint32_t r = 0, x = i;
    for (uint32_t v = 1u << 31; x; x >>= 1, v ^= v >> 1)
      if (x & 1u) r ^= v;
    EXPECT_EQ(sobol_dim1(i), r) << i;
  }
}

TEST(SolverSampling, ConvexSamplerStaysInsideAndIsUniform) {
  // A triangle (fan path) and a parallelogram (bilinear path): points inside, and the
  // mean of a 1000 x 1000 grid of samples is the centroid (uniform density).
  const std::vector<rad::meshing::Vec3> tri = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  const std::vector<rad::meshing::Vec3> quad = {{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 1, 0}};
  const std::vector<rad::meshing::Vec3> pent = {
      {0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 2, 0}, {-1, 1, 0}};
  for (const auto* poly : {&tri, &quad, &pent}) {
    ConvexSampler s;
    ASSERT_TRUE(s.init(poly->data(), static_cast<int>(poly->size())));
    rad::meshing::Vec3 mean{};
    const int n = 1000;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) mean += s.sample((i + 0.5) / n, (k + 0.5) / n) / (n * n);
    // Area centroid of the polygon.
    rad::meshing::Vec3 c{};
    double area = 0;
    for (size_t k = 1; k + 1 < poly->size(); ++k) {
      const double a = length(cross((*poly)[k] - (*poly)[0], (*poly)[k + 1] - (*poly)[0]));
      c += ((*poly)[0] + (*poly)[k] + (*poly)[k + 1]) * (a / 3);
      area += a;
    }
    c = c / area;
    EXPECT_NEAR(mean.x, c.x, 2e-3);
    EXPECT_NEAR(mean.y, c.y, 2e-3);
  }
  const rad::meshing::Vec3 line[3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  ConvexSampler degenerate;
  EXPECT_FALSE(degenerate.init(line, 3));
}

// sample_2d gives bit for bit the points of its documented definition (Sobol' digits by
// reverse_bits / sobol_dim1, the shuffle by nested_uniform_scramble) on short streams
// (m <= 8), for both streams and many scrambles: the reference that the 8-wide form
// below is held to, pinned so that a faster sample_2d cannot drift from it.
TEST(SolverSampling, ShortStreamTablesMatchTheDefinition) {
  for (uint64_t h = 1; h < 200; ++h) {
    const Scramble2 s = make_scramble(mix64(h));
    for (int m = 2; m <= 8; ++m)
      for (uint32_t i = 0; i < (1u << m); ++i)
        for (bool shuffled : {false, true}) {
          const uint32_t low = (1u << m) - 1u;
          const uint32_t j = shuffled ? (nested_uniform_scramble(i, s.shuffle) & low) : i;
          const uint32_t top = ~(0xffffffffu >> m);
          const uint32_t ju = hash32(j ^ s.jitter), jv = hash32(ju ^ s.y);
          const uint32_t bu = ((sobol_dim0(j) ^ s.x) & top) | (ju & ~top);
          const uint32_t bv = ((sobol_dim1(j) ^ s.y) & top) | (jv & ~top);
          double u, v;
          sample_2d(i, s, m, shuffled, u, v);
          ASSERT_EQ(u, (bu + 0.5) / 4294967296.0) << h << " " << m << " " << i;
          ASSERT_EQ(v, (bv + 0.5) / 4294967296.0) << h << " " << m << " " << i;
        }
  }
}

// The 8-wide form used by patch_row (sample_2d_pairs8, vectorised) against sample_2d,
// bit for bit, for every point of every short stream (m <= 8) and many scrambles.
TEST(SolverSampling, EightWideBatchMatchesSample2d) {
  for (uint64_t h = 1; h < 100; ++h) {
    const Scramble2 se = make_scramble(mix64(h)), sp = make_scramble(mix64(h ^ 0x5bd1e995u));
    for (int m = 2; m <= 8; ++m)
      for (uint32_t first = 0; first < (1u << m); first += 8) {
        double eu[8], ev[8], pu[8], pv[8];
        sample_2d_pairs8(first, se, sp, m, eu, ev, pu, pv);
        for (uint32_t l = 0; l < 8 && first + l < (1u << m); ++l) {
          double u, v;
          sample_2d(first + l, se, m, false, u, v);
          ASSERT_EQ(eu[l], u) << h << " " << m << " " << first + l;
          ASSERT_EQ(ev[l], v) << h << " " << m << " " << first + l;
          sample_2d(first + l, sp, m, true, u, v);
          ASSERT_EQ(pu[l], u) << h << " " << m << " " << first + l;
          ASSERT_EQ(pv[l], v) << h << " " << m << " " << first + l;
        }
      }
  }
}

}  // namespace
