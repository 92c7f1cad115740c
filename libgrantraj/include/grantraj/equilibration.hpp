// Where a per-frame series becomes steady, decided by the data (docs/physics.md m):
// Chodera's rule (J. Chem. Theory Comput. 12, 1799 (2016)) with the conventions of
// pymbar 3.1's timeseries.statisticalInefficiency and detectEquilibration, which the
// tests use as the oracle (tests/python/test_equilibration.py).
#pragma once
#include <cstddef>
#include <vector>

namespace grantraj {

struct InefficiencyOptions {
  //! Lags 1, 2, 4, 7, 11, ... (step growing by one), each weighted by its step, instead
  //! of every lag (pymbar's `fast`).
  bool fast = false;
  //! The sum stops at the first lag t > mintime with C(t) <= 0 (pymbar's `mintime`).
  size_t mintime = 3;
};

//! g = 1 + 2 sum_t C(t) (1 - t/N) (times the lag step when fast), C the normalised
//! autocovariance (mean and variance of the whole series, 1/(N - t) per lag), summed up
//! to the first lag t > mintime where C(t) <= 0; at least 1. A constant series gives 1
//! (pymbar raises instead). DataError for fewer than 2 values or a non-finite one
//! (`where` names its index).
double statistical_inefficiency(const std::vector<double>& series, const InefficiencyOptions& opt = {});

struct EquilibrationOptions {
  bool fast = true;   //!< g(t0) with InefficiencyOptions::fast (pymbar's default here)
  size_t nskip = 1;   //!< try only origins t0 = 0, nskip, 2 nskip, ... (>= 1)
  size_t mintime = 3;
};

struct Equilibration {
  size_t t0 = 0;     //!< the first steady frame (index into the series)
  double g = 1;      //!< statistical inefficiency of series[t0:]
  double n_eff = 1;  //!< (T - t0) / g: effectively independent samples in series[t0:]
};

//! For each origin t0 < T - 1: g(t0) = statistical inefficiency of series[t0:]; t0 is
//! the origin maximising pymbar's N_eff = (T - t0 + 1)/g(t0), compared in single precision
//! with the first maximum winning (pymbar 3.1's count and storage, so that t0 is its t0).
//! A series[t0:] with every value equal counts as one sample, g = T - t0 + 1 (pymbar's);
//! a constant series gives {0, 1, 1}. Cost O(T K) for K lags (K <= sqrt(2 T) when fast).
//! DataError for fewer than 2 values or a non-finite one; std::invalid_argument for
//! nskip == 0.
Equilibration detect_equilibration(const std::vector<double>& series, const EquilibrationOptions& opt = {});

}  // namespace grantraj
