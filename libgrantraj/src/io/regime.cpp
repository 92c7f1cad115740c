#include "grantraj/io/regime.hpp"

#include <algorithm>
#include <numeric>
#include <string>

#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/layout.hpp"

namespace grantraj::io {
namespace {
double frame_mean(hid_t file, const char* name, bool largest = false) {
  const std::string path = generator_observable(file, name);
  if (path.empty()) return std::nan("");
  const auto v = h5::read_dataset<double>(file, path);
  if (v.empty()) return std::nan("");
  if (largest) return *std::max_element(v.begin(), v.end());
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
}  // namespace

regime::Regime read_regime(hid_t file) {
  regime::Regime r;
  r.inertial_number = frame_mean(file, "inertial_number");
  r.stiffness_number = frame_mean(file, "stiffness_number");
  r.scaled_pressure = frame_mean(file, "scaled_pressure");
  r.mean_overlap = frame_mean(file, "mean_overlap");
  r.max_overlap = frame_mean(file, "max_overlap", true);
  return r;
}

}  // namespace grantraj::io
