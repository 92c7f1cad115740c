#include "grantraj/region.hpp"

namespace grantraj {

size_t rows_inside(const Region& r, const double* position, const double* values, size_t n,
                   std::vector<double>& out) {
  out.clear();
  const size_t a = static_cast<size_t>(r.axis);
  for (size_t i = 0; i < n; ++i)
    if (r.contains(position[3 * i + a]))
      for (size_t d = 0; d < 3; ++d) out.push_back(values[3 * i + d]);
  return out.size() / 3;
}

std::vector<int> region_groups(const Region& r, const std::vector<double>& position) {
  const size_t n = position.size() / 3, a = static_cast<size_t>(r.axis);
  std::vector<int> group(n);
  for (size_t i = 0; i < n; ++i) group[i] = r.contains(position[3 * i + a]) ? 0 : -1;
  return group;
}

}  // namespace grantraj
