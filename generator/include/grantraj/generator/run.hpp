// A whole generator run (docs/scenes.md, "Running a scene"): initial state, plan, the
// segments stepped by the Engine, frames and per-frame observables written to H5MD, with
// checkpoints, resume, blow-up checks and progress.
//
// Files beside the output OUT:
//   OUT.part   the trajectory so far, written incrementally and flushed after every frame
//              (readable H5MD after kill -9, with every frame written before the kill;
//              also what a run that blew up leaves, with its good frames);
//   OUT.ckpt   the last checkpoint (engine state, frames written, observables so far),
//              replaced atomically (temporary file + rename).
// When the run ends, OUT is written afresh from OUT.part (so its bytes do not depend on
// how OUT.part was appended, e.g. across a resume) and both are removed. OUT keeps the
// state after the last step, from which an extension (a longer production) continues:
// the extended OUT equals, byte for byte, that of a run made at the longer length. With OUT = "-"
// (stdout) the .part lives in the temporary directory and there are no checkpoints.
#pragma once
#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include "grantraj/generator/initial_file.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"
#include "grantraj/io/document.hpp"

namespace grantraj::gen {

struct RunOptions {
  std::string output = "-";  //!< the finished document: a path, or "-" for stdout
  bool resume = false;       //!< continue from OUT.ckpt (from step 0 if there is none)
  //! Continue the finished run OUT (its end state) to the scene's longer production; with
  //! resume too, an interrupted extension continues from OUT.ckpt where there is one.
  bool extend = false;
  std::string source;        //!< the scene's file name, for messages and provenance
  //! The state to start from (generate --initial); null: the scene's packing.
  const InitialState* initial = nullptr;
  //! Set (to the signal number) by a SIGINT/SIGTERM handler: the run finishes the current
  //! step, writes a checkpoint (file outputs) and returns with stopped_by_signal set.
  const volatile std::sig_atomic_t* stop = nullptr;
  //! Called with the finished document: appends provenance and commits it. Default: commit.
  std::function<void(io::OutputDocument&)> commit;
  //! Test hook, called after every step (a test corrupts the state to trigger a blow-up).
  std::function<void(System&)> after_step;
};

struct RunReport {
  size_t grains = 0;
  int64_t total_steps = 0;  //!< of the whole plan
  int64_t prep_steps = 0;
  int64_t first_step = 0;  //!< where this invocation started (> 0 after a resume)
  int64_t last_step = 0;   //!< where it stopped
  size_t frames = 0;
  double wall_seconds = 0;      //!< the whole invocation
  double stepping_seconds = 0;  //!< the stepping loop only
  double atom_steps_per_second = 0;
  int64_t rebuilds = 0;     //!< neighbour-list rebuilds over the whole run
  int64_t checkpoints = 0;  //!< written by this invocation
  PackingReport packing;
  bool resumed = false;
  bool extended = false;  //!< continued a finished run from first_step
  int stopped_by_signal = 0;  //!< nonzero: interrupted; a checkpoint was written (file outputs)
  std::string part_path, checkpoint_path;
};

//! The names of the in-progress files of output `out` ("-": none).
std::string part_path(const std::string& out);
std::string checkpoint_path(const std::string& out);

//! Bound of the blow-up check on a grain's speed relative to the imposed flow:
//! |v - shear_rate (z - zlo) x| > kBlowUpSpeed * shear_rate * L stops the run.
constexpr double kBlowUpSpeed = 1000;
//! Bound of the blow-up check on the overlap of a pair, in mean diameters.
constexpr double kBlowUpOverlap = 0.5;

//! Runs (or, with resume, continues) the scene. Throws DataError when the scene cannot run,
//! a checkpoint does not fit, or the run blows up (NaN, overlap > 0.5 d, a grain faster
//! than kBlowUpSpeed shear_rate L): the good frames are then kept in OUT.part.
RunReport run_scene(const Scene& scene, const RunOptions& opt);

}  // namespace grantraj::gen
