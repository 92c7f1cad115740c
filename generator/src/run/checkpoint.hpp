// The checkpoint OUT.ckpt (run.hpp): the engine's state image, the frames written, the
// packing and the observables so far; a small HDF5 document replaced atomically (its
// temporary file renamed into place by io::OutputDocument).
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/scene.hpp"
#include "observables.hpp"

namespace grantraj::gen::run {

struct Checkpoint {
  std::vector<char> engine;  //!< Engine::save_state
  size_t grains = 0;
  int64_t step = 0;
  size_t frames = 0;
  int64_t last_frame_step = -1;
  PackingReport packing;
};

//! This build's version and revision, kept with a state (another build may not continue
//! it bit for bit).
std::string generator_version();

//! The state alone (no scene, no observables) as datasets of `loc`: a checkpoint's, and
//! the end state a finished document keeps for `generate --extend`.
void write_state(hid_t loc, const Checkpoint& c);
Checkpoint read_state(hid_t loc, const std::string& where);

void write_checkpoint(const std::string& path, const Scene& sc, const Checkpoint& c, const Observables& obs);
//! Reads a checkpoint of scene `sc` (refusing another scene's) and its observables into `obs`.
Checkpoint read_checkpoint(const std::string& path, const Scene& sc, Observables& obs);

}  // namespace grantraj::gen::run
