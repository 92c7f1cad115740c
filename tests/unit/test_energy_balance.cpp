// The energy balance (record.energy_balance, docs/physics.md j.8) against known answers:
// a damped head-on collision loses exactly what the damping dissipates, with the
// restitution of the linear spring-dashpot; an oblique frictional one balances with its
// sliding and spring terms; a sheared box balances W - D against the change of E to well
// below the time discretisation's error; and tracking the balance leaves the trajectory's
// bits as they are.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "generator_fixtures.hpp"
#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/scene.hpp"

using namespace grantraj::gen;

namespace {

double gamma_for(double en) {  // m_eff = 1/2, k_n = 1: omega0^2 = 2
  const double l = -std::log(en);
  return 2 * std::sqrt(2.0) * l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double kinetic(const System& s) {
  double k = 0;
  for (size_t i = 0; i < 3 * s.n; ++i) k += 0.5 * s.v[i] * s.v[i] + 0.5 * 0.1 * s.omega[i] * s.omega[i];
  return k;
}

// Two unit grains approaching at 0.1 along x, offset by b along y, through the contact.
struct Collision {
  double ke_in, ke_out;
  EnergyBalance eb;
};
Collision collide(double en, double mu, double b) {
  ContactModel m;
  m.mu = mu;
  m.gamma_n = gamma_for(en);
  m.dt = std::numbers::pi / std::sqrt(2.0 - 0.25 * m.gamma_n * m.gamma_n) / 100;  // t_c / 100
  System s = fixtures::unit_grains(20, {9.49, 10 - 0.5 * b, 10, 10.51, 10 + 0.5 * b, 10}, {0.05, 0, 0, -0.05, 0, 0});
  Engine e(m, 0.0, 0.2, s);
  e.track_energy(true);
  e.begin_segment(100000);
  const double ke_in = kinetic(s);
  for (int k = 0; k < 2000; ++k) e.step();  // 2000 steps: apart again after about 100
  EXPECT_EQ(e.pairs().size() > 0 ? s.f[0] : 0.0, 0.0) << "still touching";
  return {ke_in, kinetic(s), e.energy_balance()};
}

}  // namespace

TEST(EnergyBalance, HeadOnCollisionDissipatesWhatTheDampingTakes) {
  for (double en : {0.5, 0.7, 0.9}) {
    const Collision c = collide(en, 0.0, 0.0);
    // E before and after is kinetic only; W = 0. The bookkeeping is exact up to round-off
    // (the opening and closing steps included): 1e-12 of the energy in.
    EXPECT_NEAR(c.eb.energy - c.eb.energy0, c.ke_out - c.ke_in, 1e-14);
    EXPECT_NEAR(c.eb.damping + c.eb.contact_ends, c.ke_in - c.ke_out, 1e-12 * c.ke_in) << en;
    EXPECT_EQ(c.eb.sliding, 0.0);
    // The restitution of the discrete law is within 4e-3 of e_n (test_contact_law), so
    // the dissipated fraction within 2 e_n 4e-3 of 1 - e_n^2.
    EXPECT_NEAR(c.eb.damping / c.ke_in, 1 - en * en, 8e-3 * en) << en;
    // What the steps of opening and closing lose: O((omega dt)^2) of the energy, here
    // below 1e-3 of it and of either sign.
    EXPECT_LT(std::fabs(c.eb.contact_ends), 1e-3 * c.ke_in) << en;
  }
}

TEST(EnergyBalance, ObliqueFrictionalCollisionBalances) {
  // b = 0.6 d: the tangential spring reaches the Coulomb cap and the grains spin up.
  const Collision c = collide(0.7, 0.5, 0.6);
  const double lost = c.ke_in - c.ke_out;
  EXPECT_GT(c.eb.sliding, 0.01 * lost);
  EXPECT_GT(c.eb.damping, 0.1 * lost);
  // Frictionless, the same collision balances to 7e-8 of KE_in; with friction a
  // second-order remainder of the turning contact is left: 5.6e-6 of KE_in measured at
  // this fast, strongly turning collision (v = 0.1, 0.002 rad a step), 1.8e-6 at b = 0.3.
  const double d = c.eb.dissipation();
  EXPECT_NEAR(d, lost, 1.5e-5 * c.ke_in) << "damping " << c.eb.damping << " sliding " << c.eb.sliding << " projection "
                                       << c.eb.projection << " ends " << c.eb.contact_ends;
}

namespace {

Scene sheared_scene(ShearMethod method) {
  Scene sc;
  sc.name = "energy-test";
  sc.L = 6;
  sc.phi = 0.57;
  sc.shear_rate = 5e-3;
  sc.method = method;
  sc.seed = 3;
  return sc;
}

// n steps of the scene's box from its packing, in segments of `segment` steps.
Engine sheared(const Scene& sc, System& s, bool energy, int segments, int64_t segment) {
  s = make_initial_state(sc);
  Engine e(contact_model(sc), sc.shear_rate, sc.skin, s, RebuildRule::sheared, sc.method);
  e.track_energy(energy);
  for (int k = 0; k < segments; ++k) {
    e.begin_segment(segment);
    e.advance(segment);
  }
  e.settle();
  return e;
}

}  // namespace

TEST(EnergyBalance, ShearedBoxBalancesAndKeepsTheTrajectory) {
  for (ShearMethod method : {ShearMethod::deform, ShearMethod::lees_edwards}) {
    const Scene sc = sheared_scene(method);
    System on, off;
    // Strain 0.2 from rest in 4 segments (each a setup evaluation, as LAMMPS's `run`).
    const Engine a = sheared(sc, on, true, 4, 500);
    const Engine b = sheared(sc, off, false, 4, 500);
    ASSERT_EQ(on.n, off.n);
    EXPECT_EQ(std::memcmp(on.x.data(), off.x.data(), 8 * on.x.size()), 0);
    EXPECT_EQ(std::memcmp(on.v.data(), off.v.data(), 8 * on.v.size()), 0);
    EXPECT_EQ(std::memcmp(on.omega.data(), off.omega.data(), 8 * on.omega.size()), 0);
    const EnergyBalance& eb = a.energy_balance();
    EXPECT_GT(eb.work, 0);
    std::printf("%s: W %.6g  D %.6g (damping %.4g sliding %.4g projection %.3g ends %.3g)  E-E0 %.6g  r %.3g\n",
                method == ShearMethod::deform ? "deform" : "lees-edwards", eb.work, eb.dissipation(), eb.damping,
                eb.sliding, eb.projection, eb.contact_ends, eb.energy - eb.energy0, eb.residual());
    // The time discretisation leaves O((omega dt)^2 v_n dt / d)-small terms and the
    // bounded Verlet term dt^2/8 |F|^2/m (below 1e-6 of W here): a residual below 1e-5.
    // Without the opening and closing steps' terms it would be ~1e-4 (contact_ends / W).
    EXPECT_LT(std::fabs(eb.residual()), 1e-5);
    EXPECT_GT(std::fabs(eb.contact_ends), 10 * std::fabs(eb.residual() * eb.work));
  }
}
