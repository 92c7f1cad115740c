#include "grantraj/box.hpp"

#include <algorithm>
#include <cmath>

namespace grantraj {

Box Box::from_lammps(double xlo, double xhi, double ylo, double yhi, double zlo, double zhi,
                     double xy, double xz, double yz) {
  Box b;
  b.edges << xhi - xlo, 0, 0, xy, yhi - ylo, 0, xz, yz, zhi - zlo;
  b.origin << xlo, ylo, zlo;
  return b;
}

// Inverse of Domain::set_global_box; x needs xz (given on the second header line).
Box Box::from_bounding_box(double xlo_b, double xhi_b, double ylo_b, double yhi_b, double zlo_b,
                           double zhi_b, double xy, double xz, double yz) {
  const double xmin = std::min({0.0, xy, xz, xy + xz});
  const double xmax = std::max({0.0, xy, xz, xy + xz});
  return from_lammps(xlo_b - xmin, xhi_b - xmax, ylo_b - std::min(0.0, yz),
                     yhi_b - std::max(0.0, yz), zlo_b, zhi_b, xy, xz, yz);
}

std::array<double, 6> Box::bounding_box() const {
  const double xmin = std::min({0.0, xy(), xz(), xy() + xz()});
  const double xmax = std::max({0.0, xy(), xz(), xy() + xz()});
  return {origin.x() + xmin,           origin.x() + lx() + xmax,
          origin.y() + std::min(0.0, yz()), origin.y() + ly() + std::max(0.0, yz()),
          origin.z(),                  origin.z() + lz()};
}

bool Box::is_restricted() const {
  return edges(0, 1) == 0 && edges(0, 2) == 0 && edges(1, 2) == 0;
}

Eigen::Vector3d Box::to_fractional(const Eigen::Vector3d& x) const {
  // s * E = x - o  =>  E^T s^T = (x - o)^T
  return edges.transpose().partialPivLu().solve(x - origin);
}

Eigen::Vector3d Box::from_fractional(const Eigen::Vector3d& s) const {
  return origin + edges.transpose() * s;
}

Eigen::Vector3d Box::unwrap(const Eigen::Vector3d& x, const std::array<int, 3>& im) const {
  const double ix = im[0], iy = im[1], iz = im[2];
  if (is_restricted()) {
    return {x.x() + ix * lx() + iy * xy() + iz * xz(), x.y() + iy * ly() + iz * yz(),
            x.z() + iz * lz()};
  }
  return x + edges.transpose() * Eigen::Vector3d(ix, iy, iz);
}

std::array<int, 3> Box::wrap(Eigen::Vector3d& x) const {
  const Eigen::Vector3d s = to_fractional(x);
  std::array<int, 3> im{};
  for (int k = 0; k < 3; ++k) im[k] = static_cast<int>(std::floor(s[k]));
  x -= edges.transpose() * Eigen::Vector3d(im[0], im[1], im[2]);
  return im;
}

}  // namespace grantraj
