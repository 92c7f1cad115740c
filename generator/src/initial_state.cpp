#include "grantraj/generator/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/steinhardt.hpp"
#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/contacts.hpp"

namespace grantraj::gen {

uint64_t Random::next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
double Random::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Random::normal() {
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}
uint64_t Random::below(uint64_t n) { return next() % n; }

namespace {

// Diameters at the quantiles of the uniform distribution, so <d^3> is that of the
// distribution and phi comes out as asked.
std::vector<double> quantile_diameters(const Scene& sc, size_t n) {
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i)
    d[i] = sc.d_min + (sc.d_max - sc.d_min) * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
  return d;
}

double mean_d3(const Scene& sc) {
  if (sc.monodisperse()) return sc.d_min * sc.d_min * sc.d_min;
  const double a = sc.d_min, b = sc.d_max;
  return (b * b * b * b - a * a * a * a) / (4 * (b - a));
}

// One Jacobi sweep: every overlapping pair is pushed apart by its full overlap, split
// by the inverse radii; returns the largest relative overlap before the push.
double push_apart(System& s, const PairList& pl, std::vector<double>& dx) {
  std::fill(dx.begin(), dx.end(), 0.0);
  double worst = 0;
  const Cell& c = s.cell;
  for (size_t i = 0; i < s.n; ++i)
    for (uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const uint32_t j = pl.j[p];
      const int sx = pl.shift[3 * p], sy = pl.shift[3 * p + 1], sz = pl.shift[3 * p + 2];
      const double d[3] = {s.x[3 * i] - (s.x[3 * j] + sx * c.L[0] + sz * c.xz),
                           s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]),
                           s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2])};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double rs = s.radius[i] + s.radius[j];
      if (r >= rs) continue;
      worst = std::max(worst, (rs - r) / rs);
      const double push = 0.55 * (rs - r) / std::max(r, 1e-12);
      const double wi = s.radius[j] / rs, wj = s.radius[i] / rs;
      for (int k = 0; k < 3; ++k) {
        dx[3 * i + k] += wi * push * d[k];
        dx[3 * j + k] -= wj * push * d[k];
      }
    }
  for (size_t k = 0; k < dx.size(); ++k) s.x[k] += dx[k];
  return worst;
}

void wrap_positions(System& s) {
  const HInv hi(s.cell);
  for (size_t i = 0; i < s.n; ++i) {
    double lam[3];
    hi.to_lamda(s.cell, &s.x[3 * i], lam);
    for (double& l : lam) l -= std::floor(l);
    for (double& l : lam) l = std::min(std::max(l, 0.0), std::nextafter(1.0, 0.0));
    from_lamda(s.cell, lam, &s.x[3 * i]);
  }
}

}  // namespace

void remove_net_momentum(System& s) {
  double p[3] = {0, 0, 0}, m = 0;
  for (size_t i = 0; i < s.n; ++i) {
    m += s.mass[i];
    for (int k = 0; k < 3; ++k) p[k] += s.mass[i] * s.v[3 * i + k];
  }
  for (size_t i = 0; i < s.n; ++i)
    for (int k = 0; k < 3; ++k) s.v[3 * i + k] -= p[k] / m;
}

size_t grain_count(const Scene& sc) {
  const double v = sc.L * sc.L * sc.L;
  return static_cast<size_t>(std::llround(sc.phi * v / (std::numbers::pi / 6 * mean_d3(sc))));
}

System make_initial_state(const Scene& sc, PackingReport* report) {
  const size_t n = grain_count(sc);
  if (n == 0) throw DataError("the scene holds no grain (phi L^3 is below one grain volume)", sc.name);
  Random rng(sc.seed);
  System s;
  s.n = n;
  for (int k = 0; k < 3; ++k) s.cell.L[k] = sc.L;
  // Diameters shuffled (Fisher-Yates) so that size is not correlated with position.
  std::vector<double> d = quantile_diameters(sc, n);
  for (size_t i = n; i > 1; --i) std::swap(d[i - 1], d[rng.below(i)]);
  s.radius.resize(n);
  s.mass.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s.radius[i] = 0.5 * d[i];
    // As LAMMPS read_data computes rmass for atom_style sphere, so both codes agree.
    s.mass[i] = 4.0 * std::numbers::pi / 3.0 * s.radius[i] * s.radius[i] * s.radius[i] * sc.density;
  }
  // A random subset of the sites of an m^3 lattice.
  const size_t m = static_cast<size_t>(std::ceil(std::cbrt(static_cast<double>(n)) - 1e-9));
  std::vector<size_t> sites(m * m * m);
  for (size_t k = 0; k < sites.size(); ++k) sites[k] = k;
  for (size_t k = 0; k < n; ++k) std::swap(sites[k], sites[k + rng.below(sites.size() - k)]);
  std::sort(sites.begin(), sites.begin() + static_cast<std::ptrdiff_t>(n));
  const double a = sc.L / static_cast<double>(m);
  s.x.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const size_t site = sites[i];
    s.x[3 * i] = (static_cast<double>(site % m) + 0.5) * a;
    s.x[3 * i + 1] = (static_cast<double>((site / m) % m) + 0.5) * a;
    s.x[3 * i + 2] = (static_cast<double>(site / (m * m)) + 0.5) * a;
  }
  s.image.assign(3 * n, 0);

  // Grow from a scale that fits the lattice to slightly above 1, so that the final
  // radii leave a gap of at least ~1e-4 of a diameter between every pair.
  const std::vector<double> r0 = s.radius;
  const double target = 1.0 + 2e-4;
  double lam = std::min(target, 0.98 * a / sc.d_max);
  double growth = 1.02;
  const double skin = 0.3 * sc.d_min;
  PairList pairs, spare;
  std::vector<double> dx(3 * n), hold;
  PackingReport rep;
  for (;;) {
    for (size_t i = 0; i < n; ++i) s.radius[i] = lam * r0[i];
    const double tol = lam >= target ? 1e-5 : 1e-3;
    bool done = false;
    for (int it = 0; it < 20000 && !done; ++it) {
      bool rebuild = pairs.offset.size() != n + 1;
      for (size_t k = 0; !rebuild && k < 3 * n; k += 3) {
        const double ddx = s.x[k] - hold[k], ddy = s.x[k + 1] - hold[k + 1], ddz = s.x[k + 2] - hold[k + 2];
        rebuild = ddx * ddx + ddy * ddy + ddz * ddz > 0.25 * skin * skin;
      }
      if (rebuild || it == 0) {
        wrap_positions(s);
        build_pairs(s, skin, false, PairList{}, spare);
        std::swap(pairs, spare);
        hold = s.x;
      }
      const double worst = push_apart(s, pairs, dx);
      ++rep.iterations;
      done = worst < tol;
      if (it > 200) growth = std::max(1.0005, 1 + 0.5 * (growth - 1));
    }
    if (!done) throw DataError("could not remove the overlaps of the initial packing at scale " + std::to_string(lam) + " (phi too close to jamming?)", sc.name);
    ++rep.stages;
    if (lam >= target) break;
    lam = std::min(target, lam * growth);
  }
  wrap_positions(s);
  for (size_t i = 0; i < n; ++i) s.radius[i] = r0[i];

  double vol = 0;
  for (double r : s.radius) vol += 4.0 / 3 * std::numbers::pi * r * r * r;
  rep.phi = vol / s.cell.volume();
  build_pairs(s, 0.1, false, PairList{}, pairs);
  rep.min_gap = 1e300;
  for (size_t i = 0; i < n; ++i)
    for (uint32_t p = pairs.offset[i]; p < pairs.offset[i + 1]; ++p) {
      const uint32_t j = pairs.j[p];
      const int sx = pairs.shift[3 * p], sy = pairs.shift[3 * p + 1], sz = pairs.shift[3 * p + 2];
      const double ddx = s.x[3 * i] - (s.x[3 * j] + sx * s.cell.L[0]), ddy = s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * s.cell.L[1]),
                   ddz = s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * s.cell.L[2]);
      const double rs = s.radius[i] + s.radius[j];
      rep.min_gap = std::min(rep.min_gap, (std::sqrt(ddx * ddx + ddy * ddy + ddz * ddz) - rs) / rs);
    }
  if (rep.min_gap <= 0) throw DataError("the initial packing still has overlaps", sc.name);
  // The lattice start must not leave crystalline order (global Q6 ~ 1.3/sqrt(12 N) if none).
  if (n > 12) {
    const grantraj::Box box = grantraj::Box::from_lammps(0, sc.L, 0, sc.L, 0, sc.L);
    rep.q6 = grantraj::steinhardt(box, s.x.data(), n, grantraj::SteinhardtOptions{}).Q;
  }

  // The imposed stream profile plus noise of the shear scale, the noise's net momentum
  // removed: the forces conserve the momentum along the gradient, and the shear turns it
  // into a centre-of-mass velocity along the flow growing as -rate V_z t (physics.md j.7).
  s.v.resize(3 * n);
  s.omega.assign(3 * n, 0.0);
  const double sigma = sc.shear_rate * 0.5 * (sc.d_min + sc.d_max);
  for (size_t i = 0; i < 3 * n; ++i) s.v[i] = sigma * rng.normal();
  remove_net_momentum(s);
  for (size_t i = 0; i < n; ++i) s.v[3 * i] += sc.shear_rate * (s.x[3 * i + 2] - s.cell.lo[2]);
  s.f.assign(3 * n, 0.0);
  s.torque.assign(3 * n, 0.0);
  if (report) *report = rep;
  return s;
}

}  // namespace grantraj::gen
