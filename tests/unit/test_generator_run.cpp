// The run driver (run.hpp): blow-up checks stop the run naming the step and the grain and
// keep the good frames in a readable OUT.part; a stop request writes a checkpoint that a
// resume continues to the same bytes as an uninterrupted run, also on another thread count;
// a checkpoint of another scene is refused.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "grantraj/error.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/run.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"

using namespace grantraj;
using namespace grantraj::gen;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& tag) {
  fs::path d = fs::temp_directory_path() / ("grantraj-test-run-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// About 200 grains, 1000 steps, a frame every 50 steps; blow-up speed bound 1000 * 0.001 * 6 = 6 d/tau.
Scene small_scene() {
  Scene sc;
  sc.name = "run-test";
  sc.L = 6;
  sc.phi = 0.5;
  sc.shear_rate = 1e-3;
  sc.prep_strain = 0;
  sc.prod_strain = 0.02;
  sc.snapshot_every = 50;
  sc.record_nonaffine = true;
  sc.seed = 5;
  return sc;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Runs with `corrupt` applied after step `at`; expects a blow-up message with `what`.
void expect_blow_up(const std::string& tag, int64_t at, const std::function<void(System&)>& corrupt,
                    const std::string& what, int64_t checked_at, size_t good_frames) {
  const fs::path dir = temp_dir(tag);
  RunOptions opt;
  opt.output = (dir / "run.h5").string();
  opt.after_step = [&](System& s) {
    if (s.step == at) corrupt(s);
  };
  try {
    run_scene(small_scene(), opt);
    FAIL() << "expected a blow-up";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("blew up at step " + std::to_string(checked_at) + ": " + what), std::string::npos)
        << msg;
    EXPECT_NE(msg.find(std::to_string(good_frames) + " good frame(s) kept in " + opt.output + ".part"),
              std::string::npos)
        << msg;
  }
  EXPECT_FALSE(fs::exists(dir / "run.h5"));
  EXPECT_FALSE(fs::exists(dir / "run.h5.ckpt"));
  auto in = io::InputDocument::open((dir / "run.h5.part").string());
  io::TrajectoryReader r(in.file(), in.name());
  EXPECT_EQ(r.frames(), good_frames);
  EXPECT_EQ(r.step().back(), checked_at - 50);
  const std::string status =
      h5::read_attr_string(h5::open_group(in.file(), "/observables/generator"), "incomplete");
  EXPECT_NE(status.find("blew up at step " + std::to_string(checked_at)), std::string::npos) << status;
  fs::remove_all(dir);
}

}  // namespace

// What makes --extend exact (plan.hpp): a shorter production's plan is the longer one's
// up to its end, and its last segment spans, as its box schedule, the longer plan's
// segment it ends in (rate 1e-3, dt 0.02: flips at strain 0.5, 1.5, 2.5, 3.5).
TEST(GeneratorRun, ShorterPlanIsThePrefixOfTheLonger) {
  Scene sc = small_scene();
  sc.prep_strain = 0.05;
  sc.prod_strain = 4;
  const Plan longer = make_plan(sc);
  for (double strain : {0.3, 1.0, 1.7, 2.5}) {
    sc.prod_strain = strain;
    const Plan p = make_plan(sc);
    ASSERT_GT(longer.segments.size(), p.segments.size() - 1);
    for (size_t i = 0; i < p.segments.size(); ++i) {
      const Segment &a = p.segments[i], &b = longer.segments[i];
      EXPECT_EQ(a.begin, b.begin) << strain << " segment " << i;
      EXPECT_EQ(a.span, b.span) << strain << " segment " << i;
      if (i + 1 < p.segments.size()) EXPECT_EQ(a.steps, a.span);
    }
    const Segment& last = p.segments.back();
    EXPECT_EQ(last.begin + last.steps, p.total());
    EXPECT_GT(last.span, last.steps) << strain;  // none of these ends on a cut
  }
}

TEST(GeneratorRun, BlowUpOnNaN) {
  // Corrupted after step 333; the next check is the frame at step 350 (frames 0..300 good).
  expect_blow_up(
      "nan", 333, [](System& s) { s.v[3 * 4 + 1] = std::numeric_limits<double>::quiet_NaN(); },
      "grain 5 has a non-finite", 350, 7);
}

TEST(GeneratorRun, BlowUpOnOverlap) {
  // Grain 2 put 0.3 d from grain 1 just before the check at step 400 (not a frame: 400 is,
  // so frames 0..350 are good).
  expect_blow_up(
      "overlap", 399,
      [](System& s) {
        for (int k = 0; k < 3; ++k) s.x[3 + static_cast<size_t>(k)] = s.x[static_cast<size_t>(k)];
        s.x[3] += 0.3;
      },
      "grains 1 and 2 overlap by", 400, 8);
}

TEST(GeneratorRun, BlowUpOnSpeed) {
  expect_blow_up(
      "speed", 449, [](System& s) { s.v[3 * 6 + 1] = 10; }, "grain 7 moves at", 450, 9);
}

TEST(GeneratorRun, StopCheckpointResumeGivesTheSameBytes) {
  const fs::path dir = temp_dir("resume");
  // Sheared fast enough that the rebuild rule's shear term matters (it depends on the
  // largest radius: an engine constructed without the grains would rebuild elsewhere).
  Scene sc = small_scene();
  sc.shear_rate = 0.01;
  sc.prod_strain = 0.2;
  RunOptions plain;
  plain.output = (dir / "plain.h5").string();
  const RunReport full = run_scene(sc, plain);
  EXPECT_EQ(full.frames, 21u);
  EXPECT_FALSE(fs::exists(dir / "plain.h5.part"));

  volatile std::sig_atomic_t stop = 0;
  RunOptions opt;
  opt.output = (dir / "run.h5").string();
  opt.stop = &stop;
  opt.after_step = [&](System& s) {
    if (s.step == 437) stop = SIGTERM;
  };
  const RunReport first = run_scene(sc, opt);
  EXPECT_EQ(first.stopped_by_signal, SIGTERM);
  EXPECT_EQ(first.last_step, 437);
  EXPECT_EQ(first.frames, 9u);
  EXPECT_TRUE(fs::exists(dir / "run.h5.ckpt"));
  EXPECT_FALSE(fs::exists(dir / "run.h5"));

  // Without --resume the checkpoint is not overwritten; another scene is refused.
  EXPECT_THROW(run_scene(sc, opt), DataError);
  Scene other = sc;
  other.seed = 6;
  opt.resume = true;
  try {
    run_scene(other, opt);
    FAIL() << "expected a refusal";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("another scene"), std::string::npos) << e.what();
  }
  stop = 0;
  opt.after_step = nullptr;
  const RunReport second = run_scene(sc, opt);
  EXPECT_TRUE(second.resumed);
  EXPECT_EQ(second.first_step, 437);
  EXPECT_EQ(second.frames, 21u);
  EXPECT_EQ(second.rebuilds, full.rebuilds);
  EXPECT_FALSE(fs::exists(dir / "run.h5.ckpt"));
  EXPECT_FALSE(fs::exists(dir / "run.h5.part"));
  EXPECT_TRUE(slurp(dir / "run.h5") == slurp(dir / "plain.h5"))
      << "a resumed run differs from an uninterrupted one";
  fs::remove_all(dir);
}

TEST(GeneratorRun, ResumeWithAnotherThreadCountGivesTheSameBytes) {
  // 4260 grains, enough for two threads to share the steps: a run on two threads, stopped
  // and resumed on one, ends in the bytes of an uninterrupted two-thread run (every grain
  // sums its forces in one order whatever the split).
  const fs::path dir = temp_dir("threads");
  Scene sc = small_scene();
  sc.L = 16;
  sc.phi = 0.55;
  sc.shear_rate = 0.01;
  sc.prod_strain = 0.08;
  sc.snapshot_every = 100;
  RunOptions plain;
  plain.output = (dir / "plain.h5").string();
  omp_set_num_threads(2);
  const RunReport full = run_scene(sc, plain);
  EXPECT_EQ(full.frames, 5u);

  volatile std::sig_atomic_t stop = 0;
  RunOptions opt;
  opt.output = (dir / "run.h5").string();
  opt.stop = &stop;
  opt.after_step = [&](System& s) {
    if (s.step == 250) stop = SIGTERM;
  };
  EXPECT_EQ(run_scene(sc, opt).last_step, 250);
  omp_set_num_threads(1);
  stop = 0;
  opt.after_step = nullptr;
  opt.resume = true;
  EXPECT_TRUE(run_scene(sc, opt).resumed);
  EXPECT_TRUE(slurp(dir / "run.h5") == slurp(dir / "plain.h5"))
      << "a run resumed on one thread differs from an uninterrupted one on two";
  fs::remove_all(dir);
}

