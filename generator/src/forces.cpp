#include "grantraj/generator/forces.hpp"

#include <algorithm>
#include <cmath>

namespace grantraj::gen {
namespace {

// One pass over the half list. The arithmetic follows PairGranHookeHistory::compute
// term by term so that the two codes round alike (see the LAMMPS cross-check test).
template <bool Friction, bool Damping, bool Tally>
void kernel(const ContactModel& m, System& s, PairList& pl, bool update, ContactTally* tally) {
  const double* x = s.x.data();
  const double* v = s.v.data();
  const double* w = s.omega.data();
  const double* rad = s.radius.data();
  const double* mass = s.mass.data();
  double* f = s.f.data();
  double* tq = s.torque.data();
  const Cell& c = s.cell;
  const double kn = m.kn, kt = m.kt, gamman = m.gamma_n, xmu = m.mu, dt = m.dt;
  ContactTally t;
  for (size_t i = 0; i < s.n; ++i) {
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    const double radi = rad[i];
    for (uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const uint32_t j = pl.j[p];
      const int sx = pl.shift[3 * p], sy = pl.shift[3 * p + 1], sz = pl.shift[3 * p + 2];
      const double delx = xi - (x[3 * j] + (sx * c.L[0] + sz * c.xz));
      const double dely = yi - (x[3 * j + 1] + sy * c.L[1]);
      const double delz = zi - (x[3 * j + 2] + sz * c.L[2]);
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = rad[j];
      const double radsum = radi + radj;
      double* shear = Friction ? &pl.history[3 * p] : nullptr;
      if (rsq >= radsum * radsum) {
        pl.touching[p] = 0;
        if constexpr (Friction) shear[0] = shear[1] = shear[2] = 0.0;
        continue;
      }
      const double r = std::sqrt(rsq);
      const double rinv = 1.0 / r;
      const double rsqinv = 1.0 / rsq;
      // j's image streams faster by sz * (shear rate * Lz) (remap v ghosts).
      const double vr1 = v[3 * i] - (v[3 * j] + sz * c.tilt_rate);
      const double vr2 = v[3 * i + 1] - v[3 * j + 1];
      const double vr3 = v[3 * i + 2] - v[3 * j + 2];
      const double vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
      const double mi = mass[i], mj = mass[j];
      const double meff = mi * mj / (mi + mj);
      double ccel = kn * (radsum - r) * rinv;
      if constexpr (Damping) ccel -= meff * gamman * vnnr * rsqinv;
      pl.touching[p] = 1;
      double fs1 = 0, fs2 = 0, fs3 = 0;
      if constexpr (Friction) {
        const double vn1 = delx * vnnr * rsqinv, vn2 = dely * vnnr * rsqinv, vn3 = delz * vnnr * rsqinv;
        const double vt1 = vr1 - vn1, vt2 = vr2 - vn2, vt3 = vr3 - vn3;
        const double wr1 = (radi * w[3 * i] + radj * w[3 * j]) * rinv;
        const double wr2 = (radi * w[3 * i + 1] + radj * w[3 * j + 1]) * rinv;
        const double wr3 = (radi * w[3 * i + 2] + radj * w[3 * j + 2]) * rinv;
        const double vtr1 = vt1 - (delz * wr2 - dely * wr3);
        const double vtr2 = vt2 - (delx * wr3 - delz * wr1);
        const double vtr3 = vt3 - (dely * wr1 - delx * wr2);
        if (update) {
          shear[0] += vtr1 * dt;
          shear[1] += vtr2 * dt;
          shear[2] += vtr3 * dt;
        }
        const double shrmag = std::sqrt(shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);
        const double rsht = (shear[0] * delx + shear[1] * dely + shear[2] * delz) * rsqinv;
        if (update) {
          shear[0] -= rsht * delx;
          shear[1] -= rsht * dely;
          shear[2] -= rsht * delz;
        }
        fs1 = -(kt * shear[0]);
        fs2 = -(kt * shear[1]);
        fs3 = -(kt * shear[2]);
        const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
        const double fn = xmu * std::fabs(ccel * r);
        if (fs > fn) {
          if (shrmag != 0.0) {
            const double ratio = fn / fs;
            shear[0] *= ratio;
            shear[1] *= ratio;
            shear[2] *= ratio;
            fs1 *= ratio;
            fs2 *= ratio;
            fs3 *= ratio;
          } else {
            fs1 = fs2 = fs3 = 0.0;
          }
          if constexpr (Tally) ++t.sliding;
        }
      }
      const double fx = delx * ccel + fs1, fy = dely * ccel + fs2, fz = delz * ccel + fs3;
      f[3 * i] += fx;
      f[3 * i + 1] += fy;
      f[3 * i + 2] += fz;
      f[3 * j] -= fx;
      f[3 * j + 1] -= fy;
      f[3 * j + 2] -= fz;
      if constexpr (Friction) {
        const double tor1 = rinv * (dely * fs3 - delz * fs2);
        const double tor2 = rinv * (delz * fs1 - delx * fs3);
        const double tor3 = rinv * (delx * fs2 - dely * fs1);
        tq[3 * i] -= radi * tor1;
        tq[3 * i + 1] -= radi * tor2;
        tq[3 * i + 2] -= radi * tor3;
        tq[3 * j] -= radj * tor1;
        tq[3 * j + 1] -= radj * tor2;
        tq[3 * j + 2] -= radj * tor3;
      }
      if constexpr (Tally) {
        t.virial[0] += delx * fx;
        t.virial[1] += dely * fy;
        t.virial[2] += delz * fz;
        t.virial[3] += delx * fy;
        t.virial[4] += delx * fz;
        t.virial[5] += dely * fz;
        const double overlap = radsum - r;
        t.elastic_energy += 0.5 * kn * overlap * overlap;
        if constexpr (Friction)
          t.elastic_energy += 0.5 * kt * (shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);
        ++t.contacts;
        t.max_overlap = std::max(t.max_overlap, overlap / radsum);
      }
    }
  }
  if constexpr (Tally) *tally = t;
}

template <bool Friction, bool Damping>
void dispatch_tally(const ContactModel& m, System& s, PairList& pl, bool update, ContactTally* tally) {
  if (tally)
    kernel<Friction, Damping, true>(m, s, pl, update, tally);
  else
    kernel<Friction, Damping, false>(m, s, pl, update, nullptr);
}

}  // namespace

void compute_forces(const ContactModel& m, System& s, PairList& pairs, bool update_history, ContactTally* tally) {
  std::fill(s.f.begin(), s.f.end(), 0.0);
  std::fill(s.torque.begin(), s.torque.end(), 0.0);
  if (m.friction() && m.damping())
    dispatch_tally<true, true>(m, s, pairs, update_history, tally);
  else if (m.friction())
    dispatch_tally<true, false>(m, s, pairs, update_history, tally);
  else if (m.damping())
    dispatch_tally<false, true>(m, s, pairs, update_history, tally);
  else
    dispatch_tally<false, false>(m, s, pairs, update_history, tally);
}

}  // namespace grantraj::gen
