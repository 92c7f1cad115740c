#include "grantraj/generator/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "grantraj/generator/cell_math.hpp"

namespace grantraj::gen {
namespace {

constexpr double kInertia = 0.4;  // solid sphere, as fix nve/sphere

}  // namespace

Engine::Engine(ContactModel model, double shear_rate, double skin, System& s, RebuildRule rule, ShearMethod method)
    : model_(model), rate_(shear_rate), skin_(skin), rule_(rule), method_(method), s_(s) {
  le_base_ = s_.offset - rate_ * s_.cell.L[2] * s_.time;
  for (double r : s_.radius) r_max_ = std::max(r_max_, r);
  // Measured (bench/README.md 6): 0.0065-0.0105 d alike, 0.0055 d 0-4 % slower.
  inner_skin_ = std::min(skin_, 0.015 * r_max_);
  s_.f.assign(3 * s_.n, 0.0);
  s_.torque.assign(3 * s_.n, 0.0);
  if (s_.omega.size() != 3 * s_.n) s_.omega.assign(3 * s_.n, 0.0);
}

void Engine::begin_segment(int64_t nsteps) {
  settle();  // the setup evaluation below replaces the forces the pending kick needs
  seg_begin_ = s_.step;
  seg_end_ = s_.step + nsteps;
  tilt_start_ = s_.cell.xz;
  const double delt = static_cast<double>(nsteps) * model_.dt;
  tilt_stop_ = tilt_start_ + delt * rate_ * s_.cell.L[2];
  s_.cell.tilt_rate = delt != 0.0 ? (tilt_stop_ - tilt_start_) / delt : 0.0;
  if (method_ == ShearMethod::lees_edwards) s_.cell.tilt_rate = rate_ * s_.cell.L[2];
  wrap_all(false);
  rebuild();
  ContactTally t;
  compute_forces(model_, s_, pairs_, scratch_, false, scratch_.energy ? &t : nullptr);
  if (scratch_.energy) add_energy(t, true);
  if (nonaffine_ && u_.empty()) track_nonaffine(true);
}

void Engine::add_energy(ContactTally& t, bool setup) {
  scratch_.setup = setup;
  energy_out_halves(model_, s_, scratch_, &t);
  energy_.add(s_, model_, t, setup);
}

void Engine::wrap_all(bool at_flip) {
  const Cell& c = s_.cell;
  const HInv hi(c);
  for (size_t i = 0; i < s_.n; ++i) {
    double lam[3];
    hi.to_lamda(c, &s_.x[3 * i], lam);
    int32_t* img = &s_.image[3 * i];
    for (int k = 0; k < 3; ++k) {
      // A flip can move a grain more than one cell in x, so loop there (Domain::remap).
      do {
        if (lam[k] < 0.0) {
          lam[k] += 1.0;
          --img[k];
          if (k == 2) s_.v[3 * i] += c.tilt_rate;
        }
      } while (at_flip && lam[k] < 0.0);
      do {
        if (lam[k] >= 1.0) {
          lam[k] -= 1.0;
          lam[k] = std::max(lam[k], 0.0);
          ++img[k];
          if (k == 2) s_.v[3 * i] -= c.tilt_rate;
        }
      } while (at_flip && lam[k] >= 1.0);
    }
    from_lamda(c, lam, &s_.x[3 * i]);
  }
}

void Engine::rebuild() {
  if (rule_ == RebuildRule::lammps) {
    build_pairs(s_, skin_, model_.friction(), pairs_, spare_, list_scratch_);
    std::swap(pairs_, spare_);
  } else {
    build_pairs(s_, skin_, false, PairList{}, outer_, list_scratch_);
    refilter(true);
  }
  xhold_ = s_.x;
  xz_hold_ = s_.cell.xz;
  ++rebuilds_;
}

void Engine::refilter(bool outer_rebuilt) {
  filter_pairs(s_, outer_, inner_skin_, pairs_, spare_, outer_rebuilt, list_scratch_);
  if (model_.friction() && spare_.history.size() != 3 * spare_.size()) spare_.history.assign(3 * spare_.size(), 0.0);
  std::swap(pairs_, spare_);
  xhold_inner_ = s_.x;
  xz_hold_inner_ = s_.cell.xz;
  ++refilters_;
}

double Engine::displacement2(const std::vector<double>& hold, double xz_hold, size_t g0, size_t g1) const {
  const double* x = s_.x.data();
  const double* h = hold.data();
  const double e = (s_.cell.xz - xz_hold) / s_.cell.L[2];
  const double zlo = s_.cell.lo[2];
  double u2 = 0;
  // Several maxima at once: one would chain every grain's max on the last (its latency).
#pragma omp simd reduction(max : u2)
  for (size_t g = g0; g < g1; ++g) {
    const size_t i = 3 * g;
    const double dx = x[i] - h[i] - e * (h[i + 2] - zlo), dy = x[i + 1] - h[i + 1], dz = x[i + 2] - h[i + 2];
    u2 = std::max(u2, dx * dx + dy * dy + dz * dz);
  }
  return u2;
}

bool Engine::sheared_rule(double u2, double xz_hold, double skin) const {
  const double e = (s_.cell.xz - xz_hold) / s_.cell.L[2];
  const double u = std::sqrt(u2);
  return 2 * u + std::fabs(e) * (2 * r_max_ + skin + 2 * u) >= skin;
}

bool Engine::outer_stale() const {
  const int nt = thread_count(s_.n);
  double u2 = 0;
#pragma omp parallel num_threads(nt) reduction(max : u2)
  {
    const auto [g0, g1] = grains_of(omp_get_thread_num(), nt);
    u2 = displacement2(xhold_, xz_hold_, g0, g1);
  }
  return sheared_rule(u2, xz_hold_, skin_);
}

std::pair<size_t, size_t> Engine::grains_of(int t, int nt) const {
  // The force evaluation's split, so that each thread keeps finding its grains in its cache.
  const std::vector<size_t>& g = scratch_.grains;
  const auto u = static_cast<size_t>(t), m = static_cast<size_t>(nt);
  if (g.size() == m + 1 && g[m] == s_.n) return {g[u], g[u + 1]};
  return {s_.n * u / m, s_.n * (u + 1) / m};
}

bool Engine::lammps_rule(double u2) const {
  // Neighbor::check_distance for a changing triclinic box: the two largest corner moves
  // eat into the skin. Only the four corners at the top of the cell move under xz.
  const double corner = std::fabs(s_.cell.xz - xz_hold_);
  double delta = 0.5 * (skin_ - 2 * corner);
  delta = std::max(delta, 0.0);
  return u2 > delta * delta;
}

void Engine::prepare_integration() {
  // fix nve/sphere's per-grain factors dtf/m and dtf/(I/(m r^2) m r^2), evaluated as it
  // does, once; spread over the three components so that the loops vectorise.
  const double dtf = 0.5 * model_.dt, dtfrotate = dtf / kInertia;
  dtfm_.resize(3 * s_.n);
  dtirotate_.resize(3 * s_.n);
  for (size_t i = 0; i < s_.n; ++i)
    for (int k = 0; k < 3; ++k) {
      dtfm_[3 * i + k] = dtf / s_.mass[i];
      dtirotate_[3 * i + k] = dtfrotate / (s_.radius[i] * s_.radius[i] * s_.mass[i]);
    }
}

double Engine::kick_drift(int nt, bool drift, bool twice, const std::vector<double>* hold, double xz_hold) {
  double u2[ContactScratch::kMaxThreads] = {};
  // A team of one still pays libgomp's barrier wake-up (a system call): called directly.
  if (nt == 1) {
    kick_grains(0, 1, drift, twice, hold, xz_hold, u2);
  } else {
#pragma omp parallel num_threads(nt)
    kick_grains(omp_get_thread_num(), nt, drift, twice, hold, xz_hold, u2);
  }
  return *std::max_element(u2, u2 + nt);
}

void Engine::kick_grains(int t, int nt, bool drift, bool twice, const std::vector<double>* hold, double xz_hold,
                         double* u2) {
  const double start = omp_get_wtime();
  double* __restrict v = s_.v.data();
  double* __restrict x = s_.x.data();
  double* __restrict w = s_.omega.data();
  const double* __restrict f = s_.f.data();
  const double* __restrict tq = s_.torque.data();
  const double* __restrict dtfm = dtfm_.data();
  const double* __restrict dtir = dtirotate_.data();
  const double dtv = model_.dt;
  const auto [g0, g1] = grains_of(t, nt);
  // One loop: v, x and omega of a component are independent of the others.
  // Twice: v += a; v += a, each rounded as two separate kicks are.
  if (model_.friction()) {
#pragma omp simd
    for (size_t k = 3 * g0; k < 3 * g1; ++k) {
      double vk = v[k] + dtfm[k] * f[k], wk = w[k] + dtir[k] * tq[k];
      if (twice) {
        vk += dtfm[k] * f[k];
        wk += dtir[k] * tq[k];
      }
      v[k] = vk;
      w[k] = wk;
      if (drift) x[k] += dtv * vk;
    }
  } else {
#pragma omp simd
    for (size_t k = 3 * g0; k < 3 * g1; ++k) {
      double vk = v[k] + dtfm[k] * f[k];
      if (twice) vk += dtfm[k] * f[k];
      v[k] = vk;
      if (drift) x[k] += dtv * vk;
    }
  }
  // In the same pass: these x are in this thread's cache now.
  if (hold) u2[t] = displacement2(*hold, xz_hold, g0, g1);
  // Counted with the partners' shares, the other work on a thread's grains: the split
  // that balances both (a slow core can be slower still at this store-heavy loop).
  if (scratch_.threads.size() == static_cast<size_t>(nt))
    scratch_.threads[static_cast<size_t>(t)].grains.add(omp_get_wtime() - start);
}

void Engine::settle() {
  if (!kick_pending_) return;
  kick_drift(thread_count(s_.n), false, false, nullptr, 0);
  kick_pending_ = false;
}

void Engine::flip() {
  // FixDeform::pre_exchange: new tilt, Domain::image_flip (ix -= n iz), remap all.
  s_.cell.xz = tilt_flip_;
  for (size_t i = 0; i < s_.n; ++i) s_.image[3 * i] += flip_sign_ * s_.image[3 * i + 2];
  s_.flips += flip_sign_;
  wrap_all(true);
  flip_pending_ = false;
  wrap_all(false);
  rebuild();
}

void Engine::open_step() {
  if (dtfm_.size() != 3 * s_.n) prepare_integration();
  ++s_.step;
  s_.time = static_cast<double>(s_.step) * model_.dt;
  // The cell first (the kick does not use it), so that the inner-list bound, taken with
  // the kick, sees this step's tilt.
  if (method_ == ShearMethod::lees_edwards) lees_edwards_offset();
}

void Engine::close_step(bool settle) {
  if (settle)
    kick_drift(thread_count(s_.n), false, false, nullptr, 0);
  else
    kick_pending_ = true;
  if (method_ == ShearMethod::deform) deform_tilt();
  if (nonaffine_) integrate_nonaffine_end();
}

void Engine::step(ContactTally* tally, bool settle) {
  ContactTally own;
  if (scratch_.energy) {  // every step tallied and settled
    if (!tally) tally = &own;
    settle = true;
  }
  const int nt = thread_count(s_.n);
  if (nt > 1 && !flip_pending_) {
    run_steps(1, nt, tally, settle);
  } else {
    open_step();
    step_body(tally, settle);
  }
  if (scratch_.energy) add_energy(*tally, false);
}

void Engine::step_body(ContactTally* tally, bool settle) {
  // The kick and the forces each in a region of their own (or none, on one thread).
  const int nt = thread_count(s_.n);
  const ListHold hold = list_hold();
  const double u2 = kick_drift(nt, true, kick_pending_, &hold.x, hold.xz);
  kick_pending_ = false;
  if (flip_pending_)
    flip();
  else if (stale(u2, hold.xz))
    update_lists();
  compute_forces(model_, s_, pairs_, scratch_, true, tally);
  close_step(settle);
}

Engine::ListHold Engine::list_hold() const {
  if (rule_ == RebuildRule::sheared) return {xhold_inner_, xz_hold_inner_};
  return {xhold_, s_.cell.xz};
}

bool Engine::stale(double u2, double xz_hold) const {
  // The move since the list's reference: non-affine for the sheared rule's inner list;
  // plain for LAMMPS's rule (a zero tilt change).
  return rule_ == RebuildRule::sheared ? sheared_rule(u2, xz_hold, inner_skin_) : lammps_rule(u2);
}

void Engine::advance(int64_t k) {
  const int nt = thread_count(s_.n);
  while (k > 0) {
    if (nt == 1 || flip_pending_ || scratch_.energy) {
      step(nullptr, false);
      --k;
    } else {
      k -= run_steps(k, nt, nullptr, false);
    }
  }
}

int64_t Engine::run_steps(int64_t k, int nt, ContactTally* tally, bool settle) {
  // One region for the kick and the forces of each step, kept from one step to the
  // next (each fork and join of a region costs a futex call), with two spinning barriers
  // a step: one after the kick (the forces need every grain moved), one after the
  // blocks (the partners' shares need every block's). The work of one thread runs in
  // the barriers, by the last to arrive: the staleness check and the forces' split after
  // the kick; the end of a step and the start of the next after the blocks. Each thread
  // then adds its grains' partners' shares and kicks those grains. A step whose lists
  // are stale leaves the region after its kick, a Lees-Edwards flip before it; either is
  // finished outside, and ends the run, as does a deform flip due.
  const std::vector<double>& hold = list_hold().x;  // the lists change only outside the region
  int64_t done = 0;
  const auto last = [&] { return done + 1 == k; };  // the step with the tally and the settle
  open_step();
  if (flip_pending_) {
    step_body(k == 1 ? tally : nullptr, k == 1 && settle);
    return 1;
  }
  double xz_hold = list_hold().xz;
  bool twice = kick_pending_;
  kick_pending_ = false;
  double u2[ContactScratch::kMaxThreads] = {};
  RegionExit why = RegionExit::running;  // set in the barriers' serial parts
  const auto after_kick = [&] {
    if (stale(*std::max_element(u2, u2 + nt), xz_hold))
      why = RegionExit::list_stale;
    else
      forces_begin(s_, pairs_, scratch_, last() ? tally : nullptr);
  };
  const auto after_blocks = [&] {
    if (last()) {
      why = RegionExit::evaluated;
      return;
    }
    close_step(false);
    ++done;
    if (flip_pending_) {
      why = RegionExit::flip_due;
      return;
    }
    open_step();
    if (flip_pending_) {
      why = RegionExit::flip_begun;
      return;
    }
    xz_hold = list_hold().xz;
    twice = kick_pending_;
    kick_pending_ = false;
  };
  const auto n = static_cast<unsigned>(nt);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    for (;;) {
      kick_grains(t, nt, true, twice, &hold, xz_hold, u2);
      scratch_.barrier.wait(n, after_kick);
      if (why != RegionExit::running) break;
      forces_blocks(model_, s_, pairs_, scratch_, true, last() ? tally : nullptr, t);
      scratch_.barrier.wait(n, after_blocks);
      forces_partners(model_, s_, scratch_, t);
      if (why != RegionExit::running) break;
    }
  }
  switch (why) {
    case RegionExit::evaluated:
      forces_end(scratch_, tally);
      break;
    case RegionExit::list_stale:
      update_lists();
      compute_forces(model_, s_, pairs_, scratch_, true, last() ? tally : nullptr);
      break;
    case RegionExit::flip_begun:
      step_body(last() ? tally : nullptr, last() && settle);
      return done + 1;
    case RegionExit::flip_due:  // the next step flips
    case RegionExit::running:   // (not reached)
      return done;
  }
  close_step(last() && settle);
  return done + 1;
}

void Engine::update_lists() {
  const double start = omp_get_wtime();
  // The inner list may be refiltered only while the outer one still holds every pair
  // that could touch.
  if (rule_ == RebuildRule::sheared && !outer_stale()) {
    refilter(false);
  } else {
    wrap_all(false);
    rebuild();
  }
  list_seconds_ += omp_get_wtime() - start;
}

Engine::PhaseTimes Engine::phase_times() const {
  PhaseTimes p;
  p.lists = list_seconds_;
  for (const ContactScratch::Thread& th : scratch_.threads) {
    p.blocks.push_back(th.blocks.total);
    p.grains.push_back(th.grains.total);
  }
  const size_t m = scratch_.threads.size();
  const std::vector<uint8_t>& owner = scratch_.owner;
  if (m < 2 || owner.size() != s_.n) return p;
  // The grains with a pair across the split, and the 64-byte lines of x holding them.
  std::vector<char> across(s_.n, 0);
  for (size_t i = 0; i < s_.n; ++i)
    for (uint32_t q = pairs_.offset[i]; q < pairs_.offset[i + 1]; ++q)
      if (owner[i] != owner[pairs_.j[q]]) across[i] = across[pairs_.j[q]] = 1;
  p.owned.assign(m, 0);
  p.interface.assign(m, 0);
  p.interface_lines.assign(m, 0);
  size_t line = SIZE_MAX;
  for (size_t i = 0; i < s_.n; ++i) {
    ++p.owned[owner[i]];
    if (!across[i]) continue;
    ++p.interface[owner[i]];
    const size_t l = 24 * i / 64;
    if (l != line) ++p.interface_lines[owner[i]];
    line = l;
  }
  return p;
}

void Engine::lees_edwards_offset() {
  Cell& c = s_.cell;
  s_.offset = le_base_ + rate_ * c.L[2] * s_.time;
  const double tilt = s_.offset - static_cast<double>(s_.flips) * c.L[0];
  if (!schedule_flip(tilt)) c.xz = tilt;  // else step_body() applies the flip before this step's forces
}

bool Engine::schedule_flip(double tilt) {
  const double lx = s_.cell.L[0];
  if (!(tilt < -0.5 * lx || tilt > 0.5 * lx)) return false;
  flip_pending_ = true;
  tilt_flip_ = tilt;
  flip_sign_ = 0;
  if (tilt_flip_ < -0.5 * lx) {
    tilt_flip_ += lx;
    flip_sign_ = -1;
  }
  if (tilt_flip_ > 0.5 * lx) {
    tilt_flip_ -= lx;
    flip_sign_ = 1;
  }
  return true;
}

void Engine::deform_tilt() {
  Cell& c = s_.cell;
  const double delta = static_cast<double>(s_.step - seg_begin_) / static_cast<double>(seg_end_ - seg_begin_);
  double tilt = tilt_start_ + delta * (tilt_stop_ - tilt_start_);
  // FixDeform::end_of_step: the target closest to the current tilt (flips moved it by Lx).
  const double denom = c.L[0], current = c.xz / c.L[0];
  while (tilt / denom - current > 0.0) tilt -= denom;
  while (tilt / denom - current < 0.0) tilt += denom;
  if (std::fabs(tilt / denom - 1.0 - current) < std::fabs(tilt / denom - current)) tilt -= denom;
  schedule_flip(tilt);  // applied at the next step's pre_exchange
  c.xz = tilt;
  s_.offset = c.xz + static_cast<double>(s_.flips) * c.L[0];
}

void Engine::track_nonaffine(bool on) {
  nonaffine_ = on;
  if (!on) return;
  u_.assign(3 * s_.n, 0.0);
  xu_prev_.resize(3 * s_.n);
  for (size_t i = 0; i < s_.n; ++i) unwrapped(i, &xu_prev_[3 * i]);
  strain_prev_ = s_.offset / s_.cell.L[2];
}

void Engine::unwrapped(size_t i, double* xu) const {
  const Cell& c = s_.cell;
  const int32_t* img = &s_.image[3 * i];
  xu[0] = s_.x[3 * i] + img[0] * c.L[0] + img[2] * c.xz;
  xu[1] = s_.x[3 * i + 1] + img[1] * c.L[1];
  xu[2] = s_.x[3 * i + 2] + img[2] * c.L[2];
}

void Engine::integrate_nonaffine_end() {
  // u += dx_u - d(strain) (z_u - z0) over the step; z_u is linear within a step, so the
  // midpoint rule is exact (the reference for unshear's frame-interval quadrature).
  const double strain = s_.offset / s_.cell.L[2];
  const double dstrain = strain - strain_prev_;
  const double z0 = s_.cell.lo[2];
  for (size_t i = 0; i < s_.n; ++i) {
    double xu[3];
    unwrapped(i, xu);
    u_[3 * i] += (xu[0] - xu_prev_[3 * i]) - dstrain * (0.5 * (xu_prev_[3 * i + 2] + xu[2]) - z0);
    u_[3 * i + 1] += xu[1] - xu_prev_[3 * i + 1];
    u_[3 * i + 2] += xu[2] - xu_prev_[3 * i + 2];
    for (int k = 0; k < 3; ++k) xu_prev_[3 * i + k] = xu[k];
  }
  strain_prev_ = strain;
}

}  // namespace grantraj::gen
