// How long a run must be for a stated accuracy (docs/physics.md e): the error of a mean
// over independent time blocks falls as 1/sqrt(length), so a result x +- s from a run of
// length S reaches a relative error e at S (s / (e |x|))^2, or an absolute error a at
// S (s / a)^2, with blocks of the same length. The law is checked on the run itself: the
// scatter of the means over n consecutive blocks against n gives the exponent of the
// error's fall, 1/2 where the blocks are independent.
#pragma once
#include <cstddef>
#include <vector>

namespace grantraj::run_length {

//! The accuracies written when none is asked for (relative).
inline const std::vector<double> kDefaultAccuracies = {0.01, 0.02, 0.05, 0.10};

//! The length for relative error `accuracy` (> 0) of x +- s from a run of `length`; +inf
//! where x is 0 and s is not, NaN where s is not finite.
double needed(double length, double x, double s, double accuracy);
//! The same for an absolute error `accuracy` (in x's unit).
double needed_absolute(double length, double s, double accuracy);

//! The exponent a of sigma_n ~ n^-a, sigma_n the standard deviation of the means over n
//! consecutive blocks (n = 1, 2, 4, ... while at least 2 such means remain), fitted in
//! log-log weighted by each sigma_n's degrees of freedom, each log corrected for its bias.
//! NaN with fewer than 4 blocks or a zero scatter. Noisy: from 8 independent blocks its
//! mean is 1/2 but its 2.5 % quantile -0.28, from 16 +0.03 (tests/unit/test_run_length.cpp).
double exponent(const std::vector<double>& block_values);

//! The factor by which `needed` is uncertain from the error bar's own noise with B blocks
//! (the variance from B - 1 degrees of freedom, one sigma): sqrt(2 / (B - 1)).
double needed_relative_uncertainty(size_t blocks);

//! An exponent below this, from at least kExponentBlocks blocks, says the error does not
//! fall with the length (correlated blocks, a drift): the prediction is then too short.
//! Independent blocks raise it in about 2 runs in 100; from fewer blocks the exponent is
//! too noisy to warn on (tests/unit/test_run_length.cpp).
inline constexpr double kExponentWarning = 0.0;
inline constexpr size_t kExponentBlocks = 16;

}  // namespace grantraj::run_length
