// From the MSD tensor to the self-diffusion tensor D_ij = lim <du_i du_j>/(2 tau), with
// error bars by block averaging over independent time blocks (docs/physics.md e): the run is
// cut into B blocks, D is fitted in each, and the error is std(D_b)/sqrt(B). Blocks,
// not a bootstrap over particles: grains in a dense flow move collectively, so
// particles are not independent samples, while blocks much longer than the
// ballistic-to-diffusive crossover are.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <optional>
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

//! The exponent of each diagonal M_ii across the fit window, ln(M(hi)/M(lo)) / ln(hi/lo)
//! (lags in frames); NaN where undefined.
std::array<double, 3> window_exponent(const std::vector<double>& msd6, size_t lo, size_t hi);

//! The fit window's guard rails, warnings through grantraj::warn: an exponent above 1.6
//! along any axis (advective, not diffusive: a mean flow left in the displacements); below
//! 0.85 along an axis that is not periodic (the MSD saturating between walls: D too low);
//! else above kDiffusiveExponent: not yet diffusive.
//! Returns how many it raised.
int check_window(const std::array<double, 3>& exponent, const std::array<bool, 3>& periodic);

struct Fit {
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d D_error = Eigen::Matrix3d::Constant(std::nan(""));
  size_t lag_lo = 0, lag_hi = 0;  //!< fit window in frames (inclusive)
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  //!< descending
  Eigen::Vector3d eigenvalues_error = Eigen::Vector3d::Constant(std::nan(""));
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  //!< columns, matching eigenvalues
  double anisotropy = 0, anisotropy_error = std::nan("");
  size_t blocks = 0;
  std::vector<Eigen::Matrix3d> block_D;  //!< D of each block (the errors' source)
};

//! The frame interval of evenly spaced times (at least 2): (t_last - t_first)/(T - 1).
//! DataError naming the first uneven interval (more than 1e-6 relative off).
double frame_interval(const std::vector<double>& time);

//! The default diffusive window in lag strain: from 1 (the paper's ballistic-to-diffusive
//! crossover) to 2, the window of the campaign (docs/tradeoffs.md). Fixed, so D does not
//! move with the number of blocks.
inline constexpr std::array<double, 2> kDefaultFitStrain{1.0, 2.0};
//! The mean local exponent across the window above which check_window says "not yet
//! diffusive" (still on the ballistic-to-diffusive crossover: D biased high).
inline constexpr double kDiffusiveExponent = 1.25;

//! The diffusive window in lag time: `time` if given; else `strain` over |rate|; else
//! kDefaultFitStrain over |rate|. Without `time` the rate must not be 0
//! (std::invalid_argument).
std::array<double, 2> window_time(const std::optional<std::array<double, 2>>& time,
                                  const std::optional<std::array<double, 2>>& strain, double rate);

//! A window in lag time [lo, hi] as lags in frames, lo rounded up and hi down. DataError
//! when it does not fit in a block (lo < 1, hi <= lo, or hi beyond the block or run);
//! where it starts beyond the run, the message asks whether the frame interval given is
//! the MD time step.
std::array<size_t, 2> window_lags(const std::array<double, 2>& lag_time, double frame_interval,
                                  size_t block_frames, size_t frames);

//! The nine elements of m, row-major (as the outputs store [3][3] tensors).
std::vector<double> row_major(const Eigen::Matrix3d& m);

//! The lag axis of the outputs: per lag m (frames), lag time m dt, lag strain |rate| m dt
//! and the T - m origins averaged over.
struct LagAxis {
  std::vector<double> time, strain;
  std::vector<int64_t> origins;
};
LagAxis lag_axis(const std::vector<size_t>& lags, size_t frames, double frame_interval, double rate);

//! The [T][6] sums at `lags` as symmetric [L][3][3] tensors, row-major.
std::vector<double> tensors_at(const std::vector<double>& msd6, const std::vector<size_t>& lags);

//! Least-squares slope/2 of each component against lag time over lags [lo, hi]; the
//! errors come from the same fit in each block (hi must be < block length).
Fit fit(const msd::Result& r, double frame_interval, size_t lo, size_t hi);

}  // namespace grantraj::diffusion
