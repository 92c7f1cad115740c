#include "grantraj/run_length.hpp"

#include <cmath>
#include <limits>

namespace grantraj::run_length {
namespace {

//! E[ln(s^2 / sigma^2)] for a variance s^2 with k degrees of freedom: psi(k/2) - ln(k/2)
//! (psi by its recurrence from psi(1/2) or psi(1)); the log of a scatter from few means
//! is biased low, and the exponent's fit would be biased high without it.
double log_variance_bias(size_t k) {
  constexpr double euler = 0.57721566490153286;
  double psi = k % 2 ? -euler - 2 * std::log(2.0) : -euler;
  for (double x = k % 2 ? 0.5 : 1.0; x < 0.5 * static_cast<double>(k) - 0.25; x += 1) psi += 1 / x;
  return psi - std::log(0.5 * static_cast<double>(k));
}

}  // namespace

double needed(double length, double x, double s, double accuracy) {
  if (!std::isfinite(s) || !std::isfinite(x)) return std::nan("");
  if (x == 0) return s == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return needed_absolute(length, s, accuracy * std::fabs(x));
}

double needed_absolute(double length, double s, double accuracy) {
  if (!std::isfinite(s) || !(accuracy > 0)) return std::nan("");
  const double r = s / accuracy;
  return length * r * r;
}

double exponent(const std::vector<double>& v) {
  const size_t nb = v.size();
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  int levels = 0;
  for (size_t n = 1; nb / n >= 2; n *= 2) {
    const size_t groups = nb / n;  // consecutive means of n blocks (a remainder left out)
    std::vector<double> m(groups, 0.0);
    for (size_t g = 0; g < groups; ++g) {
      for (size_t k = 0; k < n; ++k) m[g] += v[g * n + k];
      m[g] /= static_cast<double>(n);
    }
    double mean = 0, ss = 0;
    for (double x : m) mean += x;
    mean /= static_cast<double>(groups);
    for (double x : m) ss += (x - mean) * (x - mean);
    if (!(ss > 0)) return std::nan("");
    const double w = static_cast<double>(groups - 1);
    const double x = std::log(static_cast<double>(n)), y = 0.5 * (std::log(ss / w) - log_variance_bias(groups - 1));
    sw += w, sx += w * x, sy += w * y, sxx += w * x * x, sxy += w * x * y;
    ++levels;
  }
  if (levels < 2 || nb < 4) return std::nan("");
  const double den = sw * sxx - sx * sx;
  return -(sw * sxy - sx * sy) / den;
}

double needed_relative_uncertainty(size_t blocks) {
  return blocks > 1 ? std::sqrt(2.0 / static_cast<double>(blocks - 1)) : std::nan("");
}

}  // namespace grantraj::run_length
