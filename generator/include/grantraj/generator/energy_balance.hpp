// The energy balance of the sheared box, accumulated over every step (record.energy_balance;
// docs/physics.md, the energy balance): the shear work W done through the streaming images
// against the dissipations D of the contact law and the change of E = KE_fluct + E_rot +
// E_elastic, so that E(t) - E(0) = W - D up to the time discretisation and round-off.
// Each force evaluation's terms come in an in-half and an out-half (EnergyTerms): the
// trapezoid rule that velocity Verlet is, step by step.
#pragma once
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct EnergyBalance {
  // Through the last evaluation (its in-halves and instantaneous terms), since step 0:
  double work = 0;          //!< W = -gdot V sum dt (P_virial,zx + P_kinetic,xz), trapezoid
  double damping = 0;       //!< normal damping, m_eff gamma_n v_n^2
  double sliding = 0;       //!< Coulomb cap
  double projection = 0;    //!< the contact normal's turn: the history's projection and F_t's work across it
  double contact_ends = 0;  //!< the steps in which contacts open and separate
  // The last evaluation's out-halves, added when the next step closes (a setup replaces them).
  double work_out = 0, damping_out = 0, turn_out = 0, ends_out = 0;
  double energy = 0;        //!< E at the last evaluation (settled velocities)
  double energy0 = 0;       //!< E at step 0
  double verlet = 0;        //!< dt^2/8 sum (|F|^2/m + |T|^2/I): E - verlet is what Verlet balances
  double verlet0 = 0;
  bool started = false;

  double dissipation() const { return damping + sliding + projection + contact_ends; }
  //! (E - E(0) - (W - D)) / W (NaN before any work).
  double residual() const;
  //! Adds the evaluation just made (its tally with ContactTally::energy filled, the
  //! out-halves included; the velocities settled): a step, or a segment's setup.
  void add(const System& s, const ContactModel& m, const ContactTally& t, bool setup);
};

}  // namespace grantraj::gen
