// Image flags rebuilt from wrapped positions alone (what MDAnalysis 2.4 hands out of a
// LAMMPS dump): by minimum image between consecutive frames, in the comoving basis of
// the sheared lattice, so that the affine motion of far images and LAMMPS's box flips
// (which change the cell, not the lattice) are followed.
#pragma once
#include <cstdint>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

class ImageRebuilder {
 public:
  //! A grain whose step between frames exceeds this fraction of the cell (in the
  //! comoving basis) is refused: near half a cell minimum image cannot tell which way
  //! it went, so frames that far apart are not trusted at all.
  static constexpr double kMaxStep = 0.25;

  explicit ImageRebuilder(size_t particles) : n_(particles) {}
  //! The next frame: positions [N][3] in `box`; writes image [N][3] such that
  //! x + image . edges continues the previous frame's unwrapped positions (frame 0:
  //! all 0). DataError naming the frame and grain where a step exceeds kMaxStep.
  void add(const Box& box, const double* position, int32_t* image);

 private:
  size_t n_, frames_ = 0;
  Eigen::Matrix3d basis_;   //!< the cell followed without flips
  std::vector<double> s_;   //!< unwrapped fractional coordinates in basis_ [N][3]
};

}  // namespace grantraj
