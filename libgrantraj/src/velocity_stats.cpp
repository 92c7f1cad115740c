#include "grantraj/velocity_stats.hpp"

#include <algorithm>
#include <boost/accumulators/accumulators.hpp>
#include <boost/accumulators/statistics/count.hpp>
#include <boost/accumulators/statistics/max.hpp>
#include <boost/accumulators/statistics/mean.hpp>
#include <boost/accumulators/statistics/min.hpp>
#include <boost/accumulators/statistics/moment.hpp>
#include <boost/accumulators/statistics/stats.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj {
namespace {

namespace ba = boost::accumulators;
using FrameAccumulator =
    ba::accumulator_set<double, ba::stats<ba::tag::count, ba::tag::mean, ba::tag::moment<2>, ba::tag::moment<3>,
                                          ba::tag::moment<4>, ba::tag::min, ba::tag::max>>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kAxis[3] = {"x", "y", "z"};

// Count-weighted pool of frames [a, b).
VelocityMoments::Sums pool(const std::vector<VelocityMoments::Sums>& frames, size_t a, size_t b) {
  VelocityMoments::Sums p;
  p.min.fill(std::numeric_limits<double>::infinity());
  p.max.fill(-std::numeric_limits<double>::infinity());
  for (size_t f = a; f < b; ++f) p.count += frames[f].count;
  if (p.count == 0) return p;
  for (size_t f = a; f < b; ++f) {
    const auto& s = frames[f];
    if (s.count == 0) continue;
    const double w = s.count / p.count;
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 4; ++k) p.raw[c][k] += w * s.raw[c][k];
      p.min[c] = std::min(p.min[c], s.min[c]);
      p.max[c] = std::max(p.max[c], s.max[c]);
    }
  }
  return p;
}

struct Component {
  double n = 0, mean = kNaN, m2 = kNaN, m4 = kNaN;
  bool constant = false;  // every sample equal: zero variance, decided exactly
};

Component central(const VelocityMoments::Sums& p, int c, double reference) {
  Component r;
  r.n = p.count;
  if (p.count == 0) return r;
  const auto& m = p.raw[c];
  const double mu = m[0];  // mean - reference
  r.mean = reference + mu;
  r.constant = p.max[c] == p.min[c];
  if (r.constant) {
    r.m2 = r.m4 = 0;
    return r;
  }
  r.m2 = std::max(0.0, m[1] - mu * mu);
  r.m4 = m[3] - 4 * mu * m[2] + 6 * mu * mu * m[1] - 3 * mu * mu * mu * mu;
  return r;
}

double variance(const Component& x) { return x.n >= 2 ? x.m2 * x.n / (x.n - 1) : kNaN; }

double excess_kurtosis(const Component& x) {
  if (x.n < 4 || !(x.m2 > 0)) return kNaN;
  const double n = x.n;
  const double g2 = x.m4 / (x.m2 * x.m2) - 3;
  // The factored form of G2 avoids the cancellation of (n^2-1) b2 against 3 (n-1)^2.
  return (n - 1) / ((n - 2) * (n - 3)) * ((n + 1) * g2 + 6);
}

// s / sqrt(B), s the sample standard deviation (ddof 1); NaN if any value is.
double block_error(const std::vector<double>& v) {
  const double b = static_cast<double>(v.size());
  double mean = 0;
  for (double x : v) mean += x;
  mean /= b;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (b - 1)) / std::sqrt(b);
}

std::string list(const std::array<bool, 3>& which) {
  std::string s;
  for (int c = 0; c < 3; ++c)
    if (which[c]) s += std::string(s.empty() ? "" : ", ") + "dv_" + kAxis[c];
  return s;
}
bool any(const std::array<bool, 3>& a) { return a[0] || a[1] || a[2]; }
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// Index of the bin [edges[j], edges[j+1]) holding a (the last bin also holds the top
// edge), starting from an estimate j; edges.size()-1 if a is outside or NaN. Checking
// against the stored edges keeps the counts consistent with the edges written out.
size_t locate(const std::vector<double>& e, double a, size_t j) {
  const size_t k = e.size() - 1;
  if (!(a >= e.front() && a <= e.back())) return k;
  j = std::min(j, k - 1);
  while (j > 0 && a < e[j]) --j;
  while (j + 1 < k && a >= e[j + 1]) ++j;
  return j;
}

void normalise(Histogram& h) {
  const size_t k = h.size();
  h.density.assign(3 * k, kNaN);
  for (int c = 0; c < 3; ++c) {
    double n_in = 0;
    for (size_t j = 0; j < k; ++j) n_in += static_cast<double>(h.count[3 * j + c]);
    if (n_in == 0) continue;
    for (size_t j = 0; j < k; ++j) h.density[3 * j + c] = static_cast<double>(h.count[3 * j + c]) / (n_in * h.width(j));
  }
}

}  // namespace

std::array<double, 3> VelocityMomentsResult::sigma() const {
  return {std::sqrt(variance[0]), std::sqrt(variance[1]), std::sqrt(variance[2])};
}

VelocityMoments::VelocityMoments(size_t blocks) : blocks_(blocks) {
  if (blocks < 2) throw std::invalid_argument("VelocityMoments: at least 2 blocks are needed for an error");
}

void VelocityMoments::add(const double* dv, size_t n) {
  if (!have_reference_ && n > 0) {
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (size_t i = 0; i < n; ++i) s += dv[3 * i + c];
      reference_[c] = s / static_cast<double>(n);
    }
    have_reference_ = true;
  }
  Sums s;
  s.count = static_cast<double>(n);
  for (int c = 0; c < 3; ++c) {
    FrameAccumulator acc;
    for (size_t i = 0; i < n; ++i) acc(dv[3 * i + c] - reference_[c]);
    if (n == 0) continue;
    s.raw[c] = {ba::mean(acc), ba::moment<2>(acc), ba::moment<3>(acc), ba::moment<4>(acc)};
    s.min[c] = ba::min(acc);
    s.max[c] = ba::max(acc);
  }
  frames_.push_back(s);
}

VelocityMomentsResult VelocityMoments::result() const {
  VelocityMomentsResult r;
  const size_t nf = frames_.size();
  r.frames = nf;
  r.blocks = blocks_;
  const Sums all = pool(frames_, 0, nf);
  r.n_samples = static_cast<uint64_t>(all.count);
  std::array<bool, 3> few_var{}, few_kurt{}, flat{};
  for (int c = 0; c < 3; ++c) {
    const Component x = central(all, c, reference_[c]);
    r.mean[c] = x.mean;
    r.variance[c] = variance(x);
    r.excess_kurtosis[c] = excess_kurtosis(x);
    few_var[c] = x.n < 2;
    few_kurt[c] = x.n < 4;
    flat[c] = x.n >= 4 && !(x.m2 > 0);
  }
  r.temperature = (r.variance[0] + r.variance[1] + r.variance[2]) / 3;
  const std::string n_str = std::to_string(r.n_samples);
  if (any(few_var)) warn("variance of " + list(few_var) + " undefined (NaN): " + n_str + " sample(s), needs at least 2");
  if (any(few_kurt))
    warn("excess kurtosis of " + list(few_kurt) + " undefined (NaN): " + n_str + " sample(s), needs at least 4");
  if (any(flat)) warn("excess kurtosis of " + list(flat) + " undefined (NaN): zero variance");

  r.variance_error.fill(kNaN);
  r.excess_kurtosis_error.fill(kNaN);
  r.temperature_error = kNaN;
  if (nf < blocks_) {
    warn("error bars undefined (NaN): " + std::to_string(nf) + " frame(s) for " + std::to_string(blocks_) +
         " blocks; errors need at least one frame per block");
    return r;
  }
  std::array<std::vector<double>, 3> var_b, kurt_b;
  std::vector<double> t_b;
  for (size_t b = 0; b < blocks_; ++b) {
    const Sums p = pool(frames_, b * nf / blocks_, (b + 1) * nf / blocks_);
    double t = 0;
    for (int c = 0; c < 3; ++c) {
      const Component x = central(p, c, reference_[c]);
      var_b[c].push_back(variance(x));
      kurt_b[c].push_back(excess_kurtosis(x));
      t += var_b[c].back() / 3;
    }
    t_b.push_back(t);
  }
  std::array<bool, 3> lost{};
  for (int c = 0; c < 3; ++c) {
    r.variance_error[c] = block_error(var_b[c]);
    r.excess_kurtosis_error[c] = block_error(kurt_b[c]);
    lost[c] = std::isfinite(r.excess_kurtosis[c]) && !std::isfinite(r.excess_kurtosis_error[c]);
  }
  r.temperature_error = block_error(t_b);
  r.variance_blocks = var_b;
  r.excess_kurtosis_blocks = kurt_b;
  r.temperature_blocks = t_b;
  if (any(lost))
    warn("excess kurtosis error of " + list(lost) +
         " undefined (NaN): a block has fewer than 4 samples or zero variance");
  return r;
}

VelocityDistribution::VelocityDistribution(const std::array<double, 3>& mean, const std::array<double, 3>& sigma,
                                           const DistributionOptions& opt)
    : mean_(mean), sigma_(sigma), threshold_(opt.tail_threshold) {
  if (opt.bins < 2) throw std::invalid_argument("VelocityDistribution: at least 2 bins");
  if (!(opt.range > 0) || !std::isfinite(opt.range)) throw std::invalid_argument("VelocityDistribution: range must be > 0");
  if (!(opt.tail_threshold >= 0)) throw std::invalid_argument("VelocityDistribution: tail threshold must be >= 0");
  for (int c = 0; c < 3; ++c) valid_[c] = std::isfinite(sigma[c]) && sigma[c] > 0 && std::isfinite(mean[c]);

  const size_t k = opt.bins;
  const double r = opt.range;
  const double kd = static_cast<double>(k);
  // edge j = r (2j - k)/k: exactly antisymmetric, and an odd k puts a bin centre at 0.
  for (size_t j = 0; j <= k; ++j) linear_.edges.push_back(r * (2 * static_cast<double>(j) - kd) / kd);
  for (size_t j = 0; j < k; ++j) linear_.center.push_back(r * (2 * static_cast<double>(j) + 1 - kd) / kd);

  per_side_ = std::max<size_t>(1, k / 2);
  const double inner = r / 100;
  log_ratio_ = std::log(r / inner) / static_cast<double>(per_side_);
  std::vector<double> side(per_side_ + 1);
  for (size_t j = 0; j <= per_side_; ++j) side[j] = inner * std::exp(log_ratio_ * static_cast<double>(j));
  side.back() = r;
  for (size_t j = per_side_ + 1; j-- > 0;) log_.edges.push_back(-side[j]);
  for (size_t j = 0; j <= per_side_; ++j) log_.edges.push_back(side[j]);
  for (size_t j = per_side_; j-- > 0;) log_.center.push_back(-std::sqrt(side[j] * side[j + 1]));
  log_.center.push_back(0.0);
  for (size_t j = 0; j < per_side_; ++j) log_.center.push_back(std::sqrt(side[j] * side[j + 1]));
  for (Histogram* h : {&linear_, &log_}) h->count.assign(3 * h->size(), 0);
}

void VelocityDistribution::add(const double* dv, size_t n) {
  const size_t kl = linear_.size(), kg = log_.size();
  const double r = linear_.edges.back();
  const double lin_scale = static_cast<double>(kl) / (2 * r);
  const double inner = log_.edges[per_side_ + 1];
  // The tail sum per frame, then over frames: ranks holding shares of the frames
  // combine their frames' sums in the serial order (gather).
  std::array<double, 3> tail{};
  for (int c = 0; c < 3; ++c) {
    if (!valid_[c]) continue;
    const double inv = 1 / sigma_[c];
    for (size_t i = 0; i < n; ++i) {
      const double a = (dv[3 * i + c] - mean_[c]) * inv;
      const double mag = std::abs(a);
      if (mag <= r) {
        const size_t j = locate(linear_.edges, a, static_cast<size_t>((a + r) * lin_scale));
        if (j < kl) ++linear_.count[3 * j + c];
        size_t g = per_side_;  // the middle bin
        if (mag >= inner) {
          const auto s = static_cast<size_t>(std::min(std::log(mag / inner) / log_ratio_, static_cast<double>(per_side_ - 1)));
          g = a > 0 ? per_side_ + 1 + s : per_side_ - 1 - s;
        }
        g = locate(log_.edges, a, g);
        if (g < kg) ++log_.count[3 * g + c];
      } else {
        ++linear_.outside[c];
        ++log_.outside[c];
      }
      if (mag > threshold_) {
        tail[c] += mag - threshold_;
        ++n_tail_[c];
      }
    }
    tail_sum_[c] += tail[c];
  }
  frame_tail_.push_back(tail);
}

VelocityDistributionResult VelocityDistribution::result() const {
  VelocityDistributionResult out;
  out.linear = linear_;
  out.log = log_;
  normalise(out.linear);
  normalise(out.log);
  out.n_tail = n_tail_;
  std::array<bool, 3> bad_sigma{}, no_tail{};
  for (int c = 0; c < 3; ++c) {
    out.tail_slope[c] = out.tail_slope_error[c] = kNaN;
    if (!valid_[c]) {
      bad_sigma[c] = true;
      continue;
    }
    if (n_tail_[c] == 0 || !(tail_sum_[c] > 0)) {
      no_tail[c] = true;
      continue;
    }
    const double nt = static_cast<double>(n_tail_[c]);
    out.tail_slope[c] = nt / tail_sum_[c];
    out.tail_slope_error[c] = out.tail_slope[c] / std::sqrt(nt);
  }
  if (any(bad_sigma)) warn("PDF and tail slope of " + list(bad_sigma) + " undefined (NaN): sigma is zero or undefined");
  if (any(no_tail))
    warn("tail slope of " + list(no_tail) + " undefined (NaN): no samples beyond the threshold " +
         num(threshold_) + " sigma");
  return out;
}

std::array<double, 3> variance_over_shear_scale(const std::array<double, 3>& variance, double rate, double diameter) {
  const double s = rate * diameter;
  if (!std::isfinite(s) || s == 0) {
    warn("variance / (shear rate d)^2 undefined (NaN): shear rate " + num(rate) + ", mean diameter " + num(diameter));
    return {kNaN, kNaN, kNaN};
  }
  return {variance[0] / (s * s), variance[1] / (s * s), variance[2] / (s * s)};
}

}  // namespace grantraj
