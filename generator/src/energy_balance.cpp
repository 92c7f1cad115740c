#include "grantraj/generator/energy_balance.hpp"

#include <cmath>

namespace grantraj::gen {
namespace {

// Per grain at the settled state: the kinetic xz terms of the two half steps
// (m vz_k -/+ dt/2 F_z) dv_x, E's kinetic parts and the Verlet term.
struct GrainSums {
  double k_in = 0, k_out = 0, kinetic = 0, verlet = 0;
};

GrainSums grain_sums(const System& s, double gdot, double dt) {
  GrainSums g;
  const double zlo = s.cell.lo[2];
  for (size_t i = 0; i < s.n; ++i) {
    const double m = s.mass[i], inertia = 0.4 * m * s.radius[i] * s.radius[i];
    const double* v = &s.v[3 * i];
    const double* f = &s.f[3 * i];
    const double* w = &s.omega[3 * i];
    const double* t = &s.torque[3 * i];
    const double dvx = v[0] - gdot * (s.x[3 * i + 2] - zlo);
    g.k_in += (m * v[2] - 0.5 * dt * f[2]) * dvx;
    g.k_out += (m * v[2] + 0.5 * dt * f[2]) * dvx;
    g.kinetic += 0.5 * m * (dvx * dvx + v[1] * v[1] + v[2] * v[2]) + 0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    g.verlet += (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) / m + (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) / inertia;
  }
  g.verlet *= dt * dt / 8;
  return g;
}

}  // namespace

double EnergyBalance::residual() const {
  return work != 0 ? (energy - energy0 - (work - dissipation())) / work : std::nan("");
}

void EnergyBalance::add(const System& s, const ContactModel& m, const ContactTally& t, bool setup) {
  const double dt = m.dt;
  // The affine gradient the dynamics has: the images stream at tilt_rate = gdot Lz.
  const double gdot = s.cell.tilt_rate / s.cell.L[2];
  const GrainSums g = grain_sums(s, gdot, dt);
  const EnergyTerms& e = t.energy;
  if (!setup) {  // the step that ends here: the last out-halves and this evaluation's in-halves
    work += work_out - 0.5 * dt * gdot * (e.virial_in + g.k_in);
    damping += damping_out + e.damping_in;
    contact_ends += ends_out + e.onset;
    projection += turn_out + e.turn_in;
  }
  if (started) {  // (E(0) is taken after step 0's setup)
    sliding += e.sliding;
    projection += e.projection;
  }
  work_out = -0.5 * dt * gdot * (e.virial_out + g.k_out);
  damping_out = e.damping_out;
  turn_out = e.turn_out;
  ends_out = e.separation;
  energy = g.kinetic + t.elastic_energy;
  verlet = g.verlet;
  if (!started) {
    energy0 = energy;
    verlet0 = verlet;
    started = true;
  }
}

}  // namespace grantraj::gen
