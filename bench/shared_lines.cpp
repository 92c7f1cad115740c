// What a cache line shared between the two cores costs the core that writes it: thread 0
// runs a kick-like pass (three arrays of 13000 doubles updated in place, four read), and
// thread 1 reads a fraction of those arrays' lines between two passes, as the other
// thread's force passes read the grains at the slab interfaces (bench/README.md section 6).
//   taskset -c 0,1 build-bench/bench/bench_shared_lines [--fractions 0 0.2 1] [--iterations 10000]
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <vector>

#include "grantraj/generator/spin_barrier.hpp"

namespace {

// Thread 0's pass per iteration, in microseconds, with thread 1 reading `fraction` of the lines.
double pass_us(double fraction, int iterations) {
  const size_t n = 13000;
  std::vector<double> v(n, 1), w(n, 1), x(n, 1), f(n, 1e-9), t(n, 1e-9), a(n, 1e-3), b(n, 1e-3);
  grantraj::gen::SpinBarrier barrier;
  double seconds = 0, sink = 0;
#pragma omp parallel num_threads(2)
  {
    const int me = omp_get_thread_num();
    for (int it = 0; it < iterations; ++it) {
      if (me == 0) {
        const double start = omp_get_wtime();
        double* __restrict V = v.data();
        double* __restrict W = w.data();
        double* __restrict X = x.data();
        const double* __restrict F = f.data();
        const double* __restrict T = t.data();
        const double* __restrict A = a.data();
        const double* __restrict B = b.data();
#pragma omp simd
        for (size_t k = 0; k < n; ++k) {
          const double vk = V[k] + A[k] * F[k];
          V[k] = vk;
          W[k] += B[k] * T[k];
          X[k] += 1e-3 * vk;
        }
        seconds += omp_get_wtime() - start;
      }
      barrier.wait(2);
      if (me == 1) {
        double s = 0;
        const auto m = static_cast<size_t>(fraction * static_cast<double>(n));
        for (size_t k = 0; k < m; k += 8) s += v[k] + w[k] + x[k];  // one load a line of each
        sink += s;
      }
      barrier.wait(2);
    }
  }
  if (sink < 0) std::printf("(%g)\n", sink);
  return 1e6 * seconds / iterations;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"the writer's cost of cache lines the other core has read"};
  std::vector<double> fractions = {0, 0.2, 1};
  int iterations = 10000;
  app.add_option("--fractions", fractions, "fractions of the lines thread 1 reads")->capture_default_str();
  app.add_option("--iterations", iterations, "passes timed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const double lines = 3 * 13000 / 8.0;
  const double alone = pass_us(0, iterations);
  std::printf("%-9s %-9s %-10s %s\n", "fraction", "lines", "pass_us", "ns per shared line");
  for (double fr : fractions) {
    const double us = fr == 0 ? alone : pass_us(fr, iterations);
    if (fr > 0)
      std::printf("%-9.2f %-9.0f %-10.2f %.1f\n", fr, fr * lines, us, 1e3 * (us - alone) / (fr * lines));
    else
      std::printf("%-9.2f %-9.0f %-10.2f -\n", fr, 0.0, us);
  }
  return 0;
}
