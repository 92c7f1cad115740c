// The measured mean velocity profile U(z) of a flow that no box deformation imposes
// (walls moved, a chute, any box without tilt), averaged over the whole run, and the
// displacements and velocities with it removed along each grain's path
// (docs/physics.md c.4):
//   u(t)  = x_u(t) - x_u(0) - integral_0^t U(z(t')) dt'   (trapezoid over frame intervals)
//           minus the centre-of-mass drift
// z is the coordinate in the cell; in a sheared periodic box a grain iz images up moves
// with its image's velocity iz d(tilt)/dt too, added from the cumulative tilt (so that on
// an exactly linear profile this is the imposed-profile quadrature of unshear.hpp).
//   dv(t) = v(t) - U(z(t))
// U is time-averaged, not per frame: a frame's own slab means hold the collective
// fluctuations of that frame, which are part of the motion being measured, and a few
// grains per slab; the steady mean flow is the run's average.
#pragma once
#include <array>
#include <vector>

#include "grantraj/trajectory.hpp"

namespace grantraj {

class MeanProfile {
 public:
  //! `bins` equal bins of [lo, hi) along `gradient_axis` (positions outside go to the end bins).
  MeanProfile(double lo, double hi, size_t bins, int gradient_axis = 2);
  void add(const Frame& frame);  //!< accumulates the frame's velocities (needs velocities)
  //! U at gradient coordinate z: linear between the centres of bins that hold grains,
  //! continued linearly beyond the outermost two (the half bin at a face of a sheared
  //! periodic cell, where U jumps by the shear across the cell); zero when no bin holds any.
  std::array<double, 3> at(double z) const;
  //! Count-weighted least-squares slope d U_flow / dz over the filled bins whose centres
  //! lie in [lo, hi] (1/time); NaN with fewer than two.
  double slope(int flow_axis, double lo, double hi) const;
  //! The span of the filled bins' centres less `margin` at each end (the whole span if
  //! that leaves nothing): the bulk, away from walls and their slip layers.
  std::array<double, 2> core(double margin) const;
  size_t bins() const { return count_.size(); }
  std::vector<double> centres() const;
  std::vector<double> mean() const;  //!< [bins][3]; NaN in an empty bin
  const std::vector<double>& count() const { return count_; }
  int gradient_axis() const { return grad_; }
  //! The count-weighted standard deviation of U_d over the filled bins, per component d:
  //! how much of the mean flow varies across the gradient.
  std::array<double, 3> spread() const;
  //! The flow: the component other than the gradient with the largest spread (the lower
  //! axis on a tie, x where nothing flows).
  int flow_axis() const;

 private:
  size_t bin_of(double z) const;
  double lo_, width_;
  int grad_;
  std::vector<double> sum_, count_;
  std::vector<size_t> filled_;  //!< bins with grains, ascending (rebuilt after add)
};

//! Streams u(t) and dv(t) frame by frame against a finished profile.
class ProfileUnshear {
 public:
  ProfileUnshear(const ParticleProperties& props, const MeanProfile& profile, int flow_axis,
                 bool remove_drift = true);
  //! Writes the frame's u [N][3]; and dv [N][3] when `dv` is given (needs velocities).
  //! `offset`: the cumulative tilt along the flow (ShearHistory::offset; 0 without tilt).
  void add(const Frame& frame, double offset, std::vector<double>& u, std::vector<double>* dv);
  const std::vector<double>& drift() const { return drift_; }  //!< removed COM drift [T][3]

 private:
  const MeanProfile& profile_;
  int flow_;
  bool remove_drift_;
  std::vector<double> mass_;
  double total_mass_ = 0;
  std::vector<double> x0_, u_prev_, advected_;
  std::vector<int32_t> image_prev_;
  double time_prev_ = 0, offset_prev_ = 0;
  size_t frames_ = 0;
  std::vector<double> drift_;
};

}  // namespace grantraj
