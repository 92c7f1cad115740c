// The driver of a whole run (run.hpp): the output's files, a fresh or resumed start, the
// plan's segments stepped by the Engine with frames, checks, checkpoints and progress,
// and the report.
#include "grantraj/generator/run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "checkpoint.hpp"
#include "extend.hpp"
#include "finished.hpp"
#include "grantraj/error.hpp"
#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/progress.hpp"
#include "health.hpp"
#include "output_lock.hpp"
#include "part_file.hpp"

namespace grantraj::gen {
namespace fs = std::filesystem;

std::string part_path(const std::string& out) { return out == "-" ? std::string() : out + ".part"; }
std::string checkpoint_path(const std::string& out) { return out == "-" ? std::string() : out + ".ckpt"; }

namespace run {
namespace {

constexpr int64_t kCheckEvery = 100;  // blow-up checks at least this often (steps)

//! What the run is writing, for the message of a failed write.
enum class Stage { none, part, checkpoint, output };

//! A failed write as one line naming the output, with what stays on disk for the user.
DataError write_failure(const DataError& e, Stage stage, const std::string& output) {
  const auto* sys = dynamic_cast<const SystemWriteError*>(&e);
  const std::string reason = sys ? sys->reason : h5::system_error_message();
  if (stage == Stage::none || reason.empty()) return e;
  if (output == "-") {  // the temporary .part goes
    const std::string what = stage == Stage::part ? temp_part_path() : "the trajectory";
    return DataError("cannot write " + what + ": " + reason, "stdout");
  }
  const std::string part = part_path(output), ckpt = checkpoint_path(output);
  const std::string resume = fs::exists(ckpt) ? "; --resume continues from the last checkpoint" : "";
  const std::string kept = " keeps the frames written so far" + resume + "): " + reason;
  if (stage == Stage::part) return DataError("cannot write " + part + " (it" + kept, output);
  if (stage == Stage::checkpoint) return DataError("cannot write " + ckpt + " (" + part + kept, output);
  return DataError("cannot write the trajectory (" + part + " keeps the whole run" + resume + "): " + reason,
                   output);
}

//! Removes a file when it goes (a stdout run's temporary .part), unless kept.
struct Cleanup {
  std::string path;
  bool keep = false;
  Cleanup() = default;
  Cleanup(const Cleanup&) = delete;
  Cleanup& operator=(const Cleanup&) = delete;
  ~Cleanup() {
    if (!keep) remove_file(path);
  }
};

class Run {
 public:
  Run(const Scene& sc, const RunOptions& opt, Stage& stage);
  RunReport go();

 private:
  using clock = std::chrono::steady_clock;
  void check_output();
  void start();
  bool run_plan();  // false: stopped by a signal
  void begin_segment(const Segment& seg);
  bool step(const Segment& seg, int64_t end);  // false: stopped by a signal
  int64_t unobserved_until(const Segment& seg, int64_t end) const;
  void write_frame(const ContactTally& t);
  void verify(const ContactTally& t);
  [[noreturn]] void blow_up(const BlowUp& b);
  Checkpoint state() const;
  void checkpoint();
  void show_progress();
  void finish();
  RunReport report() const;

  const Scene& sc_;
  const RunOptions& opt_;
  Stage& stage_;
  const clock::time_point t_start_ = clock::now();
  clock::time_point t_loop_{};
  double stepping_seconds_ = 0;
  const bool to_file_;
  const std::string part_, ckpt_;
  bool resume_ = false, extend_ = false;
  Plan plan_;
  Observables obs_;
  RunFacts facts_;
  System s_;
  std::optional<Engine> e_;
  double r_max_ = 0;
  size_t frames_ = 0;
  int64_t last_frame_step_ = -1;
  int64_t first_step_ = 0, steps_run_ = 0, checkpoints_ = 0;
  int stopped_by_ = 0;
  std::optional<OutputLock> lock_;  // before pf_: released after the part file closes
  std::unique_ptr<PartFile> pf_;
  Cleanup temp_part_;
  std::optional<Progress> progress_;
};

Run::Run(const Scene& sc, const RunOptions& opt, Stage& stage)
    : sc_(sc),
      opt_(opt),
      stage_(stage),
      to_file_(opt.output != "-"),
      part_(to_file_ ? part_path(opt.output) : temp_part_path()),
      ckpt_(to_file_ ? checkpoint_path(opt.output) : std::string()),
      obs_(sc) {}

RunReport Run::go() {
  check_output();
  plan_ = make_plan(sc_, opt_.initial ? opt_.initial->system.cell.xz : 0.0);
  start();
  progress_.emplace("generate");
  t_loop_ = clock::now();
  if (run_plan()) {
    finish();
  } else {
    progress_->finish();
    pf_->close();  // the .part stays (a stdout run's temporary one: removed by temp_part_)
    stepping_seconds_ = std::chrono::duration<double>(clock::now() - t_loop_).count();
  }
  return report();
}

void Run::check_output() {
  if (to_file_) {
    const fs::path target(opt_.output);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir)) throw DataError("output directory does not exist", dir.string());
    if (fs::is_directory(target)) throw DataError("the output is a directory", opt_.output);
    lock_.emplace(opt_.output);
  } else if (sc_.checkpoint_every > 0) {
    warn_unrecorded("run.checkpoint_every is ignored: checkpoints need a file output (-o FILE)");
  }
  resume_ = opt_.resume && to_file_;
  if (resume_ && !fs::exists(ckpt_)) {
    // With --extend too: no extension was interrupted, so this one starts.
    if (!opt_.extend) warn_unrecorded("no checkpoint " + ckpt_ + ": starting from step 0");
    resume_ = false;
  }
  extend_ = opt_.extend && !resume_;
  if (extend_ && !to_file_) throw DataError("--extend needs the finished run as the output (-o FILE)", "stdout");
  if (extend_ && !fs::exists(opt_.output)) throw DataError("no finished run here to extend", opt_.output);
  if (!resume_ && to_file_ && fs::exists(ckpt_))
    throw DataError(
        "a checkpoint of an interrupted run is here: continue it with --resume, or remove it and " + part_ +
            " to start again",
        ckpt_);
}

void Run::start() {
  Checkpoint loaded;
  const std::string from = resume_ ? ckpt_ : opt_.output;  // where a loaded state comes from
  if (resume_ || extend_) {
    loaded = resume_ ? read_checkpoint(ckpt_, sc_, obs_) : read_end_state(from, sc_, obs_);
    if (extend_ && loaded.step >= plan_.total())
      throw DataError("its run ends at step " + std::to_string(loaded.step) + ", the longer production at step " +
                          std::to_string(plan_.total()) + ": nothing to extend",
                      from);
    s_.n = loaded.grains;
    facts_.packing = loaded.packing;
    frames_ = loaded.frames;
    last_frame_step_ = loaded.last_frame_step;
  } else if (opt_.initial) {
    s_ = opt_.initial->system;
    facts_.packing = opt_.initial->packing;
  } else {
    s_ = make_initial_state(sc_, &facts_.packing);
  }
  // Resumed: the grains, and all the engine derives from them, come from the state image.
  e_.emplace(contact_model(sc_), sc_.shear_rate, sc_.skin, s_, RebuildRule::sheared, sc_.method);
  if (sc_.record_energy_balance) e_->track_energy(true);
  if (resume_ || extend_) e_->load_state(loaded.engine, from);
  facts_.grains = s_.n;
  facts_.mean_diameter = mean_diameter(s_);
  first_step_ = s_.step;
  r_max_ = s_.n ? *std::max_element(s_.radius.begin(), s_.radius.end()) : 0.0;
  const ParticleProperties props = properties(s_);
  stage_ = Stage::part;
  pf_ = resume_ || extend_ ? resume_part_file(resume_ ? part_ : from, part_, frames_, sc_, facts_, plan_, props, obs_)
                          : std::make_unique<PartFile>(part_, sc_, facts_, plan_, props, obs_);
  if (!to_file_) temp_part_.path = part_;  // goes when the run ends (kept only after a blow-up)
}

bool Run::run_plan() {
  for (const Segment& seg : plan_.segments) {
    const int64_t end = seg.begin + seg.steps;
    if (s_.step >= end) continue;  // before the checkpoint
    // Resuming inside a segment: its setup already ran (a second one would change the
    // trajectory).
    if (s_.step == seg.begin) begin_segment(seg);
    while (s_.step < end)
      if (!step(seg, end)) return false;
  }
  return true;
}

void Run::begin_segment(const Segment& seg) {
  e_->begin_segment(seg.span);  // LAMMPS `run`: setup wraps, rebuilds and evaluates forces
  if (!seg.record || s_.step % sc_.snapshot_every != 0 || s_.step == last_frame_step_) return;
  // A frame at a run's setup (LAMMPS dumps there too): the setup's contact sums,
  // evaluated on copies so that the engine's state is untouched.
  System copy = s_;
  PairList pairs = e_->pairs();
  ContactTally t;
  compute_forces(e_->model(), copy, pairs, false, &t);
  verify(t);
  write_frame(t);
}

bool Run::step(const Segment& seg, int64_t end) {
  const int64_t next = s_.step + 1;
  const bool frame = seg.record && next % sc_.snapshot_every == 0;
  const bool check = frame || next % kCheckEvery == 0;
  ContactTally t;
  if (check || opt_.after_step) {
    e_->step(check ? &t : nullptr, true);
    ++steps_run_;
  } else {
    const int64_t last = unobserved_until(seg, end);
    steps_run_ += last - s_.step;
    e_->advance(last - s_.step);
  }
  if (opt_.after_step) opt_.after_step(s_);
  if (check) verify(t);
  if (frame) write_frame(t);
  show_progress();
  const int stop = opt_.stop ? static_cast<int>(*opt_.stop) : 0;
  if (to_file_ && s_.step < plan_.total() &&
      (stop || (sc_.checkpoint_every > 0 && s_.step % sc_.checkpoint_every == 0)))
    checkpoint();
  stopped_by_ = stop;
  return !stop;
}

int64_t Run::unobserved_until(const Segment& seg, int64_t end) const {
  // Unobserved steps, through the next progress report or checkpoint and up to the next
  // observed step, go in one Engine::advance (each leaves its last half kick to the next).
  const auto after = [&](int64_t m) { return (s_.step / m + 1) * m; };  // the next multiple of m
  int64_t last = std::min({end, after(kCheckEvery) - 1, after(64)});
  if (seg.record) last = std::min(last, after(sc_.snapshot_every) - 1);
  if (sc_.checkpoint_every > 0) last = std::min(last, after(sc_.checkpoint_every));
  return last;
}

void Run::write_frame(const ContactTally& t) {
  if (frames_ == 0 && sc_.record_nonaffine) e_->track_nonaffine(true);  // u = 0 at the first frame
  Frame f;
  f.step = s_.step;
  f.time = s_.time;
  const Cell& c = s_.cell;
  f.box = Box::from_lammps(c.lo[0], c.lo[0] + c.L[0], c.lo[1], c.lo[1] + c.L[1], c.lo[2], c.lo[2] + c.L[2], 0,
                           c.xz, 0);
  f.position = s_.x;
  f.image = s_.image;
  if (sc_.method == ShearMethod::lees_edwards)
    for (size_t i = 0; i < s_.n; ++i) wrap_orthogonal(c, &f.position[3 * i], &f.image[3 * i]);
  if (sc_.record_velocity) f.velocity = s_.v;
  if (sc_.record_force) f.force = s_.f;
  if (sc_.record_angular_velocity) f.angular_velocity = s_.omega;
  const io::ShearSample sh{s_.offset, s_.offset / c.L[2], sc_.shear_rate, s_.flips};
  const Row row = obs_.measure(s_, t, sc_.shear_rate, &e_->energy_balance());
  pf_->append(f, sh, sc_.record_nonaffine ? &e_->nonaffine() : nullptr, row);
  obs_.add(row);
  ++frames_;
  last_frame_step_ = s_.step;
}

void Run::verify(const ContactTally& t) {
  if (auto b = check_health(e_->pairs(), s_, t, sc_, facts_.mean_diameter, r_max_)) blow_up(*b);
}

void Run::blow_up(const BlowUp& b) {
  const std::string status = "the run blew up at step " + std::to_string(s_.step) + ": " + b.what;
  pf_->mark(status + "; the frames before it are good");
  pf_->close();
  temp_part_.keep = true;
  remove_file(ckpt_);  // resuming would only repeat it
  throw DataError(status + " (strain " + fmt(s_.offset / s_.cell.L[2], 6) + ")" + "; " +
                      std::to_string(frames_) + " good frame(s) kept in " + part_ + "; try a smaller run.dt",
                  opt_.source.empty() ? sc_.name : opt_.source);
}

Checkpoint Run::state() const {
  Checkpoint c;
  c.engine = e_->save_state();
  c.grains = s_.n;
  c.step = s_.step;
  c.frames = frames_;
  c.last_frame_step = last_frame_step_;
  c.packing = facts_.packing;
  return c;
}

void Run::checkpoint() {
  e_->settle();
  const Checkpoint c = state();
  stage_ = Stage::checkpoint;
  write_checkpoint(ckpt_, sc_, c, obs_);
  stage_ = Stage::part;
  ++checkpoints_;
}

void Run::show_progress() {
  if ((s_.step & 63) != 0 || !progress_->enabled()) return;
  const double el = std::chrono::duration<double>(clock::now() - t_loop_).count();
  char buf[160];
  std::snprintf(buf, sizeof buf, "strain %.4g of %.4g (%s), %.3g atom-steps/s",
                static_cast<double>(s_.step) * sc_.shear_rate * sc_.dt, sc_.prep_strain + sc_.prod_strain,
                s_.step <= plan_.prep_steps ? "preparation" : "production",
                el > 0 ? static_cast<double>(s_.n) * static_cast<double>(steps_run_) / el : 0.0);
  progress_->update(static_cast<double>(s_.step) / static_cast<double>(plan_.total()), buf);
}

void Run::finish() {
  e_->settle();
  progress_->finish();
  stepping_seconds_ = std::chrono::duration<double>(clock::now() - t_loop_).count();
  pf_->close();
  pf_.reset();
  stage_ = Stage::output;
  write_finished(part_, opt_.output, opt_.commit, sc_, facts_, plan_, obs_, e_->rebuilds(), state());
  stage_ = Stage::none;
  remove_file(part_);
  temp_part_.keep = true;
  remove_file(ckpt_);
}

RunReport Run::report() const {
  RunReport rep;
  rep.grains = s_.n;
  rep.total_steps = plan_.total();
  rep.prep_steps = plan_.prep_steps;
  rep.first_step = first_step_;
  rep.last_step = s_.step;
  rep.frames = frames_;
  rep.wall_seconds = std::chrono::duration<double>(clock::now() - t_start_).count();
  rep.stepping_seconds = stepping_seconds_;
  rep.atom_steps_per_second =
      stepping_seconds_ > 0 ? static_cast<double>(s_.n) * static_cast<double>(steps_run_) / stepping_seconds_
                            : 0.0;
  rep.rebuilds = e_->rebuilds();
  rep.checkpoints = checkpoints_;
  rep.packing = facts_.packing;
  rep.resumed = resume_;
  rep.extended = extend_;
  rep.stopped_by_signal = stopped_by_;
  rep.part_path = part_;
  rep.checkpoint_path = ckpt_;
  return rep;
}

}  // namespace

}  // namespace run

RunReport run_scene(const Scene& sc, const RunOptions& opt) {
  h5::silence_library_errors();  // the .part and checkpoints are written before any document
  run::Stage stage = run::Stage::none;
  try {
    run::Run r(sc, opt, stage);
    return r.go();
  } catch (const DataError& e) {
    throw run::write_failure(e, stage, opt.output);
  }
}

}  // namespace grantraj::gen
