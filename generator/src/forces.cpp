#include "grantraj/generator/forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "contact_columns.hpp"
#include "grantraj/error.hpp"

namespace grantraj::gen {
namespace {

using namespace detail;

// Pass 1: the distance test over the candidate pairs [p0, p1), compacting the touching
// ones (branch-free) with their geometry into w. Returns how many touch.
template <bool Friction, bool Uniform>
size_t distances(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1, ContactScratch::Thread& w) {
  constexpr size_t cap = kStride;
  // Raw restrict pointers: through std::vector members the compiler would reload every
  // base pointer after each store.
  const double* __restrict x = s.x.data();
  const uint32_t* __restrict pi = pl.i.data();
  const uint32_t* __restrict pj = pl.j.data();
  const uint8_t* __restrict code = pl.code.data();
  const double* __restrict radsum = pl.radsum.data();
  uint8_t* __restrict touching = pl.touching.data();
  double* __restrict hist = pl.history.data();
  uint32_t* __restrict wp = w.pair.data();
  double* __restrict a = w.a.data();
  double* __restrict adx = a + DX * cap;
  double* __restrict ady = a + DY * cap;
  double* __restrict adz = a + DZ * cap;
  double* __restrict arsq = a + RSQ * cap;
  const double rs0 = pl.radsum0;
  size_t nt = 0;
  // One flat loop over the pairs: no inner loop of 0-6 trips to mispredict.
  for (size_t p = p0; p < p1; ++p) {
    const uint32_t i = pi[p], j = pj[p];
    const unsigned c = code[p];
    const double dx = x[3 * i] - (x[3 * j] + t.x[c]);
    const double dy = x[3 * i + 1] - (x[3 * j + 1] + t.y[c]);
    const double dz = x[3 * i + 2] - (x[3 * j + 2] + t.z[c]);
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double rs = Uniform ? rs0 : radsum[p];
    const bool touch = rsq < rs * rs;
    if constexpr (Friction) {
      // LAMMPS zeroes the history of every pair not touching; only those that just
      // separated can hold any.
      if (touching[p] && !touch) hist[3 * p] = hist[3 * p + 1] = hist[3 * p + 2] = 0.0;
    }
    touching[p] = touch;
    wp[nt] = static_cast<uint32_t>(p);
    adx[nt] = dx;
    ady[nt] = dy;
    adz[nt] = dz;
    arsq[nt] = rsq;
    nt += touch;
  }
  return nt;
}

// Pass 1 (the vector pass of the path's instruction set, if it has one), then what the
// contact law needs of the touching pairs gathered into contiguous columns. Returns how
// many touch.
template <bool Friction, bool Uniform>
size_t touching_pairs(const System& s, PairList& pl, const ShiftTable& t, size_t p0, size_t p1,
                      ContactScratch::Thread& w, Isa isa) {
#ifdef GRANTRAJ_X86_PATHS
  const size_t nt = isa == Isa::avx512 ? distances_avx512<Friction, Uniform>(s, pl, t, p0, p1, w)
                    : isa == Isa::avx2   ? distances_avx2<Friction, Uniform>(s, pl, t, p0, p1, w)
                                         : distances<Friction, Uniform>(s, pl, t, p0, p1, w);
#else
  (void)isa;
  const size_t nt = distances<Friction, Uniform>(s, pl, t, p0, p1, w);
#endif
  constexpr size_t cap = kStride;
  const uint32_t* __restrict pi = pl.i.data();
  const uint32_t* __restrict pj = pl.j.data();
  const uint8_t* __restrict code = pl.code.data();
  const double* __restrict radsum = pl.radsum.data();
  const double* __restrict hist = pl.history.data();
  const uint32_t* __restrict wp = w.pair.data();
  double* __restrict a = w.a.data();
  // Gather what the contact law needs into contiguous columns.
  const double* __restrict v = s.v.data();
  const double* __restrict om = s.omega.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict mass = s.mass.data();
  double* __restrict avr1 = a + VR1 * cap;
  double* __restrict avr2 = a + VR2 * cap;
  double* __restrict avr3 = a + VR3 * cap;
  double* __restrict ars = a + RS * cap;
  double* __restrict ameff = a + MEFF * cap;
  double* __restrict aw1 = a + WS1 * cap;
  double* __restrict aw2 = a + WS2 * cap;
  double* __restrict aw3 = a + WS3 * cap;
  double* __restrict as1 = a + S1 * cap;
  double* __restrict as2 = a + S2 * cap;
  double* __restrict as3 = a + S3 * cap;
  for (size_t k = 0; k < nt; ++k) {
    const uint32_t q = wp[k], i = pi[q], j = pj[q];
    avr1[k] = v[3 * i] - (v[3 * j] + t.vx[code[q]]);
    avr2[k] = v[3 * i + 1] - v[3 * j + 1];
    avr3[k] = v[3 * i + 2] - v[3 * j + 2];
    if constexpr (!Uniform) {
      ars[k] = radsum[q];
      // m_eff formed here, not listed per pair: needed for contacts only.
      const double mi = mass[i], mj = mass[j];
      ameff[k] = mi * mj / (mi + mj);
    }
    if constexpr (Friction) {
      const double ri = rad[i], rj = rad[j];
      aw1[k] = ri * om[3 * i] + rj * om[3 * j];
      aw2[k] = ri * om[3 * i + 1] + rj * om[3 * j + 1];
      aw3[k] = ri * om[3 * i + 2] + rj * om[3 * j + 2];
      as1[k] = hist[3 * q];
      as2[k] = hist[3 * q + 1];
      as3[k] = hist[3 * q + 2];
    }
  }
  return nt;
}

// Pass 2: the contact law of PairGranHookeHistory::compute, term by term in its order,
// over contiguous columns so that the compiler vectorises it.
// Uniform: one radius and mass for all grains, so r_i + r_j and m_eff are constants.
// Update: LAMMPS's shearupdate, a template parameter because a branch in the loop
// keeps gcc from vectorising it. Inlined into one function per instruction set below,
// each vectorised for its target: 8 or 4 lanes instead of SSE2's 2 (1.4x the whole step
// on AVX-512, bench/README.md 6). -ffp-contract=off (generator/CMakeLists.txt) keeps
// the AVX-512 one from fusing multiply-adds, so every lane rounds as the SSE2 code (and
// LAMMPS) does.
template <bool Friction, bool Damping, bool Uniform, bool Update>
[[gnu::always_inline]] inline void contact_law(const ContactModel& m, const PairList& pl, double* __restrict a, size_t k1) {
  constexpr size_t cap = kStride;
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
  for (size_t k = 0; k < k1; ++k) {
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
      if constexpr (Update) {
        sh1 += vtr1 * dt;
        sh2 += vtr2 * dt;
        sh3 += vtr3 * dt;
      }
      const double shrmag = std::sqrt(sh1 * sh1 + sh2 * sh2 + sh3 * sh3);
      const double rsht = (sh1 * delx + sh2 * dely + sh3 * delz) * rsqinv;
      if constexpr (Update) {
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
      // Selects, not branches, and the division taken in every lane (its value is used
      // only where fs > fn >= 0), so that the loop vectorises.
      const bool slide = fs > fn;
      const double q = fn / fs;
      const double ratio = slide ? (shrmag != 0.0 ? q : 0.0) : 1.0;
      const bool scale_s = slide && shrmag != 0.0;
      sh1 = scale_s ? sh1 * ratio : sh1;
      sh2 = scale_s ? sh2 * ratio : sh2;
      sh3 = scale_s ? sh3 * ratio : sh3;
      fs1 = slide ? fs1 * ratio : fs1;
      fs2 = slide ? fs2 * ratio : fs2;
      fs3 = slide ? fs3 * ratio : fs3;
      sla[k] = slide ? 1.0 : 0.0;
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

// The contact law compiled for each path: explicit functions instead of gcc's
// target_clones, whose choice (at load time, by the CPU) cannot be forced. The targets
// are those the clones had, so the code is theirs.
template <bool Friction, bool Damping, bool Uniform, bool Update>
void contact_law_baseline(const ContactModel& m, const PairList& pl, double* __restrict a, size_t k1) {
  contact_law<Friction, Damping, Uniform, Update>(m, pl, a, k1);
}
#ifdef GRANTRAJ_X86_PATHS
template <bool Friction, bool Damping, bool Uniform, bool Update>
__attribute__((target("avx2"))) void contact_law_avx2(const ContactModel& m, const PairList& pl, double* __restrict a,
                                                      size_t k1) {
  contact_law<Friction, Damping, Uniform, Update>(m, pl, a, k1);
}
template <bool Friction, bool Damping, bool Uniform, bool Update>
__attribute__((target("avx512f"))) void contact_law_avx512(const ContactModel& m, const PairList& pl,
                                                           double* __restrict a, size_t k1) {
  contact_law<Friction, Damping, Uniform, Update>(m, pl, a, k1);
}
#endif

template <bool Friction, bool Damping, bool Uniform, bool Update>
void contact_law_on(Isa isa, const ContactModel& m, const PairList& pl, double* __restrict a, size_t k1) {
#ifdef GRANTRAJ_X86_PATHS
  if (isa == Isa::avx512) return contact_law_avx512<Friction, Damping, Uniform, Update>(m, pl, a, k1);
  if (isa == Isa::avx2) return contact_law_avx2<Friction, Damping, Uniform, Update>(m, pl, a, k1);
#else
  (void)isa;
#endif
  contact_law_baseline<Friction, Damping, Uniform, Update>(m, pl, a, k1);
}

// The in-half energy terms of one touching pair k of a tallied evaluation (docs/physics.md,
// the energy balance), recomputed in scalar from the law's columns (-ffp-contract=off: the
// same operations round as the contact law's), and its record for the out-halves.
// s_old is the history before this evaluation; update is LAMMPS's shearupdate.
void tally_energy(const ContactModel& m, const PairList& pl, const double* a, size_t k, bool uniform,
                  const double* s_old, bool update, uint32_t i, uint32_t j, EnergyTerms& e,
                  std::vector<ContactScratch::EnergyRecord>& out) {
  constexpr size_t cap = kStride;
  const double dt = m.dt;
  ContactScratch::EnergyRecord r;
  r.i = i;
  r.j = j;
  for (int c = 0; c < 3; ++c) {
    r.del[c] = a[(DX + c) * cap + k];
    r.vr[c] = a[(VR1 + c) * cap + k];
    r.w[c] = m.friction() ? a[(WS1 + c) * cap + k] : 0.0;
  }
  const double rsq = a[RSQ * cap + k], dist = std::sqrt(rsq), rinv = 1.0 / dist, rsqinv = 1.0 / rsq;
  r.rs = uniform ? pl.radsum0 : a[RS * cap + k];
  const double meff = uniform ? pl.meff0 : a[MEFF * cap + k];
  const double vnnr = r.vr[0] * r.del[0] + r.vr[1] * r.del[1] + r.vr[2] * r.del[2];
  const double vn = vnnr * rinv, delta = r.rs - dist;
  r.fel = m.kn * delta;
  r.fd = -(meff * m.gamma_n * vn);
  r.s2 = 0;
  for (int c = 0; c < 3; ++c) r.fs[c] = 0;
  const double fx = a[FX * cap + k];
  r.fx = fx;
  if (update) {  // at a setup the in-halves stay those of the step before
    e.virial_in += fx * (r.del[2] - 0.5 * dt * r.vr[2]);
    e.damping_in -= 0.5 * dt * r.fd * vn;
    // Opened during this step: the trapezoid charges k_n delta over the whole move.
    double prev2 = 0, along = 0;
    for (int c = 0; c < 3; ++c) {
      const double p = r.del[c] - dt * r.vr[c];
      prev2 += p * p;
      along += p * r.del[c] * rinv;
    }
    if (prev2 >= r.rs * r.rs) e.onset += 0.5 * r.fel * (along - r.rs);
  }
  if (m.friction()) {
    const double sn[3] = {a[S1 * cap + k], a[S2 * cap + k], a[S3 * cap + k]};
    for (int c = 0; c < 3; ++c) {
      r.fs[c] = -(m.kt * sn[c]);
      r.s2 += sn[c] * sn[c];
    }
    // s_pre = s_old + vtr dt, its part along del removed (a), then the cap's ratio c.
    const double vt[3] = {r.vr[0] - r.del[0] * vnnr * rsqinv, r.vr[1] - r.del[1] * vnnr * rsqinv,
                          r.vr[2] - r.del[2] * vnnr * rsqinv};
    const double wr[3] = {r.w[0] * rinv, r.w[1] * rinv, r.w[2] * rinv};
    const double vtr[3] = {vt[0] - (r.del[2] * wr[1] - r.del[1] * wr[2]), vt[1] - (r.del[0] * wr[2] - r.del[2] * wr[0]),
                           vt[2] - (r.del[1] * wr[0] - r.del[0] * wr[1])};
    double pre[3], rsht = 0;
    for (int c = 0; c < 3; ++c) {
      pre[c] = update ? s_old[c] + vtr[c] * dt : s_old[c];
      rsht += pre[c] * r.del[c];
    }
    rsht = update ? rsht * rsqinv : 0.0;
    double proj[3], a2 = 0, sa = 0;
    for (int c = 0; c < 3; ++c) {
      proj[c] = pre[c] - rsht * r.del[c];
      a2 += proj[c] * proj[c];
      sa += s_old[c] * proj[c];
    }
    e.projection += 0.5 * m.kt * rsht * rsht * rsq;
    if (update)  // F_t(k-1) = -kt s_old over this step's v_tr dt/2
      e.turn_in -= 0.5 * dt * m.kt * (s_old[0] * vtr[0] + s_old[1] * vtr[1] + s_old[2] * vtr[2]);
    if (a[SL * cap + k] != 0.0 && a2 > 0) {
      const double ratio = std::sqrt(r.s2 / a2);
      e.sliding += 0.5 * m.kt * (1 - ratio) * (sa + ratio * a2);
    }
  }
  out.push_back(r);
}

// The energy terms of a block's touching pairs, before pass 3 stores their new history.
template <bool Friction, bool Uniform>
void tally_block_energy(const ContactModel& m, const PairList& pl, const ContactScratch::Thread& w, size_t count,
                        bool update, ContactTally& tally, std::vector<ContactScratch::EnergyRecord>& out) {
  const double* hist = pl.history.data();
  for (size_t k = 0; k < count; ++k) {
    const uint32_t p = w.pair[k];
    const double s_old[3] = {Friction ? hist[3 * p] : 0.0, Friction ? hist[3 * p + 1] : 0.0,
                             Friction ? hist[3 * p + 2] : 0.0};
    tally_energy(m, pl, w.a.data(), k, Uniform, s_old, update, pl.i[p], pl.j[p], tally.energy, out);
  }
}

// Pass 3, for the grains of one block: force and torque from their own pairs (as i) in
// pair order; each contact's share for its partner j listed for the thread that owns j;
// the history back to the pairs; the block's sums when asked for.
template <bool Friction, bool Uniform, bool Tally>
void finish_block(const ContactModel& m, System& s, PairList& pl, ContactScratch::Thread& w, const uint8_t* owner,
                  unsigned me, size_t g0, size_t g1, size_t count, ContactTally* tally) {
  constexpr size_t cap = kStride;
  const double* __restrict a = w.a.data();
  const uint32_t* __restrict wp = w.pair.data();
  const uint32_t* __restrict pi = pl.i.data();
  const uint32_t* __restrict pj = pl.j.data();
  const double* __restrict rad = s.radius.data();
  double* __restrict hist = pl.history.data();
  double* __restrict f = s.f.data();
  double* __restrict tq = s.torque.data();
  std::fill(f + 3 * g0, f + 3 * g1, 0.0);
  if constexpr (Friction) std::fill(tq + 3 * g0, tq + 3 * g1, 0.0);
  // Room for every contact in every list, then raw pointers: push_back would reload the
  // vectors' ends after each store.
  ContactScratch::Partner* end[ContactScratch::kMaxThreads];
  for (size_t t = 0; t < w.to.size(); ++t) {
    ContactScratch::Partners& list = w.to[t];
    if (list.buf.size() < list.used + count) list.buf.resize(2 * (list.used + count));
    end[t] = list.buf.data() + list.used;
  }
  ContactScratch::Partner* mine = end[me];
  for (size_t k = 0; k < count; ++k) {
    const uint32_t p = wp[k], i = pi[p], j = pj[p];
    const double fx = a[FX * cap + k], fy = a[FY * cap + k], fz = a[FZ * cap + k];
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    f[3 * i + 2] += fz;
    // This thread's own list through a register: through end[] every contact would wait
    // on the last one's store of the pointer.
    const unsigned to = owner[j];
    ContactScratch::Partner& e = to == me ? *mine++ : *end[to]++;
    e.j = j;
    e.f[0] = fx;
    e.f[1] = fy;
    e.f[2] = fz;
    if constexpr (Friction) {
      const double t1 = a[T1 * cap + k], t2 = a[T2 * cap + k], t3 = a[T3 * cap + k];
      const double ri = rad[i];
      tq[3 * i] -= ri * t1;
      tq[3 * i + 1] -= ri * t2;
      tq[3 * i + 2] -= ri * t3;
      e.t[0] = t1;
      e.t[1] = t2;
      e.t[2] = t3;
      hist[3 * p] = a[S1 * cap + k];
      hist[3 * p + 1] = a[S2 * cap + k];
      hist[3 * p + 2] = a[S3 * cap + k];
    }
    if constexpr (Tally) {
      ContactTally& t = *tally;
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
      t.overlap_sum += overlap / rs;
    }
  }
  end[me] = mine;
  for (size_t t = 0; t < w.to.size(); ++t) w.to[t].used = static_cast<size_t>(end[t] - w.to[t].buf.data());
}

// Pass 4, after the barrier: the partners' shares onto the grains of thread `me`, list by
// list in thread order, so each grain gets them in pair order whatever the split.
template <bool Friction>
void add_partner_forces(System& s, const std::vector<ContactScratch::Thread>& threads, size_t me) {
  const double* __restrict rad = s.radius.data();
  double* __restrict f = s.f.data();
  double* __restrict tq = s.torque.data();
  for (const ContactScratch::Thread& from : threads)
    for (size_t k = 0; k < from.to[me].used; ++k) {
      const ContactScratch::Partner& e = from.to[me].buf[k];
      const uint32_t j = e.j;
      f[3 * j] -= e.f[0];
      f[3 * j + 1] -= e.f[1];
      f[3 * j + 2] -= e.f[2];
      if constexpr (Friction) {
        const double rj = rad[j];
        tq[3 * j] -= rj * e.t[0];
        tq[3 * j + 1] -= rj * e.t[1];
        tq[3 * j + 2] -= rj * e.t[2];
      }
    }
}

// Thread t's blocks of a force evaluation: passes 1 to 3.
template <bool Friction, bool Damping, bool Uniform>
void evaluate_blocks(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update,
                     ContactTally* tally, size_t t) {
  const ShiftTable table(s.cell);
  ContactScratch::Thread& th = w.threads[t];
  const double start = omp_get_wtime();
  for (size_t b = w.blocks[t]; b < w.blocks[t + 1]; ++b) {
    const size_t g0 = pl.block[b], g1 = pl.block[b + 1];
    const size_t count = touching_pairs<Friction, Uniform>(s, pl, table, pl.offset[g0], pl.offset[g1], th, w.isa);
    if (update)
      contact_law_on<Friction, Damping, Uniform, true>(w.isa, m, pl, th.a.data(), count);
    else
      contact_law_on<Friction, Damping, Uniform, false>(w.isa, m, pl, th.a.data(), count);
    if (tally && w.energy) tally_block_energy<Friction, Uniform>(m, pl, th, count, update, w.tallies[b], w.records[b]);
    if (tally)
      finish_block<Friction, Uniform, true>(m, s, pl, th, w.owner.data(), static_cast<unsigned>(t), g0, g1, count,
                                           &w.tallies[b]);
    else
      finish_block<Friction, Uniform, false>(m, s, pl, th, w.owner.data(), static_cast<unsigned>(t), g0, g1, count, nullptr);
  }
  th.blocks.add(omp_get_wtime() - start);
}

// Only the physics the scene needs is compiled into the loop it runs.
template <bool Friction, bool Damping>
void by_size(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update, ContactTally* tally,
             size_t t) {
  if (pl.uniform)
    evaluate_blocks<Friction, Damping, true>(m, s, pl, w, update, tally, t);
  else
    evaluate_blocks<Friction, Damping, false>(m, s, pl, w, update, tally, t);
}

// Re-balanced from the work times of a window of evaluations, a quarter of the way to
// equal times and by at most 0.02 at once: a VM's pauses make single windows noisy.
void rebalance(std::vector<double>& share, std::vector<ContactScratch::Thread>& threads,
               ContactScratch::WorkTime ContactScratch::Thread::*work) {
  const size_t m = share.size();
  double total = 0;
  std::vector<double> speed(m);  // work per second
  for (size_t t = 0; t < m; ++t) total += speed[t] = share[t] / std::max((threads[t].*work).window, 1e-9);
  double sum = 0;
  for (size_t t = 0; t < m; ++t) {
    share[t] += std::clamp(0.25 * (speed[t] / total - share[t]), -0.02, 0.02);
    sum += share[t];
    (threads[t].*work).window = 0;
  }
  for (double& f : share) f = std::max(f / sum, 0.02 / static_cast<double>(m));  // a share of 0 could never recover
}

// at[0 .. m]: bounds of [0, n) cut at the m cumulative shares, at multiples of `align`.
void cut(const std::vector<double>& share, size_t n, size_t align, size_t* at) {
  const size_t m = share.size();
  double cumulative = 0;
  for (size_t t = 0; t <= m; ++t) {
    if (t > 0) cumulative += share[t - 1];
    const auto near = static_cast<size_t>(std::lround(cumulative * static_cast<double>(n) / static_cast<double>(align)));
    at[t] = t == 0 ? 0 : t == m ? n : std::clamp(near * align, at[t - 1], n);
  }
}

}  // namespace

void ContactScratch::partition(int nt, const PairList& pl) {
  constexpr int kWindow = 256;
  const auto m = static_cast<size_t>(nt);
  if (share.size() != m || grain_share.size() != m) {
    if (share.size() != m) share.assign(m, 1.0 / nt);
    if (grain_share.size() != m) grain_share.assign(m, 1.0 / nt);
    calls = 0;
    for (Thread& th : threads) th.blocks.window = th.grains.window = 0;
  } else if (nt > 1 && ++calls == kWindow) {
    rebalance(share, threads, &Thread::blocks);
    rebalance(grain_share, threads, &Thread::grains);
    calls = 0;
  }
  const size_t n = pl.block.back();
  size_t at[kMaxThreads + 1];
  cut(share, pl.block.size() - 1, 1, at);
  blocks.assign(at, at + m + 1);
  // Grains by 8: 24 doubles, whole cache lines of x, v, f, ... to each thread.
  cut(grain_share, n, 8, at);
  if (owner.size() == n && grains.size() == m + 1 && std::equal(at, at + m + 1, grains.begin()))
    return;  // most steps: the owners are as they were
  grains.assign(at, at + m + 1);
  owner.resize(n);
  for (size_t t = 0; t < m; ++t) std::fill(owner.begin() + static_cast<std::ptrdiff_t>(grains[t]),
                                           owner.begin() + static_cast<std::ptrdiff_t>(grains[t + 1]), static_cast<uint8_t>(t));
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::avx512: return "avx512";
    case Isa::avx2: return "avx2";
    case Isa::baseline: break;
  }
  return "default";
}

bool isa_available(Isa isa) {
#ifdef GRANTRAJ_X86_PATHS
  switch (isa) {
    case Isa::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
    case Isa::avx2: return __builtin_cpu_supports("avx2");
    case Isa::baseline: return true;
  }
#endif
  return isa == Isa::baseline;
}

namespace {
Isa isa_from_environment() {
  const char* env = std::getenv("GRANTRAJ_ISA");
  const std::string want = env ? env : "";
  if (want.empty() || want == "auto")
    return isa_available(Isa::avx512) ? Isa::avx512 : isa_available(Isa::avx2) ? Isa::avx2 : Isa::baseline;
  for (Isa isa : {Isa::baseline, Isa::avx2, Isa::avx512}) {
    if (want != isa_name(isa)) continue;
    if (!isa_available(isa))
      throw grantraj::UsageError("GRANTRAJ_ISA=" + want + ": this " +
#ifdef GRANTRAJ_X86_PATHS
                                 "CPU has no " + (isa == Isa::avx2 ? "AVX2" : "AVX-512 (F, VL, BW and DQ)") +
#else
                                 "build has only the default path" +
#endif
                                 "; unset it or choose " + (isa_available(Isa::avx2) ? "default or avx2" : "default"));
    return isa;
  }
  throw grantraj::UsageError("GRANTRAJ_ISA=" + want + ": not an instruction set (default, avx2, avx512 or auto)");
}
}  // namespace

Isa selected_isa() {
  // Read once: a static whose initialiser throws is tried again at the next call.
  static const Isa isa = isa_from_environment();
  return isa;
}

int thread_count(size_t n) {
  return std::clamp(static_cast<int>(n / 2048), 1, std::min(omp_get_max_threads(), ContactScratch::kMaxThreads));
}

void forces_begin(System& s, PairList& pl, ContactScratch& w, ContactTally* tally) {
  const int nt = thread_count(s.n);
  w.threads.resize(static_cast<size_t>(nt));
  for (ContactScratch::Thread& th : w.threads) {
    if (th.pair.size() < kStride) {
      th.pair.resize(kStride);  // vector stores run 8 past the last contact
      th.a.assign(NCOL * kStride, 0.0);
    }
    th.to.resize(static_cast<size_t>(nt));
    for (ContactScratch::Partners& list : th.to) list.used = 0;
  }
  w.tallies.assign(tally ? pl.block.size() - 1 : 0, ContactTally{});
  if (tally && w.energy) {
    w.records.resize(pl.block.size() - 1);
    for (auto& r : w.records) r.clear();
  }
  w.partition(nt, pl);
}

void forces_blocks(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update_history,
                   ContactTally* tally, int t) {
  const auto u = static_cast<size_t>(t);
  if (m.friction() && m.damping())
    by_size<true, true>(m, s, pl, w, update_history, tally, u);
  else if (m.friction())
    by_size<true, false>(m, s, pl, w, update_history, tally, u);
  else if (m.damping())
    by_size<false, true>(m, s, pl, w, update_history, tally, u);
  else
    by_size<false, false>(m, s, pl, w, update_history, tally, u);
}

void forces_partners(const ContactModel& m, System& s, ContactScratch& w, int t) {
  const auto u = static_cast<size_t>(t);
  const double start = omp_get_wtime();
  if (m.friction())
    add_partner_forces<true>(s, w.threads, u);
  else
    add_partner_forces<false>(s, w.threads, u);
  w.threads[u].grains.add(omp_get_wtime() - start);
}

void forces_thread(const ContactModel& m, System& s, PairList& pl, ContactScratch& w, bool update_history,
                   ContactTally* tally, int t) {
  const auto nt = static_cast<unsigned>(w.threads.size());
  forces_blocks(m, s, pl, w, update_history, tally, t);
  if (nt > 1) w.barrier.wait(nt);
  forces_partners(m, s, w, t);
}

void forces_end(const ContactScratch& w, ContactTally* tally) {
  if (!tally) return;
  *tally = {};
  for (const ContactTally& t : w.tallies) {
    for (int c = 0; c < 6; ++c) tally->virial[c] += t.virial[c];
    tally->elastic_energy += t.elastic_energy;
    tally->contacts += t.contacts;
    tally->sliding += t.sliding;
    tally->max_overlap = std::max(tally->max_overlap, t.max_overlap);
    tally->overlap_sum += t.overlap_sum;
    EnergyTerms& e = tally->energy;
    e.virial_in += t.energy.virial_in;
    e.damping_in += t.energy.damping_in;
    e.sliding += t.energy.sliding;
    e.projection += t.energy.projection;
    e.turn_in += t.energy.turn_in;
    e.onset += t.energy.onset;
  }
}

void energy_out_halves(const ContactModel& m, const System& s, const ContactScratch& w, ContactTally* tally) {
  EnergyTerms& e = tally->energy;
  const double dt = m.dt, h = w.setup ? 0.5 * dt : dt;  // the law's velocities to v_{k+1/2}
  const double* f = s.f.data();
  const double* tq = s.torque.data();
  const auto accel = [&](uint32_t g, int c) { return f[3 * g + c] / s.mass[g]; };
  const auto spin = [&](uint32_t g, int c) {  // r alpha = r T / (0.4 m r^2)
    return tq[3 * g + c] / (0.4 * s.mass[g] * s.radius[g]);
  };
  for (const auto& block : w.records)
    for (const ContactScratch::EnergyRecord& r : block) {
      double vr[3], next[3], d2 = 0, vn = 0, dist2 = 0;
      for (int c = 0; c < 3; ++c) {
        vr[c] = r.vr[c] + h * (accel(r.i, c) - accel(r.j, c));
        next[c] = r.del[c] + dt * vr[c];
        d2 += next[c] * next[c];
        dist2 += r.del[c] * r.del[c];
      }
      const double dist = std::sqrt(dist2);
      for (int c = 0; c < 3; ++c) vn += vr[c] * r.del[c] / dist;
      e.virial_out += r.fx * (r.del[2] + 0.5 * dt * vr[2]);
      e.damping_out -= 0.5 * dt * r.fd * vn;
      const bool separates = d2 >= r.rs * r.rs;
      if (m.friction()) {  // the tangential force's work over the next step, at this normal
        double wn[3];
        for (int c = 0; c < 3; ++c) wn[c] = r.w[c] + h * (spin(r.i, c) + spin(r.j, c));
        const double n[3] = {r.del[0] / dist, r.del[1] / dist, r.del[2] / dist};
        const double vc[3] = {vr[0] + n[1] * wn[2] - n[2] * wn[1], vr[1] + n[2] * wn[0] - n[0] * wn[2],
                              vr[2] + n[0] * wn[1] - n[1] * wn[0]};
        const double work = 0.5 * dt * (r.fs[0] * vc[0] + r.fs[1] * vc[1] + r.fs[2] * vc[2]);
        // Separating: no spring term charges it; the spring energy goes with the history.
        if (separates)
          e.separation += 0.5 * m.kt * r.s2 - work;
        else
          e.turn_out -= work;
      }
      // Separating: the elastic force's out-half work against the energy it held.
      if (separates) e.separation += 0.5 * r.fel * (r.rs - dist) - 0.5 * dt * r.fel * vn;
    }
}

void compute_forces(const ContactModel& m, System& s, PairList& pairs, ContactScratch& w, bool update_history,
                    ContactTally* tally) {
  forces_begin(s, pairs, w, tally);
  const int nt = static_cast<int>(w.threads.size());
  // A team of one still pays libgomp's barrier wake-up (a system call): called directly.
  if (nt == 1) {
    forces_thread(m, s, pairs, w, update_history, tally, 0);
  } else {
#pragma omp parallel num_threads(nt)
    forces_thread(m, s, pairs, w, update_history, tally, omp_get_thread_num());
  }
  forces_end(w, tally);
}

void compute_forces(const ContactModel& m, System& s, PairList& pairs, bool update_history, ContactTally* tally) {
  ContactScratch w;
  compute_forces(m, s, pairs, w, update_history, tally);
}

}  // namespace grantraj::gen
