#include "grantraj/unshear.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "grantraj/error.hpp"
#include "grantraj/input_checks.hpp"

namespace grantraj {

Unshear::Unshear(const ParticleProperties& props, int flow, int grad, double z0, Quadrature q, bool remove_drift)
    : flow_(flow), grad_(grad), z0_(z0), quad_(q), remove_drift_(remove_drift), mass_(props.mass) {
  for (double m : mass_) total_mass_ += m;
  const size_t n = props.size();
  x0_.resize(3 * n);
  z_prev_.resize(n);
  vz_prev_.resize(n);
  integral_.assign(n, 0.0);
  step_prev_.assign(3 * n, 0.0);
}

// A non-affine step of more than half the cell between frames is a wrong unwrapping
// (wrapped positions with image flags that do not follow them), not motion.
void Unshear::check_step(const Box& box, size_t i, int d, double v) {
  const double step = v - step_prev_[3 * i + static_cast<size_t>(d)];
  const double width = cell_width(box, d);
  if (frames_ > 0 && std::abs(step) > 0.5 * width) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.4g along %c, more than half the cell (%.4g)", std::abs(step), "xyz"[d], width);
    throw DataError("grain " + std::to_string(i) + " moved " + buf + " between frames " + std::to_string(frames_ - 1) +
                        " and " + std::to_string(frames_) +
                        " (non-affinely): the image flags do not unwrap the positions (each frame's own flags, or "
                        "none with unwrapped positions)",
                    "frame " + std::to_string(frames_));
  }
  step_prev_[3 * i + static_cast<size_t>(d)] = v;
}

void Unshear::add(const Frame& f, double strain, std::vector<double>& u) {
  const size_t n = mass_.size();
  if (f.position.size() != 3 * n) throw std::invalid_argument("Unshear::add: wrong number of particles");
  if (quad_ == Quadrature::hermite && f.velocity.size() != 3 * n)
    throw std::invalid_argument("Unshear: Hermite quadrature needs velocities");
  u.resize(3 * n);
  const double ds = strain - strain_prev_, dt = f.time - time_prev_;
  double com[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xu = f.box.unwrap({f.position[3 * i], f.position[3 * i + 1], f.position[3 * i + 2]},
                                            {f.image[3 * i], f.image[3 * i + 1], f.image[3 * i + 2]});
    const double z = xu[grad_];
    const double vz = f.velocity.empty() ? 0.0 : f.velocity[3 * i + static_cast<size_t>(grad_)];
    if (frames_ == 0) {
      for (int d = 0; d < 3; ++d) x0_[3 * i + d] = xu[d];
    } else {
      double step = ds * (0.5 * (z_prev_[i] + z) - z0_);
      if (quad_ == Quadrature::hermite) step += ds * dt * (vz_prev_[i] - vz) / 12.0;
      integral_[i] += step;
    }
    z_prev_[i] = z;
    vz_prev_[i] = vz;
    for (int d = 0; d < 3; ++d) {
      double v = xu[d] - x0_[3 * i + d];
      if (d == flow_) v -= integral_[i];
      check_step(f.box, i, d, v);
      u[3 * i + d] = v;
      com[d] += mass_[i] * v;
    }
  }
  for (int d = 0; d < 3; ++d) {
    com[d] = (remove_drift_ && total_mass_ > 0) ? com[d] / total_mass_ : 0.0;
    drift_.push_back(com[d]);
  }
  if (remove_drift_)
    for (size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) u[3 * i + d] -= com[d];
  strain_prev_ = strain;
  time_prev_ = f.time;
  ++frames_;
}

}  // namespace grantraj
