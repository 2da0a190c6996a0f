// The batched form of sample_2d (sampling.h) for the shadow rays of patch_row.
#include "sampling.h"

namespace rad::solver::detail {

// (The 32-bit integer multiplies of the hashes vectorise only from AVX2 on.)
RAD_CPU_CLONES
void sample_2d_pairs8(uint32_t first, const Scramble2& se, const Scramble2& sp, int m,
                     double* __restrict eu, double* __restrict ev, double* __restrict pu,
                     double* __restrict pv) {
  // Sobol's second dimension for indices < 256: the xor of its first 8 direction numbers
  // selected by the bits of the index (sobol_dim1 without the table, so it vectorises).
  uint32_t dir[8];
  dir[0] = 1u << 31;
  for (int b = 1; b < 8; ++b) dir[b] = dir[b - 1] ^ (dir[b - 1] >> 1);
  const uint32_t low = (1u << m) - 1u;
  const uint32_t top = ~(0xffffffffu >> m);
  const uint32_t ex = se.x, ey = se.y, ej = se.jitter;
  const uint32_t px = sp.x, py = sp.y, pj = sp.jitter, ps = sp.shuffle;
  constexpr double k = 1.0 / 4294967296.0;
  // Bit reversal of a byte, by swaps (what reverse_bits(x) >> 24 gives for x < 256).
  auto rev8 = [](uint32_t x) {
    x = ((x & 0xf0u) >> 4) | ((x & 0x0fu) << 4);
    x = ((x & 0xccu) >> 2) | ((x & 0x33u) << 2);
    return ((x & 0xaau) >> 1) | ((x & 0x55u) << 1);
  };
  auto dim1 = [&dir](uint32_t x) {
    uint32_t r = 0;
    for (int b = 0; b < 8; ++b) r ^= (0u - ((x >> b) & 1u)) & dir[b];
    return r;
  };
  // uint32 -> double through int32 (a conversion the vector units have): exact.
  auto to_double = [](uint32_t x) {
    return static_cast<double>(static_cast<int32_t>(x ^ 0x80000000u)) + 2147483648.0;
  };
  for (int l = 0; l < 8; ++l) {
    const uint32_t i = first + static_cast<uint32_t>(l);
    // Element stream: point i itself.
    const uint32_t eju = hash32(i ^ ej), ejv = hash32(eju ^ ey);
    const uint32_t ebu = (((rev8(i) << 24) ^ ex) & top) | (eju & ~top);
    const uint32_t ebv = ((dim1(i) ^ ey) & top) | (ejv & ~top);
    eu[l] = (to_double(ebu) + 0.5) * k;
    ev[l] = (to_double(ebv) + 0.5) * k;
    // Patch stream: point shuffle(i).
    const uint32_t j = rev8(laine_karras_permutation(rev8(i) << 24, ps) >> 24) & low;
    const uint32_t pju = hash32(j ^ pj), pjv = hash32(pju ^ py);
    const uint32_t pbu = (((rev8(j) << 24) ^ px) & top) | (pju & ~top);
    const uint32_t pbv = ((dim1(j) ^ py) & top) | (pjv & ~top);
    pu[l] = (to_double(pbu) + 0.5) * k;
    pv[l] = (to_double(pbv) + 0.5) * k;
  }
}

}  // namespace rad::solver::detail
