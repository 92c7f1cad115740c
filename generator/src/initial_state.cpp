#include "grantraj/generator/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/steinhardt.hpp"
#include "grantraj/generator/contacts.hpp"
#include "grantraj/generator/overlap_relax.hpp"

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

// FIRE needs 250-550 iterations from phi 0.3 to 0.61 (tests/unit/test_contact_law.cpp);
// twenty times that means the state is at or above jamming.
constexpr int64_t kMaxRelaxIterations = 10000;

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

// n uniform random centres in the box, numbered bin by bin (z, then y, then x; bins of
// about a diameter): neighbours are near in memory, which at 10^6 grains decides the
// speed of every pass over the pairs (the engine's threads also split the grains in z).
// The diameters, shuffled before, stay uncorrelated with position.
std::vector<double> random_centres_by_height(const Scene& sc, size_t n, Random& rng) {
  std::vector<double> raw(3 * n);
  for (double& x : raw) x = sc.L * rng.uniform();
  const auto nb = static_cast<size_t>(std::max(1.0, std::floor(sc.L / sc.d_max)));
  auto bin = [&](double x) { return std::min(nb - 1, static_cast<size_t>(x / sc.L * static_cast<double>(nb))); };
  std::vector<size_t> start(nb * nb * nb + 1, 0), key(n);
  for (size_t i = 0; i < n; ++i) {
    key[i] = (bin(raw[3 * i + 2]) * nb + bin(raw[3 * i + 1])) * nb + bin(raw[3 * i]);
    ++start[key[i] + 1];
  }
  for (size_t b = 0; b + 1 < start.size(); ++b) start[b + 1] += start[b];
  std::vector<double> x(3 * n);
  for (size_t i = 0; i < n; ++i) {  // a stable counting sort
    const size_t to = start[key[i]]++;
    for (int k = 0; k < 3; ++k) x[3 * to + k] = raw[3 * i + k];
  }
  return x;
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

// The smallest gap / (r_i + r_j) over the pairs within 0.1 of contact (1e300 if none).
double smallest_gap(const System& s) {
  PairList pairs;
  build_pairs(s, 0.1, false, PairList{}, pairs);
  double gap = 1e300;
  const Cell& c = s.cell;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const uint32_t i = pairs.i[p], j = pairs.j[p];
    const int sx = pairs.shift[3 * p], sy = pairs.shift[3 * p + 1], sz = pairs.shift[3 * p + 2];
    const double dx = s.x[3 * i] - (s.x[3 * j] + sx * c.L[0] + sz * c.xz), dy = s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]),
                 dz = s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2]);
    gap = std::min(gap, (std::sqrt(dx * dx + dy * dy + dz * dz) - pairs.radsum[p]) / pairs.radsum[p]);
  }
  return gap;
}

double packing_q6(const System& s) {
  if (s.n <= 12) return 0;
  const Cell& c = s.cell;
  const grantraj::Box box = grantraj::Box::from_lammps(c.lo[0], c.lo[0] + c.L[0], c.lo[1], c.lo[1] + c.L[1], c.lo[2],
                                                       c.lo[2] + c.L[2], 0, c.xz, 0);
  return grantraj::steinhardt(box, s.x.data(), s.n, grantraj::SteinhardtOptions{}).Q;
}

void draw_velocities(const Scene& sc, System& s, Random& rng) {
  const size_t n = s.n;
  // The imposed stream profile plus noise of the shear scale, the noise's net momentum
  // removed: the forces conserve the momentum along the gradient, and the shear turns it
  // into a centre-of-mass velocity along the flow growing as -rate V_z t (physics.md j.7).
  s.v.resize(3 * n);
  s.omega.assign(3 * n, 0.0);
  const double sigma = sc.shear_rate * 0.5 * (sc.d_min + sc.d_max);
  for (size_t i = 0; i < 3 * n; ++i) s.v[i] = sigma * rng.normal();
  remove_net_momentum(s);
  for (size_t i = 0; i < n; ++i) s.v[3 * i] += sc.shear_rate * (s.x[3 * i + 2] - s.cell.lo[2]);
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
  // Uniform random centres, then the overlaps relaxed away at radii 2e-4 above the final
  // ones, to 1e-4 of r_i + r_j: every final gap is then at least ~1e-4 of a diameter.
  s.x = random_centres_by_height(sc, n, rng);
  s.image.assign(3 * n, 0);
  const std::vector<double> r0 = s.radius;
  for (double& r : s.radius) r *= 1.0 + 2e-4;
  PackingReport rep;
  const RelaxReport relax = relax_overlaps(s, 1e-4, 0.3 * sc.d_min, kMaxRelaxIterations, sc.name);
  s.radius = r0;
  rep.stages = 1;
  rep.iterations = relax.iterations;

  double vol = 0;
  for (double r : s.radius) vol += 4.0 / 3 * std::numbers::pi * r * r * r;
  rep.phi = vol / s.cell.volume();
  rep.min_gap = smallest_gap(s);
  if (rep.min_gap <= 0) throw DataError("the initial packing still has overlaps", sc.name);
  // Random centres leave no crystalline order (global Q6 ~ 1.3/sqrt(12 N) if none).
  rep.q6 = packing_q6(s);

  draw_velocities(sc, s, rng);
  s.f.assign(3 * n, 0.0);
  s.torque.assign(3 * n, 0.0);
  if (report) *report = rep;
  return s;
}

}  // namespace grantraj::gen
