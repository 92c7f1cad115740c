#include "grantraj/generator/plan.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "grantraj/error.hpp"

namespace grantraj::gen {

Plan make_plan(const Scene& sc, double xz0, int lead) {
  if (!(sc.shear_rate > 0)) throw DataError("run.shear_rate must be > 0: the run length is given as strain", sc.name);
  Plan p;
  const double strain_per_step = sc.shear_rate * sc.dt;
  p.prep_steps = std::llround(sc.prep_strain / strain_per_step);
  p.prod_steps = std::max<int64_t>(1, std::llround(sc.prod_strain / strain_per_step));
  std::set<int64_t> cuts = {0, p.prep_steps};
  // The flag is raised at the end of the first step n whose tilt exceeds (k - 1/2) L,
  // and the flip happens on step n + 1; the setup lands `lead` steps before n.
  const double lx = sc.L;
  int64_t beyond = 0;  // the first cut at or past the end (deform): the last segment spans to it
  // Lees-Edwards re-bases the cell within a step and has no fix deform to work around.
  for (int64_t k = 1; sc.method == ShearMethod::deform; ++k) {
    const double tilt = (static_cast<double>(k) - 0.5) * lx - xz0;
    const auto n = static_cast<int64_t>(std::floor(tilt / (strain_per_step * sc.L))) + 1;
    if (n - lead >= p.total()) {
      beyond = n - lead;
      break;
    }
    if (n - lead > 0) cuts.insert(n - lead);
  }
  cuts.insert(p.total());
  for (auto it = cuts.begin(); std::next(it) != cuts.end(); ++it) {
    const int64_t b = *it, e = *std::next(it);
    if (e > b) p.segments.push_back({b, e - b, e - b, b >= p.prep_steps});
  }
  if (beyond > p.total()) p.segments.back().span = beyond - p.segments.back().begin;
  return p;
}

}  // namespace grantraj::gen
