// Statistical inefficiency and equilibration detection on series with known answers:
// AR(1) processes (g = (1 + phi)/(1 - phi)), an exponential transient of known length on
// stationary noise, constant series, and the running sums against the direct definition.
// (pymbar itself is the oracle in tests/python/test_equilibration.py.)
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "grantraj/equilibration.hpp"
#include "grantraj/error.hpp"

using namespace grantraj;

namespace {

//! x_{n+1} = phi x_n + e_n, e ~ N(0, 1), started in the stationary law N(0, 1/(1 - phi^2)).
std::vector<double> ar1(size_t n, double phi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> x(n);
  x[0] = e(rng) / std::sqrt(1 - phi * phi);
  for (size_t i = 1; i < n; ++i) x[i] = phi * x[i - 1] + e(rng);
  return x;
}

//! AR(1) noise (phi = 0.5, sigma = 1/sqrt(0.75)) plus amplitude * sigma * exp(-n / tau).
std::vector<double> with_transient(size_t n, double amplitude, double tau, unsigned seed) {
  auto x = ar1(n, 0.5, seed);
  const double sigma = 1 / std::sqrt(0.75);
  for (size_t i = 0; i < n; ++i) x[i] += 3.0 + amplitude * sigma * std::exp(-static_cast<double>(i) / tau);
  return x;
}

// What the estimator converges to for C(t) = phi^t: every lag gives (1 + phi)/(1 - phi);
// the fast lags 1, 2, 4, 7, ... weight C(t) by the step to the next lag (a left-end
// rectangle rule over a decaying C), which overestimates: 3.44 instead of 3 at phi = 0.5.
double expected_g(double phi, bool fast) {
  if (!fast) return (1 + phi) / (1 - phi);
  double g = 1;
  for (size_t t = 1, step = 1; t < 2000; t += step, ++step) g += 2 * std::pow(phi, static_cast<double>(t)) * static_cast<double>(step);
  return g;
}

// The estimator sums C(t) up to its first negative value, at a lag M where C has fallen
// to the noise 1/sqrt(N): Sokal's variance of a window-M estimate, var(g)/g^2 ~ 2(2M+1)/N,
// gives the tolerance; the truncation bias (the tail beyond M, ~2 phi^M/(1 - phi) for
// every lag, a few times that for the fast ones) is below a quarter of it.
double relative_sigma(size_t n, double phi) {
  const double m = std::log(std::sqrt(static_cast<double>(n))) / -std::log(phi);
  return std::sqrt(2 * (2 * m + 1) / static_cast<double>(n));
}

TEST(StatisticalInefficiency, Ar1MatchesOnePlusPhiOverOneMinusPhi) {
  for (double phi : {0.5, 0.8}) {
    const size_t n = 400000;
    const auto x = ar1(n, phi, 11);
    const double tol = 4 * relative_sigma(n, phi);
    const double g = statistical_inefficiency(x), gf = statistical_inefficiency(x, {true, 3});
    EXPECT_NEAR(g / expected_g(phi, false), 1, tol) << "phi " << phi << " g " << g << " tolerance " << tol;
    EXPECT_NEAR(gf / expected_g(phi, true), 1, tol) << "phi " << phi << " fast g " << gf << " of " << expected_g(phi, true);
  }
}

TEST(StatisticalInefficiency, WhiteNoiseIsOne) {
  // phi = 0: C(t) ~ N(0, 1/N) from lag 1, so g = 1 + O(mintime * 2/sqrt(N)).
  const auto x = ar1(100000, 0.0, 5);
  EXPECT_NEAR(statistical_inefficiency(x), 1, 8 * 2 / std::sqrt(1e5));
}

TEST(StatisticalInefficiency, ConstantAndBadSeries) {
  EXPECT_EQ(statistical_inefficiency(std::vector<double>(50, 0.1)), 1);
  EXPECT_THROW(statistical_inefficiency({1.0}), DataError);
  std::vector<double> x = ar1(20, 0.5, 1);
  x[7] = std::nan("");
  try {
    statistical_inefficiency(x);
    FAIL() << "a NaN was accepted";
  } catch (const DataError& e) {
    EXPECT_EQ(e.where(), "index 7");
  }
}

TEST(DetectEquilibration, StationaryAr1KeepsAlmostEverything) {
  // No transient: N_eff = (T - t0)/g is largest near t0 = 0 (fluctuations of g move it a
  // little), and g is the fast estimator's AR(1) value within the tolerance above.
  const size_t n = 20000;
  const auto x = ar1(n, 0.5, 3);
  const Equilibration e = detect_equilibration(x);
  EXPECT_LT(e.t0, n / 10);
  EXPECT_NEAR(e.g / expected_g(0.5, true), 1, 4 * relative_sigma(n - e.t0, 0.5));
  EXPECT_DOUBLE_EQ(e.n_eff, static_cast<double>(n - e.t0) / e.g);
}

TEST(DetectEquilibration, ExponentialTransientIsCut) {
  // A transient of 20 sigma decaying over tau = 50 frames, on T = 20000 frames of AR(1)
  // noise: it falls to the noise (sigma) at tau ln 20 = 3 tau. Before 2 tau what is left
  // (> 2.7 sigma, correlated over tau) inflates g, so t0 >= 2 tau; the maximum of N_eff
  // then lies just past 3 tau, unless a dip of g(t0) from the noise moves it later (over
  // 200 seeds: t0 in [2 tau, 6 tau] for 182, the others at 6.5..47 tau, never below 2 tau).
  // These three seeds are of the 182.
  const double tau = 50;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto x = with_transient(20000, 20, tau, seed);
    const Equilibration e = detect_equilibration(x);
    EXPECT_GE(static_cast<double>(e.t0), 2 * tau) << "seed " << seed;
    EXPECT_LE(static_cast<double>(e.t0), 6 * tau) << "seed " << seed;
    EXPECT_NEAR(e.g / expected_g(0.5, true), 1, 4 * relative_sigma(20000 - e.t0, 0.5)) << "seed " << seed;
  }
}

// The running sums choose the origin the direct definition chooses, for every option.
TEST(DetectEquilibration, RunningSumsAgreeWithTheDefinition) {
  const auto x = with_transient(700, 10, 30, 9);
  for (const EquilibrationOptions opt : {EquilibrationOptions{true, 1, 3}, EquilibrationOptions{false, 1, 3},
                                         EquilibrationOptions{true, 7, 3}, EquilibrationOptions{false, 3, 10}}) {
    size_t best_t0 = 0;
    float best = -1;
    for (size_t t0 = 0; t0 + 1 < x.size(); t0 += opt.nskip) {
      const double g =
          statistical_inefficiency(std::vector<double>(x.begin() + static_cast<std::ptrdiff_t>(t0), x.end()),
                                   {opt.fast, opt.mintime});
      const auto n = static_cast<float>(static_cast<double>(x.size() - t0 + 1) / static_cast<double>(static_cast<float>(g)));
      if (n > best) {
        best = n;
        best_t0 = t0;
      }
    }
    const Equilibration e = detect_equilibration(x, opt);
    const std::vector<double> tail(x.begin() + static_cast<std::ptrdiff_t>(best_t0), x.end());
    EXPECT_EQ(e.t0, best_t0) << "fast " << opt.fast << " nskip " << opt.nskip;
    EXPECT_NEAR(e.g, statistical_inefficiency(tail, {opt.fast, opt.mintime}), 1e-13 * e.g);
  }
}

TEST(DetectEquilibration, ConstantSeriesAndConstantTail) {
  const Equilibration c = detect_equilibration(std::vector<double>(100, 0.1));
  EXPECT_EQ(c.t0, 0u);
  EXPECT_EQ(c.g, 1);
  EXPECT_EQ(c.n_eff, 1);
  // Noise, then 50 equal values: those origins count as one sample, so t0 is in the noise.
  auto x = ar1(300, 0.5, 4);
  x.insert(x.end(), 50, 2.0);
  const Equilibration e = detect_equilibration(x);
  EXPECT_LT(e.t0, 300u);
  EXPECT_GT(e.n_eff, 10);
}

TEST(DetectEquilibration, BadInput) {
  EXPECT_THROW(detect_equilibration({1.0}), DataError);
  EXPECT_THROW(detect_equilibration({}), DataError);
  EXPECT_THROW(detect_equilibration({1.0, std::numeric_limits<double>::infinity(), 2.0}), DataError);
  EXPECT_THROW(detect_equilibration({1.0, 2.0, 3.0}, {true, 0, 3}), std::invalid_argument);
  // Two values: the only origin is 0, g = 1 (no lag fits), N_eff = 2.
  const Equilibration two = detect_equilibration({1.0, 2.0});
  EXPECT_EQ(two.t0, 0u);
  EXPECT_EQ(two.g, 1);
  EXPECT_EQ(two.n_eff, 2);
}

}  // namespace
