#include "grantraj/io/steady_state.hpp"

#include <algorithm>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/layout.hpp"

namespace grantraj::io {
namespace {

// The regime numbers (inertial_number, stiffness_number, scaled_pressure) are left out:
// each is a function of the pressure, so its t0 is the pressure's.
constexpr const char* kScalarSeries[] = {"kinetic_energy", "kinetic_energy_lab", "rotational_energy",
                                         "elastic_energy", "coordination",       "sliding_fraction",
                                         "mean_overlap",   "max_overlap"};

// The recorded pressure, else tr(P_virial + P_kinetic)/3 of each frame ([T][3][3] each,
// row-major; documents written before the pressure was recorded).
std::optional<FrameSeries> pressure(hid_t file) {
  if (const std::string p = generator_observable(file, "pressure"); !p.empty())
    return FrameSeries{"pressure", p, h5::read_dataset<double>(file, p)};
  const std::string pv = generator_observable(file, "pressure_virial"), pk = generator_observable(file, "pressure_kinetic");
  if (pv.empty() || pk.empty()) return std::nullopt;
  const auto v = h5::read_dataset<double>(file, pv), k = h5::read_dataset<double>(file, pk);
  if (v.size() != k.size() || v.size() % 9 != 0)
    throw DataError("the pressure tensors' shapes differ or are not [T][3][3]", pv + " and " + pk);
  FrameSeries s{"pressure", "trace of " + pv + " + " + pk, std::vector<double>(v.size() / 9)};
  for (size_t t = 0; t < s.values.size(); ++t)
    s.values[t] = (v[9 * t] + k[9 * t] + v[9 * t + 4] + k[9 * t + 4] + v[9 * t + 8] + k[9 * t + 8]) / 3;
  return s;
}

}  // namespace

std::vector<FrameSeries> generator_series(hid_t file) {
  std::vector<FrameSeries> out;
  if (auto p = pressure(file)) out.push_back(std::move(*p));
  for (const char* name : kScalarSeries)
    if (const std::string path = generator_observable(file, name); !path.empty())
      out.push_back({name, path, h5::read_dataset<double>(file, path)});
  return out;
}

std::vector<double> generator_strain(hid_t file) {
  const std::string path = generator_observable(file, "strain");
  return path.empty() ? std::vector<double>{} : h5::read_dataset<double>(file, path);
}

SteadyState steady_state(const FrameSeries& s, const std::vector<double>& strain) {
  SteadyState r;
  r.name = s.name;
  r.frames = s.values.size();
  try {
    r.eq = detect_equilibration(s.values);
  } catch (const DataError& e) {
    throw DataError(e.what(), s.source + (e.where().empty() ? "" : ", " + e.where()));
  }
  if (strain.size() == s.values.size()) r.strain = std::abs(strain[r.eq.t0] - strain[0]);
  return r;
}

std::vector<SteadyState> deciding_steady_states(hid_t file) {
  const auto strain = generator_strain(file);
  std::vector<SteadyState> out;
  for (const FrameSeries& s : generator_series(file))
    if (std::find(kSteadyStateSeries.begin(), kSteadyStateSeries.end(), s.name) != kSteadyStateSeries.end())
      out.push_back(steady_state(s, strain));
  return out;
}

std::optional<SteadyState> latest(const std::vector<SteadyState>& states) {
  std::optional<SteadyState> best;
  for (const SteadyState& s : states)
    if (!best || s.eq.t0 > best->eq.t0) best = s;
  return best;
}

}  // namespace grantraj::io
