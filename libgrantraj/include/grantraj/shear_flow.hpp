// The mean simple-shear flow v = rate (z - z0) x (flow axis x, gradient axis z in
// general `flow`, `gradient`) and the fluctuations about it, frame by frame.
#pragma once
#include <vector>

#include "grantraj/trajectory.hpp"

namespace grantraj {

struct FluctuationFrame {
  std::vector<double> velocity;  //!< delta v [N][3] (velocity unit)
  double z0 = 0;                 //!< gradient coordinate where the mean flow vanishes (length)
  double profile_slope = 0;      //!< least-squares d<v_flow>/d z_gradient of this frame (1/time)
  double flow_rms = 0;           //!< rms of dv along the flow (velocity)
};

//! The guard on the measured profile (a warning through grantraj::warn): the frames' mean
//! slope/rate off 1 by more than 20 %; or, where the rate is 0 in every frame (no tilt,
//! a wall-driven flow), a mean flow across the gradient, |<slope>| L, larger than the
//! frames' mean rms dv along the flow (`flow_rms`; the check is skipped when it is empty).
//! Returns the mean of slope/rate over the frames (not finite at rate 0).
double check_profile_slope(const std::vector<double>& slopes, const std::vector<double>& rates,
                           const std::vector<double>& flow_rms, double gradient_length);

//! delta v = v - rate (z - z0) e_flow, with z0 chosen so that the frame's mean delta v
//! along the flow vanishes: z0 = <z> - <v_flow>/rate (z as recorded, which keeps delta v
//! unchanged by LAMMPS's remap v). With rate == 0, z0 = <z> and delta v = v - <v>.
//! Mass-weighting is not used: every grain counts once (as in the paper).
FluctuationFrame fluctuation_velocity(const Frame& frame, double rate, int flow_axis = 0, int gradient_axis = 2);

//! The measured mean field instead of the imposed one: subtracts from dv ([N][3], the
//! imposed profile already removed) its own mean in each of `slabs` equal slabs of the
//! cell along the gradient axis (positions taken modulo the cell), component by component.
//! What remains is the fluctuation about this frame's measured profile, a piecewise
//! correction to the linear one; an empty slab is left alone.
void remove_slab_means(const Frame& frame, size_t slabs, std::vector<double>& dv, int gradient_axis = 2);

}  // namespace grantraj
