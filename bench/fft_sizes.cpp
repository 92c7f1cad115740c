// bench_fft_sizes: one FFTW r2c transform's time for each of the sizes msd::fft_size
// could pick, as msd::TensorFFT plans it (FFTW_ESTIMATE: FFTW_MEASURE would pick plans
// by timing, and the bytes of a result would change from run to run). The default
// sizes are those of msd-tensor at T = 2001 (whole run: 2T-1 = 4001 padded to 4032
// with 7-smooth sizes or 4096 with 2^a 3^b; its 250-frame blocks: 499 to 500 or 512).
// Each size: the best of --repeat rounds of enough transforms for ~4 M points.
// usage: bench_fft_sizes [--sizes 4032,4096,500,512] [--repeat 5]
#include <fftw3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <vector>

#include "grantraj/msd.hpp"

int main(int argc, char** argv) {
  CLI::App app{"FFTW r2c time per transform for msd-tensor's padded sizes"};
  std::vector<int> sizes = {4032, 4096, 500, 512};
  int repeat = 5;
  app.add_option("--sizes", sizes, "transform sizes")->delimiter(',');
  app.add_option("--repeat", repeat, "rounds; the best is reported")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  std::printf("msd::fft_size: 2*2001-1 -> %zu, 2*250-1 -> %zu\n", grantraj::msd::fft_size(4001),
              grantraj::msd::fft_size(499));
  std::printf("%8s %12s\n", "size", "us/transform");
  for (int n : sizes) {
    double* in = fftw_alloc_real(static_cast<size_t>(n));
    fftw_complex* out = fftw_alloc_complex(static_cast<size_t>(n / 2 + 1));
    const fftw_plan p = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
    for (int i = 0; i < n; ++i) in[i] = i < n / 2 ? 0.1 * (i % 7) : 0.0;  // half data, half padding
    const int reps = std::max(1, 4000000 / n);
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) fftw_execute_dft_r2c(p, in, out);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps);
    }
    std::printf("%8d %12.2f\n", n, best * 1e6);
    fftw_destroy_plan(p);
    fftw_free(in);
    fftw_free(out);
  }
  return 0;
}
