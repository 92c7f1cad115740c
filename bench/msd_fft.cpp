// bench_msd_fft: the compute part of msd-tensor alone (no HDF5, no page faults of the
// input), on one thread, for bench/README.md ("MSD throughput").
//
// Input: N synthetic random walks of T frames (drawn once, not timed). Every variant
// is the library's own code and produces the MSD tensor over the whole run and over
// `--blocks` time blocks; each is checked against the first:
//   compute      msd::compute on one thread, as msd-tensor calls it (its read callback
//                copies the walks from memory into its block buffer);
//   summed       msd::TensorFFT::add per particle and result once per sum (whole run,
//                each block): 3 r2c per particle and series, 6 c2r per sum;
//   per particle msd::TensorFFT::add and result for every particle: 6 c2r per particle
//                as well, the cost of not summing the spectra first.
// Prints the best wall time of --repeat runs, per particle, the speed-up against the
// first, and the largest relative difference from it, or with --direct-ref from
// msd::add_direct (the O(T^2) definition, an independent check of the FFT scheme),
// normalised by sqrt(M_aa M_bb), over lags >= 1.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "grantraj/msd.hpp"

namespace {

namespace msd = grantraj::msd;

double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

//! Particle sums, as TensorFFT adds them: whole run [T][6], each block [Tb][6].
struct Sums {
  std::vector<double> full;
  std::vector<std::vector<double>> blocks;
  Sums(size_t t, size_t nb, size_t tb) : full(t * 6, 0.0), blocks(nb, std::vector<double>(tb * 6, 0.0)) {}
};

//! The walks: particle i's series [T][3] at data[i * T * 3].
struct Walks {
  size_t t, n, nb, tb;
  std::vector<double> data;
  const double* series(size_t i) const { return &data[i * t * 3]; }
};

Walks random_walks(size_t t, size_t n, size_t nblocks) {
  const size_t tb = nblocks > 1 ? t / nblocks : 0;  // as msd::compute cuts the blocks
  Walks w{t, n, tb >= 2 ? nblocks : 0, tb, std::vector<double>(n * t * 3)};
  // D = 0.01 per axis with 2 time units per frame (as make_lammps_dump.py).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> step(0.0, std::sqrt(2 * 0.01 * 2.0));
  for (size_t i = 0; i < n; ++i) {
    double p[3] = {0, 0, 0};
    for (size_t k = 0; k < t; ++k)
      for (size_t d = 0; d < 3; ++d) w.data[(i * t + k) * 3 + d] = (p[d] += step(rng));
  }
  return w;
}

Sums with_compute(const Walks& w) {
  msd::Options opt;
  opt.blocks = std::max<size_t>(w.nb, 1);
  opt.threads = 1;
  auto read = [&](size_t p0, size_t p1, double* out) {  // out [T][p1-p0][3]
    for (size_t k = 0; k < w.t; ++k)
      for (size_t i = p0; i < p1; ++i) std::memcpy(&out[(k * (p1 - p0) + i - p0) * 3], &w.series(i)[3 * k], 24);
  };
  const msd::Result r = msd::compute(w.t, w.n, read, opt);
  // Particle averages back to sums, so that every variant compares alike.
  Sums s(w.t, w.nb, w.tb);
  const double n = static_cast<double>(w.n);
  for (size_t j = 0; j < s.full.size(); ++j) s.full[j] = r.full[j] * n;
  for (size_t b = 0; b < w.nb; ++b)
    for (size_t j = 0; j < s.blocks[b].size(); ++j) s.blocks[b][j] = r.blocks[b][j] * n;
  return s;
}

//! TensorFFT: `each` takes the result after every particle, else once per sum.
Sums with_tensor_fft(const Walks& w, bool each) {
  Sums s(w.t, w.nb, w.tb);
  msd::TensorFFT f(w.t);
  std::vector<std::unique_ptr<msd::TensorFFT>> bf;
  for (size_t b = 0; b < w.nb; ++b) bf.push_back(std::make_unique<msd::TensorFFT>(w.tb));
  for (size_t i = 0; i < w.n; ++i) {
    const double* x = w.series(i);
    f.add(x);
    if (each) f.result(s.full.data());
    for (size_t b = 0; b < w.nb; ++b) {
      bf[b]->add(x + 3 * b * w.tb);
      if (each) bf[b]->result(s.blocks[b].data());
    }
  }
  f.result(s.full.data());
  for (size_t b = 0; b < w.nb; ++b) bf[b]->result(s.blocks[b].data());
  return s;
}

Sums with_direct(const Walks& w) {
  Sums s(w.t, w.nb, w.tb);
  for (size_t i = 0; i < w.n; ++i) {
    msd::add_direct(w.series(i), w.t, s.full.data());
    for (size_t b = 0; b < w.nb; ++b) msd::add_direct(w.series(i) + 3 * b * w.tb, w.tb, s.blocks[b].data());
  }
  return s;
}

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

double max_rel(const Sums& ref, const Sums& x, const Walks& w) {
  double rel = max_rel(ref.full, x.full, w.t);
  for (size_t b = 0; b < w.nb; ++b) rel = std::max(rel, max_rel(ref.blocks[b], x.blocks[b], w.tb));
  return rel;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"msd-tensor's FFT work alone, one thread, through the library's entry points"};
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
  const Walks w = random_walks(t, n, nblocks);
  struct Variant {
    std::string name;
    std::function<Sums()> run;
  };
  const std::vector<Variant> variants = {
      {"msd::compute, one thread", [&] { return with_compute(w); }},
      {"TensorFFT::add, result per sum", [&] { return with_tensor_fft(w, false); }},
      {"TensorFFT::add, result per particle", [&] { return with_tensor_fft(w, true); }},
  };
  std::vector<double> best(variants.size(), 1e300);
  std::vector<Sums> results;
  for (int r = 0; r < repeat; ++r)
    for (size_t v = 0; v < variants.size(); ++v) {
      const double w0 = wall();
      Sums s = variants[v].run();
      best[v] = std::min(best[v], wall() - w0);
      if (r == 0) results.push_back(std::move(s));
    }
  std::printf("T = %zu, N = %zu, %zu blocks of %zu; one thread; best of %d; M = %zu (blocks %zu)\n", t, n, w.nb,
              w.tb, repeat, msd::fft_size(2 * t - 1), w.nb ? msd::fft_size(2 * w.tb - 1) : 0);
  double direct_s = 0;
  std::optional<Sums> direct;
  if (direct_ref) {
    const double w0 = wall();
    direct = with_direct(w);
    direct_s = wall() - w0;
  }
  const Sums& ref = direct ? *direct : results[0];
  std::printf("%-42s %9s %12s %9s %12s\n", "variant", "best s", "us/particle", "speed-up",
              direct_ref ? "rel vs direct" : "rel vs first");
  for (size_t v = 0; v < variants.size(); ++v)
    std::printf("%-42s %9.3f %12.1f %9.2f %12.1e\n", variants[v].name.c_str(), best[v],
                1e6 * best[v] / static_cast<double>(n), best[0] / best[v], max_rel(ref, results[v], w));
  if (direct_ref)
    std::printf("%-42s %9.3f %12.1f %9.2f %12s\n", "msd::add_direct (one run)", direct_s,
                1e6 * direct_s / static_cast<double>(n), best[0] / direct_s, "-");
  return 0;
}
