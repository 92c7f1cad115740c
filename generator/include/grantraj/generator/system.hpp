// The generator's state: grains (structure of arrays, row i = id i+1), the sheared
// triclinic cell in LAMMPS's convention, and the clock. Everything a checkpoint holds
// except the contact history, which lives with the neighbour list (contacts.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grantraj::gen {

//! Cell a = (Lx,0,0), b = (0,Ly,0), c = (xz,0,Lz) with origin lo; only xz tilts.
struct Cell {
  double lo[3] = {0, 0, 0};
  double L[3] = {10, 10, 10};
  double xz = 0;             //!< current tilt (length), |xz| <= Lx/2 except just before a flip
  double tilt_rate = 0;      //!< d(xz)/dt = shear_rate * Lz (LAMMPS h_rate[4])
  double volume() const { return L[0] * L[1] * L[2]; }
};

struct System {
  size_t n = 0;
  std::vector<double> x, v, omega;  //!< [N][3]: position (wrapped at rebuilds), velocity, angular velocity
  std::vector<double> f, torque;    //!< [N][3]: from the last force evaluation
  std::vector<int32_t> image;       //!< [N][3]: periodic images (LAMMPS flags)
  std::vector<double> radius, mass;  //!< [N]
  Cell cell;
  int64_t step = 0;
  double time = 0;
  double offset = 0;   //!< cumulative tilt, unwrapped across flips (length)
  int64_t flips = 0;   //!< number of flips so far
};

}  // namespace grantraj::gen
