// Small generator states for the unit tests.
#pragma once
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

}  // namespace grantraj::gen::fixtures
