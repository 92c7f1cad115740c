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
#include "grantraj/generator/energy_balance.hpp"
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
  //! Where the stepping's time went (seconds since the engine was made): per thread of
  //! the last thread count, the force passes over its blocks and the work on its grains
  //! (partners' shares and kick); and the list updates of steps (wall). The rest of a
  //! thread's wall time is waiting and serial work (bench_generator_speed prints it).
  //! With the current split, per thread: its grains, those with a pair across the split
  //! (their x, v and omega cross between the cores each step) and their lines of x.
  struct PhaseTimes {
    std::vector<double> blocks, grains;
    double lists = 0;
    std::vector<size_t> owned, interface, interface_lines;
  };
  PhaseTimes phase_times() const;
  //! The inner skin of the `sheared` rule (default: 0.015 of the largest radius).
  void set_inner_skin(double skin) { inner_skin_ = skin; }
  const PairList& pairs() const { return pairs_; }
  System& system() { return s_; }
  const ContactModel& model() const { return model_; }
  //! Exact non-affine displacement, integrated every step (empty until enabled).
  void track_nonaffine(bool on);
  const std::vector<double>& nonaffine() const { return u_; }
  //! The energy balance, accumulated every step from the next evaluation on (a segment's
  //! setup, for step 0): every step then carries a tally and settles its last half kick
  //! (the same bits). Set it before load_state, which then restores the balance too.
  void track_energy(bool on) { scratch_.energy = on; }
  const EnergyBalance& energy_balance() const { return energy_; }

  //! Everything needed to continue bit for bit (System, pair list with history, the
  //! box schedule, pending flip, rebuild reference, non-affine integral) as bytes.
  std::vector<char> save_state() const;
  //! Restores what save_state wrote; throws DataError naming `where` if it does not fit.
  void load_state(const std::vector<char>& bytes, const std::string& where);

 private:
  void wrap_all(bool image_flip);  // Domain::pbc with remap v, in fractional coordinates
  void rebuild();
  void refilter(bool outer_rebuilt);  // the inner list from outer_ (just rebuilt, or as before)
  template <class Self, class Archive>
  static void fields(Self& e, Archive& a);  // engine_state.cpp: what a checkpoint holds

  // A step, in three parts (step() and run_steps() call them):
  //   open_step   the step's clock and (Lees-Edwards) cell
  //   step_body   kick and drift, a pending flip or a list update, the forces; outside a shared region
  //   close_step  the last half kick or its deferral, the deform tilt, the non-affine sum
  void open_step();
  void step_body(ContactTally* tally, bool settle);
  void close_step(bool settle);
  //! Why run_steps' shared region ended.
  enum class RegionExit {
    running,     // not yet
    evaluated,   // the k-th step's forces: its tally and settling kick follow outside
    list_stale,  // a kick made the lists stale: updated, and the forces evaluated, outside
    flip_begun,  // a Lees-Edwards flip at the step just begun: its body runs outside
    flip_due,    // a deform flip at the next step: that step runs outside
  };
  //! Up to k steps on nt > 1 threads in one region, the k-th with tally and settle;
  //! returns the steps done (at least 1).
  int64_t run_steps(int64_t k, int nt, ContactTally* tally, bool settle);
  void deform_tilt();  // FixDeform::end_of_step: this step's tilt, scheduling a flip
  void lees_edwards_offset();  // the offset of the current time, re-basing past +-Lx/2
  bool schedule_flip(double tilt);  // a tilt beyond +-Lx/2: sets the pending flip, true
  void flip();                 // apply the pending flip: new tilt, image_flip, remap, rebuild

  // The lists are stale when a pair they leave out could touch. The force loop's list
  // (the inner one of the sheared rule) is checked against the positions and tilt of
  // its last update, list_hold(), after each kick, with u2 the largest squared move.
  struct ListHold {
    const std::vector<double>& x;
    double xz;  // LAMMPS's rule measures plain moves: the current tilt, no change
  };
  ListHold list_hold() const;
  bool stale(double u2, double xz_hold) const;  // the force loop's list, by the engine's rule
  bool outer_stale() const;                     // the sheared rule's outer (binned) list
  //! The sheared rule's bound: a non-affine move sqrt(u2) and the tilt change since
  //! xz_hold, 2U + e (2 r_max + skin + 2U) >= skin.
  bool sheared_rule(double u2, double xz_hold, double skin) const;
  bool lammps_rule(double u2) const;  // Neighbor::check_distance, the move u2 since xhold_
  //! The largest squared non-affine move of grains [g0, g1) since `hold` (at tilt xz_hold).
  double displacement2(const std::vector<double>& hold, double xz_hold, size_t g0, size_t g1) const;
  void update_lists();  // stale lists: refilter the inner one, or rebuild both

  void prepare_integration();
  //! Half kick (twice: a pending one first) and drift; with `hold`, returns
  //! displacement2(*hold, xz_hold) over all grains, taken in the same pass.
  double kick_drift(int threads, bool drift, bool twice, const std::vector<double>* hold, double xz_hold);
  //! Thread t's part of kick_drift: its grains, and its largest move into u2[t].
  void kick_grains(int t, int nt, bool drift, bool twice, const std::vector<double>* hold, double xz_hold, double* u2);
  //! Thread t's grains (of nt): those it takes in the force evaluation.
  std::pair<size_t, size_t> grains_of(int t, int nt) const;
  void integrate_nonaffine_end();
  //! The evaluation just made into the energy balance (its tally; a setup's or a step's).
  void add_energy(ContactTally& t, bool setup);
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
  double list_seconds_ = 0;  // update_lists, wall
  bool nonaffine_ = false;
  std::vector<double> u_, xu_prev_;
  double strain_prev_ = 0;
  EnergyBalance energy_;
};

}  // namespace grantraj::gen
