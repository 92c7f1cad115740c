// From the MSD tensor to the self-diffusion tensor D_ij = lim <du_i du_j>/(2 tau), with
// error bars by block averaging over independent time blocks (docs/physics.md e): the run is
// cut into B blocks, D is fitted in each, and the error is std(D_b)/sqrt(B). Blocks,
// not a bootstrap over particles: grains in a dense flow move collectively, so
// particles are not independent samples, while blocks much longer than the
// ballistic-to-diffusive crossover are.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "grantraj/msd.hpp"

namespace grantraj::diffusion {

//! sqrt(((D1-D2)^2 + (D2-D3)^2 + (D3-D1)^2) / (2 (D1^2+D2^2+D3^2))); 0 for a zero tensor.
//! (The paper's printed form has a typo, D2^3: docs/physics.md k.)
double anisotropy(const Eigen::Vector3d& eigenvalues);

//! Symmetric tensor from the six components (order msd::kPairs).
Eigen::Matrix3d tensor(const double* six);

//! Lags 0..T-1 (count == 0), or about `count` log-spaced distinct lags from 1 to T-1.
std::vector<size_t> lags(size_t frames, size_t count);

//! Local exponent d ln M / d ln m of the diagonal components at each lag, from lags
//! m/1.2 and 1.2 m (central difference in log space); NaN where undefined.
std::vector<double> alpha(const std::vector<double>& msd6, size_t frames, const std::vector<size_t>& at);

struct Fit {
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d D_error = Eigen::Matrix3d::Constant(std::nan(""));
  size_t lag_lo = 0, lag_hi = 0;  //!< fit window in frames (inclusive)
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  //!< descending
  Eigen::Vector3d eigenvalues_error = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  //!< columns, matching eigenvalues
  double anisotropy = 0, anisotropy_error = std::nan("");
  size_t blocks = 0;
};

//! Least-squares slope/2 of each component against lag time over lags [lo, hi]; the
//! errors come from the same fit in each block (hi must be < block length).
Fit fit(const msd::Result& r, double frame_interval, size_t lo, size_t hi);

}  // namespace grantraj::diffusion
