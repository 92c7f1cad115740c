// What a synchronisation costs on this machine: a futex wake-up with no waiter (the
// system call libgomp's barriers end in), an OpenMP region's fork and join, an OpenMP
// barrier, and the generator's SpinBarrier, with 2 threads (bench/README.md section 6).
//   taskset -c 0,1 build-bench/bench/bench_sync_cost [--reps 100000]
#include <linux/futex.h>
#include <omp.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "grantraj/generator/spin_barrier.hpp"

int main(int argc, char** argv) {
  CLI::App app{"synchronisation costs: futex wake, OpenMP fork+join and barrier, SpinBarrier"};
  int reps = 100000, rounds = 3;
  app.add_option("--reps", reps, "repetitions per measurement")->capture_default_str();
  app.add_option("--rounds", rounds, "measurements of each")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const double n = reps;
  int word = 0;
  volatile int sink = 0;
  grantraj::gen::SpinBarrier spin;
  std::printf("%-8s %-12s %-14s %-14s %-14s (us each, 2 threads)\n", "round", "futex_wake", "omp_fork_join",
              "omp_barrier", "spin_barrier");
  for (int r = 1; r <= rounds; ++r) {
    double t0 = omp_get_wtime();
    for (int i = 0; i < reps; ++i) syscall(SYS_futex, &word, FUTEX_WAKE_PRIVATE, 0x7fffffff, nullptr, nullptr, 0);
    double t1 = omp_get_wtime();
    for (int i = 0; i < reps; ++i) {
#pragma omp parallel num_threads(2)
      sink = sink + 1;
    }
    double t2 = omp_get_wtime();
#pragma omp parallel num_threads(2)
    for (int i = 0; i < reps; ++i) {
#pragma omp barrier
    }
    double t3 = omp_get_wtime();
#pragma omp parallel num_threads(2)
    for (int i = 0; i < reps; ++i) spin.wait(2);
    double t4 = omp_get_wtime();
    std::printf("%-8d %-12.3f %-14.3f %-14.3f %-14.3f\n", r, 1e6 * (t1 - t0) / n, 1e6 * (t2 - t1) / n,
                1e6 * (t3 - t2) / n, 1e6 * (t4 - t3) / n);
  }
  return 0;
}
