// A document's regime (docs/physics.md l) from the generator's per-frame series.
#pragma once
#include <hdf5.h>

#include <string>

#include "grantraj/regime.hpp"

namespace grantraj::io {

//! The mean over frames of component `at` of a generator series of `stride` values a
//! frame (/observables, either layout; the largest when `largest`); NaN when the
//! document has no such series or it is empty.
double frame_mean(hid_t file, const std::string& name, size_t stride = 1, size_t at = 0, bool largest = false);

//! Frame means of /observables inertial_number, stiffness_number, scaled_pressure,
//! mean_overlap and the largest max_overlap (either layout); NaN for what is absent (an
//! imported dump: unknown).
regime::Regime read_regime(hid_t file);

}  // namespace grantraj::io
