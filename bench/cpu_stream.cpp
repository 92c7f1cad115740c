// How alike this machine's CPUs are for loads and stores: a read-modify-write stream
// (a[i] += c b[i], 1.3 MB, in L2/L3) and a multiply chain (the clock alone), run on the
// CPU the caller pins it to (bench/README.md section 6):
//   for c in 0 1; do taskset -c $c build-bench/bench/bench_cpu_stream; done
#include <chrono>
#include <cstdio>
#include <vector>

int main() {
  using clock = std::chrono::steady_clock;
  const size_t n = 85000;  // two arrays of 680 kB
  std::vector<double> a(n, 1.0), b(n, 2.0);
  const int rounds = 2000;
  const auto t0 = clock::now();
  for (int r = 0; r < rounds; ++r)
    for (size_t i = 0; i < n; ++i) a[i] += 1e-9 * b[i];
  const auto t1 = clock::now();
  double x = 1.0;
  const long chain = 300000000;
  for (long i = 0; i < chain; ++i) x *= 1.0000001;
  const auto t2 = clock::now();
  const double stream = std::chrono::duration<double, std::nano>(t1 - t0).count() / (rounds * static_cast<double>(n));
  const double mul = std::chrono::duration<double, std::nano>(t2 - t1).count() / static_cast<double>(chain);
  std::printf("stream a[i] += c*b[i]: %.2f ns/element   multiply chain: %.3f ns/multiply   (%g)\n", stream, mul,
              a[7] + x);
}
