// bench_q6_scaling: grantraj::steinhardt (q6 with 12 nearest neighbours) against N, to
// show that the cell list makes it linear. Two configurations per size, both at the
// sheared box's number density 6 phi/pi with phi = 0.55 (d = 1):
//   fcc+jitter  n^3 fcc cells (a = (4/rho)^(1/3) = 1.561) with Gaussian jitter 0.1 d, in
//               a cell tilted by xz = Lx/2 (a lattice vector: n even), the flip point;
//   gas         N uniform random points in the same tilted cell (unequal local density,
//               so the k-nearest search grows its radius more often).
// Columns: best wall time of --repeat runs, on 1 thread and on --threads, split into the
// cell-list build and the whole call; time per particle (flat = linear); Q6 as a check
// (fcc+jitter ~ 0.5; gas ~ 1.3/sqrt(12 N)).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "grantraj/cell_list.hpp"
#include "grantraj/steinhardt.hpp"

namespace {

double wall() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Config {
  grantraj::Box box;
  std::vector<double> x;
};

Config make(int n, bool gas, unsigned seed) {
  const double rho = 6 * 0.55 / std::numbers::pi, a = std::cbrt(4 / rho), L = n * a;
  Config c;
  c.box = grantraj::Box::from_lammps(0, L, 0, L, 0, L, 0, L / 2, 0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0, 0.1);
  std::uniform_real_distribution<double> u(0, 1);
  const size_t count = static_cast<size_t>(4) * n * n * n;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  if (gas) {
    for (size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d p = c.box.from_fractional({u(rng), u(rng), u(rng)});
      c.x.insert(c.x.end(), {p.x(), p.y(), p.z()});
    }
    return c;
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis)
          for (int d = 0; d < 3; ++d) c.x.push_back(((d == 0 ? i : d == 1 ? j : k) + b[d]) * a + jitter(rng));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"q6 (12 nearest neighbours) time against N"};
  std::vector<int> cells = {6, 14, 30, 62};
  int repeat = 3, threads = omp_get_max_threads();
  app.add_option("--cells", cells, "fcc cells per edge (even; N = 4 n^3)")->capture_default_str();
  app.add_option("--repeat", repeat, "runs per case, best taken")->capture_default_str();
  app.add_option("--threads", threads, "threads for the parallel column")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::printf("q6, 12 nearest neighbours, phi 0.55 (rho 1.050), cell tilted xz = Lx/2; best of %d\n", repeat);
  std::printf("%-11s %9s %9s %10s %10s %12s %10s %12s %9s %s\n", "config", "N", "bins", "build s", "1 thr s",
              "1 thr ns/N", "thr s", "thr ns/N", "speedup", "Q6");
  for (const bool gas : {false, true}) {
    for (int n : cells) {
      const Config c = make(n, gas, 42);
      const size_t N = c.x.size() / 3;
      grantraj::SteinhardtOptions o;
      double build = 1e300, t1 = 1e300, tn = 1e300, Q = 0;
      std::array<int, 3> bins{};
      for (int r = 0; r < repeat; ++r) {
        // The build alone, at the radius steinhardt() picks for 12 neighbours.
        const double rb =
            std::cbrt(3 * 1.5 * 12 / (4 * std::numbers::pi * (static_cast<double>(N) / c.box.volume())));
        double t0 = wall();
        const grantraj::CellList cl(c.box, c.x.data(), N, rb);
        build = std::min(build, wall() - t0);
        bins = cl.bins();
        omp_set_num_threads(1);
        t0 = wall();
        Q = grantraj::steinhardt(c.box, c.x.data(), N, o).Q;
        t1 = std::min(t1, wall() - t0);
        omp_set_num_threads(threads);
        t0 = wall();
        grantraj::steinhardt(c.box, c.x.data(), N, o);
        tn = std::min(tn, wall() - t0);
      }
      char b[32];
      std::snprintf(b, sizeof b, "%dx%dx%d", bins[0], bins[1], bins[2]);
      const double dn = static_cast<double>(N);
      std::printf("%-11s %9zu %9s %10.4f %10.4f %12.1f %10.4f %12.1f %9.2f %.4f\n",
                  gas ? "gas" : "fcc+jitter", N, b, build, t1, 1e9 * t1 / dn, tn, 1e9 * tn / dn, t1 / tn, Q);
    }
  }
  std::printf("threads for the parallel column: %d\n", threads);
  return 0;
}
