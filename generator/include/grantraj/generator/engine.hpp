// Time stepping as LAMMPS runs `fix nve/sphere` + `fix ID all deform 1 xz erate R remap v
// flip yes` with `neigh_modify delay 0 every 1 check yes`, one `run N` per segment:
//   setup:  wrap (remap v), rebuild, forces without a history update
//   step:   half kick + drift; rebuild if needed (a pending flip first); forces;
//           half kick; then the box tilts to this step's value (so forces see the tilt
//           of the previous step, as in LAMMPS, where fix deform acts at end_of_step).
// Unlike LAMMPS 2021/2022 (docs/physics.md a.11), grains wrapped in z at a flip get the
// remap-v shift.
// ShearMethod::lees_edwards is the same lattice of images without fix deform's
// artefacts: the offset is gamma_dot Lz t at the time forces are evaluated (no one-step
// lag, no per-run interpolation), and when it passes +-Lx/2 the cell is re-based (as a
// flip) on that step. Physics identical, so the same cell code serves both.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "grantraj/generator/contacts.hpp"
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

//! When to rebuild the pair list. `lammps` is Neighbor::check_distance (any grain moved
//! more than half the skin less the box corners' motion): the same steps as LAMMPS, for
//! the cross-check. `sheared` rebuilds only when a pair could have closed the skin: with
//! U the largest non-affine displacement since the build and e the strain since then,
//! when 2U + e (2 r_max + skin + 2U) >= skin (docs/physics.md j.6; measured in bench/README.md 6); far fewer rebuilds, and
//! so a thinner skin pays. With `sheared` the binned list (skin) is an outer list, and
//! the force loop runs over an inner list filtered from it with a skin of `inner_skin`,
//! refiltered by the same bound: most candidate pairs of the outer list never touch.
//! Both rules find every contact; they differ in round-off only.
enum class RebuildRule { lammps, sheared };

class Engine {
 public:
  Engine(ContactModel model, double shear_rate, double skin, System& s, RebuildRule rule = RebuildRule::sheared,
         ShearMethod method = ShearMethod::deform);

  //! LAMMPS `run nsteps`: the box schedule restarts from the current tilt and the
  //! forces are re-evaluated (without history update) from the current state.
  void begin_segment(int64_t nsteps);
  //! One step; with a tally, the contact sums of this step's force evaluation.
  //! settle = false leaves the step's final half kick of v and omega pending, to be done
  //! in one pass with the next step's first (the same arithmetic: bit for bit the same
  //! trajectory, one pass over the arrays fewer); v and omega are then half a step
  //! behind until settle().
  void step(ContactTally* tally = nullptr, bool settle = true);
  //! k steps, none observed: step(nullptr, false) k times, the same bits. On several
  //! threads, runs of them share one OpenMP region (each region's fork and join costs
  //! a few microseconds of a step's ~100); a step that updates the lists or flips the
  //! box ends a run.
  void advance(int64_t k);
  //! The pending half kick, if any: v and omega at the end of the last step.
  void settle();

  int64_t rebuilds() const { return rebuilds_; }  //!< binned (outer) list builds
  int64_t refilters() const { return refilters_; }  //!< inner list filterings
  //! The inner skin of the `sheared` rule (default: 0.015 of the largest radius).
  void set_inner_skin(double skin) { inner_skin_ = skin; }
  const PairList& pairs() const { return pairs_; }
  System& system() { return s_; }
  const ContactModel& model() const { return model_; }
  //! Exact non-affine displacement, integrated every step (empty until enabled).
  void track_nonaffine(bool on);
  const std::vector<double>& nonaffine() const { return u_; }

  //! Everything needed to continue bit for bit (System, pair list with history, the
  //! box schedule, pending flip, rebuild reference, non-affine integral) as bytes.
  std::vector<char> save_state() const;
  //! Restores what save_state wrote; throws DataError naming `where` if it does not fit.
  void load_state(const std::vector<char>& bytes, const std::string& where);

 private:
  void wrap_all(bool image_flip);  // Domain::pbc with remap v, in fractional coordinates
  void rebuild();
  bool must_rebuild(double u2) const;  // LAMMPS's check, for the largest squared move u2 since xhold_
  //! 2U + e (2 r_max + skin + 2U) >= skin, measured from `hold` and its tilt.
  bool bound_exceeded(const std::vector<double>& hold, double xz_hold, double skin) const;
  //! The largest squared non-affine move of grains [g0, g1) since `hold` (at tilt xz_hold).
  double displacement2(const std::vector<double>& hold, double xz_hold, size_t g0, size_t g1) const;
  //! Whether a move sqrt(u2), with the tilt change since xz_hold, may have eaten the skin.
  bool exceeds(double u2, double xz_hold, double skin) const;
  void refilter(bool outer_rebuilt);  // the inner list from outer_ (just rebuilt, or as before)
  template <class Self, class Archive>
  static void fields(Self& e, Archive& a);  // engine_state.cpp: what a checkpoint holds
  void begin_step();  // the step's clock and (Lees-Edwards) cell
  void finish_step(ContactTally* tally, bool settle);  // the rest of a step, without a shared region
  void end_step(bool settle);  // its last half kick or its deferral, the deform cell, the non-affine sum
  bool stale(double u2, double xz_hold) const;  // the kick's largest move u2 calls for a list update
  //! Up to k steps on nt > 1 threads in one region, the k-th with tally and settle;
  //! returns the steps done (at least 1).
  int64_t run_steps(int64_t k, int nt, ContactTally* tally, bool settle);
  void end_of_step();
  void lees_edwards_offset();  // the offset of the current time, re-basing past +-Lx/2
  bool schedule_flip(double tilt);  // a tilt beyond +-Lx/2: sets the pending flip, true
  void flip();                 // apply the pending flip: new tilt, image_flip, remap, rebuild
  void prepare_integration();
  void update_lists();  // the moves since the lists' reference ate the inner skin: refilter or rebuild
  //! Half kick (twice: a pending one first) and drift; with `hold`, returns
  //! displacement2(*hold, xz_hold) over all grains, taken in the same pass.
  double kick_drift(int threads, bool drift, bool twice, const std::vector<double>* hold, double xz_hold);
  //! Thread t's part of kick_drift: its grains, and its largest move into u2[t].
  void kick_grains(int t, int nt, bool drift, bool twice, const std::vector<double>* hold, double xz_hold, double* u2);
  //! Thread t's grains (of nt): those it takes in the force evaluation.
  std::pair<size_t, size_t> grains_of(int t, int nt) const;
  void integrate_nonaffine_end();
  void unwrapped(size_t i, double* xu) const;

  ContactModel model_;
  double rate_, skin_;
  RebuildRule rule_;
  ShearMethod method_;
  double le_base_ = 0;  //!< lees_edwards: offset(t) = le_base_ + shear_rate Lz t
  double r_max_ = 0;
  System& s_;
  PairList pairs_, spare_;
  ContactScratch scratch_;
  bool kick_pending_ = false;  // the last step's final half kick (step with settle = false)
  std::vector<double> xhold_, xhold_inner_;
  double xz_hold_inner_ = 0;
  double inner_skin_ = 0;
  PairList outer_;
  ListScratch list_scratch_;
  std::vector<double> dtfm_, dtirotate_;  // per component: dt/2 / m, dt/2 / (0.4 m r^2)
  double xz_hold_ = 0;
  int64_t seg_begin_ = 0, seg_end_ = 0;
  double tilt_start_ = 0, tilt_stop_ = 0;
  bool flip_pending_ = false;
  double tilt_flip_ = 0;
  int flip_sign_ = 0;
  int64_t rebuilds_ = 0, refilters_ = 0;
  bool nonaffine_ = false;
  std::vector<double> u_, xu_prev_;
  double strain_prev_ = 0;
};

}  // namespace grantraj::gen
