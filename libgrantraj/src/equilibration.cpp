#include "grantraj/equilibration.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj {
namespace {

void check_series(const std::vector<double>& a) {
  if (a.size() < 2)
    throw DataError("a statistical inefficiency needs at least 2 values, the series has " + std::to_string(a.size()));
  for (size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i])) throw DataError("the series has a non-finite value", "index " + std::to_string(i));
}

//! Where the trailing run of values equal to the last one starts.
size_t constant_tail(const std::vector<double>& a) {
  size_t s = a.size() - 1;
  while (s > 0 && a[s - 1] == a.back()) --s;
  return s;
}

//! pymbar's lags: t = 1, 2, 3, ... or, fast, 1, 2, 4, 7, 11, ... each with its step as weight.
struct LagSequence {
  bool fast;
  std::vector<size_t> lag{1}, step{1};
  void extend() {
    lag.push_back(lag.back() + step.back());
    step.push_back(fast ? step.back() + 1 : 1);
  }
};

//! g of a[0, n) as pymbar's statisticalInefficiency computes it (two passes, the
//! lag products summed directly); nullopt where the variance is 0 (pymbar raises).
std::optional<double> direct_inefficiency(const double* a, size_t n, const InefficiencyOptions& opt) {
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += a[i];
  const double mu = sum / static_cast<double>(n);
  std::vector<double> d(n);
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    d[i] = a[i] - mu;
    ss += d[i] * d[i];
  }
  const double sigma2 = ss / static_cast<double>(n);
  if (sigma2 == 0) return std::nullopt;
  double g = 1;
  for (size_t t = 1, step = 1; t + 1 < n;) {
    double c = 0;
    for (size_t i = 0; i + t < n; ++i) c += d[i] * d[i + t];
    const double C = c / (static_cast<double>(n - t) * sigma2);
    if (C <= 0 && t > opt.mintime) break;
    g += 2.0 * C * (1.0 - static_cast<double>(t) / static_cast<double>(n)) * static_cast<double>(step);
    t += step;
    if (opt.fast) ++step;
  }
  return std::max(g, 1.0);
}

//! The lag sums of x[s:] for every origin s, the origin moving down one frame at a time:
//! S_t(s) = sum_{n >= s} x_n x_{n+t} gains one product per lag and frame, and the
//! autocovariance about the mean of x[s:] follows from S_t and suffix sums of x. x is the
//! series less a reference near its steady mean, which keeps the cancellation small.
class OriginSums {
 public:
  OriginSums(std::vector<double> x, bool fast) : x_(std::move(x)), lags_{fast}, suffix_(x_.size() + 1, 0.0) {
    for (size_t n = x_.size(); n-- > 0;) suffix_[n] = suffix_[n + 1] + x_[n];
  }
  //! Takes in frame s; called for s = T-1, T-2, ..., 0 in turn.
  void include(size_t s) {
    sum0_ += x_[s] * x_[s];
    for (size_t k = 0; k < sums_.size(); ++k) sums_[k] += x_[s] * x_[s + lags_.lag[k]];
  }
  //! g of x[s:] (s the last frame included); nullopt when rounding leaves no variance.
  std::optional<double> inefficiency(size_t s, size_t mintime) {
    const size_t T = x_.size(), N = T - s;
    const double n = static_cast<double>(N), mu = suffix_[s] / n;
    const double var = (sum0_ - mu * suffix_[s]) / n;
    if (!(var > 0)) return std::nullopt;
    double g = 1;
    for (size_t k = 0;; ++k) {
      if (k == lags_.lag.size()) lags_.extend();
      const size_t t = lags_.lag[k];
      if (t + 1 >= N) break;
      if (k == sums_.size()) sums_.push_back(first_sum(s, t));
      const double P = suffix_[s] - suffix_[T - t], Q = suffix_[s + t];
      const double cov = sums_[k] - mu * (P + Q) + mu * mu * static_cast<double>(N - t);
      const double C = cov / (static_cast<double>(N - t) * var);
      if (C <= 0 && t > mintime) break;
      g += 2.0 * C * (1.0 - static_cast<double>(t) / n) * static_cast<double>(lags_.step[k]);
    }
    return std::max(g, 1.0);
  }
  const std::vector<double>& x() const { return x_; }

 private:
  // A lag first needed at origin s: its sum from s on, then kept up by include().
  double first_sum(size_t s, size_t t) const {
    double c = 0;
    for (size_t i = s; i + t < x_.size(); ++i) c += x_[i] * x_[i + t];
    return c;
  }
  std::vector<double> x_;
  LagSequence lags_;
  std::vector<double> suffix_, sums_;
  double sum0_ = 0;
};

//! The reference subtracted before the running sums: the mean of the second half.
std::vector<double> centred(const std::vector<double>& a) {
  const size_t h = a.size() / 2;
  double ref = 0;
  for (size_t i = h; i < a.size(); ++i) ref += a[i];
  ref /= static_cast<double>(a.size() - h);
  std::vector<double> x(a.size());
  for (size_t i = 0; i < a.size(); ++i) x[i] = a[i] - ref;
  return x;
}

}  // namespace

double statistical_inefficiency(const std::vector<double>& series, const InefficiencyOptions& opt) {
  check_series(series);
  if (constant_tail(series) == 0) return 1;
  return direct_inefficiency(series.data(), series.size(), opt).value_or(1.0);
}

Equilibration detect_equilibration(const std::vector<double>& series, const EquilibrationOptions& opt) {
  if (opt.nskip == 0) throw std::invalid_argument("detect_equilibration: nskip must be at least 1");
  check_series(series);
  const size_t T = series.size(), tail = constant_tail(series);
  if (tail == 0) return {0, 1, 1};
  const InefficiencyOptions iopt{opt.fast, opt.mintime};
  OriginSums sums(centred(series), opt.fast);
  // pymbar stores g and N_eff = (T - t0 + 1)/g as float32 and takes the first maximum;
  // the same rounding here makes near-ties fall as they fall there.
  float best = -1;
  size_t best_t0 = 0;
  for (size_t s = T; s-- > 0;) {
    sums.include(s);
    if (s + 2 > T || s % opt.nskip != 0) continue;
    double g = static_cast<double>(T - s + 1);  // a constant tail: one sample
    if (s < tail) {
      auto gi = sums.inefficiency(s, opt.mintime);
      if (!gi) gi = direct_inefficiency(sums.x().data() + s, T - s, iopt);
      g = gi.value_or(g);
    }
    const float n_eff = static_cast<float>(static_cast<double>(T - s + 1) / static_cast<double>(static_cast<float>(g)));
    if (n_eff >= best) {
      best = n_eff;
      best_t0 = s;
    }
  }
  Equilibration r;
  r.t0 = best_t0;
  r.g = best_t0 < tail ? direct_inefficiency(series.data() + best_t0, T - best_t0, iopt).value_or(1.0)
                       : static_cast<double>(T - best_t0 + 1);
  r.n_eff = static_cast<double>(T - best_t0) / r.g;
  return r;
}

}  // namespace grantraj
