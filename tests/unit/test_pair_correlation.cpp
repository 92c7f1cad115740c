// The pair velocity correlation against answers known without it: an O(N^2) loop over
// minimum images in a tilted cell (the pair search and the sums), a plane wave
// (f = sin(kr)/(kr) and its longitudinal and transverse forms), uncorrelated hard
// spheres (f = 0 within its noise, L = the bridge over the contact gap only), threads,
// blocks and bad input.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "grantraj/cell_list.hpp"
#include "grantraj/error.hpp"
#include "grantraj/pair_correlation.hpp"

using namespace grantraj;

namespace {

constexpr double kPi = std::numbers::pi;

// Tilts near LAMMPS's limits (|xy| < Lx/2, |yz| < Ly/2), a negative one, and an origin off 0.
Box tilted_box() { return Box::from_lammps(0.5, 10.5, -1, 10, 2, 14, 4.0, -3.5, 4.5); }

double min_width(const Box& b) {
  const auto w = box_widths(b);
  return std::min({w[0], w[1], w[2]});
}

// n grains uniform in the cell, given at fractional coordinates in [-0.5, 1.5) so that
// the estimator must wrap them.
std::vector<double> random_positions(const Box& b, size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  std::vector<double> x(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = b.from_fractional(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    for (int a = 0; a < 3; ++a) x[3 * i + a] = p[a];
  }
  return x;
}

// iid Gaussian components, standard deviation 1.7 about `mean`.
std::vector<double> gaussian_velocities(size_t n, std::mt19937_64& rng, double mean = 0) {
  std::normal_distribution<double> g(mean, 1.7);
  std::vector<double> v(3 * n);
  for (double& x : v) x = g(rng);
  return v;
}

// ---- the reference: every ordered pair, its minimum image by brute force ----

struct Reference {
  std::vector<double> count, total, longitudinal, scale;  // scale: sum of |terms|
};

// The shortest of the 5^3 images around the rounded fractional difference (these
// tilts need no more), found without CellList or minimum_image.
Eigen::Vector3d shortest_image(const Eigen::Matrix3d& et, const Eigen::Matrix3d& inv,
                               const Eigen::Vector3d& d) {
  Eigen::Vector3d s = inv * d;
  for (int a = 0; a < 3; ++a) s[a] -= std::round(s[a]);
  Eigen::Vector3d best = et * s;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const Eigen::Vector3d c = et * (s + Eigen::Vector3d(i, j, k));
        if (c.squaredNorm() < best.squaredNorm()) best = c;
      }
  return best;
}

Reference brute_force(const Box& b, const std::vector<double>& x, const std::vector<double>& dv, double dr,
                      size_t bins) {
  const Eigen::Matrix3d et = b.edges.transpose(), inv = et.inverse();
  Reference ref{std::vector<double>(bins), std::vector<double>(bins), std::vector<double>(bins),
                std::vector<double>(bins)};
  const size_t n = x.size() / 3;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const Eigen::Vector3d d(x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]);
      const Eigen::Vector3d r = shortest_image(et, inv, d);
      const double len = r.norm();
      if (len >= static_cast<double>(bins) * dr) continue;
      const size_t k = static_cast<size_t>(len / dr);
      const Eigen::Vector3d vi(dv[3 * i], dv[3 * i + 1], dv[3 * i + 2]),
          vj(dv[3 * j], dv[3 * j + 1], dv[3 * j + 2]);
      const double t = vi.dot(vj), l = vi.dot(r) * vj.dot(r) / r.squaredNorm();
      ref.count[k] += 1;
      ref.total[k] += t;
      ref.longitudinal[k] += l;
      ref.scale[k] += std::abs(t) + std::abs(l);
    }
  return ref;
}

// Largest |a - b| / scale over the bins (0 where both are 0).
double max_relative(const std::vector<double>& a, const std::vector<double>& b,
                    const std::vector<double>& scale) {
  double m = 0;
  for (size_t k = 0; k < a.size(); ++k)
    if (scale[k] > 0) m = std::max(m, std::abs(a[k] - b[k]) / scale[k]);
  return m;
}

void expect_matches_brute_force(double r_max) {
  const Box b = tilted_box();
  std::mt19937_64 rng(7);
  PairCorrelationOptions opt{0.1, r_max, 10};
  PairCorrelationEstimator est(opt, 2);
  Reference sum;
  for (int frame = 0; frame < 2; ++frame) {
    const auto x = random_positions(b, 900, rng);
    const auto dv = gaussian_velocities(900, rng, 0.3);  // a mean too: dv need not average to 0
    est.add(b, x.data(), dv.data(), 900);
    const Reference ref = brute_force(b, x, dv, opt.dr, est.bins());
    if (sum.count.empty())
      sum = ref;
    else
      for (size_t k = 0; k < est.bins(); ++k) {
        sum.count[k] += ref.count[k];
        sum.total[k] += ref.total[k];
        sum.longitudinal[k] += ref.longitudinal[k];
        sum.scale[k] += ref.scale[k];
      }
  }
  const auto got = est.totals();
  ASSERT_EQ(got.count.size(), sum.count.size());
  EXPECT_EQ(got.count, sum.count);  // integers: exactly
  const double dt = max_relative(got.total, sum.total, sum.scale);
  const double dl = max_relative(got.longitudinal, sum.longitudinal, sum.scale);
  EXPECT_LT(dt, 1e-12);
  EXPECT_LT(dl, 1e-12);
  double pairs = 0;
  for (double c : sum.count) pairs += c;
  EXPECT_GT(pairs, 1e5);
  std::printf(
      "  r_max %.3f (half width %.3f): %.0f ordered pairs, max relative difference total %.2g, "
      "longitudinal %.2g\n",
      r_max, 0.5 * min_width(b), pairs, dt, dl);
}

// ---- spherical Bessel forms of a plane wave ----

// j0(x) and j1(x)/x, by series near 0 where the closed forms cancel.
double sph_j0(double x) { return std::abs(x) < 1e-3 ? 1 - x * x / 6 : std::sin(x) / x; }
double j1_over_x(double x) {
  return std::abs(x) < 1e-2 ? 1.0 / 3 - x * x / 30 : (std::sin(x) / x - std::cos(x)) / (x * x);
}

// The mean of g(k r) over a bin [lo, hi) weighted by r^2 (uniform pairs), Simpson's rule.
template <class G>
double bin_mean(G g, double k, double lo, double hi) {
  const int m = 64;
  double num = 0, den = 0;
  for (int i = 0; i <= m; ++i) {
    const double r = lo + (hi - lo) * i / m;
    const double w = (i == 0 || i == m ? 1 : (i % 2 ? 4 : 2)) * r * r;
    num += w * g(k * r);
    den += w;
  }
  return num / den;
}

}  // namespace

// The pair search and the per-bin sums against the O(N^2) loop, in a tilted cell: once
// below half the smallest width (one image per pair) and once above (several images
// within r_max: only the shortest counts).
TEST(PairCorrelation, MatchesBruteForceMinimumImages) {
  const double w = min_width(tilted_box());
  expect_matches_brute_force(0.49 * w);
  expect_matches_brute_force(0.75 * w);
}

// dv = A cos(k.x + phi) e with k a reciprocal-lattice vector of the tilted cell (so the
// field is periodic). Over uniform random grains, <dv_i . dv_j> at separation r is
// (A^2/2) cos(k.r), whose mean over directions is (A^2/2) j0(kr): f = j0(kr). With
// e || k, (e.r^)^2 = mu^2 gives f_L = 3 (j0 - 2 j1/x), f_T = 3 j1/x (x = kr); with
// e _|_ k, f_L = 3 j1/x and f_T = (3 j0 - 3 j1/x)/2.
// Noise (per frame, fresh grains): a pair's term has variance <= 1 in units of f, and
// the pairs sharing a grain share its amplitude, which adds 2 f^2/N (N grains); so
// sigma^2 <= (1/P + 2/N)/F, P unordered pairs in the bin per frame. Tolerance 5 sigma.
TEST(PairCorrelation, PlaneWaveGivesSphericalBesselForms) {
  const Box b = tilted_box();
  const Eigen::Matrix3d recip = 2 * kPi * b.edges.inverse();  // columns: reciprocal vectors
  const Eigen::Vector3d k = recip.col(0) + recip.col(1) - recip.col(2);
  const double kk = k.norm();
  const size_t n = 3000, frames = 6;
  const double dr = 0.1, r_max = 0.49 * min_width(b);
  for (const bool parallel : {true, false}) {
    Eigen::Vector3d e = k / kk;
    if (!parallel) e = k.cross(Eigen::Vector3d(1, 0, 0)).normalized();
    PairCorrelationEstimator est({dr, r_max, 3}, frames);
    std::mt19937_64 rng(parallel ? 11 : 12);
    std::uniform_real_distribution<double> phase(0, 2 * kPi);
    for (size_t f = 0; f < frames; ++f) {
      const auto x = random_positions(b, n, rng);
      const double phi = phase(rng);
      std::vector<double> dv(3 * n);
      for (size_t i = 0; i < n; ++i) {
        const double c = 2.5 * std::cos(k.dot(Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2])) + phi);
        for (int a = 0; a < 3; ++a) dv[3 * i + a] = c * e[a];
      }
      est.add(b, x.data(), dv.data(), n);
    }
    const auto res = est.result();
    EXPECT_NEAR(res.variance, 2.5 * 2.5 / 2, 0.05 * 2.5 * 2.5 / 2);
    const auto fl = [&](double x) {
      return parallel ? 3 * (sph_j0(x) - 2 * j1_over_x(x)) : 3 * j1_over_x(x);
    };
    const auto ft = [&](double x) { return parallel ? 3 * j1_over_x(x) : 1.5 * (sph_j0(x) - j1_over_x(x)); };
    double worst = 0, deviation = 0;
    for (size_t j = 0; j < res.r.size(); ++j) {
      const double pairs = res.pairs[j] / 2;  // unordered, per frame
      if (pairs < 20) continue;
      const double lo = static_cast<double>(j) * dr, hi = lo + dr;
      const double sigma =
          std::sqrt((1 / pairs + 2.0 / static_cast<double>(n)) / static_cast<double>(frames));
      const double want[3] = {bin_mean(sph_j0, kk, lo, hi), bin_mean(fl, kk, lo, hi),
                              bin_mean(ft, kk, lo, hi)};
      const double got[3] = {res.f[j], res.f_longitudinal[j], res.f_transverse[j]};
      for (int q = 0; q < 3; ++q) {
        EXPECT_NEAR(got[q], want[q], 5 * sigma) << "part " << q << " at r = " << res.r[j];
        worst = std::max(worst, std::abs(got[q] - want[q]) / sigma);
        deviation = std::max(deviation, std::abs(got[q] - want[q]));
      }
      EXPECT_NEAR((res.f_longitudinal[j] + 2 * res.f_transverse[j]) / 3, res.f[j], 1e-12);
    }
    std::printf("  e %s k, |k| = %.3f, kr up to %.2f: largest |f - j-form| %.3g, %.2f sigma\n",
                parallel ? "||" : "_|_", kk, kk * r_max, deviation, worst);
    EXPECT_GT(kk * r_max, kPi);  // the curves cross zero inside r_max
  }
}

// Hard spheres (d = 1, random sequential addition to volume fraction 0.3) with iid
// Gaussian dv: f = 0 with variance 2/(3 P), P the ordered pairs in the bin over all
// frames; the bins below contact are empty; L is the bridge from (0, 1) to the first
// populated bin centre r1 (f ~ 0 there), about r1/2.
TEST(PairCorrelation, UncorrelatedGrainsGiveOnlyTheBridge) {
  const size_t n = 1000, frames = 8;
  const double side = std::cbrt(static_cast<double>(n) * kPi / 6 / 0.3);
  const Box b = Box::from_lammps(0, side, 0, side, 0, side);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, side);
  PairCorrelationEstimator est({0.05, 5, 8}, frames);
  for (size_t f = 0; f < frames; ++f) {
    std::vector<Eigen::Vector3d> placed;
    while (placed.size() < n) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      bool free = true;
      for (const auto& q : placed) {
        Eigen::Vector3d d = p - q;
        for (int a = 0; a < 3; ++a) d[a] -= side * std::round(d[a] / side);
        if (d.squaredNorm() < 1) {
          free = false;
          break;
        }
      }
      if (free) placed.push_back(p);
    }
    std::vector<double> x;
    for (const auto& p : placed) x.insert(x.end(), {p[0], p[1], p[2]});
    const auto dv = gaussian_velocities(n, rng);
    est.add(b, x.data(), dv.data(), n);
  }
  const auto res = est.result();
  size_t first = res.r.size(), used = 0;
  double z2 = 0, err2 = 0, sigma2 = 0;
  for (size_t j = 0; j < res.r.size(); ++j) {
    if (res.pairs[j] == 0) {
      EXPECT_LT(res.r[j], 1.0) << "an empty bin beyond contact";
      EXPECT_TRUE(std::isnan(res.f[j]));
      continue;
    }
    first = std::min(first, j);
    const double sigma = std::sqrt(2.0 / (3 * res.pairs[j] * static_cast<double>(frames)));
    EXPECT_LT(std::abs(res.f[j]), 4.5 * sigma) << "r = " << res.r[j];
    z2 += res.f[j] * res.f[j] / (sigma * sigma);
    err2 += res.f_error[j] * res.f_error[j];
    sigma2 += sigma * sigma;
    ++used;
  }
  ASSERT_LT(first, res.r.size());
  EXPECT_DOUBLE_EQ(res.r[first], 1.025);  // contact at 1: the bin [1, 1.05)
  // The noise model holds: mean z^2 ~ 1 (chi^2 of ~80 bins), the block errors ~ sigma.
  EXPECT_NEAR(z2 / static_cast<double>(used), 1, 0.45);
  EXPECT_NEAR(err2 / sigma2, 1, 0.45);
  // L recomputed from the returned f: the line from (0, 1), then trapezoids, to the zero.
  double L = 0, r0 = 0, f0 = 1;
  for (size_t j = first; j < res.r.size(); ++j) {
    const double f1 = res.f[j], h = res.r[j] - r0;
    if (f1 <= 0) {
      L += 0.5 * f0 * f0 / (f0 - f1) * h;
      break;
    }
    L += 0.5 * (f0 + f1) * h;
    r0 = res.r[j];
    f0 = f1;
  }
  EXPECT_NEAR(res.length, L, 1e-12);
  EXPECT_NEAR(res.length, res.r[first] / 2, 0.05);
  EXPECT_TRUE(std::isfinite(res.length_error));
  std::printf(
      "  %zu bins beyond contact: mean z^2 %.3f, block/analytic error^2 %.3f; L = %.4f +- %.4f (r1/2 = "
      "%.4f)\n",
      used, z2 / static_cast<double>(used), err2 / sigma2, res.length, res.length_error, res.r[first] / 2);
}

namespace {

// Bitwise equality of two results (NaN included).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

PairCorrelationResult run_frames(size_t frames, size_t blocks, int threads) {
  const Box b = tilted_box();
  std::mt19937_64 rng(5);
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  PairCorrelationEstimator est({0.1, 4, blocks}, frames);
  for (size_t f = 0; f < frames; ++f) {
    const auto x = random_positions(b, 4000, rng);  // >= 2048: the threaded path
    const auto dv = gaussian_velocities(4000, rng);
    est.add(b, x.data(), dv.data(), 4000);
  }
  omp_set_num_threads(before);
  return est.result();
}

}  // namespace

// One overlapping pair below contact, its velocities opposed, must not set the crossing:
// its bin holds under 1 % of the fullest bin's pairs and is bridged like an empty one.
TEST(PairCorrelation, ASparseBinBelowContactIsBridged) {
  const double side = 12;
  const Box b = Box::from_lammps(0, side, 0, side, 0, side);
  std::vector<double> x;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) x.insert(x.end(), {1.5 * i + 0.1, 1.5 * j + 0.1, 1.5 * k + 0.1});
  const size_t n = x.size() / 3 + 1;
  x.insert(x.end(), {0.92, 0.1, 0.1});  // 0.82 from grain 0, the lattice spacing is 1.5
  std::mt19937_64 rng(5);
  auto dv = gaussian_velocities(n, rng);
  for (int a = 0; a < 3; ++a) dv[3 * (n - 1) + a] = -dv[static_cast<size_t>(a)];  // opposed: f = -1 there
  PairCorrelationEstimator est({0.05, 5, 2}, 1);
  est.add(b, x.data(), dv.data(), n);
  const auto res = est.result();
  const size_t bin = static_cast<size_t>(0.82 / 0.05);
  ASSERT_GT(res.pairs[bin], 0);
  EXPECT_LT(res.f[bin], 0) << "the pair is reported (f = -|dv_0|^2 / <|dv|^2>)";
  EXPECT_FALSE(res.crossing < 1.0) << "but does not end the integral: crossing " << res.crossing;
  EXPECT_GT(res.length, 0.6) << "the bridge from (0, 1) to the first full bin at 1.5 is about 0.75";
}

TEST(PairCorrelation, SameBitsForAnyThreadCount) {
  const auto one = run_frames(3, 3, 1), two = run_frames(3, 3, 2);
  EXPECT_TRUE(same_bits(one.pairs, two.pairs));
  EXPECT_TRUE(same_bits(one.f, two.f));
  EXPECT_TRUE(same_bits(one.f_error, two.f_error));
  EXPECT_TRUE(same_bits(one.f_longitudinal, two.f_longitudinal));
  EXPECT_TRUE(same_bits(one.f_transverse, two.f_transverse));
  EXPECT_TRUE(same_bits({one.length, one.length_error, one.length_longitudinal, one.length_transverse},
                        {two.length, two.length_error, two.length_longitudinal, two.length_transverse}));
}

TEST(PairCorrelation, BlockErrors) {
  const auto single = run_frames(1, 10, 0);
  EXPECT_EQ(single.blocks, 1u);
  EXPECT_TRUE(std::isnan(single.length_error));
  EXPECT_TRUE(std::isnan(single.length_longitudinal_error));
  for (double e : single.f_error) EXPECT_TRUE(std::isnan(e));
  const auto two = run_frames(2, 10, 0);
  EXPECT_EQ(two.blocks, 2u);
  EXPECT_TRUE(std::isfinite(two.length_error));
  EXPECT_TRUE(std::isfinite(two.length_transverse_error));
  for (size_t j = 0; j < two.r.size(); ++j)
    if (two.r[j] > 0.5) {
      EXPECT_TRUE(std::isfinite(two.f_error[j])) << j;
    }
}

TEST(PairCorrelation, IntegralFromContact) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double r0 = 0;
  // An empty bin is bridged: (0,1) -> (2, 0.5) -> (3, -0.5), the zero at 2.5.
  EXPECT_DOUBLE_EQ(integral_from_contact({1, 2, 3, 4}, {nan, 0.5, -0.5, 0.7}, &r0), 1.5 + 0.125);
  EXPECT_DOUBLE_EQ(r0, 2.5);
  // No zero: to the last sample, crossing NaN.
  EXPECT_DOUBLE_EQ(integral_from_contact({1, 2}, {0.5, 0.5}, &r0), 0.75 + 0.5);
  EXPECT_TRUE(std::isnan(r0));
  EXPECT_TRUE(std::isnan(integral_from_contact({1, 2}, {nan, nan})));
}

TEST(PairCorrelation, BadInput) {
  const Box b = tilted_box();
  std::mt19937_64 rng(9);
  auto x = random_positions(b, 50, rng);
  auto dv = gaussian_velocities(50, rng);
  PairCorrelationEstimator est({0.1, 3, 10}, 3);
  dv[3 * 17 + 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(est.add(b, x.data(), dv.data(), 50), DataError);
  dv[3 * 17 + 1] = 0;
  x[3 * 5] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(est.add(b, x.data(), dv.data(), 50), DataError);
  x[3 * 5] = x[3 * 6];  // two grains at one place: no direction
  x[3 * 5 + 1] = x[3 * 6 + 1];
  x[3 * 5 + 2] = x[3 * 6 + 2];
  EXPECT_THROW(est.add(b, x.data(), dv.data(), 50), DataError);
  EXPECT_THROW(PairCorrelationEstimator({0.1, 0, 10}, 3), DataError);
  EXPECT_THROW(PairCorrelationEstimator({0.1, -1, 10}, 3), DataError);
  EXPECT_THROW(PairCorrelationEstimator({0, 3, 10}, 3), DataError);
  EXPECT_THROW(PairCorrelationEstimator({0.1, std::numeric_limits<double>::quiet_NaN(), 10}, 3), DataError);
  EXPECT_THROW(PairCorrelationEstimator({0.1, 3, 10}, 0), std::invalid_argument);
}
