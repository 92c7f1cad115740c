// Where grantraj puts what it computes (docs/file-format.md, "Layout"). H5MD readers
// such as MDAnalysis read every member of /observables as a time series with one value
// per trajectory frame; so /observables holds only such series (the generator's
// per-frame observables, one H5MD element each), and the analysis tools' results live
// in /analysis. Documents written before this layout kept both in /observables; the
// readers here find them there too.
#pragma once
#include <hdf5.h>

#include <string>

namespace grantraj::io {

//! The group of the analysis result `name` (e.g. "diffusion"): /analysis/NAME, or
//! /observables/NAME in a document that has only that (the earlier layout).
std::string result_group(hid_t file, const std::string& name);

//! The dataset of the generator's per-frame observable `name` (e.g. "coordination"):
//! /observables/NAME/value, or /observables/generator/NAME in the earlier layout; ""
//! if the document has neither.
std::string generator_observable(hid_t file, const std::string& name);

}  // namespace grantraj::io
