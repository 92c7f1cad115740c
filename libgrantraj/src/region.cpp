#include "grantraj/region.hpp"

#include <algorithm>
#include <numbers>

namespace grantraj {

int wall_normal(const std::array<bool, 3>& periodic) {
  int axis = -1, walled = 0;
  for (int a = 0; a < 3; ++a)
    if (!periodic[static_cast<size_t>(a)]) {
      axis = a;
      ++walled;
    }
  return walled == 1 ? axis : -1;
}

size_t rows_inside(const Region& r, const double* position, const double* values, size_t n,
                   std::vector<double>& out) {
  out.clear();
  const size_t a = static_cast<size_t>(r.axis);
  for (size_t i = 0; i < n; ++i)
    if (r.contains(position[3 * i + a]))
      for (size_t d = 0; d < 3; ++d) out.push_back(values[3 * i + d]);
  return out.size() / 3;
}

namespace {
// The volume of a sphere of radius r centred at 0 below the plane at height h.
double volume_below(double r, double h) {
  const double t = std::clamp(h, -r, r);
  return std::numbers::pi * (r + t) * (r + t) * (2 * r - t) / 3;
}
}  // namespace

double slab_solid_fraction(const Region& r, const double* position, const std::vector<double>& diameter,
                           double area, size_t* inside) {
  const size_t a = static_cast<size_t>(r.axis);
  double volume = 0;
  size_t count = 0;
  for (size_t i = 0; i < diameter.size(); ++i) {
    const double z = position[3 * i + a], radius = diameter[i] / 2;
    volume += volume_below(radius, r.hi - z) - volume_below(radius, r.lo - z);
    count += r.contains(z) ? 1 : 0;
  }
  if (inside) *inside = count;
  return volume / (area * (r.hi - r.lo));
}

std::vector<int> region_groups(const Region& r, const std::vector<double>& position) {
  const size_t n = position.size() / 3, a = static_cast<size_t>(r.axis);
  std::vector<int> group(n);
  for (size_t i = 0; i < n; ++i) group[i] = r.contains(position[3 * i + a]) ? 0 : -1;
  return group;
}

}  // namespace grantraj
