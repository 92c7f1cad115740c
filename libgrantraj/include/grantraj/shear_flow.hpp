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
};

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
