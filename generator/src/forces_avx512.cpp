// The force loop's distance test on AVX-512 (contact_columns.hpp): 8 candidate pairs at
// once, the touching ones compressed into the columns (in a register, then a full store
// into the spare slots). The arithmetic is that of distances (forces.cpp), operation by
// operation without fused multiply-adds, so the results are the same bits
// (test_force_split). Gathering the contacts' velocities, spins and history 8 at a time
// too was 15 % slower than touching_pairs' scalar loop, so that stays scalar. This file
// alone is compiled for AVX-512 (generator/CMakeLists.txt); forces.cpp calls into it
// only on the AVX-512 path (ContactScratch::isa).
#include "contact_columns.hpp"

#ifdef GRANTRAJ_X86_PATHS
#include <immintrin.h>

namespace grantraj::gen::detail {
namespace {

// Masked with a zero source: gcc 12's plain gather leaves its source "uninitialized".
inline __m512d gather(__mmask8 m, __m256i idx, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, idx, base, 8);
}

inline __m256i times3(__m256i v) { return _mm256_add_epi32(_mm256_add_epi32(v, v), v); }

// table[c] for 8 codes c < 32 from four registers: 3 shuffles instead of a gather.
struct Lookup32 {
  __m512d t0, t1, t2, t3;
  explicit Lookup32(const double* t)
      : t0(_mm512_loadu_pd(t)), t1(_mm512_loadu_pd(t + 8)), t2(_mm512_loadu_pd(t + 16)), t3(_mm512_loadu_pd(t + 24)) {}
  __m512d operator()(__m256i code) const {
    const __m512i c = _mm512_maskz_cvtepu32_epi64(0xFF, code);
    const __mmask8 high = _mm512_cmpge_epu64_mask(c, _mm512_set1_epi64(16));
    return _mm512_mask_blend_pd(high, _mm512_permutex2var_pd(t0, c, t1), _mm512_permutex2var_pd(t2, c, t3));
  }
};

// x, y and z of the grains i of 8 consecutive pairs. Pairs are listed by i, so the 8
// usually belong to fewer than 8 consecutive grains: three loads and shuffles then,
// three gathers otherwise.
struct Grains3 {
  __m512d x, y, z;
};
inline Grains3 grains_i(const double* x, size_t n, __m256i vi, __m256i i3, uint32_t lo, uint32_t hi, __mmask8 m) {
  if (hi - lo < 8) {
    const double* base = x + 3 * static_cast<size_t>(lo);
    const size_t room = 3 * (n - lo);  // doubles from base to the end of x
    const auto load = [&](size_t o) {
      return _mm512_maskz_loadu_pd(room >= o + 8 ? __mmask8{0xFF} : room > o ? static_cast<__mmask8>((1u << (room - o)) - 1) : __mmask8{0}, base + o);
    };
    const __m512d a = load(0), b = load(8), c = load(16);
    const __m512i r = _mm512_maskz_cvtepu32_epi64(0xFF, times3(_mm256_sub_epi32(vi, _mm256_set1_epi32(static_cast<int>(lo)))));
    const auto pick = [&](__m512i k) {
      return _mm512_mask_blend_pd(_mm512_cmpge_epu64_mask(k, _mm512_set1_epi64(16)), _mm512_permutex2var_pd(a, k, b),
                                  _mm512_maskz_permutexvar_pd(0xFF, k, c));
    };
    const __m512i one = _mm512_set1_epi64(1);
    return {pick(r), pick(_mm512_add_epi64(r, one)), pick(_mm512_add_epi64(r, _mm512_add_epi64(one, one)))};
  }
  return {gather(m, i3, x), gather(m, i3, x + 1), gather(m, i3, x + 2)};
}

inline __mmask8 first(size_t left) {
  return left >= 8 ? __mmask8{0xFF} : static_cast<__mmask8>((1u << left) - 1);
}

}  // namespace

template <bool Friction, bool Uniform>
size_t distances_avx512(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1, ContactScratch::Thread& w) {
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
  const Lookup32 tx(t.x), ty(t.y), tz(t.z);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d rs0 = _mm512_set1_pd(pl.radsum0);
  size_t nt = 0;
  // 8 candidates from p: m selects the lanes in range (a constant all-ones but at the end).
  const auto group = [&](size_t p, __mmask8 m) __attribute__((always_inline)) {
    const __m256i vi = _mm256_maskz_loadu_epi32(m, pi + p), vj = _mm256_maskz_loadu_epi32(m, pj + p);
    const __m256i c = _mm256_maskz_cvtepu8_epi32(0xFF, _mm_maskz_loadu_epi8(m, code + p));
    const __m256i i3 = times3(vi), j3 = times3(vj);
    const Grains3 xi = grains_i(x, s.n, vi, i3, pi[p], pi[p + static_cast<size_t>(31 - __builtin_clz(m))], m);
    const __m512d dx = _mm512_sub_pd(xi.x, _mm512_add_pd(gather(m, j3, x), tx(c)));
    const __m512d dy = _mm512_sub_pd(xi.y, _mm512_add_pd(gather(m, j3, x + 1), ty(c)));
    const __m512d dz = _mm512_sub_pd(xi.z, _mm512_add_pd(gather(m, j3, x + 2), tz(c)));
    const __m512d rsq = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __m512d rs = Uniform ? rs0 : _mm512_maskz_loadu_pd(m, radsum + p);
    const __mmask8 touch = _mm512_mask_cmp_pd_mask(m, rsq, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
    if constexpr (Friction) {
      // LAMMPS zeroes the history of every pair not touching; only those that just
      // separated can hold any.
      const __m128i before = _mm_maskz_loadu_epi8(m, touching + p);
      for (unsigned sep = _mm_test_epi8_mask(before, before) & 0xFFu & ~unsigned{touch}; sep != 0; sep &= sep - 1) {
        double* h = hist + 3 * (p + static_cast<size_t>(__builtin_ctz(sep)));
        h[0] = h[1] = h[2] = 0.0;
      }
    }
    _mm_mask_storeu_epi8(touching + p, m, _mm_maskz_set1_epi8(touch, 1));
    const auto keep32 = [&](uint32_t* col, __m256i v) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(col + nt), _mm256_maskz_compress_epi32(touch, v));
    };
    const auto keep = [&](Col col, __m512d v) {
      _mm512_storeu_pd(a + col * cap + nt, _mm512_maskz_compress_pd(touch, v));
    };
    keep32(wp, _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(p)), lane));
    keep(DX, dx);
    keep(DY, dy);
    keep(DZ, dz);
    keep(RSQ, rsq);
    nt += static_cast<size_t>(__builtin_popcount(touch));
  };
  size_t p = p0;
  for (; p + 8 <= p1; p += 8) group(p, 0xFF);
  if (p < p1) group(p, first(p1 - p));
  return nt;
}

template size_t distances_avx512<false, false>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                                    ContactScratch::Thread&);
template size_t distances_avx512<false, true>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                                   ContactScratch::Thread&);
template size_t distances_avx512<true, false>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                                   ContactScratch::Thread&);
template size_t distances_avx512<true, true>(const System&, PairList&, const ShiftTable&, size_t, size_t,
                                                  ContactScratch::Thread&);

}  // namespace grantraj::gen::detail
#endif
