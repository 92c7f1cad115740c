// The flow regime of a run (docs/physics.md l): the dimensionless groups that say whether
// the paper's scalings D ~ rate d^2 and T ~ (rate d)^2 (collisional flow of hard grains)
// may be assumed, and the warnings where they may not.
#pragma once
#include <cmath>
#include <string>

namespace grantraj::regime {

//! da Cruz et al. (2005): below I = 1e-3 the flow is quasi-static.
constexpr double kQuasiStatic = 1e-3;
//! Chialvo, Sun & Sundaresan (2012): the stresses depend on k_n once p d/k_n exceeds about 1e-3.
constexpr double kSoft = 1e-3;

//! Frame means (the largest overlap: the largest over frames); NaN where unknown.
struct Regime {
  double inertial_number = std::nan("");
  double stiffness_number = std::nan("");
  double scaled_pressure = std::nan("");
  double mean_overlap = std::nan("");
  double max_overlap = std::nan("");
  bool known() const { return std::isfinite(inertial_number); }
};

//! Warns (grantraj::warn) when the run is quasi-static or its grains soft; `what` names
//! the numbers at stake ("D/(rate d^2) and T/(rate d)^2").
void check(const Regime& r, const std::string& what);
//! "inertial number I 0.145, stiffness p d/kn 0.00238, ...", one line.
std::string describe(const Regime& r);

}  // namespace grantraj::regime
