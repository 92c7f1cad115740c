#include "grantraj/shear_flow.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "grantraj/error.hpp"

namespace grantraj {

FluctuationFrame fluctuation_velocity(const Frame& f, double rate, int flow, int grad) {
  const size_t n = f.position.size() / 3;
  if (f.velocity.size() != 3 * n) throw std::invalid_argument("fluctuation_velocity: the frame has no velocities");
  FluctuationFrame out;
  out.velocity.resize(3 * n);
  if (n == 0) return out;
  double mz = 0, mv = 0;
  for (size_t i = 0; i < n; ++i) {
    mz += f.position[3 * i + grad];
    mv += f.velocity[3 * i + flow];
  }
  mz /= static_cast<double>(n);
  mv /= static_cast<double>(n);
  double szz = 0, szv = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dz = f.position[3 * i + grad] - mz;
    szz += dz * dz;
    szv += dz * (f.velocity[3 * i + flow] - mv);
  }
  out.profile_slope = szz > 0 ? szv / szz : 0.0;
  out.z0 = rate != 0 ? mz - mv / rate : mz;
  double mean[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      double v = f.velocity[3 * i + d];
      if (d == flow) v -= rate * (f.position[3 * i + grad] - out.z0);
      out.velocity[3 * i + d] = v;
      mean[d] += v;
    }
  // Remove the residual mean (zero along the flow by construction when rate != 0).
  for (int d = 0; d < 3; ++d) mean[d] /= static_cast<double>(n);
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) out.velocity[3 * i + d] -= mean[d];
    ss += out.velocity[3 * i + flow] * out.velocity[3 * i + flow];
  }
  out.flow_rms = std::sqrt(ss / static_cast<double>(n));
  return out;
}

double check_profile_slope(const std::vector<double>& slopes, const std::vector<double>& rates,
                           const std::vector<double>& flow_rms, double length) {
  const size_t t = slopes.size();
  if (rates.size() != t) throw std::invalid_argument("check_profile_slope: slopes and rates differ in length");
  double mean_ratio = 0, slope = 0, rms = 0;
  bool tilted = false;
  for (size_t k = 0; k < t; ++k) {
    mean_ratio += slopes[k] / rates[k];
    slope += slopes[k] / static_cast<double>(t);
    tilted = tilted || rates[k] != 0;
  }
  mean_ratio /= static_cast<double>(t);
  for (double r : flow_rms) rms += r / static_cast<double>(flow_rms.size());
  if (std::isfinite(mean_ratio) && std::abs(mean_ratio - 1) > 0.2)
    warn("the measured velocity profile slope is " + std::to_string(mean_ratio) +
         " x the imposed shear rate: the flow is not simple shear (banding?) or the rate is wrong");
  else if (!tilted && !flow_rms.empty() && std::abs(slope) * length > rms)
    warn("the measured velocity profile has slope " + std::to_string(slope) +
         " (a mean flow across the gradient larger than the fluctuations) and the box imposes none "
         "(no tilt, rate 0): a wall-driven flow? remove the measured profile (unshear --mean-flow profile)");
  return mean_ratio;
}

void remove_slab_means(const Frame& f, size_t slabs, std::vector<double>& dv, int grad) {
  const size_t n = f.position.size() / 3;
  if (slabs == 0) throw std::invalid_argument("remove_slab_means: no slabs");
  if (dv.size() != 3 * n) throw std::invalid_argument("remove_slab_means: dv is not [N][3]");
  // The gradient coordinate depends on the last fractional coordinate only (edges are
  // lower triangular: row 2 is (xz, yz, lz)).
  const double lo = f.box.origin[grad], len = f.box.edges(grad, grad);
  std::vector<size_t> slab(n);
  std::vector<double> sum(3 * slabs, 0.0), count(slabs, 0.0);
  for (size_t i = 0; i < n; ++i) {
    double s = (f.position[3 * i + grad] - lo) / len;
    s -= std::floor(s);
    slab[i] = std::min(slabs - 1, static_cast<size_t>(s * static_cast<double>(slabs)));
    count[slab[i]] += 1;
    for (int d = 0; d < 3; ++d) sum[3 * slab[i] + d] += dv[3 * i + d];
  }
  for (size_t b = 0; b < slabs; ++b)
    for (int d = 0; d < 3; ++d) sum[3 * b + d] = count[b] > 0 ? sum[3 * b + d] / count[b] : 0.0;
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) dv[3 * i + d] -= sum[3 * slab[i] + d];
}

}  // namespace grantraj
