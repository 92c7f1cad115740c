// The contact law of LAMMPS pair gran/hooke/history (docs/physics.md j.1), evaluated in the same
// order, and instantiated only for what a scene needs: without friction no tangential
// history or torques, without damping no velocity term in the normal force.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grantraj/generator/contacts.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/spin_barrier.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct ContactModel {
  double kn = 1;       //!< normal stiffness
  double kt = 2.0 / 7; //!< tangential stiffness
  double gamma_n = 0;  //!< normal damping (1/time), multiplied by m_eff as in LAMMPS
  double mu = 0.5;     //!< Coulomb coefficient
  double dt = 0.02;    //!< for the history increment s += v_t dt
  bool friction() const { return mu > 0; }
  bool damping() const { return gamma_n > 0; }
};

//! The scene's contact law (the engine's, and the LAMMPS deck's pair_style coefficients).
inline ContactModel contact_model(const Scene& sc) {
  return {sc.kn, sc.kn * sc.kt_over_kn, sc.damping(), sc.mu, sc.dt};
}

//! The energy bookkeeping of one force evaluation F_k (docs/physics.md, the energy
//! balance), filled when ContactScratch::energy is set. A force's work is split by the
//! trapezoid rule of velocity Verlet into an in-half (over the step that ends at this
//! evaluation, with the half-step velocities v_{k-1/2} the law used) and an out-half
//! (over the next step, with v_{k+1/2} = v_{k-1/2} + dt F_k / m, or, at a segment's setup,
//! v_k + dt/2 F_k / m). Every term is a sum over the touching pairs; dissipations >= 0.
struct EnergyTerms {
  double virial_in = 0, virial_out = 0;    //!< sum F_x (del_z -/+ dt/2 vr_z) at the half steps
  double damping_in = 0, damping_out = 0;  //!< dt/2 sum m_eff gamma_n v_n(k-1/2) v_n(half step)
  double sliding = 0;     //!< spring energy the Coulomb cap removes, trapezoid-consistent
  double projection = 0;  //!< spring energy the projection onto the tangent plane removes
  //! The contact normal's turn within a step: the spring terms charge the last tangential
  //! force F_t(k-1) over v_tr with the normal of k (turn_in, at k); what it did over the
  //! step is with the normal of k-1 (turn_out, -its work, from the evaluation k-1).
  double turn_in = 0, turn_out = 0;
  double onset = 0;       //!< the trapezoid's loss over the step in which a contact opens
  double separation = 0;  //!< the same over the next step, for a contact that will separate,
                          //!< with the tangential spring energy discarded with its history
};

//! Sums over contacts at one force evaluation (filled only when asked for).
struct ContactTally {
  std::array<double, 6> virial{};  //!< sum of del (x) F over pairs: xx yy zz xy xz yz (LAMMPS order)
  double elastic_energy = 0;       //!< 1/2 kn delta^2 + 1/2 kt |s|^2
  size_t contacts = 0;             //!< touching pairs
  size_t sliding = 0;              //!< pairs at the Coulomb limit
  double max_overlap = 0;          //!< largest (r_i + r_j - r) / (r_i + r_j)
  double overlap_sum = 0;          //!< sum of (r_i + r_j - r) / (r_i + r_j) over touching pairs
  EnergyTerms energy;              //!< with ContactScratch::energy only
};

//! The instruction sets the force loop has a path for: baseline x86-64 (SSE2: the scalar
//! distance pass, the contact law on 2 lanes), AVX2 (4 lanes) and AVX-512 (8). Every path
//! gives the same bits (no fused multiply-adds; test_force_split, test_contact_law).
enum class Isa : uint8_t { baseline, avx2, avx512 };
//! "default", "avx2" or "avx512", as GRANTRAJ_ISA spells them.
const char* isa_name(Isa isa);
//! Whether this build and this CPU can run isa's path (baseline always).
bool isa_available(Isa isa);
//! The path force evaluations take: the widest available, or the one the environment
//! variable GRANTRAJ_ISA names (default, avx2, avx512; auto or unset: the widest), so that
//! every path can be timed and tested on one machine. Read once; an unknown name or a path
//! this CPU or build lacks is a UsageError.
Isa selected_isa();

//! Threads used for n grains: all OpenMP allows, but none below ~2000 grains per thread,
//! where a step is too short to share (a barrier costs more than it saves).
int thread_count(size_t n);

//! Working arrays of the force evaluation, kept between steps so that a step allocates
//! nothing, and the split of the work between threads. The pairs are taken in blocks of
//! whole grains (PairList::block); a thread takes a run of blocks, and its share follows
//! the measured speed of each thread (the cores of a VM can differ by 1.6x). No sum
//! depends on the split, so the results are the same bits for any split and thread count.
struct ContactScratch {
  static constexpr size_t kBlock = 512;  //!< most pairs in a block
  static constexpr int kMaxThreads = 64;
  //! A contact's force and torque term, for its partner j (added after the barrier).
  struct Partner {
    uint32_t j;
    double f[3], t[3];
  };
  struct Partners {
    std::vector<Partner> buf;
    size_t used = 0;
  };
  //! Seconds of one kind of work: since the last re-balance, and in all.
  struct WorkTime {
    double window = 0, total = 0;
    void add(double seconds) {
      window += seconds;
      total += seconds;
    }
  };
  struct Thread {
    std::vector<uint32_t> pair;  // touching pairs of the block, compacted
    std::vector<double> a;       // per touching pair: geometry, velocities, results
    std::vector<Partners> to;    // [thread owning j]: in pair order
    WorkTime blocks;             // on its blocks (passes 1-3)
    WorkTime grains;             // on its grains (the partners' shares, the engine's kick)
  };
  std::vector<Thread> threads;
  std::vector<ContactTally> tallies;  // one per block, summed in block order
  //! A touching pair's state at a tallied evaluation, kept for the out-halves of the
  //! energy terms (energy_out_halves), which need every grain's force first.
  struct EnergyRecord {
    uint32_t i, j;
    double del[3], vr[3], w[3], fs[3];  // separation, the law's velocities, tangential force
    double rs, fel, fd, s2, fx;         // r_i + r_j, k_n delta, damping force (along del/r), |s|^2, F_x
  };
  bool energy = false;                         // fill ContactTally::energy (and records)
  bool setup = false;                          // the evaluation is a segment's setup (no history update)
  std::vector<std::vector<EnergyRecord>> records;  // per block, in pair order
  // Two splits, each balanced on its own work: the blocks (passes 1-3) and the grains
  // (the partners' shares, and the engine's kick). They need not match: a barrier
  // separates the two kinds of work, and the sums' order is the pairs' either way.
  std::vector<double> share;          // fraction of the blocks each thread takes
  std::vector<double> grain_share;    // and of the grains
  std::vector<size_t> blocks;         // thread t takes blocks blocks[t] .. blocks[t+1]
  std::vector<size_t> grains;         // and grains grains[t] .. grains[t+1]
  std::vector<uint8_t> owner;         // [N]: the thread that takes each grain
  int calls = 0;                      // evaluations since the last re-balance
  Isa isa = selected_isa();           // the path taken (tests set others)
  SpinBarrier barrier;                // the evaluation's (passes, then partners' shares) and the step's (kick, then forces)
  //! Sets blocks, grains and owner for nt threads, re-balancing the shares now and then.
  void partition(int nt, const PairList& pl);
};

//! f and torque := contact forces at the current x, v, omega and cell. update_history =
//! false is LAMMPS's setup evaluation (shearupdate = 0). tally may be null. Every
//! grain's sum is taken in one order (its pairs as i, then as j, each in pair order),
//! whichever thread computes what, so results are the same bits for any thread count.
void compute_forces(const ContactModel& m, System& s, PairList& pairs, ContactScratch& scratch,
                    bool update_history, ContactTally* tally);
//! compute_forces in parts, for a caller's own OpenMP region (the engine's step runs its
//! kick in the same one): forces_begin serially (it fixes the splits), then on each of
//! the scratch's threads (t = 0 .. thread_count(s.n) - 1) forces_blocks(t), a barrier
//! and forces_partners(t), or forces_thread(t), which holds the barrier; then forces_end
//! serially (the tally's sums).
void forces_begin(System& s, PairList& pairs, ContactScratch& scratch, ContactTally* tally);
void forces_blocks(const ContactModel& m, System& s, PairList& pairs, ContactScratch& scratch, bool update_history,
                   ContactTally* tally, int t);
void forces_partners(const ContactModel& m, System& s, ContactScratch& scratch, int t);
void forces_thread(const ContactModel& m, System& s, PairList& pairs, ContactScratch& scratch, bool update_history,
                   ContactTally* tally, int t);
void forces_end(const ContactScratch& scratch, ContactTally* tally);
//! The out-half energy terms of the evaluation just made with scratch.energy set (its
//! records and the grains' forces and torques), into tally->energy; serial, block order.
void energy_out_halves(const ContactModel& m, const System& s, const ContactScratch& scratch, ContactTally* tally);
//! The same with a scratch of its own (tests).
void compute_forces(const ContactModel& m, System& s, PairList& pairs, bool update_history, ContactTally* tally);

}  // namespace grantraj::gen
