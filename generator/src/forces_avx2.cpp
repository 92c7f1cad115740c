// The force loop's distance test on AVX2 (contact_columns.hpp): 4 candidate pairs at
// once, the touching ones compacted into the columns. AVX2 has neither masks nor a
// compress, so the 4 comparisons become a 4-bit mask that indexes a table of
// permutations moving the touching lanes to the front, and a full store into the spare
// slots (the AVX-512 pass's vcompress). The arithmetic is that of distances (forces.cpp), operation by operation
// without fused multiply-adds (this file is compiled with -mavx2 alone), so the results
// are the same bits (test_force_split). This file alone is compiled for AVX2
// (generator/CMakeLists.txt); forces.cpp calls into it only on the AVX2 path.
#include <algorithm>
#include <cstring>

#include "contact_columns.hpp"

#ifdef GRANTRAJ_X86_PATHS
#include <immintrin.h>

namespace grantraj::gen::detail {
namespace {

// For each 4-bit mask of touching lanes: the dword permutation that moves those lanes'
// doubles to the front, their lane numbers, how many, and the touching flags as bytes.
struct Compaction {
  alignas(32) int32_t perm[16][8];
  alignas(16) int32_t lane[16][4];
  uint32_t flags[16];
  uint32_t count[16];
};
constexpr Compaction make_compaction() {
  Compaction c{};
  for (uint32_t m = 0; m < 16; ++m) {
    uint32_t k = 0;
    for (uint32_t l = 0; l < 4; ++l) {
      c.flags[m] |= ((m >> l) & 1u) << (8 * l);
      if (!((m >> l) & 1u)) continue;
      c.perm[m][2 * k] = static_cast<int32_t>(2 * l);
      c.perm[m][2 * k + 1] = static_cast<int32_t>(2 * l + 1);
      c.lane[m][k] = static_cast<int32_t>(l);
      ++k;
    }
    c.count[m] = k;
  }
  return c;
}
constexpr Compaction kCompaction = make_compaction();

}  // namespace

template <bool Friction, bool Uniform>
size_t distances_avx2(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1, ContactScratch::Thread& w) {
  constexpr size_t cap = kStride;
  const double* __restrict x = s.x.data();
  const uint32_t* __restrict pi = pl.i.data();
  const uint32_t* __restrict pj = pl.j.data();
  const uint8_t* __restrict code = pl.code.data();
  const double* __restrict radsum = pl.radsum.data();
  uint8_t* __restrict touching = pl.touching.data();
  double* __restrict hist = pl.history.data();
  uint32_t* __restrict wp = w.pair.data();
  double* __restrict a = w.a.data();
  const __m256d rs0 = _mm256_set1_pd(pl.radsum0);
  const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  size_t nt = 0;
  // 4 candidates from p, read through gi, gj, gc, gr (the lists themselves, or for the
  // last group copies padded with its last pair); only the lanes in `valid` count.
  const auto group = [&](size_t p, const uint32_t* gi, const uint32_t* gj, const uint8_t* gc, const double* gr,
                         unsigned valid) __attribute__((always_inline)) {
    // Each pair's x_i - (x_j + shift) as a row (dx, dy, dz, 0): a grain's x, y and z are
    // consecutive, so two masked loads (the 4th double, the next grain's or past the end
    // of x, is not read) and the shift's row, then a 4x4 transpose; instead of 6-9 gathers.
    __m256d r[4];
    for (int l = 0; l < 4; ++l) {
      const __m256d xi = _mm256_maskload_pd(x + 3 * static_cast<size_t>(gi[l]), xyz);
      const __m256d xj = _mm256_maskload_pd(x + 3 * static_cast<size_t>(gj[l]), xyz);
      r[l] = _mm256_sub_pd(xi, _mm256_add_pd(xj, _mm256_load_pd(t.xyz[gc[l]])));
    }
    const __m256d lo01 = _mm256_unpacklo_pd(r[0], r[1]), hi01 = _mm256_unpackhi_pd(r[0], r[1]);  // x0 x1 z0 z1, y0 y1 . .
    const __m256d lo23 = _mm256_unpacklo_pd(r[2], r[3]), hi23 = _mm256_unpackhi_pd(r[2], r[3]);
    const __m256d dx = _mm256_permute2f128_pd(lo01, lo23, 0x20);
    const __m256d dy = _mm256_permute2f128_pd(hi01, hi23, 0x20);
    const __m256d dz = _mm256_permute2f128_pd(lo01, lo23, 0x31);
    const __m256d rsq = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    const __m256d rs = Uniform ? rs0 : _mm256_loadu_pd(gr);
    const unsigned touch =
        static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(rsq, _mm256_mul_pd(rs, rs), _CMP_LT_OQ))) & valid;
    if constexpr (Friction) {
      // LAMMPS zeroes the history of every pair not touching; only those that just
      // separated can hold any.
      uint32_t b = 0;  // the 4 flags (0 or 1) as bytes
      if (valid == 0xF)
        std::memcpy(&b, touching + p, 4);
      else
        for (unsigned l = 0; valid >> l; ++l) b |= static_cast<uint32_t>(touching[p + l]) << (8 * l);
      const unsigned was = (b & 1u) | ((b >> 7) & 2u) | ((b >> 14) & 4u) | ((b >> 21) & 8u);
      for (unsigned sep = was & ~touch; sep != 0; sep &= sep - 1) {
        double* h = hist + 3 * (p + static_cast<size_t>(__builtin_ctz(sep)));
        h[0] = h[1] = h[2] = 0.0;
      }
    }
    if (valid == 0xF)
      std::memcpy(touching + p, &kCompaction.flags[touch], 4);
    else
      for (unsigned l = 0; valid >> l; ++l) touching[p + l] = static_cast<uint8_t>((touch >> l) & 1u);
    const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompaction.perm[touch]));
    const auto keep = [&](Col col, __m256d v) {
      _mm256_storeu_pd(a + col * cap + nt, _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(v), perm)));
    };
    _mm_storeu_si128(reinterpret_cast<__m128i*>(wp + nt),
                     _mm_add_epi32(_mm_set1_epi32(static_cast<int>(p)),
                                   _mm_load_si128(reinterpret_cast<const __m128i*>(kCompaction.lane[touch]))));
    keep(DX, dx);
    keep(DY, dy);
    keep(DZ, dz);
    keep(RSQ, rsq);
    nt += kCompaction.count[touch];
  };
  size_t p = p0;
  for (; p + 4 <= p1; p += 4) group(p, pi + p, pj + p, code + p, Uniform ? nullptr : radsum + p, 0xF);
  if (p < p1) {
    // The last 1-3 pairs, padded with copies of the last so that every lane reads a grain.
    uint32_t gi[4], gj[4];
    uint8_t gc[4];
    double gr[4];
    for (size_t l = 0; l < 4; ++l) {
      const size_t q = std::min(p + l, p1 - 1);
      gi[l] = pi[q];
      gj[l] = pj[q];
      gc[l] = code[q];
      gr[l] = Uniform ? 0.0 : radsum[q];
    }
    group(p, gi, gj, gc, gr, (1u << (p1 - p)) - 1);
  }
  return nt;
}

template size_t distances_avx2<false, false>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                             ContactScratch::Thread&);
template size_t distances_avx2<false, true>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                            ContactScratch::Thread&);
template size_t distances_avx2<true, false>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                            ContactScratch::Thread&);
template size_t distances_avx2<true, true>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                           ContactScratch::Thread&);

}  // namespace grantraj::gen::detail
#endif
