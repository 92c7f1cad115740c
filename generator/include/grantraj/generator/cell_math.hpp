// Fractional ("lamda") coordinates of the xz-tilted cell, evaluated in the same order as
// LAMMPS's Domain::x2lamda / lamda2x so that rebuild-time wrapping rounds as it does.
#pragma once
#include <cmath>
#include <cstdint>

#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct HInv {
  double h0, h1, h2, h4;  //!< 1/Lx, 1/Ly, 1/Lz, -xz/(Lx Lz)
  explicit HInv(const Cell& c)
      : h0(1 / c.L[0]), h1(1 / c.L[1]), h2(1 / c.L[2]), h4((0.0 - c.L[1] * c.xz) / (c.L[0] * c.L[1] * c.L[2])) {}
  void to_lamda(const Cell& c, const double* x, double* lam) const {
    const double d0 = x[0] - c.lo[0], d1 = x[1] - c.lo[1], d2 = x[2] - c.lo[2];
    lam[0] = h0 * d0 + 0.0 * d1 + h4 * d2;
    lam[1] = h1 * d1 + 0.0 * d2;
    lam[2] = h2 * d2;
  }
};

inline void from_lamda(const Cell& c, const double* lam, double* x) {
  x[0] = c.L[0] * lam[0] + 0.0 * lam[1] + c.xz * lam[2] + c.lo[0];
  x[1] = c.L[1] * lam[1] + 0.0 * lam[2] + c.lo[1];
  x[2] = c.L[2] * lam[2] + c.lo[2];
}

//! Lees-Edwards output convention: x and y moved by whole edges a and b into the
//! orthogonal box [lo, lo + L), with the image flags changed to match, so that
//! x + image . edges (the unwrapped position) is unchanged. z is left as the engine
//! holds it: moving along c would change the velocity of the image as well.
inline void wrap_orthogonal(const Cell& c, double* x, int32_t* image) {
  for (int k = 0; k < 2; ++k) {
    const double n = std::floor((x[k] - c.lo[k]) / c.L[k]);
    if (n != 0.0) {
      x[k] -= n * c.L[k];
      image[k] += static_cast<int32_t>(n);
    }
  }
}

}  // namespace grantraj::gen
