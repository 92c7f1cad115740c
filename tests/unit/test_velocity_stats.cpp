// The velocity statistics on samples with known answers: Gaussian and Laplace laws
// (moments, block errors, PDFs, tail slope), hand-computed G2, and degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "grantraj/velocity_stats.hpp"

using namespace grantraj;

namespace {

constexpr size_t kFrames = 100, kPerFrame = 10000;  // n = 1e6 samples per component
constexpr double kN = static_cast<double>(kFrames * kPerFrame);

// kFrames frames of [kPerFrame][3] iid samples.
template <class Draw>
std::vector<std::vector<double>> frames_of(Draw draw, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> f(kFrames, std::vector<double>(3 * kPerFrame));
  for (auto& fr : f)
    for (double& x : fr) x = draw(rng);
  return f;
}

// Laplace law of unit variance: p(x) = exp(-sqrt2 |x|) / sqrt2 (scale b = 1/sqrt2, var 2b^2 = 1),
// so in units of sigma its tail is exponential with rate sqrt2.
double laplace(std::mt19937_64& rng) {
  std::exponential_distribution<double> e(std::sqrt(2.0));
  std::bernoulli_distribution sign(0.5);
  return sign(rng) ? e(rng) : -e(rng);
}
double laplace_cdf(double x) { return x < 0 ? 0.5 * std::exp(std::sqrt(2.0) * x) : 1 - 0.5 * std::exp(-std::sqrt(2.0) * x); }
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

struct Both {
  VelocityMomentsResult m;
  VelocityDistributionResult d;
};
Both run_both(const std::vector<std::vector<double>>& frames, size_t blocks = 10, DistributionOptions opt = {}) {
  VelocityMoments mom(blocks);
  for (const auto& f : frames) mom.add(f);
  Both b{mom.result(), {}};
  VelocityDistribution dist(b.m, opt);
  for (const auto& f : frames) dist.add(f);
  b.d = dist.result();
  return b;
}

double integral(const Histogram& h, int c) {
  double s = 0;
  for (size_t k = 0; k < h.size(); ++k) s += h.density[3 * k + c] * h.width(k);
  return s;
}

// Bins with an expected count E >= min_expected must hold E +- 4 sqrt(E) (Poisson).
// 4 sigma: over the ~100-250 bins checked a fluctuation that large has a chance of
// about 1 %, so a failure means a wrong bin or normalisation, not bad luck.
template <class Cdf>
void expect_poisson_match(const Histogram& h, const Both& b, Cdf cdf, double min_expected, double max_abs_center) {
  int checked = 0;
  for (int c = 0; c < 3; ++c) {
    double n_in = 0;
    for (size_t k = 0; k < h.size(); ++k) n_in += static_cast<double>(h.count[3 * k + c]);
    const double m = b.m.mean[c], s = b.m.sigma()[c];
    for (size_t k = 0; k < h.size(); ++k) {
      if (std::abs(h.center[k]) > max_abs_center) continue;
      // The bins are in units of the sample's sigma about its mean.
      const double e = n_in * (cdf(m + s * h.edges[k + 1]) - cdf(m + s * h.edges[k]));
      if (e < min_expected) continue;
      EXPECT_NEAR(static_cast<double>(h.count[3 * k + c]), e, 4 * std::sqrt(e)) << "component " << c << " bin " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 30);
}

}  // namespace

TEST(VelocityStats, GaussianMomentsAndPdf) {
  const auto frames = frames_of([](std::mt19937_64& r) { return std::normal_distribution<double>(0, 1)(r); }, 42);
  const Both b = run_both(frames);
  EXPECT_EQ(b.m.n_samples, kFrames * kPerFrame);
  EXPECT_EQ(b.m.frames, kFrames);
  const double var_sd = std::sqrt(2 / (kN - 1));  // sampling sd of the unbiased variance, sigma = 1
  const double kurt_sd = std::sqrt(24 / kN);      // asymptotic sd of G2 for a normal law
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(b.m.mean[c], 0, 3 / std::sqrt(kN));
    EXPECT_NEAR(b.m.variance[c], 1, 3 * var_sd);
    EXPECT_NEAR(b.m.excess_kurtosis[c], 0, 3 * kurt_sd);
    // Block errors of iid frames estimate the same sampling sd; with B = 10 the sd of a
    // standard-deviation estimate is ~1/sqrt(2(B-1)) = 24 %, so allow 3 of those.
    EXPECT_NEAR(b.m.variance_error[c] / var_sd, 1, 0.71);
    EXPECT_NEAR(b.m.excess_kurtosis_error[c] / kurt_sd, 1, 0.71);
  }
  EXPECT_DOUBLE_EQ(b.m.temperature, (b.m.variance[0] + b.m.variance[1] + b.m.variance[2]) / 3);
  EXPECT_NEAR(b.m.temperature, 1, 3 * var_sd / std::sqrt(3.0));
  EXPECT_NEAR(b.m.temperature_error / (var_sd / std::sqrt(3.0)), 1, 0.71);

  ASSERT_EQ(b.d.linear.size(), 101u);
  ASSERT_EQ(b.d.log.size(), 101u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(integral(b.d.linear, c), 1, 1e-12);
    EXPECT_NEAR(integral(b.d.log, c), 1, 1e-12);
    EXPECT_EQ(b.d.linear.outside[c], 0u);  // P(|x| > 8) = 1e-15
  }
  expect_poisson_match(b.d.linear, b, normal_cdf, 100, 3.0);
  expect_poisson_match(b.d.log, b, normal_cdf, 100, 8.0);
}

TEST(VelocityStats, LaplaceKurtosisAndTailSlope) {
  const auto frames = frames_of(laplace, 7);
  const Both b = run_both(frames);
  // Asymptotic var of m4/m2^2 for a symmetric law: (mu8 - 4 mu6 mu4 + 4 mu4^3 - mu4^2)/n with
  // the Laplace moments mu_k = k! b^k, b = 1/sqrt2: mu4 = 6, mu6 = 90, mu8 = 2520 -> 1188/n.
  const double kurt_sd = std::sqrt(1188 / kN);
  const double var_sd = std::sqrt((6.0 - 1) / kN);  // (mu4 - sigma^4)/n
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(b.m.variance[c], 1, 3 * var_sd);
    EXPECT_NEAR(b.m.excess_kurtosis[c], 3, 3 * kurt_sd);
    // The excess over u of an exponential tail is exponential with the same rate.
    EXPECT_NEAR(b.d.tail_slope[c], std::sqrt(2.0), 3 * b.d.tail_slope_error[c]);
    // n_tail ~ n exp(-2 sqrt2) = 5.9e4, so SE = sqrt2/sqrt(n_tail) ~ 0.006.
    EXPECT_NEAR(static_cast<double>(b.d.n_tail[c]) / kN, std::exp(-2 * std::sqrt(2.0)), 0.002);
    EXPECT_NEAR(b.d.tail_slope_error[c], b.d.tail_slope[c] / std::sqrt(static_cast<double>(b.d.n_tail[c])), 1e-15);
    EXPECT_NEAR(integral(b.d.linear, c), 1, 1e-12);
    EXPECT_NEAR(integral(b.d.log, c), 1, 1e-12);
    // P(|x| > 8) = exp(-8 sqrt2) = 1.2e-5: a dozen samples lie beyond the range.
    EXPECT_LT(b.d.linear.outside[c], 40u);
  }
  expect_poisson_match(b.d.linear, b, laplace_cdf, 100, 3.0);
  expect_poisson_match(b.d.log, b, laplace_cdf, 100, 8.0);
}

TEST(VelocityStats, TailThresholdOption) {
  const auto frames = frames_of(laplace, 11);
  const Both b = run_both(frames, 10, {51, 10, 3.0});
  EXPECT_EQ(b.d.linear.size(), 51u);
  EXPECT_EQ(b.d.log.size(), 51u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.d.tail_slope[c], std::sqrt(2.0), 3 * b.d.tail_slope_error[c]);
}

TEST(VelocityStats, KurtosisMatchesHandComputedG2) {
  // x = 1 2 3 4 10 over two frames: mean 4, deviations -3 -2 -1 0 6,
  // m2 = 50/5 = 10, m4 = 1394/5 = 278.8, G2 = (24 * 2.788 - 3 * 16)/(3 * 2) = 3.152,
  // variance = 50/4 = 12.5 (scipy.stats.kurtosis(bias=False) and numpy ddof=1 agree).
  // y = 2x + 100 has the same G2 (and variance 50); z = -x too.
  const std::vector<double> xs = {1, 2, 3, 4, 10};
  std::vector<double> f1, f2;
  for (size_t i = 0; i < xs.size(); ++i) {
    auto& f = i < 2 ? f1 : f2;
    f.insert(f.end(), {xs[i], 2 * xs[i] + 100, -xs[i]});
  }
  VelocityMoments m(2);
  m.add(f1);
  m.add(f2);
  const auto r = m.result();
  EXPECT_EQ(r.n_samples, 5u);
  EXPECT_NEAR(r.excess_kurtosis[0], 3.152, 1e-12);
  EXPECT_NEAR(r.excess_kurtosis[1], 3.152, 1e-12);
  EXPECT_NEAR(r.excess_kurtosis[2], 3.152, 1e-12);
  EXPECT_NEAR(r.variance[0], 12.5, 1e-12);
  EXPECT_NEAR(r.variance[1], 50, 1e-12);
  EXPECT_NEAR(r.mean[1], 108, 1e-12);
  EXPECT_NEAR(r.temperature, (12.5 + 50 + 12.5) / 3, 1e-12);
}

TEST(VelocityStats, BlockErrorIsStdOfBlockValuesOverSqrtB) {
  // Block b = one frame of two particles at +-s_b: its unbiased variance is 2 s_b^2.
  const std::vector<double> s = {1, 2, 3, 4, 5};
  VelocityMoments m(5);
  for (double sb : s) m.add(std::vector<double>{sb, sb, sb, -sb, -sb, -sb});
  const auto r = m.result();
  // Block values 2, 8, 18, 32, 50: mean 22, squared deviations 400 196 16 100 784 -> s^2 = 1496/4.
  EXPECT_NEAR(r.variance_error[0], std::sqrt(1496.0 / 4) / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(r.temperature_error, std::sqrt(1496.0 / 4) / std::sqrt(5.0), 1e-12);
  EXPECT_TRUE(std::isnan(r.excess_kurtosis_error[0]));  // blocks of 2 samples have no G2
  // Pooled: 10 samples, m2 = 2*(1+4+9+16+25)/10 = 11, variance = 110/9.
  EXPECT_NEAR(r.variance[0], 110.0 / 9, 1e-12);
}

TEST(VelocityStats, FewerThanFourSamplesGiveNaNKurtosis) {
  VelocityMoments m(2);
  m.add(std::vector<double>{1, 0, 0, 2, 1, 0, 4, 0, 1});
  testing::internal::CaptureStderr();
  const auto r = m.result();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.n_samples, 3u);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(r.excess_kurtosis[c]));
  EXPECT_NEAR(r.variance[0], 7.0 / 3, 1e-12);  // 1 2 4: mean 7/3, sum sq dev 14/3, /2
  EXPECT_NE(err.find("needs at least 4"), std::string::npos) << err;
  EXPECT_NE(err.find("frame(s) for 2 blocks"), std::string::npos) << err;  // 1 frame, 2 blocks
  EXPECT_TRUE(std::isnan(r.variance_error[0]));
}

TEST(VelocityStats, ZeroVarianceIsNaNWithoutCrash) {
  // dv_x is 0.1 everywhere (a value whose running mean is inexact), y and z vary.
  VelocityMoments m(5);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  std::vector<std::vector<double>> frames;
  for (int k = 0; k < 10; ++k) {
    std::vector<double> f;
    for (int i = 0; i < 7; ++i) f.insert(f.end(), {0.1, g(rng), g(rng)});
    m.add(f);
    frames.push_back(f);
  }
  testing::internal::CaptureStderr();
  const auto r = m.result();
  VelocityDistribution d(r);
  for (const auto& f : frames) d.add(f);
  const auto dr = d.result();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.variance[0], 0.0);
  EXPECT_EQ(r.variance_error[0], 0.0);
  EXPECT_TRUE(std::isnan(r.excess_kurtosis[0]));
  EXPECT_TRUE(std::isfinite(r.excess_kurtosis[1]));
  EXPECT_NE(err.find("excess kurtosis of dv_x undefined (NaN): zero variance"), std::string::npos) << err;
  EXPECT_NE(err.find("PDF and tail slope of dv_x undefined"), std::string::npos) << err;
  EXPECT_TRUE(std::isnan(dr.linear.density[0]));
  EXPECT_TRUE(std::isnan(dr.tail_slope[0]));
  EXPECT_NEAR(integral(dr.linear, 1), 1, 1e-12);
}

TEST(VelocityStats, OneParticleFrames) {
  // A single frame of one particle: nothing is defined, nothing crashes.
  {
    VelocityMoments m;
    m.add(std::vector<double>{0.5, -0.25, 1});
    testing::internal::CaptureStderr();
    const auto r = m.result();
    VelocityDistribution d(r);
    d.add(std::vector<double>{0.5, -0.25, 1});
    const auto dr = d.result();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(r.n_samples, 1u);
    EXPECT_DOUBLE_EQ(r.mean[2], 1);
    EXPECT_TRUE(std::isnan(r.variance[0]));
    EXPECT_TRUE(std::isnan(r.temperature));
    EXPECT_TRUE(std::isnan(r.excess_kurtosis[0]));
    EXPECT_TRUE(std::isnan(dr.tail_slope[0]));
    EXPECT_NE(err.find("needs at least 2"), std::string::npos) << err;
  }
  // Many one-particle frames pool into a usable sample; empty frames are harmless.
  VelocityMoments m(5);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  std::vector<double> all;
  for (int k = 0; k < 50; ++k) {
    const std::vector<double> f = {g(rng), g(rng), g(rng)};
    m.add(f);
    all.insert(all.end(), f.begin(), f.end());
  }
  m.add(nullptr, 0);
  const auto r = m.result();
  double mean = 0, ss = 0;
  for (size_t i = 0; i < 50; ++i) mean += all[3 * i] / 50;
  for (size_t i = 0; i < 50; ++i) ss += (all[3 * i] - mean) * (all[3 * i] - mean);
  EXPECT_EQ(r.n_samples, 50u);
  EXPECT_EQ(r.frames, 51u);
  EXPECT_NEAR(r.variance[0], ss / 49, 1e-13);
  EXPECT_TRUE(std::isfinite(r.excess_kurtosis[0]));
  EXPECT_TRUE(std::isfinite(r.variance_error[0]));
  EXPECT_TRUE(std::isfinite(r.excess_kurtosis_error[0]));  // blocks of 10 samples
}

TEST(VelocityStats, BinsAreSymmetricAndHoldTheEdges) {
  VelocityDistribution d({0, 0, 0}, {1, 1, 1}, {5, 2, 1});
  // Samples exactly at -range, 0 and +range (inside), and beyond (outside).
  d.add(std::vector<double>{-2, 0, 0, 2, 0, 0, 2.5, 0, 0, 0, 0, 0});
  const auto r = d.result();
  const auto& lin = r.linear;
  ASSERT_EQ(lin.edges.size(), 6u);
  EXPECT_EQ(lin.edges.front(), -2);
  EXPECT_EQ(lin.edges.back(), 2);
  EXPECT_EQ(lin.center[2], 0.0);
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(lin.edges[k], -lin.edges[5 - k]);
  EXPECT_EQ(lin.count[3 * 0], 1u);
  EXPECT_EQ(lin.count[3 * 2], 1u);
  EXPECT_EQ(lin.count[3 * 4], 1u);
  EXPECT_EQ(lin.outside[0], 1u);
  EXPECT_EQ(lin.count[3 * 2 + 1], 4u);  // y: all zero
  const auto& lg = r.log;
  ASSERT_EQ(lg.size(), 5u);  // middle bin + 2 per side
  EXPECT_DOUBLE_EQ(lg.edges[3], 0.02);  // range/100
  EXPECT_EQ(lg.edges.back(), 2);
  EXPECT_NEAR(lg.edges[4], 0.2, 1e-15);  // geometric: 0.02 * 10
  EXPECT_NEAR(lg.center[4], std::sqrt(0.2 * 2), 1e-15);
  EXPECT_EQ(lg.center[2], 0.0);
  EXPECT_EQ(lg.count[3 * 0], 1u);
  EXPECT_EQ(lg.count[3 * 2], 1u);
  EXPECT_EQ(lg.count[3 * 4], 1u);
  // Tail |x| > 1: 2, 2 and 2.5 -> excesses 1, 1, 1.5.
  EXPECT_EQ(r.n_tail[0], 3u);
  EXPECT_NEAR(r.tail_slope[0], 3 / 3.5, 1e-15);
}

TEST(VelocityStats, ShearScaleAndBadOptions) {
  const auto s = variance_over_shear_scale({4e-6, 1e-6, 2.25e-6}, 1e-3, 1.0);
  EXPECT_NEAR(s[0], 4, 1e-12);
  EXPECT_NEAR(s[2], 2.25, 1e-12);
  testing::internal::CaptureStderr();
  const auto z = variance_over_shear_scale({1, 1, 1}, 0, 1);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("undefined"), std::string::npos);
  EXPECT_TRUE(std::isnan(z[1]));
  EXPECT_THROW(VelocityMoments(1), std::invalid_argument);
  EXPECT_THROW(VelocityDistribution({0, 0, 0}, {1, 1, 1}, {1, 8, 2}), std::invalid_argument);
  EXPECT_THROW(VelocityDistribution({0, 0, 0}, {1, 1, 1}, {11, 0, 2}), std::invalid_argument);
  EXPECT_THROW(VelocityDistribution({0, 0, 0}, {1, 1, 1}, {11, 8, -1}), std::invalid_argument);
}
