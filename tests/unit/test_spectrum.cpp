// The gridded velocity field, its energy spectrum and its integral lengths against fields
// whose answers are known: a single Fourier mode (orthogonal, tilted and flipped cells),
// Gaussian random fields of prescribed spectrum, uncorrelated grains (the window and
// shot-noise corrections), an isotropic solenoidal field with R_L(r) = exp(-r/l) (and
// its two integral lengths, gridded and from pairs), and the trusted cut at pi/d.
// Grains sit on the grid nodes where an exact answer is wanted (NGP is then exact).
#include <fftw3.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "grantraj/error.hpp"
#include "grantraj/integral_length.hpp"
#include "grantraj/pair_correlation.hpp"
#include "grantraj/spectrum.hpp"

using namespace grantraj;

namespace {

constexpr double kPi = std::numbers::pi;
using Grid = std::array<size_t, 3>;

Box make_box(double lx, double ly, double lz, double xy = 0, double xz = 0, double yz = 0,
             Eigen::Vector3d origin = Eigen::Vector3d::Zero()) {
  Box b;
  b.edges << lx, 0, 0, xy, ly, 0, xz, yz, lz;
  b.origin = origin;
  return b;
}

// The reciprocal basis by its definition a_i . b_j = 2 pi delta_ij (cross products,
// independent of the library's matrix inverse).
std::array<Eigen::Vector3d, 3> reciprocal(const Box& b) {
  const Eigen::Vector3d a0 = b.edges.row(0), a1 = b.edges.row(1), a2 = b.edges.row(2);
  const double v = a0.dot(a1.cross(a2));
  return {2 * kPi * a1.cross(a2) / v, 2 * kPi * a2.cross(a0) / v, 2 * kPi * a0.cross(a1) / v};
}

int64_t signed_index(size_t i, size_t n) {
  return i < (n + 1) / 2 ? static_cast<int64_t>(i) : static_cast<int64_t>(i) - static_cast<int64_t>(n);
}

// One grain of unit mass on every node g of the grid: x = o + sum_a (g_a/N_a) edge_a.
std::vector<double> lattice(const Box& b, const Grid& g) {
  std::vector<double> x;
  x.reserve(3 * g[0] * g[1] * g[2]);
  for (size_t i = 0; i < g[0]; ++i)
    for (size_t j = 0; j < g[1]; ++j)
      for (size_t k = 0; k < g[2]; ++k) {
        const Eigen::Vector3d s(static_cast<double>(i) / static_cast<double>(g[0]),
                                static_cast<double>(j) / static_cast<double>(g[1]),
                                static_cast<double>(k) / static_cast<double>(g[2]));
        const Eigen::Vector3d p = b.from_fractional(s);
        x.insert(x.end(), {p[0], p[1], p[2]});
      }
  return x;
}

// Options that keep the raw mode power (exact for grains on the nodes with NGP).
FieldOptions raw_options() { return {Assignment::ngp, false, false}; }

SpectrumResult spectrum_of(const Box& b, const Grid& g, const std::vector<double>& x,
                           const std::vector<double>& dv, const FieldOptions& opt, double dk = 0) {
  VelocityField f(g, opt.assignment, 1);
  const std::vector<double> m(x.size() / 3, 1.0);
  f.compute(b, x.data(), dv.data(), m.data(), m.size());
  SpectrumOptions so;
  so.field = opt;
  so.dk = dk;
  SpectrumEstimator est(so, 1);
  est.add(f);
  return est.result();
}

// ---- a single Fourier mode ----

struct Mode {
  Eigen::Vector3d k, e;
  double amp, phase;
};
std::vector<double> mode_velocity(const Box& b, const std::vector<double>& x, const Mode& md) {
  std::vector<double> dv(x.size());
  for (size_t i = 0; i < x.size() / 3; ++i) {
    const Eigen::Vector3d r = Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - b.origin;
    const double c = md.amp * std::cos(md.k.dot(r) + md.phase);
    for (int a = 0; a < 3; ++a) dv[3 * i + a] = c * md.e[a];
  }
  return dv;
}
double half_m_dv2(const std::vector<double>& dv) {
  double s = 0;
  for (double v : dv) s += v * v;
  return 0.5 * s / static_cast<double>(dv.size() / 3);
}

// All energy in shell n0 (1-based) and nothing elsewhere; the sum = 1/2 <m dv^2>.
void expect_single_shell(const SpectrumResult& r, size_t n0, double energy, double amp,
                         const Eigen::Vector3d& e) {
  ASSERT_GE(r.E.size(), n0);
  double elsewhere = 0;
  for (size_t s = 0; s < r.E.size(); ++s)
    if (s + 1 != n0) elsewhere += std::abs(r.E[s]) * r.dk;
  EXPECT_LT(elsewhere, 1e-20 * energy) << "energy outside the mode's shell";
  EXPECT_NEAR(r.energy_raw / energy, 1.0, 1e-10) << "Parseval: sum E dk vs 1/2 <m dv^2>";
  EXPECT_NEAR(r.energy_field / energy, 1.0, 1e-10);
  EXPECT_NEAR(r.E[n0 - 1] * r.dk / (0.25 * amp * amp), 1.0, 1e-10) << "a cos mode holds A^2/4 per unit mass";
  for (size_t a = 0; a < 3; ++a)
    EXPECT_NEAR(r.E_component[a * r.E.size() + n0 - 1] * r.dk, 0.25 * amp * amp * e[a] * e[a],
                1e-12 * energy);
  EXPECT_LT(std::abs(r.energy_mean), 1e-25 * energy);
  std::printf("  Parseval: |sum E dk / (1/2 <m dv^2>) - 1| = %.2g; outside the shell %.2g of the energy\n",
              std::abs(r.energy_raw / energy - 1), elsewhere / energy);
}

TEST(Spectrum, SingleModeOrthogonalOddSizes) {
  const Grid g{15, 18, 21};  // not powers of two, odd and even
  const Box b = make_box(7.5, 9, 10.5, 0, 0, 0, {-1, 0.5, 2});
  const auto x = lattice(b, g);
  const Eigen::Vector3d m0(2, -3, 4);
  Mode md{2 * kPi * Eigen::Vector3d(m0[0] / 7.5, m0[1] / 9, m0[2] / 10.5),
          Eigen::Vector3d(1, 2, -0.5).normalized(), 0.7, 0.3};
  const auto dv = mode_velocity(b, x, md);
  const auto r = spectrum_of(b, g, x, dv, raw_options());
  EXPECT_NEAR(r.dk, 2 * kPi / 10.5, 1e-15);
  const size_t n0 = static_cast<size_t>(std::lround(md.k.norm() / r.dk));
  expect_single_shell(r, n0, half_m_dv2(dv), md.amp, md.e);
  EXPECT_NEAR(r.k_mean[n0 - 1], static_cast<double>(n0) * r.dk, 0.5 * r.dk);
  EXPECT_GT(r.n_modes[n0 - 1], 0.0);
}

TEST(Spectrum, SingleModeTiltedAndFlippedCell) {
  // N3 divides N1, so the nodes of the cell are nodes of the flipped cell too.
  const Grid g{20, 15, 10};
  const double lx = 10, ly = 7.5, lz = 5, xz = 0.55 * lx;
  const Box b = make_box(lx, ly, lz, 0, xz, 0, {0.3, -0.2, 0.1});
  Box flipped = b;
  flipped.edges.row(2) -= b.edges.row(0);  // xz -> xz - Lx, as LAMMPS's flip
  const auto x = lattice(b, g);
  // In the flipped cell the mode is (3, 1, 2 - 3): inside both grids' index ranges.
  const Eigen::Vector3d m0(3, 1, 2);
  // docs/physics.md f.3: kx = 2 pi m1/Lx, ky = 2 pi m2/Ly, kz = 2 pi (m3/Lz - m1 xz/(Lx Lz)).
  const Eigen::Vector3d k0(2 * kPi * m0[0] / lx, 2 * kPi * m0[1] / ly,
                           2 * kPi * (m0[2] / lz - m0[0] * xz / (lx * lz)));
  const auto rb = reciprocal(b);
  EXPECT_LT((k0 - (m0[0] * rb[0] + m0[1] * rb[1] + m0[2] * rb[2])).norm(), 1e-12);
  Mode md{k0, Eigen::Vector3d(0.2, -1, 0.4).normalized(), 1.3, -0.8};
  const auto dv = mode_velocity(b, x, md);
  const double energy = half_m_dv2(dv);
  const double dk = 2 * kPi / lx;
  const size_t n0 = static_cast<size_t>(std::lround(k0.norm() / dk));
  // The same |k| would fall in another shell if the tilt were ignored.
  ASSERT_NE(n0, static_cast<size_t>(
                    std::lround(2 * kPi * Eigen::Vector3d(m0[0] / lx, m0[1] / ly, m0[2] / lz).norm() / dk)));
  const auto before = spectrum_of(b, g, x, dv, raw_options(), dk);
  const auto after = spectrum_of(flipped, g, x, dv, raw_options(), dk);
  expect_single_shell(before, n0, energy, md.amp, md.e);
  expect_single_shell(after, n0, energy, md.amp, md.e);
  // Shells past the grids' Nyquist indices may differ in number, and hold nothing here.
  for (size_t s = 0; s < std::min(before.E.size(), after.E.size()); ++s) {
    EXPECT_NEAR(before.E[s], after.E[s], 1e-12 * before.E[n0 - 1]);
    // The flip relabels modes, and shells keep them; only near the grids' Nyquist
    // indices (|k| > 4.2 here) do the two cells pick different aliases of a mode.
    if (before.k[s] < 4.0) {
      EXPECT_DOUBLE_EQ(before.n_modes[s], after.n_modes[s]) << "shell " << s + 1;
    }
  }
}

// ---- Gaussian random fields of a prescribed spectrum ----

// Realisations u on the nodes with <u_hat_a(m) u_hat_a(m)*> = Phi(|k|) (2 pi)^3/V (1 - k_a^2/k^2),
// Phi = E(k)/(4 pi k^2): white noise filtered in Fourier space and projected normal to k
// (solenoidal). Odd grid sizes, so no Nyquist mode needs a conjugate of itself.
class FieldGenerator {
 public:
  template <class Spec>
  FieldGenerator(const Box& b, const Grid& g, Spec spectrum)
      : g_(g), n_(g[0] * g[1] * g[2]), h_(g[0] * g[1] * (g[2] / 2 + 1)) {
    for (size_t v : g)
      if (v % 2 == 0) throw std::invalid_argument("odd sizes only");
    real_ = fftw_alloc_real(3 * n_);
    cplx_ = fftw_alloc_complex(3 * h_);
    const int dims[3] = {static_cast<int>(g[0]), static_cast<int>(g[1]), static_cast<int>(g[2])};
    fwd_ = fftw_plan_many_dft_r2c(3, dims, 3, real_, nullptr, 1, static_cast<int>(n_), cplx_, nullptr, 1,
                                  static_cast<int>(h_), FFTW_ESTIMATE);
    bwd_ = fftw_plan_many_dft_c2r(3, dims, 3, cplx_, nullptr, 1, static_cast<int>(h_), real_, nullptr, 1,
                                  static_cast<int>(n_), FFTW_ESTIMATE);
    const auto rb = reciprocal(b);
    const double volume = b.volume();
    filter_.assign(9 * h_, 0.0);
    for (size_t i = 0; i < g[0]; ++i)
      for (size_t j = 0; j < g[1]; ++j)
        for (size_t l = 0; l <= g[2] / 2; ++l) {
          const Eigen::Vector3d k = static_cast<double>(signed_index(i, g[0])) * rb[0] +
                                    static_cast<double>(signed_index(j, g[1])) * rb[1] +
                                    static_cast<double>(l) * rb[2];
          const double kk = k.norm();
          if (kk == 0) continue;
          const double phi = spectrum(kk) / (4 * kPi * kk * kk) * std::pow(2 * kPi, 3) / volume;
          const double amp = std::sqrt(static_cast<double>(n_) * phi);
          const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - k * k.transpose() / (kk * kk);
          double* f = &filter_[9 * ((i * g[1] + j) * (g[2] / 2 + 1) + l)];
          for (int a = 0; a < 3; ++a)
            for (int c = 0; c < 3; ++c) f[3 * a + c] = amp * proj(a, c);
        }
  }
  ~FieldGenerator() {
    fftw_destroy_plan(fwd_);
    fftw_destroy_plan(bwd_);
    fftw_free(real_);
    fftw_free(cplx_);
  }
  //! One realisation, dv [N][3] in node order (as lattice()).
  std::vector<double> draw(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    for (size_t i = 0; i < 3 * n_; ++i) real_[i] = normal(rng);
    fftw_execute(fwd_);
    const double inv_n = 1.0 / static_cast<double>(n_);
    for (size_t q = 0; q < h_; ++q) {
      const double* f = &filter_[9 * q];
      double re[3], im[3];
      for (int a = 0; a < 3; ++a) {
        re[a] = im[a] = 0;
        for (int c = 0; c < 3; ++c) {
          re[a] += f[3 * a + c] * cplx_[static_cast<size_t>(c) * h_ + q][0];
          im[a] += f[3 * a + c] * cplx_[static_cast<size_t>(c) * h_ + q][1];
        }
      }
      for (size_t a = 0; a < 3; ++a) {
        cplx_[a * h_ + q][0] = re[a] * inv_n;
        cplx_[a * h_ + q][1] = im[a] * inv_n;
      }
    }
    fftw_execute(bwd_);
    std::vector<double> dv(3 * n_);
    for (size_t i = 0; i < n_; ++i)
      for (size_t a = 0; a < 3; ++a) dv[3 * i + a] = real_[a * n_ + i];
    return dv;
  }

 private:
  Grid g_;
  size_t n_, h_;
  double* real_;
  fftw_complex* cplx_;
  fftw_plan fwd_, bwd_;
  std::vector<double> filter_;
};

// The ensemble mean of the shells, over the full set of modes m (not the half spectrum).
template <class Spec>
std::vector<double> expected_shells(const Box& b, const Grid& g, Spec spectrum, double dk) {
  const auto rb = reciprocal(b);
  std::vector<double> e;
  for (size_t i = 0; i < g[0]; ++i)
    for (size_t j = 0; j < g[1]; ++j)
      for (size_t l = 0; l < g[2]; ++l) {
        const Eigen::Vector3d k = static_cast<double>(signed_index(i, g[0])) * rb[0] +
                                  static_cast<double>(signed_index(j, g[1])) * rb[1] +
                                  static_cast<double>(signed_index(l, g[2])) * rb[2];
        const double kk = k.norm();
        if (kk == 0) continue;
        const size_t s = std::max<size_t>(1, static_cast<size_t>(std::floor(kk / dk + 0.5 + 1e-9))) - 1;
        if (e.size() <= s) e.resize(s + 1, 0.0);
        // 1/2 * trace of the projector (2) * Phi (2 pi)^3 / V, per unit k.
        e[s] += 0.5 * 2 * spectrum(kk) / (4 * kPi * kk * kk) * std::pow(2 * kPi, 3) / b.volume() / dk;
      }
  return e;
}

TEST(Spectrum, GaussianRandomFieldRecoveredInTiltedCell) {
  const Grid g{25, 25, 27};
  const Box b = make_box(12.5, 12.5, 13.5, 0, 0.3 * 12.5, 0);
  const double k0 = 2.0;
  auto spec = [&](double k) { return std::pow(k / k0, 4) * std::exp(-2 * (k / k0) * (k / k0)); };
  FieldGenerator gen(b, g, spec);
  const auto x = lattice(b, g);
  const std::vector<double> m(x.size() / 3, 1.0);
  constexpr size_t kFrames = 16;
  VelocityField f(g, Assignment::ngp, 1);
  SpectrumOptions so;
  so.field = raw_options();
  so.blocks = kFrames;
  SpectrumEstimator est(so, kFrames);
  std::mt19937_64 rng(20240611);
  for (size_t t = 0; t < kFrames; ++t) {
    const auto dv = gen.draw(rng);
    f.compute(b, x.data(), dv.data(), m.data(), m.size());
    est.add(f);
  }
  const auto r = est.result();
  const auto want = expected_shells(b, g, spec, r.dk);
  auto wrong_spec = [&](double k) { return spec(k * 1.1); };  // a 10% shift in k
  const auto wrong = expected_shells(b, g, wrong_spec, r.dk);
  double peak = 0;
  for (double v : want) peak = std::max(peak, v);
  double chi2 = 0, chi2_wrong = 0;
  size_t dof = 0;
  for (size_t s = 0; s < std::min(want.size(), r.E.size()); ++s) {
    if (want[s] < 1e-3 * peak) continue;
    const double z = (r.E[s] - want[s]) / r.E_error[s];
    EXPECT_LT(std::abs(z), 4.0) << "shell " << s + 1 << " k = " << r.k[s] << ": E " << r.E[s] << " +- "
                                << r.E_error[s] << ", prescribed " << want[s];
    chi2 += z * z;
    chi2_wrong += std::pow((r.E[s] - wrong[s]) / r.E_error[s], 2);
    ++dof;
  }
  ASSERT_GE(dof, 8u);
  std::printf("  chi2/dof = %.2f over %zu shells (a 10%% shift in k: %.1f)\n",
              chi2 / static_cast<double>(dof), dof, chi2_wrong / static_cast<double>(dof));
  // With 16 one-frame blocks the errors come from 15 degrees of freedom each.
  EXPECT_LT(chi2 / static_cast<double>(dof), 2.0) << "chi2 " << chi2 << " over " << dof << " shells";
  EXPECT_GT(chi2_wrong / static_cast<double>(dof), 10.0) << "the test would not see a 10% error in k";
}

// --shells mode-mean: a shell's E is its sum over modes times (4 pi k^2 dk V/(2 pi)^3)/n_modes,
// frame by frame. A cube's first shell holds 18 modes untilted and fewer tilted, so the sum
// changes with the tilt where the mean does not.
TEST(Spectrum, ModeMeanShellsScaleBytheContinuumCount) {
  const Grid g{12, 12, 12};
  const double L = 6;
  std::vector<size_t> first_shell;
  for (const double tilt : {0.0, 0.5 * L}) {
    const Box b = make_box(L, L, L, 0, tilt, 0);
    const auto x = lattice(b, g);
    const auto rb = reciprocal(b);
    Mode md{rb[0] + rb[2], Eigen::Vector3d(0, 1, 0), 0.7, 0.3};
    const auto dv = mode_velocity(b, x, md);
    FieldOptions opt = raw_options();
    const auto sum = spectrum_of(b, g, x, dv, opt);
    VelocityField f(g, opt.assignment, 1);
    const std::vector<double> m(x.size() / 3, 1.0);
    f.compute(b, x.data(), dv.data(), m.data(), m.size());
    SpectrumOptions so;
    so.field = opt;
    so.shells = ShellNorm::mode_mean;
    SpectrumEstimator est(so, 1);
    est.add(f);
    const auto mean = est.result();
    ASSERT_EQ(sum.E.size(), mean.E.size());
    const double density = L * L * L / std::pow(2 * kPi, 3);
    size_t nonzero = 0;
    for (size_t s = 0; s < sum.E.size(); ++s) {
      const double k = static_cast<double>(s + 1) * sum.dk;
      const double want = sum.E[s] * 4 * kPi * k * k * sum.dk * density / sum.n_modes[s];
      EXPECT_NEAR(mean.E[s], want, 1e-12 * std::abs(sum.E[s]) + 1e-300) << "shell " << s + 1;
      EXPECT_EQ(mean.n_modes[s], sum.n_modes[s]);
      nonzero += sum.E[s] != 0;
    }
    EXPECT_GE(nonzero, 1u);
    first_shell.push_back(static_cast<size_t>(sum.n_modes[0]));
  }
  EXPECT_EQ(first_shell[0], 18u) << "|m| = 1 and sqrt 2 round to shell 1 of a cube";
  EXPECT_NE(first_shell[0], first_shell[1]) << "the tilt changes the first shell's count";
}

// ---- uncorrelated grains: window deconvolution and shot noise ----

struct WhiteRun {
  SpectrumResult kept, subtracted, undeconvolved;
  IntegralLengthResult lengths;
  double white_floor_xx = 0;
};

WhiteRun white_field(Assignment a, const Grid& g, const Box& b, size_t grains, size_t frames, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> normal;
  std::vector<double> x(3 * grains), dv(3 * grains), m(grains, 1.0);
  VelocityField f(g, a, 2);
  SpectrumOptions keep, sub, raw;
  keep.field = {a, true, false};
  sub.field = {a, true, true};
  raw.field = {a, false, false};
  keep.blocks = sub.blocks = raw.blocks = frames;
  SpectrumEstimator e1(keep, frames), e2(sub, frames), e3(raw, frames);
  CorrelationOptions co;
  co.field = {a, false, false};
  co.blocks = frames;
  CorrelationEstimator ce(co, frames);
  for (size_t t = 0; t < frames; ++t) {
    for (size_t i = 0; i < grains; ++i) {
      const Eigen::Vector3d p = b.from_fractional(Eigen::Vector3d(uni(rng), uni(rng), uni(rng)));
      for (int c = 0; c < 3; ++c) {
        x[3 * i + c] = p[c];
        dv[3 * i + c] = normal(rng);
      }
    }
    f.compute(b, x.data(), dv.data(), m.data(), grains);
    e1.add(f);
    e2.add(f);
    e3.add(f);
    ce.add(f);
  }
  return {e1.result(), e2.result(), e3.result(), ce.result()};
}

// Deconvolved with the shot noise kept, uncorrelated grains give the flat point-grain
// level S per mode: E = shot_noise in every shell, up to the corners of the grid.
// Statistics: each mode's |u_hat_a|^2 is exponential (relative sd 1), so a shell of n
// modes over F frames and 3 components has relative error 1/sqrt(3 n F) (0.6% for
// n = 500, F = 20); the errors used are the measured block errors.
void expect_flat(const WhiteRun& w, const char* name) {
  const auto& r = w.kept;
  size_t checked = 0;
  double worst = 0;
  for (size_t s = 0; s < r.E.size(); ++s) {
    if (r.n_modes[s] < 200) continue;
    const double ratio = r.E[s] / r.shot_noise[s], err = r.E_error[s] / r.shot_noise[s];
    EXPECT_LT(std::abs(ratio - 1), 4 * err)
        << name << " shell " << s + 1 << ": E/S = " << ratio << " +- " << err;
    EXPECT_LT(std::abs(ratio - 1), 0.03) << name << " shell " << s + 1;
    worst = std::max(worst, std::abs(ratio - 1));
    ++checked;
  }
  EXPECT_GE(checked, 8u) << name;
  // Without deconvolution the same grains are far from flat at the grid scale: the
  // test sees the correction (C(m) falls to 1/3 per CIC axis, 2/15 per TSC axis).
  const auto& u = w.undeconvolved;
  double lowest = 1;
  for (size_t s = 0; s < u.E.size(); ++s)
    if (u.n_modes[s] >= 200) lowest = std::min(lowest, u.E_raw[s] / r.shot_noise[s]);
  EXPECT_LT(lowest, 0.6) << name << ": the raw spectrum should drop";
  // With the self term removed nothing is left: E consistent with 0 in every shell.
  const auto& z = w.subtracted;
  for (size_t s = 0; s < z.E.size(); ++s)
    if (z.n_modes[s] >= 200) {
      EXPECT_LT(std::abs(z.E[s]), 4 * z.E_error[s]) << name << " shell " << s + 1 << " after subtraction";
    }
  std::printf("  %s: flat to %.2f%% over %zu shells; raw down to %.2f of flat\n", name, 100 * worst, checked,
              lowest);
}

TEST(Spectrum, DeconvolutionFlattensWhiteFieldCic) {
  const Grid g{15, 18, 21};
  const Box b = make_box(7.5, 9, 10.5, 0, 2.0, 0);
  const auto w = white_field(Assignment::cic, g, b, 20000, 20, 7);
  expect_flat(w, "CIC");
  // Uncorrelated grains on the coarse-grained (CIC) grid: L_xx = 0.75 h along x (h = 0.5
  // here): the resolution floor integral-length reports, measured and computed.
  const auto& L = w.lengths;
  // (Exact but for the k = 0 mode, left out: it shifts R by -1 against R(0) ~ N (2/3)^3,
  // N = 5670 cells, i.e. by about 1e-3.)
  EXPECT_NEAR(L.white_noise_length[0], 0.75 * 0.5, 0.005 * 0.375);
  EXPECT_NEAR(L.length[0], L.white_noise_length[0], 4 * L.length_error[0] + 1e-3);
}

TEST(Spectrum, DeconvolutionFlattensWhiteFieldTsc) {
  const Grid g{15, 18, 21};
  const Box b = make_box(7.5, 9, 10.5, 0, -2.0, 0);
  const auto w = white_field(Assignment::tsc, g, b, 20000, 20, 11);
  expect_flat(w, "TSC");
  const auto& L = w.lengths;
  // TSC: c(w) = 11/20 + 13/30 cos w + 1/60 cos 2w, so R(j h)/R(0) = 1, 13/33, 1/66, 0
  // and L = (1/2 + 13/33 + 1/66) h = 10/11 h.
  // (Less the k = 0 mode: R(0) ~ N (11/20)^3, a shift of about 2e-3.)
  EXPECT_NEAR(L.white_noise_length[0], 10.0 / 11.0 * 0.5, 0.005 * 0.4545);
  EXPECT_NEAR(L.length[0], L.white_noise_length[0], 4 * L.length_error[0] + 1e-3);
}

// Deposition in slabs and mode sums in fixed chunks: the same numbers for any number of
// threads (sizes above the library's thresholds for going parallel).
TEST(Spectrum, SameResultForAnyThreadCount) {
  const Grid g{40, 36, 30};
  const Box b = make_box(20, 18, 15, 0, 7.7, 0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  const size_t n = 40000;
  std::vector<double> x(3 * n), dv(3 * n), m(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = b.from_fractional(Eigen::Vector3d(uni(rng), uni(rng), uni(rng)) * 1.2 -
                                                Eigen::Vector3d::Constant(0.1));
    for (int c = 0; c < 3; ++c) {
      x[3 * i + c] = p[c];
      dv[3 * i + c] = uni(rng) - 0.5;
    }
    m[i] = 0.7 + uni(rng);
  }
  std::vector<std::vector<double>> e;
  for (int threads : {1, 2, 3}) {
    VelocityField f(g, Assignment::tsc, threads);
    f.compute(b, x.data(), dv.data(), m.data(), n);
    const auto s = f.shells({Assignment::tsc, true, true}, 1.0);
    e.push_back(s.energy);
  }
  for (size_t t = 1; t < e.size(); ++t) EXPECT_EQ(e[0], e[t]) << "threads " << t + 1;
}

TEST(Spectrum, RejectsNoGrains) {
  VelocityField f({4, 4, 4}, Assignment::cic, 1);
  const Box b = make_box(1, 1, 1);
  // Bad data is a DataError; a bad grid or kernel name is the caller's argument.
  EXPECT_THROW(f.compute(b, nullptr, nullptr, nullptr, 0), DataError);
  const std::vector<double> x{0.5, 0.5, 0.5}, dv{std::nan(""), 0, 0}, m{1};
  EXPECT_THROW(f.compute(b, x.data(), dv.data(), m.data(), 1), DataError);
  EXPECT_THROW(f.compute(make_box(1, 0, 1), x.data(), x.data(), m.data(), 1), DataError);
  EXPECT_THROW(VelocityField({0, 4, 4}, Assignment::cic, 1), std::invalid_argument);
  EXPECT_THROW(parse_assignment("pcs"), std::invalid_argument);
  // 1e5^3 cells need petabytes: the estimate is there before anything is allocated.
  EXPECT_GT(velocity_field_bytes({100000, 100000, 100000}), 1e15);
  EXPECT_NEAR(velocity_field_bytes({64, 64, 64}) / (64.0 * 64 * 64), 32 + 64 * 33.0 / 64 + 16.0 / 64, 1e-9);
}

// ---- integral lengths ----

TEST(IntegralLength, TrapezoidToFirstZero) {
  const double R[] = {2, 1, -1, 5};
  double r0 = 0;
  // 0.5 (1 + 0.5) + crossing at 1.5: 0.5 * 0.5 * 0.5.
  EXPECT_DOUBLE_EQ(integral_to_first_zero(R, 4, 1.0, &r0), 0.875);
  EXPECT_DOUBLE_EQ(r0, 1.5);
  const double S[] = {1, 0.5, 0.25};
  EXPECT_DOUBLE_EQ(integral_to_first_zero(S, 3, 2.0, &r0), 0.75 * 2 + 0.375 * 2);
  EXPECT_TRUE(std::isnan(r0));
  const double Z[] = {0, 1};
  EXPECT_TRUE(std::isnan(integral_to_first_zero(Z, 2, 1.0)));
}

// R along the physical axes of a tilted cell (z is no grid line there): one cosine mode
// A e cos(k0.x + phi) has R_aa(r e_d) = (A^2 e_a^2 / 2) cos(r k0_d) at every r.
TEST(IntegralLength, SingleModeCorrelationInTiltedCell) {
  const Grid g{20, 15, 10};
  const double lx = 10, ly = 7.5, lz = 5, xz = 0.37 * lx;
  const Box b = make_box(lx, ly, lz, 0, xz, 0);
  const auto x = lattice(b, g);
  const auto rb = reciprocal(b);
  Mode md{2 * rb[0] - 1 * rb[1] + 3 * rb[2], Eigen::Vector3d(0.3, 0.5, -1).normalized(), 0.9, 1.1};
  const auto dv = mode_velocity(b, x, md);
  VelocityField f(g, Assignment::ngp, 1);
  const std::vector<double> m(x.size() / 3, 1.0);
  f.compute(b, x.data(), dv.data(), m.data(), m.size());
  std::vector<double> lines;
  std::array<double, 2> iso{};
  const double dr = 0.173;  // no grid spacing
  const size_t nr = 30;
  f.correlation_lines(raw_options(), dr, nr, lines, iso);
  for (size_t d = 0; d < 3; ++d)
    for (size_t a = 0; a < 3; ++a)
      for (size_t j = 0; j < nr; ++j) {
        const double want = 0.5 * md.amp * md.amp * md.e[static_cast<Eigen::Index>(a)] *
                            md.e[static_cast<Eigen::Index>(a)] *
                            std::cos(static_cast<double>(j) * dr * md.k[static_cast<Eigen::Index>(d)]);
        EXPECT_NEAR(lines[(d * 3 + a) * nr + j], want, 1e-13)
            << "dir " << d << " comp " << a << " r " << static_cast<double>(j) * dr;
      }
  EXPECT_NEAR(iso[0] / iso[1], 1 / md.k.norm(), 1e-13);
}

// An isotropic solenoidal field whose longitudinal correlation is f(r) = exp(-r/l):
// E(k) ~ (k l)^4 / (1 + (k l)^2)^3 (its (3 pi/4) int E/k / int E is exactly l), so
// g(r) = f + r f'/2 = exp(-r/l)(1 - r/(2l)) crosses zero at 2l and integrates to
// l (1 + e^-2)/2 = 0.5677 l there. l = 2, cells of l/8, a cube of 7.9 l.
TEST(IntegralLength, ExponentialCorrelation) {
  constexpr size_t kN = 63;
  const Grid g{kN, kN, kN};
  const double len = 15.75, ell = 2.0, h = len / kN;
  const Box b = make_box(len, len, len);
  auto spec = [&](double k) { return std::pow(k * ell, 4) / std::pow(1 + k * ell * k * ell, 3); };
  FieldGenerator gen(b, g, spec);
  const auto x = lattice(b, g);
  const std::vector<double> m(x.size() / 3, 1.0);
  constexpr size_t kFrames = 16;
  VelocityField f(g, Assignment::ngp, 1);
  CorrelationOptions co;
  co.field = raw_options();
  co.blocks = kFrames;
  CorrelationEstimator est(co, kFrames);
  std::mt19937_64 rng(99);
  for (size_t t = 0; t < kFrames; ++t) {
    const auto dv = gen.draw(rng);
    f.compute(b, x.data(), dv.data(), m.data(), m.size());
    est.add(f);
  }
  const auto r = est.result();
  EXPECT_NEAR(r.dr, h, 1e-15);

  // The ensemble answer of this discrete field, from its prescribed modes: along a grid
  // axis, R_aa(j h e_d) = sum_{m_d} cos(2 pi m_d j/N) sum_{other m} Phi_aa(m).
  const size_t nr = r.r.size();
  ASSERT_EQ(nr, kN / 2 + 1);
  std::vector<double> marginal(9 * kN, 0.0);  // [d][a][m_d index]
  double iso_num = 0, iso_den = 0;
  const double dk = 2 * kPi / len;
  for (size_t i = 0; i < kN; ++i)
    for (size_t j = 0; j < kN; ++j)
      for (size_t l = 0; l < kN; ++l) {
        const size_t idx[3] = {i, j, l};
        const Eigen::Vector3d k = dk * Eigen::Vector3d(static_cast<double>(signed_index(i, kN)),
                                                       static_cast<double>(signed_index(j, kN)),
                                                       static_cast<double>(signed_index(l, kN)));
        const double kk = k.norm();
        if (kk == 0) continue;
        const double phi = spec(kk) / (kk * kk);
        iso_num += 2 * phi / kk;
        iso_den += 2 * phi;
        for (size_t d = 0; d < 3; ++d)
          for (size_t a = 0; a < 3; ++a)
            marginal[(d * 3 + a) * kN + idx[d]] +=
                phi * (1 - k[static_cast<Eigen::Index>(a)] * k[static_cast<Eigen::Index>(a)] / (kk * kk));
      }
  std::vector<double> want(9 * nr, 0.0);
  for (size_t q = 0; q < 9; ++q)
    for (size_t s = 0; s < nr; ++s)
      for (size_t i = 0; i < kN; ++i)
        want[q * nr + s] +=
            marginal[q * kN + i] *
            std::cos(2 * kPi * static_cast<double>(signed_index(i, kN)) * static_cast<double>(s) / kN);
  const double want_iso = 0.75 * kPi * iso_num / iso_den;
  const double exact_l = ell, exact_t = ell * (1 + std::exp(-2.0)) / 2;
  // Discretisation: the grid keeps |k| < pi/h only, and E ~ k^-2 beyond, so R(0) lacks
  // about 16/(3 pi K) of the energy, K = pi l/h = 25: up to 7% (less, the cube holds
  // more than the sphere); the integrals themselves barely change (E/k ~ k^-3).
  constexpr double kDiscretisation = 0.07;
  for (size_t d = 0; d < 3; ++d)
    for (size_t a = 0; a < 3; ++a) {
      const double expect = integral_to_first_zero(&want[(d * 3 + a) * nr], nr, h);
      const double got = r.length[d * 3 + a], err = r.length_error[d * 3 + a];
      const double exact = d == a ? exact_l : exact_t;
      EXPECT_LT(std::abs(got - expect), 4 * err) << "L[" << d << "][" << a << "] = " << got << " +- " << err
                                                 << ", this field's ensemble value " << expect;
      EXPECT_LT(err, 0.06 * exact) << "errors too large for the test to mean anything";
      EXPECT_NEAR(expect / exact, 1.0, kDiscretisation) << "L[" << d << "][" << a << "]";
      EXPECT_NEAR(got / exact, 1.0, kDiscretisation + 4 * err / exact) << "L[" << d << "][" << a << "]";
      std::printf("  L[%zu][%zu] = %.4f +- %.4f (ensemble %.4f, continuum %.4f)\n", d, a, got, err, expect,
                  exact);
    }
  EXPECT_LT(std::abs(r.isotropic - want_iso), 4 * r.isotropic_error);
  EXPECT_NEAR(want_iso / ell, 1.0, 0.03);  // only the energy of E beyond the grid: ~2%
  EXPECT_NEAR(r.isotropic / ell, 1.0, 0.03 + 4 * r.isotropic_error / ell);
  std::printf("  isotropic %.4f +- %.4f (ensemble %.4f, l = %.1f)\n", r.isotropic, r.isotropic_error,
              want_iso, ell);
}

// ---- two integral lengths of one field ----

// L_iso (the grid's (3 pi/4) int E/k / int E) and L_pairs (int_0^{r0} f, f(r) =
// <dv_i . dv_j>/<|dv|^2> over pairs, pair_correlation.hpp) are two definitions, and they
// differ on one and the same field. For ExponentialCorrelation's field (f_L = exp(-r/l)),
// f = (f_L + 2 f_T)/3 = exp(-r/l)(1 - r/(3l)) crosses zero at 3l, so in the continuum
// L_iso = l and L_pairs = l (2 + e^-3)/3: L_iso/L_pairs = 3/(2 + e^-3) = 1.464. Here the
// grains sit on the nodes (NGP, nothing corrected), so the grid holds the grains' own
// velocities and the grid has no effect; both estimators read one field. Each is checked
// against its ensemble value for this discrete field (4 sigma), and that ensemble ratio
// against the continuum: the grid keeps |k| < pi/h only (K = pi l/h = 9.4), but both
// lengths are normalised by the same variance, so the energy the grid lacks cancels to
// first order; what is left (bins, the bridge to the first neighbour at h, the 7 l box) is
// held to 3 %. l = 3 h, a cube of 21 h = 7 l (odd sizes: the generator's rule), 8 frames.
TEST(IntegralLength, GriddedAndPairLengthsOfOneField) {
  constexpr size_t kN = 21, kFrames = 8;
  const Grid g{kN, kN, kN};
  const double len = 21.0, ell = 3.0, h = len / kN;
  const Box b = make_box(len, len, len);
  auto spec = [&](double k) { return std::pow(k * ell, 4) / std::pow(1 + k * ell * k * ell, 3); };
  FieldGenerator gen(b, g, spec);
  const auto x = lattice(b, g);
  const std::vector<double> m(x.size() / 3, 1.0);
  VelocityField f(g, Assignment::ngp, 1);
  CorrelationOptions co;
  co.field = raw_options();
  co.blocks = kFrames;
  CorrelationEstimator grid_est(co, kFrames);
  PairCorrelationOptions po;
  po.dr = h / 20;  // about one lattice shell per populated bin at r ~ 10 h
  po.r_max = len / 2;
  po.blocks = kFrames;
  PairCorrelationEstimator pair_est(po, kFrames);
  // The pairs of a random third of the grains (a ninth of the pairs, the same field):
  // every offset keeps about the same share of pairs, so the ensemble below still holds.
  std::mt19937_64 rng(7);
  std::vector<size_t> pick(m.size());
  for (size_t i = 0; i < pick.size(); ++i) pick[i] = i;
  std::shuffle(pick.begin(), pick.end(), rng);
  pick.resize(pick.size() / 3);
  std::vector<double> xs(3 * pick.size()), dvs(3 * pick.size());
  for (size_t t = 0; t < kFrames; ++t) {
    const auto dv = gen.draw(rng);
    f.compute(b, x.data(), dv.data(), m.data(), m.size());
    grid_est.add(f);
    for (size_t q = 0; q < pick.size(); ++q)
      for (size_t a = 0; a < 3; ++a) {
        xs[3 * q + a] = x[3 * pick[q] + a];
        dvs[3 * q + a] = dv[3 * pick[q] + a];
      }
    pair_est.add(b, xs.data(), dvs.data(), pick.size());
  }
  const auto grid = grid_est.result();
  const auto pairs = pair_est.result();

  // The ensemble: per mode the trace of the spectral tensor, 2 Phi (solenoidal); the
  // correlation at a lattice offset o is C(o) = sum_m 2 Phi(m) cos(2 pi m.o/N), and every
  // grain sees every offset once (odd N: the signed offsets are the minimum images).
  const double dk = 2 * kPi / len;
  std::vector<double> trace(kN * kN * kN, 0.0), cosine(kN);
  for (size_t i = 0; i < kN; ++i) cosine[i] = std::cos(2 * kPi * static_cast<double>(i) / kN);
  double iso_num = 0, iso_den = 0;
  for (size_t i = 0; i < kN * kN * kN; ++i) {
    const Eigen::Vector3d k = dk * Eigen::Vector3d(static_cast<double>(signed_index(i / (kN * kN), kN)),
                                                   static_cast<double>(signed_index(i / kN % kN, kN)),
                                                   static_cast<double>(signed_index(i % kN, kN)));
    const double kk = k.norm();
    if (kk == 0) continue;
    trace[i] = 2 * spec(kk) / (kk * kk);
    iso_num += trace[i] / kk;
    iso_den += trace[i];
  }
  const double want_iso = 0.75 * kPi * iso_num / iso_den;
  std::vector<double> bin_sum(pairs.r.size(), 0.0), bin_n(pairs.r.size(), 0.0);
  const int64_t half = kN / 2;
  for (int64_t a = -half; a <= half; ++a)
    for (int64_t bb = -half; bb <= half; ++bb)
      for (int64_t c = -half; c <= half; ++c) {
        const double r = h * std::sqrt(static_cast<double>(a * a + bb * bb + c * c));
        if (r == 0 || r >= pairs.r_max) continue;
        double cs = 0;
        for (size_t i = 0; i < kN * kN * kN; ++i) {
          if (trace[i] == 0) continue;
          const int64_t phase = signed_index(i / (kN * kN), kN) * a + signed_index(i / kN % kN, kN) * bb +
                                signed_index(i % kN, kN) * c;
          cs += trace[i] * cosine[static_cast<size_t>(((phase % static_cast<int64_t>(kN)) + kN) % kN)];
        }
        const auto bin = static_cast<size_t>(r / po.dr);
        bin_sum[bin] += cs / iso_den;
        bin_n[bin] += 1;
      }
  std::vector<double> want_f(pairs.r.size(), std::nan(""));
  for (size_t q = 0; q < want_f.size(); ++q)
    if (bin_n[q] > 0) want_f[q] = bin_sum[q] / bin_n[q];
  const double want_pairs = integral_from_contact(pairs.r, want_f);

  EXPECT_LT(std::abs(grid.isotropic - want_iso), 4 * grid.isotropic_error)
      << "L_iso " << grid.isotropic << " +- " << grid.isotropic_error << ", ensemble " << want_iso;
  EXPECT_LT(std::abs(pairs.length - want_pairs), 4 * pairs.length_error)
      << "L_pairs " << pairs.length << " +- " << pairs.length_error << ", ensemble " << want_pairs;
  EXPECT_LT(grid.isotropic_error, 0.03 * want_iso) << "errors too large for the test to mean anything";
  EXPECT_LT(pairs.length_error, 0.03 * want_pairs) << "errors too large for the test to mean anything";
  const double continuum = 3 / (2 + std::exp(-3.0));
  EXPECT_NEAR(want_iso / want_pairs / continuum, 1.0, 0.03);
  std::printf("  L_pairs %.4f +- %.4f (ensemble %.4f), L_iso %.4f +- %.4f (ensemble %.4f), l = %.1f\n",
              pairs.length, pairs.length_error, want_pairs, grid.isotropic, grid.isotropic_error, want_iso, ell);
  std::printf("  in units of L_pairs: L_pairs = 1.00, L_iso = %.3f (ensemble %.3f, continuum %.3f)\n",
              grid.isotropic / pairs.length, want_iso / want_pairs, continuum);
}

// ---- the trusted cut ----

// At L = 20 d the shell n = 10 has its centre at 10 (2 pi/20) = pi, the very double
// std::numbers::pi, and pi/d for mean diameters 1 - 1e-15, 1 and 1 + 1e-15 falls a few
// ulp either side of it: the strict k < pi/d trusted that shell for the first only. The
// rule (trusted_shells) counts it for all three, and never shell 11; likewise L = 8 d
// (the demo's box) has 4 trusted shells and an odd L = 7 d has 3.
TEST(Spectrum, TrustedCutDoesNotDependOnTheLastBitsOfTheDiameter) {
  const double len = 20, dk = 2 * kPi / len;
  ASSERT_EQ(10 * dk, kPi) << "the case this test is about: a shell centre at pi exactly";
  const double diameters[3] = {1 - 1e-15, 1.0, 1 + 1e-15};
  ASSERT_TRUE(10 * dk < kPi / diameters[0]) << "the strict rule would trust shell 10 here";
  ASSERT_FALSE(10 * dk < kPi / diameters[2]) << "and not here";
  const Box b = make_box(len, len, len);
  const Grid g{16, 16, 16};  // |k| up to 8 sqrt(3) dk: 14 shells
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> normal;
  constexpr size_t kGrains = 400;
  std::vector<double> x(3 * kGrains), dv(3 * kGrains), m(kGrains, 1.0);
  for (size_t i = 0; i < kGrains; ++i) {
    const Eigen::Vector3d p = b.from_fractional(Eigen::Vector3d(uni(rng), uni(rng), uni(rng)));
    for (int c = 0; c < 3; ++c) {
      x[3 * i + c] = p[c];
      dv[3 * i + c] = normal(rng);
    }
  }
  VelocityField f(g, Assignment::cic, 1);
  f.compute(b, x.data(), dv.data(), m.data(), kGrains);
  for (double d : diameters) {
    EXPECT_EQ(trusted_shells(dk, kPi / d), 10u) << "d = 1 + " << d - 1;
    EXPECT_EQ(trusted_shells(2 * kPi / 8, kPi / d), 4u) << "d = 1 + " << d - 1;
    EXPECT_EQ(trusted_shells(2 * kPi / 7, kPi / d), 3u) << "d = 1 + " << d - 1;
    SpectrumOptions so;
    so.k_trusted = kPi / d;
    SpectrumEstimator est(so, 1);
    est.add(f);
    const auto r = est.result();
    ASSERT_EQ(r.dk, dk);
    ASSERT_GT(r.trusted.size(), 11u);
    for (size_t s = 0; s < r.trusted.size(); ++s)
      EXPECT_EQ(r.trusted[s], s < 10 ? 1 : 0) << "shell " << s + 1 << ", d = 1 + " << d - 1;
  }
  EXPECT_EQ(trusted_shells(dk, std::numeric_limits<double>::infinity()), std::numeric_limits<size_t>::max());
  EXPECT_EQ(trusted_shells(dk, 0.5 * dk), 0u);
  EXPECT_THROW(trusted_shells(0, 1), std::invalid_argument);
}

}  // namespace
