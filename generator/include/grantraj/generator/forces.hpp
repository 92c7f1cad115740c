// The contact law of LAMMPS pair gran/hooke/history (physics.md j), evaluated in the same
// order, and instantiated only for what a scene needs: without friction no tangential
// history or torques, without damping no velocity term in the normal force.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grantraj/generator/contacts.hpp"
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

//! Sums over contacts at one force evaluation (filled only when asked for).
struct ContactTally {
  std::array<double, 6> virial{};  //!< sum of del (x) F over pairs: xx yy zz xy xz yz (LAMMPS order)
  double elastic_energy = 0;       //!< 1/2 kn delta^2 + 1/2 kt |s|^2
  size_t contacts = 0;             //!< touching pairs
  size_t sliding = 0;              //!< pairs at the Coulomb limit
  double max_overlap = 0;          //!< largest (r_i + r_j - r) / (r_i + r_j)
};

//! Threads used for n grains: all OpenMP allows, but none below ~2000 grains per thread,
//! where a step is too short to share (a barrier costs more than it saves).
int thread_count(size_t n);

//! Working arrays of the three passes (distance test, contact law, scatter), kept
//! between steps so that a step allocates nothing. The passes run block by block over
//! kBlock candidate pairs, so that these arrays stay in cache.
struct ContactScratch {
  static constexpr size_t kBlock = 512;
  //! A force (and torque) on a grain outside the thread's range, added after the barrier.
  struct Far {
    uint32_t j;
    double f[3], t[3];
  };
  struct Thread {
    std::vector<uint32_t> pair, i, j;  // touching pairs of the block, compacted
    std::vector<double> a;             // per touching pair: geometry, velocities, results
    std::vector<Far> far;
    ContactTally tally;
  };
  std::vector<Thread> threads;
  std::vector<size_t> range;  // thread t owns grains range[t] .. range[t+1]
};

//! f and torque := contact forces at the current x, v, omega and cell. update_history =
//! false is LAMMPS's setup evaluation (shearupdate = 0). tally may be null. Threads
//! (OpenMP) own contiguous ranges of grains; for one thread count the sums are
//! always taken in the same order, so results are reproducible.
void compute_forces(const ContactModel& m, System& s, PairList& pairs, ContactScratch& scratch,
                    bool update_history, ContactTally* tally);
//! The same with a scratch of its own (tests).
void compute_forces(const ContactModel& m, System& s, PairList& pairs, bool update_history, ContactTally* tally);

}  // namespace grantraj::gen
