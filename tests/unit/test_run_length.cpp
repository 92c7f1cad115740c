// The run length predicted for a stated accuracy (grantraj/run_length.hpp): the law's
// arithmetic, the measured exponent of the error's fall on independent and on correlated
// blocks, and on Brownian walks with a known D: the length predicted from short runs gives,
// run at that length, a seed-to-seed spread of D equal to the accuracy asked for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "grantraj/diffusion.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/run_length.hpp"
#include "grantraj/msd.hpp"
#include "grantraj/run_length.hpp"

using namespace grantraj;

TEST(RunLength, TheLaw) {
  // 6 % from strain 10: 2 % needs (6/2)^2 = 9 times the length.
  EXPECT_DOUBLE_EQ(run_length::needed(10, 1.0, 0.06, 0.02), 90);
  EXPECT_DOUBLE_EQ(run_length::needed(10, -2.0, 0.12, 0.02), 90);  // |x|
  EXPECT_DOUBLE_EQ(run_length::needed_absolute(10, 0.5, 1.0), 2.5);
  EXPECT_TRUE(std::isinf(run_length::needed(10, 0.0, 0.1, 0.02)));
  EXPECT_TRUE(std::isnan(run_length::needed(10, 1.0, std::nan(""), 0.02)));
  EXPECT_NEAR(run_length::needed_relative_uncertainty(8), std::sqrt(2.0 / 7), 1e-15);
  EXPECT_EQ(io::parse_accuracies({"2%", "0.05"}), (std::vector<double>{0.02, 0.05}));
  EXPECT_EQ(io::parse_accuracies({}), run_length::kDefaultAccuracies);
  for (const char* bad : {"2", "0%", "x%", "2%%", "", "150%"})
    EXPECT_THROW(io::parse_accuracies({bad}), UsageError) << bad;
}

TEST(RunLength, ExponentOfIndependentAndCorrelatedBlocks) {
  // Independent blocks: sigma_n ~ n^-1/2. From 8 blocks the exponent is noisy (levels of
  // 8, 4 and 2 means) but unbiased: its mean over 4000 runs is 1/2 within 0.03 (its
  // standard error is 0.01). From 16 blocks it falls below the warning threshold in few
  // runs; a random walk of block values (fully correlated, the error does not fall)
  // falls below it in most (the fractions are printed).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const int runs = 4000;
  double sum = 0;
  int low = 0, walk_low = 0;
  for (int r = 0; r < runs; ++r) {
    std::vector<double> v8(8), v(16), w(16);
    double acc = 0;
    for (double& x : v8) x = g(rng);
    for (size_t k = 0; k < 16; ++k) {
      v[k] = g(rng);
      w[k] = (acc += g(rng));
    }
    sum += run_length::exponent(v8);
    low += run_length::exponent(v) < run_length::kExponentWarning;
    walk_low += run_length::exponent(w) < run_length::kExponentWarning;
  }
  std::printf("exponent: mean %.3f (8 blocks); below %g from 16: independent %.3f, random walk %.3f\n",
              sum / runs, run_length::kExponentWarning, static_cast<double>(low) / runs,
              static_cast<double>(walk_low) / runs);
  EXPECT_NEAR(sum / runs, 0.5, 0.03);
  EXPECT_LT(static_cast<double>(low) / runs, 0.04);
  EXPECT_GT(static_cast<double>(walk_low) / runs, 0.4);
  EXPECT_TRUE(std::isnan(run_length::exponent({1.0, 2.0, 3.0})));
}

namespace {

// Isotropic Brownian walks of n grains over t frames (dt = 1), D = 0.01: the MSD and
// the fit over lags 1 .. 25 in blocks of 50 frames.
diffusion::Fit brownian_fit(size_t n, size_t t, unsigned seed) {
  const double D = 0.01;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, std::sqrt(2 * D));
  std::vector<double> x(t * n * 3);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      double acc = 0;
      for (size_t k = 0; k < t; ++k) x[(k * n + i) * 3 + c] = (acc += g(rng));
    }
  auto read = [&](size_t p0, size_t p1, double* out) {
    for (size_t k = 0; k < t; ++k)
      for (size_t i = p0; i < p1; ++i)
        for (int c = 0; c < 3; ++c) out[(k * (p1 - p0) + (i - p0)) * 3 + c] = x[(k * n + i) * 3 + c];
  };
  msd::Options opt;
  opt.blocks = t / 50;
  const msd::Result r = msd::compute(t, n, read, opt);
  return diffusion::fit(r, 1.0, 1, 25);
}

}  // namespace

TEST(RunLength, PredictedLengthReachesTheAccuracyOnBrownianWalks) {
  // Short runs (400 frames, 8 blocks) predict the length for a third of their relative
  // error on D_xx (about 9 times longer); runs of that length from other seeds scatter
  // about the known D = 0.01 by the accuracy asked for. Tolerance 1.5: the rms over 16
  // seeds is uncertain by about 18 %, the predicted length (mean of 8) by about 19 %, so
  // 10 % in the spread.
  const size_t n = 40, t0 = 400;
  double rel = 0;
  for (unsigned s = 0; s < 8; ++s) {
    const diffusion::Fit f = brownian_fit(n, t0, 100 + s);
    rel += f.D_error(0, 0) / f.D(0, 0) / 8;
  }
  const double accuracy = rel / 3;
  double need = 0;
  for (unsigned s = 0; s < 8; ++s) {
    const diffusion::Fit f = brownian_fit(n, t0, 100 + s);
    need += run_length::needed(static_cast<double>(t0), f.D(0, 0), f.D_error(0, 0), accuracy) / 8;
  }
  const size_t t = static_cast<size_t>(std::llround(need / 50)) * 50;  // whole blocks
  ASSERT_GT(t, 4 * t0);
  double ss = 0;
  const int seeds = 16;
  for (int s = 0; s < seeds; ++s) {
    const diffusion::Fit f = brownian_fit(n, t, 500 + s);
    ss += std::pow(f.D(0, 0) / 0.01 - 1, 2);
  }
  const double spread = std::sqrt(ss / seeds);
  std::printf("accuracy %.4f asked, %zu frames predicted (short runs %zu): seed spread %.4f\n", accuracy, t, t0,
              spread);
  EXPECT_GT(spread / accuracy, 1 / 1.5) << "spread " << spread << " accuracy " << accuracy << " frames " << t;
  EXPECT_LT(spread / accuracy, 1.5) << "spread " << spread << " accuracy " << accuracy << " frames " << t;
}
