// The box strain history from the cell: the tilt unwrapped across box flips (a flip
// moves the tilt by one period, the flow edge L_flow, so the strain by L_flow/L_gradient),
// and the shear rate of each frame from it. import-lammps and the Python module's
// Trajectory.from_arrays both build their ShearHistory here.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "grantraj/box.hpp"
#include "grantraj/trajectory.hpp"

namespace grantraj {

//! Unwraps one tilt across flips (a tilt jumps by -+period when LAMMPS flips the box).
//! With a predicted increment (rate x L_gradient x interval) the flips are counted from
//! the prediction, so frames may be many flips apart; else the tilt's change between
//! frames must be under half a period.
struct TiltTrack {
  std::vector<double> cumulative;  //!< tilt + flips x period (length)
  std::vector<int64_t> flips;
  void add(double tilt, double period, std::optional<double> predicted_increment);
};

//! Least-squares slope of y against x; NaN for fewer than 2 points or constant x.
double least_squares_slope(const std::vector<double>& x, const std::vector<double>& y);

//! Each frame's rate from the strain's differences: (s_k - s_{k-1})/(t_k - t_{k-1}),
//! frame 0 taking frame 1's; empty for fewer than 2 frames.
std::vector<double> frame_rates(const std::vector<double>& times, const std::vector<double>& strain);

//! The shear history of restricted cells sheared along `flow` with gradient `gradient`:
//! the tilt edges(gradient, flow) unwrapped (period edges(flow, flow)), strain = it over
//! edges(gradient, gradient), the rates of frame_rates and the nominal one: `rate` if
//! given (it also predicts the flips), else the least-squares slope of strain on time.
//! `times` may be empty (no rates: rate and nominal_rate left NaN / empty).
ShearHistory strain_history(const std::vector<Box>& boxes, const std::vector<double>& times,
                            std::optional<double> rate, int flow = 0, int gradient = 2);

}  // namespace grantraj
