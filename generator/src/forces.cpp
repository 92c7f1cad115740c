#include "grantraj/generator/forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace grantraj::gen {
namespace {

// Per touching pair, columns of ContactScratch::a (structure of arrays, stride = capacity).
enum Col { DX, DY, DZ, RSQ, VR1, VR2, VR3, WS1, WS2, WS3, RS, MEFF, S1, S2, S3, FX, FY, FZ, T1, T2, T3, SL, NCOL };

struct ShiftTable {
  double x[27], y[27], z[27], vx[27];
  explicit ShiftTable(const Cell& c) {
    for (int code = 0; code < 27; ++code) {
      const int sx = code % 3 - 1, sy = (code / 3) % 3 - 1, sz = code / 9 - 1;
      x[code] = sx * c.L[0] + sz * c.xz;
      y[code] = sy * c.L[1];
      z[code] = sz * c.L[2];
      vx[code] = sz * c.tilt_rate;  // j's image streams faster by sz * rate * Lz (remap v ghosts)
    }
  }
};

// Pass 1: the distance test over the pairs of grains [i0, i1), compacting the touching
// ones (branch-free) with their geometry and velocities. Returns how many touch.
template <bool Friction, bool Uniform>
size_t touching_pairs(const System& s, PairList& pl, const ShiftTable& t, size_t i0, size_t i1, size_t base,
                      ContactScratch& w, size_t cap) {
  const double* x = s.x.data();
  double* a = w.a.data();
  size_t nt = base;
  for (size_t i = i0; i < i1; ++i) {
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    for (uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const uint32_t j = pl.j[p];
      const unsigned c = pl.code[p];
      const double dx = xi - (x[3 * j] + t.x[c]);
      const double dy = yi - (x[3 * j + 1] + t.y[c]);
      const double dz = zi - (x[3 * j + 2] + t.z[c]);
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double rs = Uniform ? pl.radsum0 : pl.radsum[p];
      const bool touch = rsq < rs * rs;
      if constexpr (Friction) {
        // LAMMPS zeroes the history of every pair not touching; only those that just
        // separated can hold any.
        if (pl.touching[p] && !touch) pl.history[3 * p] = pl.history[3 * p + 1] = pl.history[3 * p + 2] = 0.0;
      }
      pl.touching[p] = touch;
      w.pair[nt] = p;
      w.i[nt] = static_cast<uint32_t>(i);
      w.j[nt] = j;
      a[DX * cap + nt] = dx;
      a[DY * cap + nt] = dy;
      a[DZ * cap + nt] = dz;
      a[RSQ * cap + nt] = rsq;
      nt += touch;
    }
  }
  // Gather what the contact law needs into contiguous columns.
  const double* v = s.v.data();
  const double* om = s.omega.data();
  const double* rad = s.radius.data();
  for (size_t k = base; k < nt; ++k) {
    const uint32_t i = w.i[k], j = w.j[k], p = w.pair[k];
    a[VR1 * cap + k] = v[3 * i] - (v[3 * j] + t.vx[pl.code[p]]);
    a[VR2 * cap + k] = v[3 * i + 1] - v[3 * j + 1];
    a[VR3 * cap + k] = v[3 * i + 2] - v[3 * j + 2];
    if constexpr (!Uniform) {
      a[RS * cap + k] = pl.radsum[p];
      a[MEFF * cap + k] = pl.meff[p];
    }
    if constexpr (Friction) {
      const double ri = rad[i], rj = rad[j];
      a[WS1 * cap + k] = ri * om[3 * i] + rj * om[3 * j];
      a[WS2 * cap + k] = ri * om[3 * i + 1] + rj * om[3 * j + 1];
      a[WS3 * cap + k] = ri * om[3 * i + 2] + rj * om[3 * j + 2];
      a[S1 * cap + k] = pl.history[3 * p];
      a[S2 * cap + k] = pl.history[3 * p + 1];
      a[S3 * cap + k] = pl.history[3 * p + 2];
    }
  }
  return nt - base;
}

// Pass 2: the contact law of PairGranHookeHistory::compute, term by term in its order,
// over contiguous columns so that the compiler vectorises it.
// Uniform: one radius and mass for all grains, so r_i + r_j and m_eff are constants.
template <bool Friction, bool Damping, bool Uniform>
void contact_law(const ContactModel& m, const PairList& pl, bool update, double* __restrict a, size_t k0, size_t k1,
                 size_t cap) {
  const double rs0 = pl.radsum0, meff0 = pl.meff0;
  const double kn = m.kn, kt = m.kt, gamman = m.gamma_n, xmu = m.mu, dt = m.dt;
  double* __restrict dxa = a + DX * cap;
  double* __restrict dya = a + DY * cap;
  double* __restrict dza = a + DZ * cap;
  double* __restrict rsqa = a + RSQ * cap;
  double* __restrict vr1a = a + VR1 * cap;
  double* __restrict vr2a = a + VR2 * cap;
  double* __restrict vr3a = a + VR3 * cap;
  double* __restrict ws1a = a + WS1 * cap;
  double* __restrict ws2a = a + WS2 * cap;
  double* __restrict ws3a = a + WS3 * cap;
  double* __restrict rsa = a + RS * cap;
  double* __restrict meffa = a + MEFF * cap;
  double* __restrict s1a = a + S1 * cap;
  double* __restrict s2a = a + S2 * cap;
  double* __restrict s3a = a + S3 * cap;
  double* __restrict fxa = a + FX * cap;
  double* __restrict fya = a + FY * cap;
  double* __restrict fza = a + FZ * cap;
  double* __restrict t1a = a + T1 * cap;
  double* __restrict t2a = a + T2 * cap;
  double* __restrict t3a = a + T3 * cap;
  double* __restrict sla = a + SL * cap;
#pragma omp simd
  for (size_t k = k0; k < k1; ++k) {
    const double delx = dxa[k], dely = dya[k], delz = dza[k], rsq = rsqa[k];
    const double r = std::sqrt(rsq);
    const double rinv = 1.0 / r;
    const double rsqinv = 1.0 / rsq;
    const double vr1 = vr1a[k], vr2 = vr2a[k], vr3 = vr3a[k];
    const double vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
    const double rs = Uniform ? rs0 : rsa[k];
    double ccel = kn * (rs - r) * rinv;
    if constexpr (Damping) ccel -= (Uniform ? meff0 : meffa[k]) * gamman * vnnr * rsqinv;
    double fs1 = 0, fs2 = 0, fs3 = 0;
    if constexpr (Friction) {
      const double vt1 = vr1 - delx * vnnr * rsqinv, vt2 = vr2 - dely * vnnr * rsqinv,
                   vt3 = vr3 - delz * vnnr * rsqinv;
      const double wr1 = ws1a[k] * rinv, wr2 = ws2a[k] * rinv, wr3 = ws3a[k] * rinv;
      const double vtr1 = vt1 - (delz * wr2 - dely * wr3);
      const double vtr2 = vt2 - (delx * wr3 - delz * wr1);
      const double vtr3 = vt3 - (dely * wr1 - delx * wr2);
      double sh1 = s1a[k], sh2 = s2a[k], sh3 = s3a[k];
      if (update) {
        sh1 += vtr1 * dt;
        sh2 += vtr2 * dt;
        sh3 += vtr3 * dt;
      }
      const double shrmag = std::sqrt(sh1 * sh1 + sh2 * sh2 + sh3 * sh3);
      const double rsht = (sh1 * delx + sh2 * dely + sh3 * delz) * rsqinv;
      if (update) {
        sh1 -= rsht * delx;
        sh2 -= rsht * dely;
        sh3 -= rsht * delz;
      }
      fs1 = -(kt * sh1);
      fs2 = -(kt * sh2);
      fs3 = -(kt * sh3);
      const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
      const double fn = xmu * std::fabs(ccel * r);
      // The Coulomb cap: s and F_t scaled to mu |F_n| (zero when there is no history).
      const double ratio = fs > fn ? (shrmag != 0.0 ? fn / fs : 0.0) : 1.0;
      if (fs > fn && shrmag != 0.0) {
        sh1 *= ratio;
        sh2 *= ratio;
        sh3 *= ratio;
      }
      if (fs > fn) {
        fs1 *= ratio;
        fs2 *= ratio;
        fs3 *= ratio;
      }
      sla[k] = fs > fn ? 1.0 : 0.0;
      s1a[k] = sh1;
      s2a[k] = sh2;
      s3a[k] = sh3;
      t1a[k] = rinv * (dely * fs3 - delz * fs2);
      t2a[k] = rinv * (delz * fs1 - delx * fs3);
      t3a[k] = rinv * (delx * fs2 - dely * fs1);
    }
    fxa[k] = delx * ccel + fs1;
    fya[k] = dely * ccel + fs2;
    fza[k] = delz * ccel + fs3;
  }
}

// Pass 3: forces and torques onto the grains, in pair order; a partner outside this
// thread's range goes to the thread's own buffer, summed after the barrier.
template <bool Friction, bool Uniform, bool Tally>
void scatter(const ContactModel& m, System& s, PairList& pl, const ContactScratch& w, size_t k0, size_t k1,
             size_t cap, size_t lo, size_t hi, double* far, ContactTally* tally) {
  const double* a = w.a.data();
  const double* rad = s.radius.data();
  double* f = s.f.data();
  double* tq = s.torque.data();
  const size_t n = s.n;
  ContactTally t;
  for (size_t k = k0; k < k1; ++k) {
    const uint32_t i = w.i[k], j = w.j[k];
    const double fx = a[FX * cap + k], fy = a[FY * cap + k], fz = a[FZ * cap + k];
    const bool local = j >= lo && j < hi;
    double* fj = local ? f : far;
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    f[3 * i + 2] += fz;
    fj[3 * j] -= fx;
    fj[3 * j + 1] -= fy;
    fj[3 * j + 2] -= fz;
    if constexpr (Friction) {
      const uint32_t p = w.pair[k];
      pl.history[3 * p] = a[S1 * cap + k];
      pl.history[3 * p + 1] = a[S2 * cap + k];
      pl.history[3 * p + 2] = a[S3 * cap + k];
      const double tor1 = a[T1 * cap + k], tor2 = a[T2 * cap + k], tor3 = a[T3 * cap + k];
      const double ri = rad[i], rj = rad[j];
      double* tj = local ? tq : far + 3 * n;
      tq[3 * i] -= ri * tor1;
      tq[3 * i + 1] -= ri * tor2;
      tq[3 * i + 2] -= ri * tor3;
      tj[3 * j] -= rj * tor1;
      tj[3 * j + 1] -= rj * tor2;
      tj[3 * j + 2] -= rj * tor3;
    }
    if constexpr (Tally) {
      const double delx = a[DX * cap + k], dely = a[DY * cap + k], delz = a[DZ * cap + k];
      t.virial[0] += delx * fx;
      t.virial[1] += dely * fy;
      t.virial[2] += delz * fz;
      t.virial[3] += delx * fy;
      t.virial[4] += delx * fz;
      t.virial[5] += dely * fz;
      const double rs = Uniform ? pl.radsum0 : a[RS * cap + k];
      const double overlap = rs - std::sqrt(a[RSQ * cap + k]);
      t.elastic_energy += 0.5 * m.kn * overlap * overlap;
      if constexpr (Friction) {
        const double s1 = a[S1 * cap + k], s2 = a[S2 * cap + k], s3 = a[S3 * cap + k];
        t.elastic_energy += 0.5 * m.kt * (s1 * s1 + s2 * s2 + s3 * s3);
        t.sliding += a[SL * cap + k] != 0.0;
      }
      ++t.contacts;
      t.max_overlap = std::max(t.max_overlap, overlap / rs);
    }
  }
  if constexpr (Tally) *tally = t;
}

template <bool Friction, bool Damping, bool Uniform>
void evaluate(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update, ContactTally* tally) {
  const size_t n = s.n, np = pl.size();
  const int nt = thread_count(n);
  const size_t cap = std::max<size_t>(np, 1);
  if (w.pair.size() < cap) {
    w.pair.resize(cap);
    w.i.resize(cap);
    w.j.resize(cap);
  }
  if (w.a.size() < NCOL * cap) w.a.assign(NCOL * cap, 0.0);
  // Ranges of grains with about equal numbers of pairs.
  w.range.assign(static_cast<size_t>(nt) + 1, n);
  w.range[0] = 0;
  for (int t = 1; t < nt; ++t) {
    const auto target = static_cast<uint32_t>(np * static_cast<size_t>(t) / static_cast<size_t>(nt));
    w.range[t] = static_cast<size_t>(std::lower_bound(pl.offset.begin(), pl.offset.end(), target) - pl.offset.begin());
    w.range[t] = std::clamp(w.range[t], w.range[t - 1], n);
  }
  w.far.resize(static_cast<size_t>(nt));
  std::vector<ContactTally> tallies(static_cast<size_t>(nt));
  const ShiftTable table(s.cell);
  std::fill(s.f.begin(), s.f.end(), 0.0);
  std::fill(s.torque.begin(), s.torque.end(), 0.0);
#pragma omp parallel num_threads(nt)
  {
    const auto t = static_cast<size_t>(omp_get_thread_num());
    const size_t lo = w.range[t], hi = w.range[t + 1];
    const size_t base = pl.offset[lo];
    const size_t count = touching_pairs<Friction, Uniform>(s, pl, table, lo, hi, base, w, cap);
    contact_law<Friction, Damping, Uniform>(m, pl, update, w.a.data(), base, base + count, cap);
    std::vector<double>& far = w.far[t];
    if (nt > 1) far.assign(6 * n, 0.0);
    double* farp = nt > 1 ? far.data() : nullptr;
    if (tally)
      scatter<Friction, Uniform, true>(m, s, pl, w, base, base + count, cap, lo, hi, farp, &tallies[t]);
    else
      scatter<Friction, Uniform, false>(m, s, pl, w, base, base + count, cap, lo, hi, farp, nullptr);
    if (nt > 1) {
#pragma omp barrier
#pragma omp for schedule(static)
      for (size_t k = 0; k < 3 * n; ++k)
        for (int u = 0; u < nt; ++u) {
          s.f[k] += w.far[static_cast<size_t>(u)][k];
          s.torque[k] += w.far[static_cast<size_t>(u)][3 * n + k];
        }
    }
  }
  if (tally) {
    *tally = {};
    for (const ContactTally& t : tallies) {
      for (int c = 0; c < 6; ++c) tally->virial[c] += t.virial[c];
      tally->elastic_energy += t.elastic_energy;
      tally->contacts += t.contacts;
      tally->sliding += t.sliding;
      tally->max_overlap = std::max(tally->max_overlap, t.max_overlap);
    }
  }
}

template <bool Friction, bool Damping>
void by_size(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update, ContactTally* tally) {
  if (pl.uniform)
    evaluate<Friction, Damping, true>(m, s, pl, w, update, tally);
  else
    evaluate<Friction, Damping, false>(m, s, pl, w, update, tally);
}

}  // namespace

int thread_count(size_t n) { return std::clamp(static_cast<int>(n / 2048), 1, omp_get_max_threads()); }

void compute_forces(const ContactModel& m, System& s, PairList& pairs, ContactScratch& w, bool update_history,
                    ContactTally* tally) {
  // Only the physics the scene needs is compiled into the loop it runs.
  if (m.friction() && m.damping())
    by_size<true, true>(m, s, pairs, w, update_history, tally);
  else if (m.friction())
    by_size<true, false>(m, s, pairs, w, update_history, tally);
  else if (m.damping())
    by_size<false, true>(m, s, pairs, w, update_history, tally);
  else
    by_size<false, false>(m, s, pairs, w, update_history, tally);
}

void compute_forces(const ContactModel& m, System& s, PairList& pairs, bool update_history, ContactTally* tally) {
  ContactScratch w;
  compute_forces(m, s, pairs, w, update_history, tally);
}

}  // namespace grantraj::gen
