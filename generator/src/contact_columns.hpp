// The force loop's working layout, shared by its scalar passes (forces.cpp) and its
// vector distance passes (forces_avx2.cpp, forces_avx512.cpp): the scratch columns of a
// block's touching pairs and the step's table of periodic image shifts.
#pragma once
#include <cstddef>

#include "grantraj/generator/forces.hpp"

// The AVX2 and AVX-512 paths are built by gcc for x86-64 (their distance passes in files
// compiled for them, the contact law through target attributes in forces.cpp) and taken
// only where the CPU has them (ContactScratch::isa); clang (the fuzzing build) and other
// CPUs have the baseline path alone.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define GRANTRAJ_X86_PATHS 1
#endif

namespace grantraj::gen::detail {

// Per touching pair of a block, columns of ContactScratch::Thread::a, kStride apart: 4 KiB
// apart they would alias in the load/store unit's 4 KiB disambiguation, every load of one
// column waiting on the stores to another. The 8 spare slots take a vector's full store.
constexpr size_t kStride = ContactScratch::kBlock + 8;
// The columns, per touching pair p = (i, j) with j at its periodic image (written by pass):
//   DX DY DZ     del = x_i - x_j, the separation                          (1: distances)
//   RSQ          |del|^2                                                  (1)
//   VR1 VR2 VR3  v_i - v_j, j's image streaming by sz tilt_rate in x     (1b: gathered)
//   WS1 WS2 WS3  r_i omega_i + r_j omega_j (friction)                     (1b)
//   RS           r_i + r_j (not when all grains are alike: radsum0)      (1b)
//   MEFF         m_i m_j / (m_i + m_j) (not when alike: meff0)            (1b)
//   S1 S2 S3     tangential history s: read in, the updated s out        (1b, 2)
//   SL           1 where the Coulomb cap applied (sliding), else 0        (2: contact law)
//   FX FY FZ     the force on i (normal and tangential)                  (2)
//   T1 T2 T3     del x F_t / r (friction): pass 3 takes r_i times it off i's torque, r_j off j's  (2)
enum Col { DX, DY, DZ, RSQ, VR1, VR2, VR3, WS1, WS2, WS3, RS, MEFF, S1, S2, S3, SL, FX, FY, FZ, T1, T2, T3, NCOL };

struct ShiftTable {
  double x[32] = {}, y[32] = {}, z[32] = {}, vx[32] = {};  // 27 used: 32 fill whole vectors
  alignas(32) double xyz[32][4] = {};                       // x, y, z, 0: one vector a code (AVX2)
  explicit ShiftTable(const Cell& c) {
    for (int code = 0; code < 27; ++code) {
      const int sx = code % 3 - 1, sy = (code / 3) % 3 - 1, sz = code / 9 - 1;
      x[code] = sx * c.L[0] + sz * c.xz;
      y[code] = sy * c.L[1];
      z[code] = sz * c.L[2];
      vx[code] = sz * c.tilt_rate;  // j's image streams faster by sz * rate * Lz (remap v ghosts)
      xyz[code][0] = x[code];
      xyz[code][1] = y[code];
      xyz[code][2] = z[code];
    }
  }
};

#ifdef GRANTRAJ_X86_PATHS
//! distances (forces.cpp) 8 pairs at once, filling the pair, DX, DY, DZ and RSQ columns
//! of w; the same bits. Returns how many touch. Needs AVX-512 F, VL, BW and DQ.
template <bool Friction, bool Uniform>
size_t distances_avx512(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1, ContactScratch::Thread& w);
//! The same 4 pairs at once, on AVX2.
template <bool Friction, bool Uniform>
size_t distances_avx2(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1, ContactScratch::Thread& w);
#endif

}  // namespace grantraj::gen::detail
