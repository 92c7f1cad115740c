// Periodic triclinic cell in the LAMMPS convention: the ROWS of `edges` are the edge
// vectors a = (Lx,0,0), b = (xy,Ly,0), c = (xz,yz,Lz); a general (rotated) cell is
// allowed too. x = origin + s * edges for fractional s (row vector).
#pragma once
#include <Eigen/Dense>
#include <array>

namespace grantraj {

struct Box {
  Eigen::Matrix3d edges = Eigen::Matrix3d::Identity();  //!< rows are a, b, c (length d)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     //!< (xlo, ylo, zlo) (length d)

  //! From LAMMPS cell parameters (xlo..zhi are the cell, not the bounding box).
  static Box from_lammps(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi,
                         double xy = 0, double xz = 0, double yz = 0);
  //! From a text dump's `BOX BOUNDS xy xz yz` lines, which hold the bounding box.
  static Box from_bounding_box(double xlo_bound, double xhi_bound, double ylo_bound,
                               double yhi_bound, double zlo_bound, double zhi_bound, double xy,
                               double xz, double yz);
  //! The bounding box LAMMPS writes for this cell: {xlo_b, xhi_b, ylo_b, yhi_b, zlo_b, zhi_b}.
  std::array<double, 6> bounding_box() const;

  double lx() const { return edges(0, 0); }
  double ly() const { return edges(1, 1); }
  double lz() const { return edges(2, 2); }
  double xy() const { return edges(1, 0); }
  double xz() const { return edges(2, 0); }
  double yz() const { return edges(2, 1); }
  double volume() const { return std::abs(edges.determinant()); }
  //! True when a, b, c have the LAMMPS lower-triangular form (tilts are then meaningful).
  bool is_restricted() const;

  Eigen::Vector3d to_fractional(const Eigen::Vector3d& x) const;
  Eigen::Vector3d from_fractional(const Eigen::Vector3d& s) const;
  //! x + ix a + iy b + iz c, summed in LAMMPS's order (Domain::unmap).
  Eigen::Vector3d unwrap(const Eigen::Vector3d& x, const std::array<int, 3>& image) const;
  //! Wraps x into the cell (fractional [0,1)) and returns the image flags that undo it.
  std::array<int, 3> wrap(Eigen::Vector3d& x) const;
};

}  // namespace grantraj
