// Removing the mean shear flow from trajectories (docs/physics.md c). Streams frame by
// frame with O(N) state:
//   u(t) = x_u(t) - x_u(0) - e_flow * integral_0^t rate (z_u - z0) dt'
// where the integral is accumulated per frame interval from the box strain history
// (rate dt = d strain), so a varying rate is handled; then the centre-of-mass drift
// is removed. Its increments equal the integral of delta v_x dt, so u is stationary
// and one series per particle (the FFT MSD applies directly).
#pragma once
#include <vector>

#include "grantraj/trajectory.hpp"

namespace grantraj {

enum class Quadrature {
  trapezoid,  //!< d strain * ((z_a + z_b)/2 - z0): bias rate^2 Delta^2 D_zz / 12 on D_xx
  hermite     //!< + d strain * Delta (vz_a - vz_b)/12: exact for cubic z(t); needs velocities
};

class Unshear {
 public:
  //! `z0` is the gradient coordinate where the imposed stream vanishes (LAMMPS: zlo).
  Unshear(const ParticleProperties& props, int flow_axis, int gradient_axis, double z0, Quadrature q,
          bool remove_drift = true);
  //! Adds the next frame (strain = cumulative box strain, time in the time unit) and
  //! writes its non-affine displacement u [N][3]. DataError where a grain's non-affine
  //! step since the previous frame exceeds half the cell's width (wrong image flags).
  void add(const Frame& frame, double strain, std::vector<double>& u);
  const std::vector<double>& drift() const { return drift_; }  //!< removed COM drift [T][3]

 private:
  void check_step(const Box& box, size_t i, int d, double v);
  int flow_, grad_;
  double z0_;
  Quadrature quad_;
  bool remove_drift_;
  std::vector<double> mass_;
  double total_mass_ = 0;
  std::vector<double> x0_, z_prev_, vz_prev_, integral_, step_prev_;
  double strain_prev_ = 0, time_prev_ = 0;
  size_t frames_ = 0;
  std::vector<double> drift_;
};

}  // namespace grantraj
