// The generator's contact law and integrator against analytic results (docs/physics.md j).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "generator_fixtures.hpp"

using namespace grantraj::gen;

namespace {

// Two unit grains (density 6/pi: mass 1) in a big box, no shear.
System pair(double gap, double v_rel) {
  return fixtures::unit_grains(20, {9.5 - 0.5 * gap, 10, 10, 10.5 + 0.5 * gap, 10, 10},
                              {0.5 * v_rel, 0, 0, -0.5 * v_rel, 0, 0});
}

double gamma_for(double en) {  // m_eff = 1/2, k_n = 1: omega0^2 = 2
  if (en >= 1) return 0;
  const double l = -std::log(en);
  return 2 * std::sqrt(2.0) * l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double measured_restitution(double en, double dt) {
  ContactModel m;
  m.kn = 1;
  m.mu = 0;
  m.gamma_n = gamma_for(en);
  m.dt = dt;
  System s = pair(0.01, 0.1);
  Engine e(m, 0.0, 0.2, s);
  e.begin_segment(100000);
  for (int k = 0; k < 100000 && !(s.x[3] - s.x[0] > 1.02 && s.v[3] - s.v[0] > 0); ++k) e.step();
  return (s.v[3] - s.v[0]) / 0.1;
}

}  // namespace

TEST(ContactLaw, HeadOnRestitutionMatchesTheFormula) {
  // The error in e is O(dt): the damping sees the half-kicked velocity and the contact
  // starts and ends between steps. At dt = t_c/100 it is below 4e-3 (the largest, at
  // e_n = 0.5, is 3.6e-3), and halving dt must halve it; e_n = 1 is exact to 1e-6.
  for (double en : {0.5, 0.7, 0.9, 1.0}) {
    const double tc = std::numbers::pi / std::sqrt(2.0 - 0.25 * gamma_for(en) * gamma_for(en));
    const double e1 = measured_restitution(en, tc / 100), e2 = measured_restitution(en, tc / 200);
    std::printf("en %.2f: measured %.8f (dt = tc/100), %.8f (tc/200)\n", en, e1, e2);
    if (en == 1.0) {
      EXPECT_NEAR(e1, en, 1e-6);
      EXPECT_NEAR(e2, en, 1e-6);
      continue;
    }
    EXPECT_NEAR(e1, en, 4e-3) << en;
    const double ratio = (e2 - en) / (e1 - en);
    EXPECT_GT(ratio, 0.4) << en;
    EXPECT_LT(ratio, 0.6) << en;
  }
}

TEST(ContactLaw, CoulombCapOnASlidingContact) {
  // A pair held at fixed overlap, sliding at constant tangential speed: the tangential
  // force grows as k_t v t until it reaches mu F_n, then stays there.
  ContactModel m;
  m.kn = 1;
  m.kt = 2.0 / 7;
  m.mu = 0.5;
  m.gamma_n = 0;
  m.dt = 0.01;
  System s = pair(-0.02, 0);
  s.v = {0, 0.05, 0, 0, -0.05, 0};
  PairList old, pl;
  build_pairs(s, 0.2, true, old, pl);
  const double fn = 0.02;  // k_n * overlap
  double ft_max = 0;
  for (int k = 1; k <= 400; ++k) {
    compute_forces(m, s, pl, true, nullptr);
    const double ft = std::fabs(s.f[1]);
    ft_max = std::max(ft_max, ft);
    const double elastic = m.kt * 0.1 * m.dt * k;  // k_t |v_t| t
    if (elastic < m.mu * fn * (1 - 1e-9))
      EXPECT_NEAR(ft, elastic, 1e-12) << k;
    else
      EXPECT_NEAR(ft, m.mu * fn, 1e-15) << k;
    EXPECT_NEAR(std::fabs(s.f[0]), fn, 1e-15);
  }
  EXPECT_NEAR(ft_max, m.mu * fn, 1e-15);
}

TEST(ContactLaw, TorquesBalanceTheTangentialForce) {
  // tau_i / r_i = tau_j / r_j = -(n x F_t): equal, and the pair's torque about the contact
  // plus del x F vanishes to O(overlap) (LAMMPS's convention).
  ContactModel m;
  m.mu = 0.5;
  m.gamma_n = 0.3;
  System s = pair(-0.03, 0.0);
  s.radius = {0.5, 0.6};
  s.mass = {1, 1.728};
  s.x[3] = 9.5 + 0.6 - 0.03 + 0.1;
  s.x[4] = 10.3;
  s.v = {0.01, 0.02, -0.03, -0.02, 0.01, 0.04};
  s.omega = {0.1, -0.2, 0.3, 0.05, 0.02, -0.1};
  PairList old, pl;
  build_pairs(s, 0.2, true, old, pl);
  compute_forces(m, s, pl, true, nullptr);
  ASSERT_GT(std::hypot(s.torque[0], s.torque[1], s.torque[2]), 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.torque[k] / 0.5, s.torque[3 + k] / 0.6, 1e-15);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.f[k], -s.f[3 + k], 0.0);
  // The torque is perpendicular to the normal: it comes only from the tangential force.
  const double d[3] = {s.x[0] - s.x[3], s.x[1] - s.x[4], s.x[2] - s.x[5]};
  EXPECT_NEAR(d[0] * s.torque[0] + d[1] * s.torque[1] + d[2] * s.torque[2], 0.0, 1e-15);
}

TEST(ContactLaw, EnergyIsConservedWithoutDampingOrFriction) {
  // e_n = 1, mu = 0: a dense gas in a periodic box; velocity Verlet keeps the total
  // energy to O(dt^2) with no drift: the spread over 20000 steps stays below 1e-3.
  Scene sc;
  sc.L = 6;
  sc.phi = 0.5;
  sc.shear_rate = 0;
  sc.seed = 7;
  System s = make_initial_state(sc);
  Random rng(3);
  for (double& v : s.v) v = 0.05 * rng.normal();
  ContactModel m;
  m.mu = 0;
  m.gamma_n = 0;
  m.dt = 0.02;
  Engine e(m, 0.0, 0.2, s);
  e.begin_segment(20000);
  auto energy = [&](const ContactTally& t) {
    double k = 0;
    for (size_t i = 0; i < s.n; ++i)
      for (int c = 0; c < 3; ++c) k += 0.5 * s.mass[i] * s.v[3 * i + c] * s.v[3 * i + c];
    return k + t.elastic_energy;
  };
  ContactTally t;
  e.step(&t);
  const double e0 = energy(t);
  double lo = e0, hi = e0;
  size_t contacts = 0;
  for (int k = 0; k < 20000; ++k) {
    e.step(&t);
    const double en = energy(t);
    lo = std::min(lo, en);
    hi = std::max(hi, en);
    contacts += t.contacts;
  }
  std::printf("energy %.6g, spread %.3g relative, %zu contacts seen\n", e0, (hi - lo) / e0, contacts);
  EXPECT_GT(contacts, 1000u);
  EXPECT_LT((hi - lo) / e0, 1e-3);
}

TEST(InitialState, NoOverlapsUpTo061) {
  for (double phi : {0.3, 0.57, 0.61}) {
    Scene sc;
    sc.L = 7;
    sc.phi = phi;
    PackingReport rep;
    System s = make_initial_state(sc, &rep);
    EXPECT_GT(rep.min_gap, 0.0) << phi;
    EXPECT_NEAR(rep.phi, phi, 0.002) << phi;
    EXPECT_EQ(fixtures::count_pairs_brute_force(s, 0, false), 0u) << phi;
    // No crystalline order: the ideal-gas level of Q6 is 1.3/sqrt(12 N) (docs/physics.md h);
    // dense random packings measure 1.5-2.5 times it, an fcc crystallite of a fraction X
    // of the grains adds 0.57 X, so 4 times the level bounds X below ~15 % at this N.
    const double q6_level = 1.3 / std::sqrt(12.0 * static_cast<double>(s.n));
    EXPECT_LT(rep.q6, 4 * q6_level) << phi;
    std::printf("phi %.2f: N %zu, achieved %.5f, min gap %.2e, %lld FIRE iterations, Q6 %.4f (random %.4f)\n", phi,
                s.n, rep.phi, rep.min_gap, static_cast<long long>(rep.iterations), rep.q6, q6_level);
  }
}

TEST(InitialState, NoNetMomentumAboutTheStreamProfile) {
  // Before the fix the noise's mean (~ rate d / sqrt(N) per component) stayed: V_z is
  // conserved, and the shear turned it into V_x = -rate V_z t (0.34 rate d at strain 25,
  // phi 0.49). The sum of m |dv| bounds the round-off of the mean: 1e-14 of it.
  Scene sc;
  sc.L = 8;
  sc.phi = 0.55;
  sc.shear_rate = 1e-3;
  System s = make_initial_state(sc);
  double p[3] = {0, 0, 0}, scale = 0;
  for (size_t i = 0; i < s.n; ++i)
    for (int k = 0; k < 3; ++k) {
      const double dv = s.v[3 * i + k] - (k == 0 ? sc.shear_rate * (s.x[3 * i + 2] - s.cell.lo[2]) : 0.0);
      p[k] += s.mass[i] * dv;
      scale += s.mass[i] * std::abs(dv);
    }
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(p[k]), 1e-14 * scale) << k;
}

TEST(InitialState, IterationsDoNotGrowWithN) {
  // O(N): FIRE's iteration count is set by phi, not N (measured 258 at L = 40, N = 70918);
  // eight times the grains may change it by chance, not by a factor.
  std::vector<int64_t> its;
  for (double L : {7.0, 14.0}) {
    Scene sc;
    sc.L = L;
    sc.phi = 0.586;
    PackingReport rep;
    make_initial_state(sc, &rep);
    its.push_back(rep.iterations);
    std::printf("L %.0f: %lld FIRE iterations\n", L, static_cast<long long>(rep.iterations));
  }
  EXPECT_LT(its[1], 2 * its[0]);
  EXPECT_LT(its[1], 1000);
}

TEST(ContactLaw, MonodisperseFastPathEqualsTheGeneralOne) {
  // The uniform-size instantiation drops per-pair r_i + r_j and m_eff loads; it must
  // give the same forces, torques and history bit for bit.
  Scene sc;
  sc.L = 6;
  sc.phi = 0.6;
  sc.d_min = sc.d_max = 1.0;
  sc.shear_rate = 0.01;
  System s = make_initial_state(sc);
  for (size_t i = 0; i < s.n; ++i) s.radius[i] *= 1.02;  // make contacts
  Random rng(5);
  for (double& w : s.omega) w = 0.1 * rng.normal();
  ContactModel m;
  m.gamma_n = 0.3;
  PairList old, fast;
  build_pairs(s, 0.1, true, old, fast);
  ASSERT_TRUE(fast.uniform);
  PairList general = fast;
  general.uniform = false;
  System a = s, b = s;
  ContactTally ta, tb;
  for (int k = 0; k < 3; ++k) {
    compute_forces(m, a, fast, true, &ta);
    compute_forces(m, b, general, true, &tb);
  }
  EXPECT_GT(ta.contacts, s.n / 2);
  EXPECT_EQ(ta.contacts, tb.contacts);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.torque, b.torque);
  EXPECT_EQ(fast.history, general.history);
}

namespace {
// One pair by the formulas of forces.cpp written out in scalar code (this file is built
// for baseline x86-64, where gcc has no FMA to fuse with): the reference every SIMD lane
// of the cloned contact law must equal bit for bit.
struct PairResult {
  double f[3], tor[3], s[3];
  bool slid;
};
PairResult reference_pair(const ContactModel& m, const System& s, size_t i, size_t j, const double* hist) {
  const double delx = s.x[3 * i] - s.x[3 * j], dely = s.x[3 * i + 1] - s.x[3 * j + 1],
               delz = s.x[3 * i + 2] - s.x[3 * j + 2];
  const double rsq = delx * delx + dely * dely + delz * delz;
  const double r = std::sqrt(rsq), rinv = 1.0 / r, rsqinv = 1.0 / rsq;
  const double vr1 = s.v[3 * i] - s.v[3 * j], vr2 = s.v[3 * i + 1] - s.v[3 * j + 1],
               vr3 = s.v[3 * i + 2] - s.v[3 * j + 2];
  const double vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
  const double meff = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
  double ccel = m.kn * ((s.radius[i] + s.radius[j]) - r) * rinv;
  ccel -= meff * m.gamma_n * vnnr * rsqinv;
  const double vt1 = vr1 - delx * vnnr * rsqinv, vt2 = vr2 - dely * vnnr * rsqinv, vt3 = vr3 - delz * vnnr * rsqinv;
  const double ri = s.radius[i], rj = s.radius[j];
  const double wr1 = (ri * s.omega[3 * i] + rj * s.omega[3 * j]) * rinv;
  const double wr2 = (ri * s.omega[3 * i + 1] + rj * s.omega[3 * j + 1]) * rinv;
  const double wr3 = (ri * s.omega[3 * i + 2] + rj * s.omega[3 * j + 2]) * rinv;
  const double vtr1 = vt1 - (delz * wr2 - dely * wr3), vtr2 = vt2 - (delx * wr3 - delz * wr1),
               vtr3 = vt3 - (dely * wr1 - delx * wr2);
  double sh1 = hist[0] + vtr1 * m.dt, sh2 = hist[1] + vtr2 * m.dt, sh3 = hist[2] + vtr3 * m.dt;
  const double shrmag = std::sqrt(sh1 * sh1 + sh2 * sh2 + sh3 * sh3);
  const double rsht = (sh1 * delx + sh2 * dely + sh3 * delz) * rsqinv;
  sh1 -= rsht * delx;
  sh2 -= rsht * dely;
  sh3 -= rsht * delz;
  double fs1 = -(m.kt * sh1), fs2 = -(m.kt * sh2), fs3 = -(m.kt * sh3);
  const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  const double fn = m.mu * std::fabs(ccel * r);
  if (fs > fn) {
    const double ratio = shrmag != 0.0 ? fn / fs : 0.0;
    if (shrmag != 0.0) {
      sh1 *= ratio;
      sh2 *= ratio;
      sh3 *= ratio;
    }
    fs1 *= ratio;
    fs2 *= ratio;
    fs3 *= ratio;
  }
  PairResult out{};
  out.slid = fs > fn;
  out.f[0] = delx * ccel + fs1;
  out.f[1] = dely * ccel + fs2;
  out.f[2] = delz * ccel + fs3;
  out.tor[0] = rinv * (dely * fs3 - delz * fs2);
  out.tor[1] = rinv * (delz * fs1 - delx * fs3);
  out.tor[2] = rinv * (delx * fs2 - dely * fs1);
  out.s[0] = sh1;
  out.s[1] = sh2;
  out.s[2] = sh3;
  return out;
}
}  // namespace

TEST(ContactLaw, EveryVectorLaneRoundsAsTheScalarFormula) {
  // 216 isolated overlapping pairs (full vectors of every width, plus a remainder), with
  // random sizes, velocities, spins and history, some sliding and some not. Whatever
  // clone the CPU selects (AVX-512, AVX2, SSE2), forces, torques and history must be
  // the scalar ones bit for bit: a fused multiply-add or a reordered sum would differ.
  Random rng(11);
  std::vector<double> x, v, radius;
  const int side = 6;
  for (int c = 0; c < side * side * side; ++c) {
    const double cx = 2.0 + 4.0 * (c % side), cy = 2.0 + 4.0 * ((c / side) % side), cz = 2.0 + 4.0 * (c / 36);
    radius.push_back(0.45 + 0.1 * rng.uniform());
    radius.push_back(0.45 + 0.1 * rng.uniform());
    const double dir[3] = {rng.normal(), rng.normal(), rng.normal()};
    const double len = std::hypot(dir[0], dir[1], dir[2]);
    const double sep = radius[radius.size() - 2] + radius.back() - (0.005 + 0.05 * rng.uniform());
    for (int k = 0; k < 3; ++k) x.push_back((k == 0 ? cx : k == 1 ? cy : cz) + 0.5 * sep * dir[k] / len);
    for (int k = 0; k < 3; ++k) x.push_back((k == 0 ? cx : k == 1 ? cy : cz) - 0.5 * sep * dir[k] / len);
    for (int k = 0; k < 6; ++k) v.push_back(0.05 * rng.normal());
  }
  System s = fixtures::unit_grains(4.0 * side, x, v);
  for (size_t i = 0; i < s.n; ++i) {
    s.radius[i] = radius[i];
    s.mass[i] = std::pow(2 * s.radius[i], 3);
    for (int k = 0; k < 3; ++k) s.omega[3 * i + k] = 0.2 * rng.normal();
  }
  ContactModel m;
  m.mu = 0.5;
  m.gamma_n = 0.4;
  m.kt = 2.0 / 7;
  m.dt = 0.02;
  PairList old, pl;
  build_pairs(s, 0.2, true, old, pl);
  ASSERT_EQ(pl.size(), 216u);
  std::fill(pl.touching.begin(), pl.touching.end(), 1);
  for (double& h : pl.history) h = 0.05 * rng.normal();  // large: many pairs slide
  const std::vector<double> hist0 = pl.history;
  compute_forces(m, s, pl, true, nullptr);
  size_t sliding = 0;
  for (size_t p = 0; p < pl.size(); ++p) {
    const size_t i = pl.i[p], j = pl.j[p];
    const PairResult want = reference_pair(m, s, i, j, &hist0[3 * p]);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(s.f[3 * i + k], want.f[k]) << "pair " << p;
      ASSERT_EQ(s.f[3 * j + k], -want.f[k]) << "pair " << p;
      ASSERT_EQ(s.torque[3 * i + k], -(s.radius[i] * want.tor[k])) << "pair " << p;
      ASSERT_EQ(pl.history[3 * p + k], want.s[k]) << "pair " << p;
    }
    sliding += want.slid;
  }
  std::printf("%zu of 216 pairs at the Coulomb limit\n", sliding);
  EXPECT_GT(sliding, 20u);  // both branches of the cap are exercised
  EXPECT_LT(sliding, 196u);
}
