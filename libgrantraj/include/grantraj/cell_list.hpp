// Neighbour search in a periodic triclinic cell (any tilt, |xz| > Lx/2 included), linear
// in N. Particles are binned in fractional coordinates; the bin count per axis comes
// from the cell's perpendicular widths w_a = V/|b x c| (not from Lx, Ly, Lz), so a
// bond of length r changes the fractional coordinate s_a by at most r/w_a and a
// sphere of radius R is covered by ceil(R n_a / w_a) bins either side, however
// strongly the cell is tilted. Every periodic image is enumerated explicitly, so in
// a small cell (R above half a width) all images within R are found, each once.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

//! A neighbour j of particle i: the bond r = x_j + shift - x_i to one image of j.
struct Bond {
  Eigen::Vector3d r;               //!< bond vector (length)
  double r2 = 0;                   //!< |r|^2
  uint32_t j = 0;                  //!< neighbour's row
  std::array<int32_t, 3> image{};  //!< which image of j: the shift is image . edges
};

//! The LAMMPS minimum image of a displacement (Domain::minimum_image): shift by c
//! until |dz| <= Lz/2, then by b until |dy| <= Ly/2, then by a until |dx| <= Lx/2,
//! each shift carrying its tilts. This is the shortest image for |d| below half the
//! smallest perpendicular width (box_widths); longer, in a tilted cell it may not be,
//! and CellList then differs (it finds every image). For a cell that is not in the
//! restricted (lower-triangular) form, rounds the fractional components instead.
Eigen::Vector3d minimum_image(const Box& box, Eigen::Vector3d d);

//! Perpendicular widths of the cell (distance between opposite faces) along a*, b*, c*.
std::array<double, 3> box_widths(const Box& box);

class CellList {
 public:
  //! Bins the rows of `positions` ([n][3], wrapped or not: they are wrapped here) so
  //! that a query of radius `bin_radius` visits the 27 neighbouring bins. Positions
  //! are kept, not referenced. Throws DataError for a degenerate cell or positions
  //! that are not finite, std::invalid_argument for bin_radius <= 0.
  CellList(const Box& box, const double* positions, size_t n, double bin_radius);

  size_t size() const { return index_.size(); }
  const std::array<int, 3>& bins() const { return n_; }
  const std::array<double, 3>& widths() const { return width_; }
  //! Bins visited either side per axis for a query of radius R (1 for R = bin radius).
  std::array<int, 3> reach(double radius) const;
  //! The rows in bin order: querying in this order keeps consecutive queries in
  //! neighbouring memory (2x faster for 1e6 particles given in random order).
  const std::vector<uint32_t>& order() const { return index_; }

  //! Appends to `out` every image of every particle within `radius` (|r| < radius)
  //! of particle i, i's own images included (not i itself), in a fixed order.
  //! DataError if the radius spans more than ~1e7 images of the cell.
  void within(size_t i, double radius, std::vector<Bond>& out) const;
  //! The k bonds of particle i with the smallest |r| (ties: by j, then image), sorted.
  //! The radius starts at the bin radius and grows by 1.5 until k are inside, so
  //! images count in a cell holding fewer than k+1 particles. `out` is overwritten.
  void nearest(size_t i, size_t k, std::vector<Bond>& out) const;

 private:
  Eigen::Matrix3d edges_;  // rows a, b, c
  std::array<int, 3> n_{1, 1, 1};
  std::array<double, 3> width_{};
  double bin_radius_ = 0;
  std::vector<uint32_t> start_;             // bin b holds sorted rows [start_[b], start_[b+1])
  std::vector<Eigen::Vector3d> x_;          // wrapped Cartesian positions (origin removed), in bin order
  std::vector<uint32_t> index_;             // original row of each sorted slot
  std::vector<uint32_t> slot_;              // sorted slot of each original row
  std::vector<std::array<int, 3>> bin_of_;  // bin coordinates of each original row
};

}  // namespace grantraj
