// The finished document OUT, written afresh from the in-progress file: its bytes depend
// only on the content, not on how the .part was appended (e.g. across a resume).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/scene.hpp"
#include "checkpoint.hpp"
#include "grantraj/io/document.hpp"
#include "observables.hpp"
#include "parameters.hpp"

namespace grantraj::gen::run {

//! Writes `output` from the in-progress file `part`, with the state `end` after the last
//! step in /parameters/generator/end_state (what --extend continues from), and commits it through `commit`
//! (default: OutputDocument::commit).
void write_finished(const std::string& part, const std::string& output,
                    const std::function<void(io::OutputDocument&)>& commit, const Scene& sc,
                    const RunFacts& facts, const Plan& plan, const Observables& obs, int64_t rebuilds,
                    const Checkpoint& end);

}  // namespace grantraj::gen::run
