#include "grantraj/io/regime.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/layout.hpp"

namespace grantraj::io {
double frame_mean(hid_t file, const std::string& name, size_t stride, size_t at, bool largest) {
  const std::string path = generator_observable(file, name);
  if (path.empty()) return std::nan("");
  const auto v = h5::read_dataset<double>(file, path);
  double sum = 0, hi = -HUGE_VAL;
  size_t n = 0;
  for (size_t k = at; k < v.size(); k += stride, ++n) {
    sum += v[k];
    hi = std::max(hi, v[k]);
  }
  if (n == 0) return std::nan("");
  return largest ? hi : sum / static_cast<double>(n);
}

regime::Regime read_regime(hid_t file) {
  regime::Regime r;
  r.inertial_number = frame_mean(file, "inertial_number");
  r.stiffness_number = frame_mean(file, "stiffness_number");
  r.scaled_pressure = frame_mean(file, "scaled_pressure");
  r.mean_overlap = frame_mean(file, "mean_overlap");
  r.max_overlap = frame_mean(file, "max_overlap", 1, 0, true);
  return r;
}

}  // namespace grantraj::io
