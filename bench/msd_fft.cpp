// bench_msd_fft: the compute part of msd-tensor alone (no HDF5, no page faults of the
// input), on one thread, for the proposals in bench/README.md ("MSD throughput").
//
// Input: N synthetic random walks of T frames ([N][T][3], drawn once, not timed).
// Every variant produces the particle-summed MSD tensor over the whole run and over
// `--blocks` time blocks, exactly what msd::compute accumulates (msd.cpp), and is checked
// against the first:
//   lib          msd::TensorFFT::add per particle and per block, as msd::compute calls it:
//                3 r2c + 6 c2r transforms of size M = fft_size(2T-1) per particle
//                (FFTW_ESTIMATE plans);
//   same/measure the same algorithm re-implemented here with FFTW_MEASURE plans (the
//                planning flag alone);
//   accum        the proposal: the inverse FFT is linear, so sum the six cross spectra
//                2 Re(conj(A) B) and the lag-0 products x_k y_k over the particles, and run
//                the six c2r transforms and the Q recursion once per result at the end:
//                3 r2c per particle instead of 9 transforms (ESTIMATE plans);
//   accum/meas   the same with FFTW_MEASURE plans;
//   accum/pow2   accum with M = the next power of two >= 2T-1 instead of 2^a3^b5^c7^d.
// Prints a table: best wall time of --repeat runs, per particle, the speed-up against
// lib, and the largest relative difference from lib, or with --direct-ref from
// msd::add_direct (the O(T^2) sums), normalised by sqrt(M_aa M_bb), over lags >= 1.
// Planning time (FFTW_MEASURE, per plan set) is reported separately.
#include <fftw3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "grantraj/msd.hpp"

namespace {

namespace msd = grantraj::msd;

double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

size_t pow2_at_least(size_t n) {
  size_t m = 1;
  while (m < n) m <<= 1;
  return m;
}

// Plans and buffers for one series length; `accumulate` chooses the algorithm.
class Engine {
 public:
  Engine(size_t t, size_t m, unsigned flags) : t_(t), m_(m), h_(m / 2 + 1) {
    in_ = fftw_alloc_real(m_);
    out_ = fftw_alloc_real(m_);
    for (auto& s : spec_) s = fftw_alloc_complex(h_);
    cross_ = fftw_alloc_complex(h_);
    const double p0 = wall();
    forward_ = fftw_plan_dft_r2c_1d(static_cast<int>(m_), in_, spec_[0], flags);
    backward_ = fftw_plan_dft_c2r_1d(static_cast<int>(m_), cross_, out_, flags);
    plan_s_ = wall() - p0;
    centered_.resize(3 * t_);
    sum_spec_.assign(6 * h_, 0.0);  // real cross spectra (the imaginary part is zero)
    sum_prod_.assign(6 * t_, 0.0);
  }
  ~Engine() {
    fftw_destroy_plan(forward_);
    fftw_destroy_plan(backward_);
    fftw_free(in_);
    fftw_free(out_);
    for (auto& s : spec_) fftw_free(s);
    fftw_free(cross_);
  }
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;
  double plan_seconds() const { return plan_s_; }

  // series[T][3] (stride 3): the three forward transforms of the centred components.
  void forward(const double* series) {
    for (int d = 0; d < 3; ++d) {
      double mean = 0;
      for (size_t k = 0; k < t_; ++k) mean += series[3 * k + d];
      mean /= static_cast<double>(t_);
      double* c = &centered_[static_cast<size_t>(d) * t_];
      for (size_t k = 0; k < t_; ++k) c[k] = series[3 * k + d] - mean;
      std::memcpy(in_, c, t_ * sizeof(double));
      std::fill(in_ + t_, in_ + m_, 0.0);
      fftw_execute_dft_r2c(forward_, in_, spec_[d]);
    }
  }

  // The current algorithm: six c2r transforms per particle, adds M_ab(m) into acc[m*6+c].
  void add_per_particle(const double* series, double* acc) {
    forward(series);
    const double inv_m = 1.0 / static_cast<double>(m_);
    for (size_t c = 0; c < 6; ++c) {
      const auto [a, b] = msd::kPairs[c];
      const fftw_complex* A = spec_[a];
      const fftw_complex* B = spec_[b];
      for (size_t j = 0; j < h_; ++j) {
        cross_[j][0] = 2.0 * (A[j][0] * B[j][0] + A[j][1] * B[j][1]);
        cross_[j][1] = 0.0;
      }
      fftw_execute_dft_c2r(backward_, cross_, out_);
      const double* x = &centered_[static_cast<size_t>(a) * t_];
      const double* y = &centered_[static_cast<size_t>(b) * t_];
      double q = 0;
      for (size_t k = 0; k < t_; ++k) q += x[k] * y[k];
      q *= 2;
      for (size_t m = 0; m < t_; ++m) {
        if (m > 0) q -= x[m - 1] * y[m - 1] + x[t_ - m] * y[t_ - m];
        acc[m * 6 + c] += (q - out_[m] * inv_m) / static_cast<double>(t_ - m);
      }
    }
  }

  // The proposal, per particle: accumulate the cross spectra and the products x_k y_k.
  void accumulate(const double* series) {
    forward(series);
    for (size_t c = 0; c < 6; ++c) {
      const auto [a, b] = msd::kPairs[c];
      const fftw_complex* A = spec_[a];
      const fftw_complex* B = spec_[b];
      double* s = &sum_spec_[c * h_];
      for (size_t j = 0; j < h_; ++j) s[j] += 2.0 * (A[j][0] * B[j][0] + A[j][1] * B[j][1]);
      const double* x = &centered_[static_cast<size_t>(a) * t_];
      const double* y = &centered_[static_cast<size_t>(b) * t_];
      double* p = &sum_prod_[c * t_];
      for (size_t k = 0; k < t_; ++k) p[k] += x[k] * y[k];
    }
  }
  // ... and once at the end: six c2r transforms and the Q recursion on the sums.
  void finish(double* acc) {
    const double inv_m = 1.0 / static_cast<double>(m_);
    for (size_t c = 0; c < 6; ++c) {
      for (size_t j = 0; j < h_; ++j) {
        cross_[j][0] = sum_spec_[c * h_ + j];
        cross_[j][1] = 0.0;
      }
      fftw_execute_dft_c2r(backward_, cross_, out_);
      const double* p = &sum_prod_[c * t_];
      double q = 0;
      for (size_t k = 0; k < t_; ++k) q += p[k];
      q *= 2;
      for (size_t m = 0; m < t_; ++m) {
        if (m > 0) q -= p[m - 1] + p[t_ - m];
        acc[m * 6 + c] += (q - out_[m] * inv_m) / static_cast<double>(t_ - m);
      }
    }
    std::fill(sum_spec_.begin(), sum_spec_.end(), 0.0);
    std::fill(sum_prod_.begin(), sum_prod_.end(), 0.0);
  }

 private:
  size_t t_, m_, h_;
  double* in_;
  double* out_;
  fftw_complex* spec_[3];
  fftw_complex* cross_;
  fftw_plan forward_, backward_;
  double plan_s_ = 0;
  std::vector<double> centered_, sum_spec_, sum_prod_;
};

struct Out {
  std::vector<double> full;                 // [T][6], summed over particles
  std::vector<std::vector<double>> blocks;  // per block [Tb][6]
};

double max_rel(const std::vector<double>& ref, const std::vector<double>& x, size_t t) {
  double worst = 0;
  for (size_t m = 1; m < t; ++m)
    for (size_t c = 0; c < 6; ++c) {
      const auto [a, b] = msd::kPairs[c];
      const double scale = std::sqrt(std::abs(ref[m * 6 + static_cast<size_t>(a)] * ref[m * 6 + static_cast<size_t>(b)]));
      if (scale > 0) worst = std::max(worst, std::abs(x[m * 6 + c] - ref[m * 6 + c]) / scale);
    }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"msd-tensor's FFT work alone, one thread: the current scheme against proposals"};
  size_t t = 5000, n = 1078, nblocks = 8;
  int repeat = 3;
  bool direct_ref = false;
  app.add_option("--frames", t, "T")->capture_default_str();
  app.add_option("--particles", n, "N")->capture_default_str();
  app.add_option("--blocks", nblocks, "time blocks, as msd-tensor --blocks")->capture_default_str();
  app.add_option("--repeat", repeat, "runs per variant, the best is reported")->capture_default_str();
  app.add_flag("--direct-ref", direct_ref, "also run msd::add_direct (O(T^2)) once and measure every variant against it");
  CLI11_PARSE(app, argc, argv);
  if (t < 8 || n < 1) {
    std::fprintf(stderr, "bench_msd_fft: need T >= 8 and N >= 1\n");
    return 2;
  }
  const size_t tb = nblocks > 1 ? t / nblocks : 0;
  const size_t nb = tb >= 2 ? nblocks : 0;

  // Random walks, D = 0.01 per axis with 2 time units per frame (as make_lammps_dump.py).
  std::vector<double> data(n * t * 3);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> step(0.0, std::sqrt(2 * 0.01 * 2.0));
  for (size_t i = 0; i < n; ++i) {
    double p[3] = {0, 0, 0};
    for (size_t k = 0; k < t; ++k)
      for (int d = 0; d < 3; ++d) data[(i * t + k) * 3 + static_cast<size_t>(d)] = (p[d] += step(rng));
  }

  struct Variant {
    std::string name;
    std::function<Out()> run;
  };
  auto fresh = [&] {
    Out o;
    o.full.assign(t * 6, 0.0);
    o.blocks.assign(nb, std::vector<double>(tb * 6, 0.0));
    return o;
  };
  double plan_measure_full = 0, plan_measure_block = 0;
  auto per_particle = [&](unsigned flags, bool lib) {
    return [&, flags, lib] {
      Out o = fresh();
      if (lib) {
        msd::TensorFFT f(t);
        std::unique_ptr<msd::TensorFFT> bf;
        if (nb) bf = std::make_unique<msd::TensorFFT>(tb);
        for (size_t i = 0; i < n; ++i) {
          const double* s = &data[i * t * 3];
          f.add(s, o.full.data());
          for (size_t b = 0; b < nb; ++b) bf->add(s + 3 * b * tb, o.blocks[b].data());
        }
      } else {
        Engine f(t, msd::fft_size(2 * t - 1), flags);
        std::unique_ptr<Engine> bf;
        if (nb) bf = std::make_unique<Engine>(tb, msd::fft_size(2 * tb - 1), flags);
        if (flags & FFTW_MEASURE) {
          plan_measure_full = f.plan_seconds();
          plan_measure_block = bf ? bf->plan_seconds() : 0;
        }
        for (size_t i = 0; i < n; ++i) {
          const double* s = &data[i * t * 3];
          f.add_per_particle(s, o.full.data());
          for (size_t b = 0; b < nb; ++b) bf->add_per_particle(s + 3 * b * tb, o.blocks[b].data());
        }
      }
      return o;
    };
  };
  // The accumulating scheme: the whole run and each block need their own sums.
  auto accum = [&](unsigned flags, bool pow2) {
    return [&, flags, pow2] {
      Out o = fresh();
      const size_t mf = pow2 ? pow2_at_least(2 * t - 1) : msd::fft_size(2 * t - 1);
      const size_t mb = pow2 ? pow2_at_least(2 * std::max<size_t>(tb, 1) - 1) : msd::fft_size(2 * std::max<size_t>(tb, 1) - 1);
      Engine f(t, mf, flags);
      std::vector<std::unique_ptr<Engine>> bf;
      for (size_t b = 0; b < nb; ++b) bf.push_back(std::make_unique<Engine>(tb, mb, flags));
      for (size_t i = 0; i < n; ++i) {
        const double* s = &data[i * t * 3];
        f.accumulate(s);
        for (size_t b = 0; b < nb; ++b) bf[b]->accumulate(s + 3 * b * tb);
      }
      f.finish(o.full.data());
      for (size_t b = 0; b < nb; ++b) bf[b]->finish(o.blocks[b].data());
      return o;
    };
  };
  std::vector<Variant> variants = {
      {"lib: msd::TensorFFT::add (ESTIMATE)", per_particle(FFTW_ESTIMATE, true)},
      {"same algorithm, FFTW_MEASURE", per_particle(FFTW_MEASURE, false)},
      {"accum: spectra summed, ESTIMATE", accum(FFTW_ESTIMATE, false)},
      {"accum, FFTW_MEASURE", accum(FFTW_MEASURE, false)},
      {"accum, ESTIMATE, M = power of 2", accum(FFTW_ESTIMATE, true)},
  };
  // Plan once with MEASURE before timing, so that wisdom makes later MEASURE plans cheap
  // and planning is not in the timed runs (its cost is reported on its own).
  {
    const double p0 = wall();
    Engine warm(t, msd::fft_size(2 * t - 1), FFTW_MEASURE);
    const double p1 = wall();
    if (nb) Engine warmb(tb, msd::fft_size(2 * tb - 1), FFTW_MEASURE);
    std::printf("FFTW_MEASURE planning, first time: M = %zu: %.3f s (both plans); M = %zu: %.3f s\n",
                msd::fft_size(2 * t - 1), p1 - p0, nb ? msd::fft_size(2 * tb - 1) : 0, wall() - p1);
  }
  std::vector<double> best(variants.size(), 1e300);
  std::vector<Out> results(variants.size());
  for (int r = 0; r < repeat; ++r)
    for (size_t v = 0; v < variants.size(); ++v) {
      const double w0 = wall();
      results[v] = variants[v].run();
      best[v] = std::min(best[v], wall() - w0);
    }
  std::printf("T = %zu, N = %zu, %zu blocks of %zu; one thread; best of %d; M = %zu (blocks %zu), pow2 %zu (%zu)\n", t, n,
              nb, tb, repeat, msd::fft_size(2 * t - 1), nb ? msd::fft_size(2 * tb - 1) : 0, pow2_at_least(2 * t - 1),
              nb ? pow2_at_least(2 * tb - 1) : 0);
  const Out* ref = &results[0];
  Out direct;
  double direct_s = 0;
  if (direct_ref) {
    direct = fresh();
    const double w0 = wall();
    for (size_t i = 0; i < n; ++i) {
      const double* s = &data[i * t * 3];
      msd::add_direct(s, t, direct.full.data());
      for (size_t b = 0; b < nb; ++b) msd::add_direct(s + 3 * b * tb, tb, direct.blocks[b].data());
    }
    direct_s = wall() - w0;
    ref = &direct;
  }
  std::printf("%-40s %9s %12s %9s %12s\n", "variant", "best s", "us/particle", "speed-up",
              direct_ref ? "rel vs direct" : "rel vs lib");
  for (size_t v = 0; v < variants.size(); ++v) {
    double rel = max_rel(ref->full, results[v].full, t);
    for (size_t b = 0; b < nb; ++b) rel = std::max(rel, max_rel(ref->blocks[b], results[v].blocks[b], tb));
    std::printf("%-40s %9.3f %12.1f %9.2f %12.1e\n", variants[v].name.c_str(), best[v],
                1e6 * best[v] / static_cast<double>(n), best[0] / best[v], rel);
  }
  if (direct_ref)
    std::printf("%-40s %9.3f %12.1f %9.2f %12s\n", "msd::add_direct (one run)", direct_s,
                1e6 * direct_s / static_cast<double>(n), best[0] / direct_s, "-");
  std::printf("(in-run MEASURE planning with wisdom present: full %.4f s, block %.4f s)\n", plan_measure_full,
              plan_measure_block);
  return 0;
}
