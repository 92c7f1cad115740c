// Trajectory cross-check of the generator with LAMMPS (Debian's lmp): the same initial
// state (written by lammps-deck) of ~300 grains, sheared through a box flip, run by
// both codes along the same plan; every dumped frame is compared grain by grain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/lammps_deck.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/io/byte_source.hpp"
#include "grantraj/io/lammps_dump.hpp"

using namespace grantraj;
using namespace grantraj::gen;
namespace fs = std::filesystem;

namespace {

Scene cross_check_scene() {
  Scene sc;
  sc.name = "crosscheck";
  sc.L = 6.5;
  sc.phi = 0.57;
  sc.en = 0.7;
  sc.mu = 0.5;
  sc.dt = 0.02;
  sc.shear_rate = 0.025;  // strain 0.5 (the first flip) after 1000 steps
  sc.prep_strain = 0;
  sc.prod_strain = 1.6;   // 3200 steps, flips after steps 1000 and 3000
  sc.snapshot_every = 50;
  // A grain can sit below z = 0 at the second flip's setup under the `sheared` rule, which
  // had not rebuilt since it crossed, while LAMMPS (and the `lammps` rule) wrapped it
  // mid-run: a setup wrap uses the current tilt, a mid-run one the tilt of the step before,
  // so the states then differ by rate dt Lz in x (3.25e-3 d) and diverge. Whether a grain
  // does depends on the seed (seed 12 does); SameTrajectoryThroughAFlip checks that shift.
  sc.seed = 12;
  return sc;
}

struct Frames {
  std::map<int64_t, std::vector<double>> xu, vu;  // by step: [N][3], ids in order
};

// Unwrapped positions and the velocity of the unbounded image (v + iz rate Lz x), which
// do not depend on when each code wrapped a grain. The forces of step n saw the tilt of
// step n-1 (fix deform acts at end_of_step), so the image a grain's x belongs to is
// offset by that tilt: a frame's own tilt would add iz rate dt Lz, i.e. differ between
// codes that wrapped the grain on different steps.
void unbounded(const Box& b, const double* x, const double* img, const double* v, double rate, double dt,
               double* xu, double* vu) {
  for (int k = 0; k < 3; ++k) xu[k] = x[k] + img[0] * b.edges(0, k) + img[1] * b.edges(1, k) + img[2] * b.edges(2, k);
  xu[0] -= img[2] * rate * dt * b.lz();
  vu[0] = v[0] + img[2] * rate * b.lz();
  vu[1] = v[1];
  vu[2] = v[2];
}

Frames read_dump(const fs::path& p, double rate, double dt) {
  Frames out;
  io::DumpReader r(io::LineReader(io::open_byte_source(p.string(), false), p.string()));
  io::DumpHeader h;
  std::vector<double> c;
  while (r.next_header(h)) {
    std::vector<int> sel;
    for (const char* name : {"x", "y", "z", "ix", "iy", "iz", "vx", "vy", "vz"}) {
      const auto it = std::find(h.columns.begin(), h.columns.end(), name);
      sel.push_back(static_cast<int>(it - h.columns.begin()));
    }
    r.read_atoms(h, sel, {false, false, false, true, true, true, false, false, false}, c);
    auto& xu = out.xu[h.step];
    auto& vu = out.vu[h.step];
    xu.resize(3 * h.atoms);
    vu.resize(3 * h.atoms);
    for (size_t i = 0; i < h.atoms; ++i)
      unbounded(h.box, &c[9 * i], &c[9 * i + 3], &c[9 * i + 6], rate, dt, &xu[3 * i], &vu[3 * i]);
  }
  return out;
}

std::map<int64_t, std::vector<double>> read_observables(const fs::path& p) {
  std::map<int64_t, std::vector<double>> out;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    int64_t step;
    is >> step;
    std::vector<double> v(7);
    for (double& x : v) is >> x;
    out[step] = v;
  }
  return out;
}

struct Both {
  explicit Both(RebuildRule rule);
  fs::path dir;
  Scene scene = cross_check_scene();
  int rc = -1;
  Frames lammps, ours;
  std::map<int64_t, std::vector<double>> lmp_obs, our_obs;
  size_t n = 0;
  int64_t flips = 0;
  Plan plan;
};

// LAMMPS's run of the deck, made once for both rebuild rules.
struct Reference {
  Reference();
  fs::path dir;
  int rc = -1;
  Frames frames;
  std::map<int64_t, std::vector<double>> obs;
};

Reference::Reference() {
  const Scene scene = cross_check_scene();
  dir = fs::temp_directory_path() / ("grantraj-gen-lammps-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  write_lammps_deck(scene, make_initial_state(scene), make_plan(scene), dir.string());
  const std::string lmp = GRANTRAJ_LMP;
  if (!lmp.empty()) {
    const std::string cmd = "cd '" + dir.string() + "' && '" + lmp + "' -in in.lammps -log log.lammps -screen none";
    rc = std::system(cmd.c_str());
  }
  if (rc == 0) {
    frames = read_dump(dir / "dump.lammps", scene.shear_rate, scene.dt);
    obs = read_observables(dir / "observables.lammps");
  }
  if (!std::getenv("GRANTRAJ_KEEP")) fs::remove_all(dir);
}

const Reference& reference() {
  static const Reference r;
  return r;
}

// The generator from the same initial state (make_initial_state is deterministic).
Both::Both(RebuildRule rule) {
  const Reference& ref = reference();
  dir = ref.dir;
  rc = ref.rc;
  lammps = ref.frames;
  lmp_obs = ref.obs;
  System s = make_initial_state(scene);
  n = s.n;
  plan = make_plan(scene);
  Engine e(contact_model(scene), scene.shear_rate, scene.skin, s, rule);
  for (const Segment& seg : plan.segments) {
    e.begin_segment(seg.span);
    for (int64_t k = 0; k < seg.steps; ++k) {
      const bool snap = (s.step + 1) % scene.snapshot_every == 0;
      ContactTally t;
      e.step(snap ? &t : nullptr);
      if (!snap) continue;
      Box b = Box::from_lammps(s.cell.lo[0], s.cell.lo[0] + s.cell.L[0], s.cell.lo[1], s.cell.lo[1] + s.cell.L[1],
                               s.cell.lo[2], s.cell.lo[2] + s.cell.L[2], 0, s.cell.xz, 0);
      auto& xu = ours.xu[s.step];
      auto& vu = ours.vu[s.step];
      xu.resize(3 * n);
      vu.resize(3 * n);
      for (size_t i = 0; i < n; ++i) {
        const double img[3] = {double(s.image[3 * i]), double(s.image[3 * i + 1]), double(s.image[3 * i + 2])};
        unbounded(b, &s.x[3 * i], img, &s.v[3 * i], scene.shear_rate, scene.dt, &xu[3 * i], &vu[3 * i]);
      }
      std::vector<double> o(7);
      for (int c = 0; c < 6; ++c) o[c] = t.virial[c] / s.cell.volume();
      o[6] = 2.0 * static_cast<double>(t.contacts) / static_cast<double>(n);
      our_obs[s.step] = o;
    }
  }
  flips = s.flips;
}

const Both& both(RebuildRule rule) {
  static Both lammps_rule(RebuildRule::lammps), sheared_rule(RebuildRule::sheared);
  return rule == RebuildRule::lammps ? lammps_rule : sheared_rule;
}

class GeneratorLammps : public ::testing::TestWithParam<RebuildRule> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(RebuildRules, GeneratorLammps, ::testing::Values(RebuildRule::lammps, RebuildRule::sheared),
                         [](const auto& p) { return p.param == RebuildRule::lammps ? "lammps" : "sheared"; });

// Round-off (1e-16 relative) grows about tenfold per 1000 steps here, to ~1e-11 d at step
// 3200 (printed below); 1e-9 leaves a hundredfold margin, while any modelling difference
// (the tilt lag, a missed remap-v shift, the history rotation) shows as 1e-4 or more.
TEST_P(GeneratorLammps, SameTrajectoryThroughAFlip) {
  ASSERT_FALSE(std::string(GRANTRAJ_LMP).empty()) << "lmp not found: install Debian's lammps package";
  const Both& b = both(GetParam());
  ASSERT_EQ(b.rc, 0) << "lmp failed: see " << b.dir;
  EXPECT_EQ(b.flips, 2);
  size_t compared = 0;
  for (const auto& [step, xu] : b.ours.xu) {
    const auto it = b.lammps.xu.find(step);
    ASSERT_NE(it, b.lammps.xu.end()) << "LAMMPS has no frame at step " << step;
    double dx = 0, dv = 0, vscale = 0;
    for (size_t k = 0; k < xu.size(); ++k) {
      dx = std::max(dx, std::fabs(xu[k] - it->second[k]));
      dv = std::max(dv, std::fabs(b.ours.vu.at(step)[k] - b.lammps.vu.at(step)[k]));
      vscale = std::max(vscale, std::fabs(b.lammps.vu.at(step)[k]));
    }
    if (step % 500 == 0)
      std::printf("step %5lld: max |dx_u| %.3e d, max |dv_u| %.3e (of %.3e)\n", static_cast<long long>(step), dx, dv,
                  vscale);
    ++compared;
    // The sheared rule's setup wrap at the second flip (see scene()): at its first frame
    // one grain is off by the tilt lag rate dt Lz, plus what its changed contacts did in the
    // steps to the frame (1e-4 of the lag measured; 1e-3 allowed), and the runs diverge.
    const double lag = b.scene.shear_rate * b.scene.dt * b.scene.L;
    if (GetParam() == RebuildRule::sheared && step >= 3000 && dx > 1e-9) {
      EXPECT_EQ(step, 3000) << "the sheared rule departs from LAMMPS after the second flip's first frame";
      EXPECT_NEAR(dx, lag, 1e-3 * lag) << "not the tilt lag of a setup wrap";
      std::printf("step %5lld: the sheared rule's setup wrap: max |dx_u| %.6e d = rate dt Lz %.6e d; not compared "
                  "further\n", static_cast<long long>(step), dx, lag);
      break;
    }
    EXPECT_LT(dx, 1e-9) << "step " << step;
    EXPECT_LT(dv, 1e-9 * vscale) << "step " << step;
  }
  EXPECT_EQ(compared, GetParam() == RebuildRule::sheared && compared < 64u ? 60u : 64u);
}

TEST_P(GeneratorLammps, SameStressAndCoordination) {
  // Sums over ~300 contacts of terms that agree to ~1e-12: 1e-8 relative leaves margin;
  // the coordination number counts contacts, so it must be equal.
  const Both& b = both(GetParam());
  ASSERT_EQ(b.rc, 0);
  ASSERT_EQ(b.our_obs.size(), 64u);
  for (const auto& [step, ours] : b.our_obs) {
    if (GetParam() == RebuildRule::sheared && step >= 3000) break;  // past its setup wrap (see scene())
    ASSERT_TRUE(b.lmp_obs.count(step)) << "LAMMPS wrote no observables at step " << step;
    const auto& theirs = b.lmp_obs.at(step);
    const double scale = std::fabs(theirs[0]) + std::fabs(theirs[1]) + std::fabs(theirs[2]);
    ASSERT_GT(scale, 0) << step;
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(ours[c], theirs[c], 1e-8 * scale) << "step " << step << " component " << c;
    // LAMMPS's contact/atom is stale on the first step of a run (docs/physics.md a.13).
    const bool first_of_run = std::any_of(b.plan.segments.begin(), b.plan.segments.end(),
                                          [&](const Segment& g) { return g.begin + 1 == step; });
    if (!first_of_run) {
      EXPECT_NEAR(ours[6], theirs[6], 1e-12) << "step " << step;
    }
  }
  const auto& last = b.our_obs.rbegin()->second;
  std::printf("last frame: P_virial xx %.10g (LAMMPS %.10g), coordination %.6g (LAMMPS %.6g)\n", last[0],
              b.lmp_obs.rbegin()->second[0], last[6], b.lmp_obs.rbegin()->second[6]);
}
