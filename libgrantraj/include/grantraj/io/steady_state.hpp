// Where a document's per-frame series become steady (docs/physics.md m): the generator's
// scalar series in /observables, each through detect_equilibration, for `show`,
// `--skip-strain auto` and the check at the end of `generate`.
#pragma once
#include <hdf5.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/equilibration.hpp"

namespace grantraj::io {

struct FrameSeries {
  std::string name;    //!< "pressure", or the element's name ("kinetic_energy")
  std::string source;  //!< the dataset(s) it is read from, for messages
  std::vector<double> values;
};

//! The generator's per-frame scalar series present in `file` (either layout), in this
//! order: pressure (recorded, else tr(pressure_virial + pressure_kinetic)/3 where both
//! are), then kinetic_energy, kinetic_energy_lab, rotational_energy, elastic_energy,
//! coordination, sliding_fraction, mean_overlap, max_overlap.
std::vector<FrameSeries> generator_series(hid_t file);

struct SteadyState {
  std::string name;
  size_t frames = 0;  //!< T, the series' length
  Equilibration eq;
  double strain = std::nan("");  //!< |strain(t0) - strain(0)|; NaN without a strain per frame
};

//! detect_equilibration on `s` (defaults), t0 as a strain from `strain` (one per frame,
//! else ignored). DataError naming the series' source when it is too short or not finite.
SteadyState steady_state(const FrameSeries& s, const std::vector<double>& strain);

//! The frames' strain, /observables/strain (either layout); empty without.
std::vector<double> generator_strain(hid_t file);

//! The series that say where a run is steady: pressure, kinetic energy, coordination.
inline const std::vector<std::string> kSteadyStateSeries = {"pressure", "kinetic_energy", "coordination"};

//! Of the kSteadyStateSeries in `file`, each one's steady state, in that order (empty if
//! the document has none of them).
std::vector<SteadyState> deciding_steady_states(hid_t file);
//! The latest of those (largest t0; the first listed on a tie).
std::optional<SteadyState> latest(const std::vector<SteadyState>& states);

}  // namespace grantraj::io
