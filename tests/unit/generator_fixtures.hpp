// Small generator states for the unit tests.
#pragma once
#include <cmath>
#include <cstddef>
#include <vector>

#include "grantraj/generator/system.hpp"

namespace grantraj::gen::fixtures {

//! Unit grains (diameter 1, mass 1: density 6/pi) at x with velocities v ([N][3] each)
//! in a cubic cell of edge `box` at the origin, untilted, at rest in rotation.
inline System unit_grains(double box, std::vector<double> x, std::vector<double> v) {
  System s;
  s.n = x.size() / 3;
  for (double& l : s.cell.L) l = box;
  s.x = std::move(x);
  s.v = std::move(v);
  s.omega.assign(3 * s.n, 0.0);
  s.image.assign(3 * s.n, 0);
  s.radius.assign(s.n, 0.5);
  s.mass.assign(s.n, 1.0);
  s.f.assign(3 * s.n, 0.0);
  s.torque.assign(3 * s.n, 0.0);
  return s;
}

//! The test oracle of the pair lists and the packing: pairs i < j, each image of j over
//! the 27 nearest once, closer than r_i + r_j + skin (`inclusive`: or at it), by brute force.
inline size_t count_pairs_brute_force(const System& s, double skin, bool inclusive) {
  size_t count = 0;
  const Cell& c = s.cell;
  for (size_t i = 0; i < s.n; ++i)
    for (size_t j = i + 1; j < s.n; ++j)
      for (int sz = -1; sz <= 1; ++sz) {
        const double cut = s.radius[i] + s.radius[j] + skin;
        const double dz = s.x[3 * i + 2] - s.x[3 * j + 2] - sz * c.L[2];
        if (std::fabs(dz) > cut) continue;  // (only to save time)
        for (int sy = -1; sy <= 1; ++sy) {
          const double dy = s.x[3 * i + 1] - s.x[3 * j + 1] - sy * c.L[1];
          if (std::fabs(dy) > cut) continue;
          for (int sx = -1; sx <= 1; ++sx) {
            const double dx = s.x[3 * i] - s.x[3 * j] - (sx * c.L[0] + sz * c.xz);
            const double r2 = dx * dx + dy * dy + dz * dz;
            count += inclusive ? r2 <= cut * cut : r2 < cut * cut;
          }
        }
      }
  return count;
}

}  // namespace grantraj::gen::fixtures
