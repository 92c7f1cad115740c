#include <gtest/gtest.h>

#include "grantraj/box.hpp"

using grantraj::Box;

// Inverting the dump's bounding box must give the cell back for every sign of every tilt.
TEST(Box, BoundingBoxInversionAllTiltSigns) {
  const double t[3] = {-1.7, 0.0, 2.3};
  int cases = 0;
  for (double xy : t)
    for (double xz : t)
      for (double yz : t) {
        const Box b = Box::from_lammps(-3.5, 6.5, 1.0, 9.0, -2.0, 5.0, xy, xz, yz);
        const auto bb = b.bounding_box();
        const Box r = Box::from_bounding_box(bb[0], bb[1], bb[2], bb[3], bb[4], bb[5], xy, xz, yz);
        EXPECT_NEAR((r.edges - b.edges).cwiseAbs().maxCoeff(), 0.0, 1e-14) << xy << " " << xz << " " << yz;
        EXPECT_NEAR((r.origin - b.origin).cwiseAbs().maxCoeff(), 0.0, 1e-14);
        ++cases;
      }
  EXPECT_EQ(cases, 27);
}

TEST(Box, BoundingBoxMatchesLammpsFormula) {
  // xy = -1, xz = 2: xlo_bound = xlo + min(0,-1,2,1) = xlo - 1; xhi_bound = xhi + 2.
  const Box b = Box::from_lammps(0, 10, 0, 8, 0, 6, -1, 2, 0.5);
  const auto bb = b.bounding_box();
  EXPECT_DOUBLE_EQ(bb[0], -1);
  EXPECT_DOUBLE_EQ(bb[1], 12);
  EXPECT_DOUBLE_EQ(bb[2], 0);
  EXPECT_DOUBLE_EQ(bb[3], 8.5);
}

TEST(Box, UnwrapUsesTiltsLikeLammps) {
  const Box b = Box::from_lammps(0, 10, 0, 8, 0, 6, 0.5, 3.0, -1.0);
  const Eigen::Vector3d x(1, 2, 3);
  const Eigen::Vector3d u = b.unwrap(x, {2, -1, 3});
  EXPECT_DOUBLE_EQ(u.x(), 1 + 2 * 10 - 1 * 0.5 + 3 * 3.0);
  EXPECT_DOUBLE_EQ(u.y(), 2 - 1 * 8 + 3 * -1.0);
  EXPECT_DOUBLE_EQ(u.z(), 3 + 3 * 6);
}

TEST(Box, WrapInvertsUnwrapAndHandlesFaces) {
  const Box b = Box::from_lammps(-5, 5, -5, 5, -5, 5, 0, 4.9, 0);
  Eigen::Vector3d x(12.3, -7.1, 15.2);
  const Eigen::Vector3d orig = x;
  const auto im = b.wrap(x);
  const Eigen::Vector3d s = b.to_fractional(x);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(s[k], 0.0);
    EXPECT_LT(s[k], 1.0);
  }
  EXPECT_NEAR((b.unwrap(x, im) - orig).norm(), 0, 1e-13);
  // Exactly on the upper z face: wraps to the lower face with iz = 1 (LAMMPS remap).
  Eigen::Vector3d face(0, 0, 5);
  const auto imf = b.wrap(face);
  EXPECT_EQ(imf[2], 1);
  EXPECT_DOUBLE_EQ(face.z(), -5);
  EXPECT_DOUBLE_EQ(face.x(), -4.9);
}

TEST(Box, VolumeIgnoresTilt) {
  const Box b = Box::from_lammps(0, 10, 0, 8, 0, 6, 0.5, 3.0, -1.0);
  EXPECT_NEAR(b.volume(), 480.0, 1e-12);
}
