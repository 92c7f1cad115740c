#include "grantraj/mean_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace grantraj {

MeanProfile::MeanProfile(double lo, double hi, size_t bins, int grad)
    : lo_(lo), width_((hi - lo) / static_cast<double>(bins)), grad_(grad), sum_(3 * bins, 0.0), count_(bins, 0.0) {
  if (bins == 0 || !(hi > lo)) throw std::invalid_argument("MeanProfile: need bins >= 1 and hi > lo");
}

size_t MeanProfile::bin_of(double z) const {
  const double s = std::floor((z - lo_) / width_);
  if (!(s > 0)) return 0;
  return std::min(count_.size() - 1, static_cast<size_t>(s));
}

void MeanProfile::add(const Frame& f) {
  const size_t n = f.position.size() / 3;
  if (f.velocity.size() != 3 * n) throw std::invalid_argument("MeanProfile::add: the frame has no velocities");
  for (size_t i = 0; i < n; ++i) {
    const size_t b = bin_of(f.position[3 * i + static_cast<size_t>(grad_)]);
    count_[b] += 1;
    for (size_t d = 0; d < 3; ++d) sum_[3 * b + d] += f.velocity[3 * i + d];
  }
  filled_.clear();
  for (size_t b = 0; b < count_.size(); ++b)
    if (count_[b] > 0) filled_.push_back(b);
}

std::vector<double> MeanProfile::centres() const {
  std::vector<double> c(count_.size());
  for (size_t b = 0; b < c.size(); ++b) c[b] = lo_ + (static_cast<double>(b) + 0.5) * width_;
  return c;
}

std::vector<double> MeanProfile::mean() const {
  std::vector<double> m(sum_.size(), std::nan(""));
  for (size_t b = 0; b < count_.size(); ++b)
    if (count_[b] > 0)
      for (size_t d = 0; d < 3; ++d) m[3 * b + d] = sum_[3 * b + d] / count_[b];
  return m;
}

std::array<double, 3> MeanProfile::at(double z) const {
  std::array<double, 3> u{0, 0, 0};
  if (filled_.empty()) return u;
  const auto value = [&](size_t b, size_t d) { return sum_[3 * b + d] / count_[b]; };
  const double s = (z - lo_) / width_ - 0.5;  // in units of bins, centre of bin b at s = b
  // The first filled bin whose centre is at or above z.
  const auto hi = std::lower_bound(filled_.begin(), filled_.end(), s,
                                   [](size_t b, double x) { return static_cast<double>(b) < x; });
  if (filled_.size() == 1) {
    for (size_t d = 0; d < 3; ++d) u[d] = value(filled_[0], d);
    return u;
  }
  // Beyond the outer centres (half a bin at a face): the line through the two outer bins.
  const auto upper = hi == filled_.begin() ? hi + 1 : hi == filled_.end() ? hi - 1 : hi;
  const size_t b1 = *upper, b0 = *(upper - 1);
  const double w = (s - static_cast<double>(b0)) / static_cast<double>(b1 - b0);
  for (size_t d = 0; d < 3; ++d) u[d] = (1 - w) * value(b0, d) + w * value(b1, d);
  return u;
}

std::array<double, 3> MeanProfile::spread() const {
  std::array<double, 3> s{0, 0, 0};
  double n = 0;
  std::array<double, 3> mean{0, 0, 0};
  for (size_t b : filled_) {
    n += count_[b];
    for (size_t d = 0; d < 3; ++d) mean[d] += sum_[3 * b + d];
  }
  if (n == 0) return s;
  for (size_t d = 0; d < 3; ++d) mean[d] /= n;
  for (size_t b : filled_)
    for (size_t d = 0; d < 3; ++d) {
      const double dev = sum_[3 * b + d] / count_[b] - mean[d];
      s[d] += count_[b] * dev * dev / n;
    }
  for (double& v : s) v = std::sqrt(v);
  return s;
}

int MeanProfile::flow_axis() const {
  const std::array<double, 3> s = spread();
  int best = -1;
  for (int d = 0; d < 3; ++d)
    if (d != grad_ && (best < 0 || s[static_cast<size_t>(d)] > s[static_cast<size_t>(best)])) best = d;
  return best;
}

std::array<double, 2> MeanProfile::core(double margin) const {
  if (filled_.empty()) return {lo_, lo_ + width_ * static_cast<double>(count_.size())};
  const std::vector<double> c = centres();
  const double a = c[filled_.front()], b = c[filled_.back()];
  if (b - a > 2 * margin) return {a + margin, b - margin};
  return {a, b};
}

double MeanProfile::slope(int flow, double lo, double hi) const {
  const std::vector<double> c = centres();
  double n = 0, sz = 0, sv = 0;
  for (size_t b : filled_)
    if (c[b] >= lo && c[b] <= hi) {
      n += count_[b];
      sz += count_[b] * c[b];
      sv += sum_[3 * b + static_cast<size_t>(flow)];
    }
  size_t used = 0;
  double szz = 0, szv = 0;
  for (size_t b : filled_)
    if (c[b] >= lo && c[b] <= hi) {
      ++used;
      const double dz = c[b] - sz / n;
      szz += count_[b] * dz * dz;
      szv += dz * (sum_[3 * b + static_cast<size_t>(flow)] - count_[b] * sv / n);
    }
  return used >= 2 && szz > 0 ? szv / szz : std::nan("");
}

ProfileUnshear::ProfileUnshear(const ParticleProperties& props, const MeanProfile& profile, int flow,
                               bool remove_drift)
    : profile_(profile), flow_(flow), remove_drift_(remove_drift), mass_(props.mass) {
  for (double m : mass_) total_mass_ += m;
  x0_.resize(3 * props.size());
  u_prev_.resize(3 * props.size());
  advected_.assign(3 * props.size(), 0.0);
  image_prev_.assign(props.size(), 0);
}

void ProfileUnshear::add(const Frame& f, double offset, std::vector<double>& u, std::vector<double>* dv) {
  const size_t n = mass_.size();
  if (f.position.size() != 3 * n) throw std::invalid_argument("ProfileUnshear::add: wrong number of particles");
  if (dv && f.velocity.size() != 3 * n) throw std::invalid_argument("ProfileUnshear::add: no velocities");
  u.resize(3 * n);
  if (dv) dv->resize(3 * n);
  const double dt = f.time - time_prev_, doffset = offset - offset_prev_;
  const size_t g = static_cast<size_t>(profile_.gradient_axis()), fl = static_cast<size_t>(flow_);
  double com[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xu = f.box.unwrap({f.position[3 * i], f.position[3 * i + 1], f.position[3 * i + 2]},
                                            {f.image[3 * i], f.image[3 * i + 1], f.image[3 * i + 2]});
    const std::array<double, 3> U = profile_.at(f.position[3 * i + g]);
    const int32_t iz = f.image[3 * i + g];
    if (frames_ > 0) advected_[3 * i + fl] += 0.5 * static_cast<double>(image_prev_[i] + iz) * doffset;
    image_prev_[i] = iz;
    for (size_t d = 0; d < 3; ++d) {
      if (frames_ == 0)
        x0_[3 * i + d] = xu[static_cast<int>(d)];
      else
        advected_[3 * i + d] += 0.5 * (u_prev_[3 * i + d] + U[d]) * dt;
      u_prev_[3 * i + d] = U[d];
      const double v = xu[static_cast<int>(d)] - x0_[3 * i + d] - advected_[3 * i + d];
      u[3 * i + d] = v;
      com[d] += mass_[i] * v;
      if (dv) (*dv)[3 * i + d] = f.velocity[3 * i + d] - U[d];
    }
  }
  for (size_t d = 0; d < 3; ++d) {
    com[d] = (remove_drift_ && total_mass_ > 0) ? com[d] / total_mass_ : 0.0;
    drift_.push_back(com[d]);
  }
  if (remove_drift_)
    for (size_t i = 0; i < n; ++i)
      for (size_t d = 0; d < 3; ++d) u[3 * i + d] -= com[d];
  time_prev_ = f.time;
  offset_prev_ = offset;
  ++frames_;
}

}  // namespace grantraj
