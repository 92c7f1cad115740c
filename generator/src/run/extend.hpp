// A finished run read back to be extended (`generate --extend`): its end state and
// observables, refused unless the scene is the file's with a longer production.
#pragma once
#include <string>

#include "checkpoint.hpp"
#include "grantraj/generator/scene.hpp"
#include "observables.hpp"

namespace grantraj::gen::run {

//! The state after the last step of the finished document `path` and its observables
//! (into `obs`). Throws DataError naming `path` unless it holds an end state of the scene
//! `sc` with only run.prod_strain changed, to a longer one.
Checkpoint read_end_state(const std::string& path, const Scene& sc, Observables& obs);

}  // namespace grantraj::gen::run
