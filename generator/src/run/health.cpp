#include "health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "grantraj/generator/run.hpp"

namespace grantraj::gen::run {
namespace {

std::optional<BlowUp> non_finite(const System& s) {
  for (size_t i = 0; i < s.n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const size_t a = 3 * i + static_cast<size_t>(k);
      const char* what = !std::isfinite(s.x[a])       ? "position"
                         : !std::isfinite(s.v[a])     ? "velocity"
                         : !std::isfinite(s.omega[a]) ? "angular velocity"
                         : !std::isfinite(s.f[a])     ? "force"
                                                      : nullptr;
      if (what) return BlowUp{"grain " + std::to_string(i + 1) + " has a non-finite " + what};
    }
  }
  return std::nullopt;
}

std::optional<BlowUp> overlap(const PairList& p, const System& s, const ContactTally& t, double d_mean,
                              double r_max) {
  const double bound = kBlowUpOverlap * d_mean;
  if (!(t.max_overlap * 2 * r_max > bound)) return std::nullopt;
  // Find the pair: the tally only has the largest relative overlap.
  const Cell& c = s.cell;
  double worst = 0;
  size_t wi = 0, wj = 0;
  for (size_t i = 0; i < s.n; ++i)
    for (uint32_t q = p.offset[i]; q < p.offset[i + 1]; ++q) {
      const size_t j = p.j[q];
      const double sx = p.shift[3 * q], sy = p.shift[3 * q + 1], sz = p.shift[3 * q + 2];
      const double dx = s.x[3 * i] - (s.x[3 * j] + sx * c.L[0] + sz * c.xz);
      const double dy = s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]);
      const double dz = s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2]);
      const double ov = s.radius[i] + s.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (ov > worst) {
        worst = ov;
        wi = i;
        wj = j;
      }
    }
  if (!(worst > bound)) return std::nullopt;
  return BlowUp{"grains " + std::to_string(std::min(wi, wj) + 1) + " and " +
                std::to_string(std::max(wi, wj) + 1) + " overlap by " + fmt(worst, 3) + " d (more than " +
                fmt(bound, 3) + " d, half a mean diameter)"};
}

std::optional<BlowUp> too_fast(const System& s, const Scene& sc) {
  const double vmax = kBlowUpSpeed * sc.shear_rate * sc.L;
  double worst = 0;
  size_t wi = 0;
  for (size_t i = 0; i < s.n; ++i) {
    const double dvx = s.v[3 * i] - sc.shear_rate * (s.x[3 * i + 2] - s.cell.lo[2]);
    const double v2 = dvx * dvx + s.v[3 * i + 1] * s.v[3 * i + 1] + s.v[3 * i + 2] * s.v[3 * i + 2];
    if (v2 > worst) {
      worst = v2;
      wi = i;
    }
  }
  if (!(std::sqrt(worst) > vmax)) return std::nullopt;
  return BlowUp{"grain " + std::to_string(wi + 1) + " moves at " + fmt(std::sqrt(worst), 3) +
                " d/tau relative to the imposed flow (more than " + fmt(kBlowUpSpeed, 6) +
                " shear_rate L = " + fmt(vmax, 3) + " d/tau)"};
}

}  // namespace

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::optional<BlowUp> check_health(const PairList& pairs, const System& s, const ContactTally& t,
                                   const Scene& sc, double d_mean, double r_max) {
  if (auto b = non_finite(s)) return b;
  if (auto b = overlap(pairs, s, t, d_mean, r_max)) return b;
  return too_fast(s, sc);
}

}  // namespace grantraj::gen::run
