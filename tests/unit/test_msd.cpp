// The diffusion pipeline on synthetic trajectories with known answers: FFT against the
// direct sum, Brownian motion in a sheared flipping box with a known D tensor (D_xz
// included) and honest error bars, the tau^3 trap of initial-z subtraction, the
// quadrature bias of decimated frames, and extremes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "grantraj/diffusion.hpp"
#include "grantraj/mean_profile.hpp"
#include "grantraj/msd.hpp"
#include "grantraj/shear_flow.hpp"
#include "grantraj/unshear.hpp"

using namespace grantraj;

namespace {

double max_rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double scale = 0, diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    scale = std::max(scale, std::abs(b[i]));
    diff = std::max(diff, std::abs(a[i] - b[i]));
  }
  return scale > 0 ? diff / scale : diff;
}

// A synthetic sheared run: every grain's non-affine part is a Brownian walk with
// covariance 2 D dt per frame; the unwrapped position adds the mean flow integrated
// with the trapezoid over the frames (so unshear's trapezoid is exact), and frames
// store wrapped positions + images in a box that flips every unit of strain.
struct SyntheticRun {
  std::vector<Frame> frames;
  std::vector<double> strain;
  std::vector<std::vector<Eigen::Vector3d>> truth;  // the Brownian part per frame
  ParticleProperties props;
};

SyntheticRun brownian_run(size_t n, size_t t, const Eigen::Matrix3d& D, double rate, double dt, unsigned seed,
                 size_t substeps = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> uni(-5, 5);
  const double L = 10;
  const Eigen::Matrix3d chol = (2 * D * dt / static_cast<double>(substeps)).llt().matrixL();
  SyntheticRun r;
  for (size_t i = 0; i < n; ++i) {
    r.props.id.push_back(static_cast<int64_t>(i + 1));
    r.props.species.push_back(1);
    r.props.diameter.push_back(1);
    r.props.mass.push_back(1);
  }
  std::vector<Eigen::Vector3d> x0(n), u(n, Eigen::Vector3d::Zero()), xu(n);
  for (size_t i = 0; i < n; ++i) x0[i] = {uni(rng), uni(rng), uni(rng)};
  xu = x0;
  const double zlo = -L / 2;
  for (size_t k = 0; k < t; ++k) {
    const double time = dt * static_cast<double>(k);
    if (k > 0) {
      for (size_t i = 0; i < n; ++i)
        for (size_t s = 0; s < substeps; ++s) {
          const Eigen::Vector3d du = chol * Eigen::Vector3d(g(rng), g(rng), g(rng));
          const double z_before = x0[i].z() + u[i].z();
          u[i] += du;
          const double z_after = x0[i].z() + u[i].z();
          xu[i] += du;
          xu[i].x() += rate * dt / static_cast<double>(substeps) * (0.5 * (z_before + z_after) - zlo);
        }
    }
    double tilt = rate * L * time;
    tilt -= L * std::floor(tilt / L + 0.5);
    Frame f;
    f.step = static_cast<int64_t>(k);
    f.time = time;
    f.box = Box::from_lammps(-L / 2, L / 2, -L / 2, L / 2, zlo, L / 2, 0, tilt, 0);
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector3d x = xu[i];
      const auto im = f.box.wrap(x);
      for (int d = 0; d < 3; ++d) {
        f.position.push_back(x[d]);
        f.image.push_back(im[d]);
        f.velocity.push_back(d == 0 ? rate * (x.z() - zlo) : 0.0);  // the stream, as remap v records it
      }
    }
    r.frames.push_back(std::move(f));
    r.strain.push_back(rate * time);
    r.truth.push_back(u);
  }
  return r;
}

// The run's non-affine displacements, held in memory, with the block reader msd wants.
struct Unsheared {
  size_t n = 0, t = 0;
  std::vector<double> u;  // [t][n][3]
  void read(size_t p0, size_t p1, double* out) const {
    for (size_t k = 0; k < t; ++k)
      for (size_t i = p0; i < p1; ++i)
        for (int d = 0; d < 3; ++d) out[(k * (p1 - p0) + (i - p0)) * 3 + d] = u[(k * n + i) * 3 + d];
  }
  auto reader() const {
    return [this](size_t p0, size_t p1, double* out) { read(p0, p1, out); };
  }
};

Unsheared unshear_all(const SyntheticRun& r, size_t stride = 1) {
  Unsheared out;
  out.n = r.props.size();
  Unshear un(r.props, 0, 2, -5.0, Quadrature::trapezoid);
  std::vector<double> u;
  for (size_t k = 0; k < r.frames.size(); k += stride, ++out.t) {
    un.add(r.frames[k], r.strain[k], u);
    out.u.insert(out.u.end(), u.begin(), u.end());
  }
  return out;
}

// unshear then the MSD tensor, all in memory.
msd::Result analyse(const SyntheticRun& r, size_t blocks, size_t stride = 1) {
  const Unsheared us = unshear_all(r, stride);
  msd::Options opt;
  opt.blocks = blocks;
  return msd::compute(us.t, us.n, us.reader(), opt);
}

Eigen::Matrix3d known_D() {
  Eigen::Matrix3d D;
  D << 0.010, 0, 0.003, 0, 0.005, 0, 0.003, 0, 0.008;
  return D;
}

}  // namespace

TEST(MsdFFT, EqualsTheDirectSum) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0, 1);
  for (size_t t : {1, 2, 3, 7, 37, 64, 101}) {
    for (double offset : {0.0, 1e5}) {
      std::vector<double> s(3 * t);
      double acc = 0;
      for (size_t k = 0; k < t; ++k)
        for (int d = 0; d < 3; ++d) {
          acc += g(rng);
          s[3 * k + d] = offset + acc * (d + 1);
        }
      std::vector<double> fft(6 * t, 0.0), direct(6 * t, 0.0);
      msd::TensorFFT f(t);
      f.add(s.data());
      f.result(fft.data());
      msd::add_direct(s.data(), t, direct.data());
      EXPECT_LT(max_rel_diff(fft, direct), 1e-10) << "T = " << t << " offset " << offset;
    }
  }
  EXPECT_EQ(msd::fft_size(73), 81u);
  EXPECT_EQ(msd::fft_size(2 * 2001 - 1), 4096u);
  EXPECT_EQ(msd::fft_size(2 * 250 - 1), 512u);
}

TEST(Diffusion, RecoversAKnownTensorInAFlippingBox) {
  const Eigen::Matrix3d D = known_D();
  const SyntheticRun r = brownian_run(200, 1600, D, 0.02, 1.0, 11);  // strain 32: 32 flips
  // Unshear must give back the Brownian part exactly (up to the removed mean).
  Unshear un(r.props, 0, 2, -5.0, Quadrature::trapezoid, false);
  std::vector<double> u;
  double worst = 0;
  for (size_t k = 0; k < r.frames.size(); ++k) {
    un.add(r.frames[k], r.strain[k], u);
    for (size_t i = 0; i < 200; ++i)
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(u[3 * i + d] - r.truth[k][i][d]));
  }
  EXPECT_LT(worst, 1e-9);
  const msd::Result res = analyse(r, 8);
  const diffusion::Fit f = diffusion::fit(res, 1.0, 1, res.block_frames / 2);
  for (auto [a, b] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 2}}) {
    EXPECT_NEAR(f.D(a, b), D(a, b), 3 * f.D_error(a, b)) << a << b;
    EXPECT_GT(f.D_error(a, b), 0);
  }
  EXPECT_NEAR(f.D(0, 1), 0, 3 * f.D_error(0, 1));
}

TEST(Diffusion, ErrorBarsAreHonestOverSeeds) {
  // 24 seeds x 4 components: the truth must fall within 2 sigma in about 95 % of cases.
  // With B = 8 blocks, std/sqrt(B) has 7 degrees of freedom: P(|t_7| < 2) = 0.914;
  // over 96 trials the count's sd is 2.9 %, so [0.83, 0.99] is a 3-sigma band.
  const Eigen::Matrix3d D = known_D();
  int inside = 0, trials = 0;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (unsigned seed = 100; seed < 124; ++seed) {
    const SyntheticRun r = brownian_run(60, 800, D, 0.02, 1.0, seed);
    const msd::Result res = analyse(r, 8);
    const diffusion::Fit f = diffusion::fit(res, 1.0, 1, res.block_frames / 2);
    mean += f.D / 24.0;
    for (auto [a, b] : {std::pair{0, 0}, {1, 1}, {2, 2}, {0, 2}}) {
      inside += std::abs(f.D(a, b) - D(a, b)) < 2 * f.D_error(a, b);
      ++trials;
    }
  }
  const double coverage = static_cast<double>(inside) / trials;
  EXPECT_GE(coverage, 0.83);
  EXPECT_LE(coverage, 0.99);
  RecordProperty("coverage_2sigma", std::to_string(coverage));
  // No bias: the mean over seeds agrees with the truth to a few per cent.
  EXPECT_NEAR(mean(0, 0) / D(0, 0), 1.0, 0.05);
  EXPECT_NEAR(mean(0, 2) / D(0, 2), 1.0, 0.10);
}

TEST(Diffusion, InitialZSubtractionShowsTheTauCubedLaw) {
  // Delta x' = Delta x_u - rate tau (z_u(t0) - zlo): <Delta x'^2> = 2 Dxx tau +
  // 2 rate Dxz tau^2 + (2/3) rate^2 Dzz tau^3 and <Delta x' Delta z> = 2 Dxz tau + rate Dzz tau^2.
  const Eigen::Matrix3d D = known_D();
  const double rate = 0.02;
  const SyntheticRun r = brownian_run(300, 1200, D, rate, 1.0, 21);
  std::vector<std::vector<Eigen::Vector3d>> xu(r.frames.size());
  for (size_t k = 0; k < r.frames.size(); ++k)
    for (size_t i = 0; i < 300; ++i) {
      const Frame& f = r.frames[k];
      xu[k].push_back(f.box.unwrap({f.position[3 * i], f.position[3 * i + 1], f.position[3 * i + 2]},
                                   {f.image[3 * i], f.image[3 * i + 1], f.image[3 * i + 2]}));
    }
  for (size_t tau : {50, 100, 200}) {
    double xx = 0, xz = 0;
    size_t count = 0;
    for (size_t k = 0; k + tau < xu.size(); k += 10)
      for (size_t i = 0; i < 300; ++i) {
        const double dx = xu[k + tau][i].x() - xu[k][i].x() - rate * static_cast<double>(tau) * (xu[k][i].z() + 5.0);
        const double dz = xu[k + tau][i].z() - xu[k][i].z();
        xx += dx * dx;
        xz += dx * dz;
        ++count;
      }
    xx /= static_cast<double>(count);
    xz /= static_cast<double>(count);
    const double T = static_cast<double>(tau);
    const double want_xx = 2 * D(0, 0) * T + 2 * rate * D(0, 2) * T * T + 2.0 / 3 * rate * rate * D(2, 2) * T * T * T;
    const double want_xz = 2 * D(0, 2) * T + rate * D(2, 2) * T * T;
    EXPECT_NEAR(xx / want_xx, 1.0, 0.08) << "tau " << tau;
    EXPECT_NEAR(xz / want_xz, 1.0, 0.12) << "tau " << tau;
    // The cubic term dominates at rate*tau = 4: the naive 2 Dxx tau is far below.
    if (tau == 200) {
      EXPECT_GT(xx, 3 * 2 * D(0, 0) * T);
    }
  }
}

TEST(Diffusion, QuadratureBiasOfDecimatedFrames) {
  // delta D_xx = rate^2 Delta^2 D_zz / 12 for snapshot interval Delta (docs/physics.md c.2).
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  D.diagonal() << 0.1, 0.1, 0.1;
  const double rate = 0.5;
  const SyntheticRun r = brownian_run(300, 2401, D, rate, 1.0 / 8, 31, 16);  // fine frames, near-exact flow integral
  double bias1 = 0;
  for (size_t stride : {8, 16, 32}) {  // Delta = 1, 2, 4
    const msd::Result res = analyse(r, 4, stride);
    const double delta = static_cast<double>(stride) / 8;
    const diffusion::Fit f = diffusion::fit(res, delta, 1, res.block_frames / 2);
    const double bias = f.D(0, 0) - D(0, 0);
    const double predicted = rate * rate * delta * delta * D(2, 2) / 12;
    if (stride == 8) bias1 = bias;
    if (stride == 32) {
      // 0.0333 predicted at Delta = 4; the measured excess over Delta = 1 is within 20 %.
      EXPECT_NEAR((bias - bias1) / (predicted - rate * rate * D(2, 2) / 12), 1.0, 0.2);
    }
    EXPECT_NEAR(f.D(1, 1), D(1, 1), 4 * f.D_error(1, 1) + 1e-3);  // y is unaffected
  }
}

TEST(Diffusion, TinyShearRateAndHugeStrainKeepPrecision) {
  // rate 1e-6 through strain 100: unwrapped x reaches ~1e3 d; u must stay exact.
  const Eigen::Matrix3d D = known_D() * 1e-6;
  const SyntheticRun r = brownian_run(20, 400, D, 1e-6, 2.5e5, 41);
  Unshear un(r.props, 0, 2, -5.0, Quadrature::trapezoid, false);
  std::vector<double> u;
  double worst = 0;
  for (size_t k = 0; k < r.frames.size(); ++k) {
    un.add(r.frames[k], r.strain[k], u);
    for (size_t i = 0; i < 20; ++i)
      for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(u[3 * i + d] - r.truth[k][i][d]));
  }
  EXPECT_GT(r.strain.back(), 99.0);
  EXPECT_LT(worst, 1e-9);
}

TEST(Diffusion, DegenerateCases) {
  EXPECT_EQ(diffusion::anisotropy(Eigen::Vector3d::Zero()), 0.0);
  EXPECT_NEAR(diffusion::anisotropy(Eigen::Vector3d(1, 1, 1)), 0.0, 1e-15);
  EXPECT_NEAR(diffusion::anisotropy(Eigen::Vector3d(1, 0, 0)), 1.0, 1e-15);
  // One particle, two frames: lag 1 has one origin.
  std::vector<double> s = {0, 0, 0, 1, 2, 3};
  std::vector<double> acc(12, 0.0);
  msd::TensorFFT f(2);
  f.add(s.data());
  f.result(acc.data());
  EXPECT_NEAR(acc[6 + 0], 1.0, 1e-14);
  EXPECT_NEAR(acc[6 + 2], 9.0, 1e-14);
  EXPECT_NEAR(acc[6 + 4], 3.0, 1e-14);  // xz
  const auto lags = diffusion::lags(1000, 50);
  EXPECT_EQ(lags.front(), 0u);
  EXPECT_EQ(lags.back(), 999u);
  EXPECT_TRUE(std::is_sorted(lags.begin(), lags.end()));
}

TEST(Diffusion, GroupsPartitionTheAverage) {
  // Per-group averages weighted by their sizes give back the all-particle average;
  // particles in group -1 are left out.
  const Unsheared us = unshear_all(brownian_run(30, 200, known_D(), 0.02, 1.0, 51));
  const size_t n = us.n, t = us.t;
  const auto read = us.reader();
  msd::Options opt;
  opt.blocks = 4;
  opt.memory_bytes = 7 * t * 3 * sizeof(double);  // 7 particles per block: exercises the blocking
  const msd::Result whole = msd::compute(t, n, read, opt);
  std::vector<int> group(n);
  for (size_t i = 0; i < n; ++i) group[i] = static_cast<int>(i % 3) - 1;  // -1, 0, 1
  const auto parts = msd::compute_groups(t, n, read, opt, group, 2);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].particles, 10u);
  std::vector<int> only01(n);
  for (size_t i = 0; i < n; ++i) only01[i] = group[i] < 0 ? -1 : 0;
  const msd::Result both = msd::compute_groups(t, n, read, opt, only01, 1)[0];
  for (size_t j = 0; j < t * 6; ++j)
    EXPECT_NEAR(both.full[j], 0.5 * (parts[0].full[j] + parts[1].full[j]), 1e-12 * (1 + std::abs(both.full[j])));
  EXPECT_NEAR(whole.full[50 * 6], (10 * both.full[50 * 6] * 2 + 10 * msd::compute_groups(t, n, read, opt, [&] {
                                     std::vector<int> g(n);
                                     for (size_t i = 0; i < n; ++i) g[i] = group[i] < 0 ? 0 : -1;
                                     return g;
                                   }(), 1)[0].full[50 * 6]) / 30,
              1e-12);
}

TEST(MsdFFT, ManyParticlesEqualTheDirectSum) {
  // The FFT path sums cross spectra over particles before one inverse transform;
  // the result must still equal the per-particle direct definition.
  const Unsheared us = unshear_all(brownian_run(25, 150, known_D(), 0.02, 1.0, 61));
  const size_t n = us.n, t = us.t;
  const auto read = us.reader();
  msd::Options fft_opt, direct_opt;
  fft_opt.blocks = direct_opt.blocks = 3;
  fft_opt.memory_bytes = 6 * t * 3 * sizeof(double);  // several particle blocks
  direct_opt.direct = true;
  const msd::Result a = msd::compute(t, n, read, fft_opt), b = msd::compute(t, n, read, direct_opt);
  EXPECT_LT(max_rel_diff(a.full, b.full), 1e-10);
  for (size_t k = 0; k < a.blocks.size(); ++k) EXPECT_LT(max_rel_diff(a.blocks[k], b.blocks[k]), 1e-10);
}

// The measured-profile path (mean_profile.hpp) on a sheared periodic box whose mean flow
// is exactly the imposed one: the same displacements as the imposed path, up to the
// profile's binning error, and the same D.
TEST(Diffusion, MeasuredProfileAgreesWithTheImposedOneInAFlippingBox) {
  const Eigen::Matrix3d D = known_D();
  const SyntheticRun r = brownian_run(200, 1600, D, 0.02, 1.0, 11);
  MeanProfile profile(-5, 5, 20, 2);
  for (const Frame& f : r.frames) profile.add(f);
  EXPECT_NEAR(profile.slope(0, -5, 5), 0.02, 2e-4);
  ProfileUnshear pu(r.props, profile, 0, false);
  Unshear un(r.props, 0, 2, -5.0, Quadrature::trapezoid, false);
  std::vector<double> a, b, dv;
  Unsheared both[2];
  double worst = 0;
  for (size_t k = 0; k < r.frames.size(); ++k) {
    un.add(r.frames[k], r.strain[k], a);
    pu.add(r.frames[k], 0.02 * 10 * r.frames[k].time, b, &dv);
    both[0].u.insert(both[0].u.end(), a.begin(), a.end());
    both[1].u.insert(both[1].u.end(), b.begin(), b.end());
    for (size_t i = 0; i < 3 * 200; ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  }
  // Bin means sit at bin centres: U errs by ~rate w / sqrt(12 per-bin samples), a few 1e-5,
  // over 1600 time units: a few 0.01 (measured 0.054).
  std::printf("profile vs imposed: largest u difference %.3g\n", worst);
  EXPECT_LT(worst, 0.2);
  msd::Options opt;
  opt.blocks = 8;
  std::array<diffusion::Fit, 2> fit;
  for (int p = 0; p < 2; ++p) {
    both[p].n = 200;
    both[p].t = r.frames.size();
    const msd::Result res = msd::compute(both[p].t, both[p].n, both[p].reader(), opt);
    fit[p] = diffusion::fit(res, 1.0, 1, res.block_frames / 2);
  }
  for (int d = 0; d < 3; ++d) {
    std::printf("D_%d%d profile / imposed %.6f\n", d, d, fit[1].D(d, d) / fit[0].D(d, d));
    EXPECT_NEAR(fit[1].D(d, d) / fit[0].D(d, d), 1.0, 1e-3) << d;  // measured 2.5e-5 on D_xx
  }
}

// The fit window's guards: advective (an exponent near 2) anywhere, saturating only where
// the direction is bounded.
TEST(Diffusion, WindowGuards) {
  std::vector<double> m(6 * 101, 0.0);
  for (size_t k = 0; k <= 100; ++k) {
    const double t = static_cast<double>(k);
    m[6 * k + 0] = t * t;                          // advective
    m[6 * k + 1] = t;                              // diffusive
    m[6 * k + 2] = 50 * (1 - std::exp(-t / 20));  // saturating
  }
  const auto e = diffusion::window_exponent(m, 10, 80);
  EXPECT_NEAR(e[0], 2.0, 1e-12);
  EXPECT_NEAR(e[1], 1.0, 1e-12);
  EXPECT_LT(e[2], 0.6);
  EXPECT_EQ(diffusion::check_window(e, {true, true, false}), 2);
  EXPECT_EQ(diffusion::check_window(e, {true, true, true}), 1);
  EXPECT_EQ(diffusion::check_window({1.05, 0.98, 0.9}, {true, true, false}), 0);
  // Between diffusive and advective: "not yet diffusive" above 1.25 (the 1.17 is not).
  EXPECT_EQ(diffusion::check_window({1.3, 1.17, 1.0}, {true, true, true}), 1);
  EXPECT_EQ(diffusion::check_window({1.24, 1.17, 0.8}, {true, true, true}), 0);
}

// The measured-slope guard: off the imposed rate; or a mean flow where the box imposes none.
TEST(ShearFlow, ProfileSlopeGuard) {
  testing::internal::CaptureStderr();
  EXPECT_NEAR(check_profile_slope({0.01, 0.01}, {0.01, 0.01}, {1e-3, 1e-3}, 10), 1.0, 1e-15);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  testing::internal::CaptureStderr();
  check_profile_slope({0.015, 0.015}, {0.01, 0.01}, {}, 10);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("not simple shear"), std::string::npos);
  // Rate 0 (no tilt): a slope of 64.5 across 12 mm against fluctuations of 0.05 m/s warns;
  // a slope within the noise does not.
  testing::internal::CaptureStderr();
  check_profile_slope({64.5, 64.5}, {0, 0}, {0.05, 0.05}, 0.012);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("imposes none"), std::string::npos);
  testing::internal::CaptureStderr();
  check_profile_slope({1.0, -1.5}, {0, 0}, {0.05, 0.05}, 0.012);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}
