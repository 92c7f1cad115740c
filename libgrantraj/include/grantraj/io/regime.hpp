// A document's regime (docs/physics.md l) from the generator's per-frame series.
#pragma once
#include <hdf5.h>

#include "grantraj/regime.hpp"

namespace grantraj::io {

//! Frame means of /observables inertial_number, stiffness_number, scaled_pressure,
//! mean_overlap and the largest max_overlap (either layout); NaN for what is absent (an
//! imported dump: unknown).
regime::Regime read_regime(hid_t file);

}  // namespace grantraj::io
