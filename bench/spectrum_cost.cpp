// bench_spectrum_cost: what `grantraj spectrum` costs per frame against a bare FFTW
// transform of the same grid, measured side by side in one run (issue 5: target within
// 3x, deposition included).
//
// Input: a dense granular-like frame drawn once (not timed): grains uniform in a
// tilted cell (xz = 0.3 L) at the number density of phi = 0.55 (1.05 per d^3), random
// velocities, unit masses; cells of d/2 (the tool's default grid), so grains = 0.13
// per cell.
// Cases, each the best of --repeat rounds (every case runs once per round):
//   r2c x1     one fftw r2c of the N1 N2 N3 real grid (FFTW_ESTIMATE, as the library)
//   r2c x3     the three momentum components in one plan_many: the FFT work the
//              spectrum cannot avoid
//   compute    VelocityField::compute: fractional coordinates, kernel nodes, bucketing,
//              deposition (mass + 3 momentum grids), scaling, the x3 transform
//   spectrum   compute + SpectrumEstimator::add (the mode loop into shells): one frame of
//              `grantraj spectrum` without the HDF5 read
// and the ratios spectrum / r2c x1 and spectrum / r2c x3.
#include <fftw3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "grantraj/spectrum.hpp"

namespace {

double wall() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Case {
  std::string name;
  double best = std::numeric_limits<double>::infinity();
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"spectrum cost per frame against a bare FFTW r2c transform of the same grid"};
  std::vector<size_t> sizes{32, 64, 96, 128};
  size_t repeat = 5;
  int threads = 1;
  std::string assignment = "cic";
  app.add_option("--grid", sizes, "grid sizes N (N^3 nodes, cells of d/2)")->capture_default_str();
  app.add_option("--repeat", repeat, "rounds (best of)")->capture_default_str();
  app.add_option("--threads", threads, "threads of the library and of FFTW")->capture_default_str();
  app.add_option("--assignment", assignment, "ngp, cic or tsc")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const grantraj::Assignment a = grantraj::parse_assignment(assignment);
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
  fftw_init_threads();
#endif

  std::printf("%6s %9s %11s %11s %11s %11s %9s %9s\n", "N", "grains", "r2c x1 ms", "r2c x3 ms", "compute ms",
              "spectrum ms", "vs x1", "vs x3");
  for (size_t n : sizes) {
    const double h = 0.5, len = h * static_cast<double>(n);
    grantraj::Box box;
    box.edges << len, 0, 0, 0, len, 0, 0.3 * len, 0, len;
    const size_t grains = static_cast<size_t>(1.05 * len * len * len);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> uni(0, 1);
    std::normal_distribution<double> normal(0, 1e-3);
    std::vector<double> x(3 * grains), dv(3 * grains), m(grains, 1.0);
    for (size_t i = 0; i < grains; ++i) {
      const Eigen::Vector3d p = box.from_fractional(Eigen::Vector3d(uni(rng), uni(rng), uni(rng)));
      for (int c = 0; c < 3; ++c) {
        x[3 * i + c] = p[c];
        dv[3 * i + c] = normal(rng);
      }
    }
    // Bare transforms, planned like the library's (ESTIMATE, same thread count).
    const size_t cells = n * n * n, half = n * n * (n / 2 + 1);
    double* in = fftw_alloc_real(3 * cells);
    fftw_complex* out = fftw_alloc_complex(3 * half);
    for (size_t i = 0; i < 3 * cells; ++i) in[i] = uni(rng);
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
    fftw_plan_with_nthreads(cells >= (size_t{1} << 18) ? threads : 1);
#endif
    const int dims[3] = {static_cast<int>(n), static_cast<int>(n), static_cast<int>(n)};
    fftw_plan one = fftw_plan_dft_r2c_3d(dims[0], dims[1], dims[2], in, out, FFTW_ESTIMATE);
    fftw_plan three = fftw_plan_many_dft_r2c(3, dims, 3, in, nullptr, 1, static_cast<int>(cells), out,
                                             nullptr, 1, static_cast<int>(half), FFTW_ESTIMATE);
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
    fftw_plan_with_nthreads(1);
#endif
    grantraj::VelocityField field({n, n, n}, a, threads);
    grantraj::SpectrumOptions opt;
    opt.field.assignment = a;
    Case c1{"r2c x1"}, c3{"r2c x3"}, cc{"compute"}, cs{"spectrum"};
    for (size_t r = 0; r < repeat; ++r) {
      double t = wall();
      fftw_execute(one);
      c1.best = std::min(c1.best, wall() - t);
      t = wall();
      fftw_execute(three);
      c3.best = std::min(c3.best, wall() - t);
      t = wall();
      field.compute(box, x.data(), dv.data(), m.data(), grains);
      cc.best = std::min(cc.best, wall() - t);
      grantraj::SpectrumEstimator est(opt, 1);
      t = wall();
      field.compute(box, x.data(), dv.data(), m.data(), grains);
      est.add(field);
      cs.best = std::min(cs.best, wall() - t);
    }
    std::printf("%6zu %9zu %11.3f %11.3f %11.3f %11.3f %9.2f %9.2f\n", n, grains, 1e3 * c1.best,
                1e3 * c3.best, 1e3 * cc.best, 1e3 * cs.best, cs.best / c1.best, cs.best / c3.best);
    std::fflush(stdout);
    fftw_destroy_plan(one);
    fftw_destroy_plan(three);
    fftw_free(in);
    fftw_free(out);
  }
  return 0;
}
