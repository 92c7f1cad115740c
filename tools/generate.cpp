// grantraj generate: runs a scene (TOML) with the reference DEM generator -> H5MD trajectory.
#include <signal.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "grantraj/error.hpp"
#include "grantraj/generator/run.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/io/regime.hpp"
#include "grantraj/io/steady_state.hpp"
#include "initial_options.hpp"
#include "scene_options.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_stop) {  // a second one: give up at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop = sig;
}

//! SIGINT/SIGTERM set g_stop while a run is in progress; restored on destruction.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    // A signal ignored on entry (nohup, a background job without job control) stays so.
    if (old_int_.sa_handler == SIG_IGN) sigaction(SIGINT, &old_int_, nullptr);
    if (old_term_.sa_handler == SIG_IGN) sigaction(SIGTERM, &old_term_, nullptr);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// The command line recorded in provenance, without --resume and --extend: a resumed or
// extended run's document is the same, byte for byte, as the uninterrupted run's.
std::string without_flag(std::string cmd, const std::string& flag) {
  for (size_t at = cmd.find(flag); at != std::string::npos; at = cmd.find(flag, at)) {
    const size_t end = at + flag.size();
    if (end == cmd.size() || cmd[end] == ' ')
      cmd.erase(at, flag.size());
    else
      at = end;
  }
  return cmd;
}

std::string without_resume(const std::string& cmd) {
  return without_flag(without_flag(cmd, " --resume"), " --extend");
}

// The check at the end (docs/physics.md m): the production is not steady when one of
// pressure, kinetic energy and coordination becomes steady only after this fraction of
// its frames.
constexpr double kSteadyFraction = 0.1;
constexpr double kUndecidedFraction = 0.75;

//! The warning for a production that is not steady, or "".
std::string steadiness_warning(hid_t file, double prep_strain) {
  if (io::generator_strain(file).size() < 2) return {};
  std::vector<io::SteadyState> states;
  try {
    states = io::deciding_steady_states(file);
  } catch (const DataError& e) {
    return std::string("steadiness not checked: ") + e.what() + ": " + e.where();
  }
  const auto last = io::latest(states);
  if (!last || static_cast<double>(last->eq.t0) <= kSteadyFraction * static_cast<double>(last->frames)) return {};
  std::string others;
  for (const auto& st : states) others += ", " + st.name + " " + std::to_string(st.eq.t0);
  char buf[512];
  // A t0 in the last quarter is what the rule gives a series too short for its own
  // correlation time (the tail's g falls to 1): that says "too short", not "a transient".
  if (static_cast<double>(last->eq.t0) > kUndecidedFraction * static_cast<double>(last->frames)) {
    std::snprintf(buf, sizeof buf,
                  "steadiness undecided: %s's t0 falls at frame %zu of %zu (N_eff %.3g; t0 of %s), where the "
                  "rest is too short to measure its correlation (docs/physics.md m): the production is too short "
                  "to tell; lengthen it (--set run.prod_strain=...)",
                  last->name.c_str(), last->eq.t0, last->frames, last->eq.n_eff, others.substr(2).c_str());
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "the production is not steady: %s becomes steady only at frame %zu of %zu (strain %.3g, g %.3g, "
                "N_eff %.3g; t0 of %s), past the first %.0f%% of the frames (docs/physics.md m); lengthen the "
                "preparation (--set run.prep_strain=%.3g) or analyse with --skip-strain auto",
                last->name.c_str(), last->eq.t0, last->frames, last->strain, last->eq.g, last->eq.n_eff,
                others.substr(2).c_str(), 100 * kSteadyFraction, prep_strain + last->strain);
  return buf;
}

//! The run's regime as one line ("" without the series), warned of where the paper's
//! scalings are not to be assumed (docs/physics.md l).
std::string regime_line(hid_t file) {
  const regime::Regime r = io::read_regime(file);
  if (!r.known()) return {};
  regime::check(r, "D/(rate d^2) and T/(rate d)^2");
  return "regime, mean over frames: " + regime::describe(r);
}

class Generate final : public Tool {
 public:
  std::string name() const override { return "generate"; }
  bool carries_input() const override { return false; }
  std::string summary() const override {
    return "run a scene with the reference DEM generator -> H5MD trajectory";
  }
  std::string description() const override {
    return R"(
Simulates the scene's sheared box of frictional, inelastic spheres, exactly as LAMMPS
pair gran/hooke/history + fix nve/sphere + fix deform xz erate ... remap v flip yes
would (docs/physics.md j): an overlap-free initial packing, preparation strain, then
production strain with a frame every run.snapshot_every steps. The scene file
(TOML, every field with its unit and range: docs/scenes.md) fixes the state point,
the run and what to record; datasets/scenes/ holds the paper's state points.
--set KEY=VALUE replaces one key of it (--set run.prod_strain=20 --set box.L=10); the
document's /parameters/scene records the scene that ran.

Output (docs/file-format.md): /particles/all (position, image, velocity, ...; the
exact per-step non-affine displacement as nonaffine_displacement_exact if recorded),
per-frame observables (pressure tensors, energies, coordination, ...) as H5MD elements /observables/NAME,
/parameters/scene (canonical TOML, hash, every field). Units: d (diameter), m (mass
of a grain of diameter 1), tau = sqrt(m/k_n). Same scene + seed give the same bytes,
with any number of threads (each grain sums its contact forces in one fixed order).

With -o FILE the trajectory grows in FILE.part (readable after a crash, every frame
flushed) and checkpoints go to FILE.ckpt every run.checkpoint_every steps and on
SIGINT/SIGTERM (the run then stops after writing one; exit status 130/143). The run
holds FILE.lock: a second generate on the same FILE is refused while it runs.
--resume continues from FILE.ckpt; the finished FILE is identical to that of an
uninterrupted run. --extend continues the finished run FILE to the scene's longer
production (--set run.prod_strain=LONGER; the scene must be the file's otherwise): the
extended FILE is identical to that of a run made at the longer length from the start
(FILE keeps the generator's state after its last step for this).

--initial FILE starts from a state of one's own instead of the scene's packing: one
frame (--frame K, default the last) of a grantraj document or a LAMMPS dump, or a LAMMPS
data file (atom_style sphere). The file gives the grains (positions, image flags,
diameters, masses, velocities and angular velocities where it has them) and the box with
its xz tilt, which must be cubic with edge box.L; the scene gives the rest. Tangential
contact history starts at zero (no file format carries it). docs/scenes.md, "Starting
from a file". A run that blows up (NaN, an overlap above half a diameter, a
grain faster than 1000 shear_rate L relative to the flow) stops with exit 1 and
keeps its good frames in FILE.part.

At the end a warning says when the production is not steady: when pressure, kinetic
energy or coordination becomes steady (its t0 by Chodera's rule, docs/physics.md m)
only after the first 10% of the frames ("undecided" past 75%: the production is then too
short to tell); `grantraj show` lists every series' t0. It also states the run's regime
(inertial number I, stiffness number p d/kn, overlaps; docs/physics.md l) and warns
when I < 1e-3 (quasi-static) or p d/kn > 1e-3 (soft grains).

Examples:
  grantraj generate datasets/scenes/demo.toml -o demo.h5
  grantraj generate datasets/scenes/demo.toml -o demo.h5 --resume   # after Ctrl-C
  grantraj generate datasets/scenes/demo.toml -o demo.h5 --extend --set run.prod_strain=40
  grantraj generate demo.toml | grantraj unshear | grantraj msd-tensor -o msd.h5)";
  }
  void configure(CLI::App& app) override {
    scene_.add(app);
    initial_.add(app);
    app.add_flag("--resume", resume_, "continue an interrupted run from OUTPUT.ckpt (needs -o FILE)");
    app.add_flag("--extend", extend_,
                 "continue the finished run OUTPUT to the scene's longer run.prod_strain (needs -o FILE)");
  }
  void run() override {
    if (resume_ && common_.output == "-")
      throw UsageError("--resume needs -o FILE: checkpoints live beside the output");
    if (extend_ && common_.output == "-") throw UsageError("--extend needs -o FILE: the finished run to extend");
    const gen::Scene scene = scene_.load();
    const std::string source = scene_.where();
    gen::RunOptions opt;
    opt.output = common_.output;
    opt.resume = resume_;
    opt.extend = extend_;
    opt.source = source;
    opt.stop = &g_stop;
    const auto initial = initial_.load(scene, [&](const std::string& w) { warn(w); });
    if (initial) opt.initial = &*initial;
    // The regime and the steady state are read from the finished document, and warned
    // of before its provenance record is written, so that the record keeps them.
    std::string regime;
    opt.commit = [&](io::OutputDocument& out) {
      regime = regime_line(out.file());
      const std::string steadiness = steadiness_warning(out.file(), scene.prep_strain);
      if (!steadiness.empty()) warn(steadiness);
      if (common_.provenance) {
        ProvenanceRecord rec = provenance(source + " (scene hash " + gen::scene_hash(scene) + ")");
        rec.command_line = without_resume(rec.command_line);
        rec.warnings = issued_warnings();
        append_provenance(out.file(), rec);
      }
      out.commit();
    };
    g_stop = 0;
    gen::RunReport rep;
    {
      StopSignals signals;
      rep = gen::run_scene(scene, opt);
    }
    const double strain = static_cast<double>(rep.last_step) * scene.shear_rate * scene.dt;
    if (rep.stopped_by_signal) {
      const int sig = rep.stopped_by_signal;
      const char* sname = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
      if (rep.checkpoint_path.empty())
        std::fprintf(
            stderr,
            "grantraj generate: stopped by %s at step %lld (strain %.6g): no checkpoint (stdout output)\n",
            sname, static_cast<long long>(rep.last_step), strain);
      else
        std::fprintf(
            stderr,
            "grantraj generate: stopped by %s at step %lld of %lld (strain %.6g), %zu frames: checkpoint "
            "written to %s; continue with: grantraj generate %s -o %s --resume\n",
            sname, static_cast<long long>(rep.last_step), static_cast<long long>(rep.total_steps), strain,
            rep.frames, rep.checkpoint_path.c_str(), (scene_.arguments() + initial_.arguments()).c_str(), common_.output.c_str());
      std::fflush(stderr);
      // Die of the signal (exit status 128 + signal in the shell), so that callers see
      // an interruption, not a failure or a success.
      std::signal(sig, SIG_DFL);
      std::raise(sig);
      return;
    }
    if (!common_.quiet) {
      std::fprintf(
          stderr,
          "grantraj generate: %zu grains, %lld steps (%lld preparation), %zu frames%s, %.3g s (stepping %.3g "
          "s), %.3g atom-steps/s, %lld neighbour-list rebuilds -> %s\n",
          rep.grains, static_cast<long long>(rep.total_steps), static_cast<long long>(rep.prep_steps),
          rep.frames,
          rep.resumed    ? (" (resumed at step " + std::to_string(rep.first_step) + ")").c_str()
          : rep.extended ? (" (extended from step " + std::to_string(rep.first_step) + ")").c_str()
                         : "",
          rep.wall_seconds, rep.stepping_seconds, rep.atom_steps_per_second,
          static_cast<long long>(rep.rebuilds), common_.output == "-" ? "stdout" : common_.output.c_str());
    }
    if (!common_.quiet && !regime.empty()) std::fprintf(stderr, "grantraj generate: %s\n", regime.c_str());
  }


 private:
  SceneOptions scene_;
  InitialOptions initial_;
  bool resume_ = false, extend_ = false;
};

}  // namespace

std::unique_ptr<Tool> make_generate() { return std::make_unique<Generate>(); }

}  // namespace grantraj::cli
