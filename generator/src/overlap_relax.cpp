#include "grantraj/generator/overlap_relax.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/contacts.hpp"

namespace grantraj::gen {
namespace {

// FIRE's constants as Bitzek et al. give them; time in units of sqrt(m/k) with m = k = 1,
// which no length scale enters (the force is k times an overlap), so the scheme is the
// same for grains of any size. dt_max 0.5: the stiffest mode of a grain with ~6 contacts
// has omega ~ sqrt(12), stable below dt ~ 0.58 (measured best of 0.2-0.7 at phi 0.586).
constexpr double kDt0 = 0.05, kDtMax = 0.5, kIncrease = 1.1, kDecrease = 0.5, kAlpha0 = 0.1, kAlphaShrink = 0.99;
constexpr int kDelay = 5;

void wrap_into_cell(System& s) {
  const HInv hi(s.cell);
  for (size_t i = 0; i < s.n; ++i) {
    double lam[3];
    hi.to_lamda(s.cell, &s.x[3 * i], lam);
    for (double& l : lam) l -= std::floor(l);
    for (double& l : lam) l = std::min(std::max(l, 0.0), std::nextafter(1.0, 0.0));
    from_lamda(s.cell, lam, &s.x[3 * i]);
  }
}

// f = -grad of the overlap energy; returns the largest overlap / (r_i + r_j).
double overlap_forces(const System& s, const PairList& pl, std::vector<double>& f) {
  std::fill(f.begin(), f.end(), 0.0);
  double worst = 0;
  const Cell& c = s.cell;
  for (size_t p = 0; p < pl.size(); ++p) {
    const uint32_t i = pl.i[p], j = pl.j[p];
    const int sx = pl.shift[3 * p], sy = pl.shift[3 * p + 1], sz = pl.shift[3 * p + 2];
    const double d[3] = {s.x[3 * i] - (s.x[3 * j] + sx * c.L[0] + sz * c.xz),
                         s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]),
                         s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2])};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double rs = pl.radsum[p];
    if (r2 >= rs * rs) continue;
    const double r = std::sqrt(r2);
    worst = std::max(worst, (rs - r) / rs);
    const double k = (rs - r) / std::max(r, 1e-12 * rs);  // coincident centres: no direction, no push
    for (int a = 0; a < 3; ++a) {
      f[3 * i + a] += k * d[a];
      f[3 * j + a] -= k * d[a];
    }
  }
  return worst;
}

bool moved_beyond(const std::vector<double>& x, const std::vector<double>& hold, double reach) {
  for (size_t k = 0; k < x.size(); k += 3) {
    const double a = x[k] - hold[k], b = x[k + 1] - hold[k + 1], c = x[k + 2] - hold[k + 2];
    if (a * a + b * b + c * c > reach * reach) return true;
  }
  return false;
}

}  // namespace

RelaxReport relax_overlaps(System& s, double tol, double skin, int64_t max_iterations, const std::string& where) {
  const size_t m = 3 * s.n;
  std::vector<double> f(m), v(m, 0.0), hold;
  PairList pl, spare;
  ListScratch scratch;
  double dt = kDt0, alpha = kAlpha0;
  int uphill_free = 0;
  RelaxReport rep;
  for (; rep.iterations < max_iterations; ++rep.iterations) {
    // Rebuilt before any grain can have closed the skin: half of it each way.
    if (hold.empty() || moved_beyond(s.x, hold, 0.5 * skin)) {
      wrap_into_cell(s);
      build_pairs(s, skin, false, PairList{}, spare, scratch);
      std::swap(pl, spare);
      hold = s.x;
      ++rep.rebuilds;
    }
    if (overlap_forces(s, pl, f) < tol) {
      wrap_into_cell(s);
      return rep;
    }
    double power = 0, vv = 0, ff = 0;
    for (size_t k = 0; k < m; ++k) {
      power += f[k] * v[k];
      vv += v[k] * v[k];
      ff += f[k] * f[k];
    }
    if (power > 0) {  // downhill: steer v towards f, and lengthen the step after a while
      const double mix = alpha * std::sqrt(vv / ff);
      for (size_t k = 0; k < m; ++k) v[k] = (1 - alpha) * v[k] + mix * f[k];
      if (++uphill_free > kDelay) {
        dt = std::min(dt * kIncrease, kDtMax);
        alpha *= kAlphaShrink;
      }
    } else {  // uphill: stop, and start again with a short step
      uphill_free = 0;
      dt *= kDecrease;
      alpha = kAlpha0;
      std::fill(v.begin(), v.end(), 0.0);
    }
    for (size_t k = 0; k < m; ++k) {  // semi-implicit Euler, unit masses
      v[k] += dt * f[k];
      s.x[k] += dt * v[k];
    }
  }
  throw DataError("could not remove the overlaps of the initial packing in " + std::to_string(max_iterations) +
                      " iterations (phi too close to jamming?)",
                  where);
}

}  // namespace grantraj::gen
