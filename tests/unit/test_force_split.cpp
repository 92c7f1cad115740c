// The force evaluation's split between threads: every grain sums its contacts in one
// order, so forces, torques, history and the tallies are the same bits for any thread
// count and any split of the blocks (the split follows measured speed, so it varies from
// run to run), and so is a sheared trajectory.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/initial_state.hpp"

using namespace grantraj::gen;

namespace {

// Dense, polydisperse, spinning and overlapping: about 7400 grains, enough for 3 threads
// (thread_count gives one per 2048 grains), with some 2.7 contacts per grain.
System make_dense_state() {
  Scene sc;
  sc.L = 19;
  sc.phi = 0.57;
  sc.shear_rate = 0.01;
  sc.seed = 11;
  System s = make_initial_state(sc);
  for (double& r : s.radius) r *= 1.015;
  Random rng(2);
  for (double& w : s.omega) w = 0.1 * rng.normal();
  return s;
}

const System& dense_state() {
  static const System s = make_dense_state();  // some seconds: made once for both tests
  return s;
}

struct Forces {
  std::vector<double> f, torque, history;
  ContactTally tally;
};

// Three evaluations (history accumulating) with `threads` threads, the blocks split by
// `share` and the grains by the same shares in reverse (the two splits are independent).
Forces evaluate(const System& s0, const PairList& pl0, int threads, std::vector<double> share) {
  System s = s0;
  PairList pl = pl0;
  ContactModel m;
  m.gamma_n = 0.3;
  ContactScratch w;
  omp_set_num_threads(threads);
  Forces out;
  for (int k = 0; k < 3; ++k) {
    w.share = share;  // partition() keeps shares of the right size (and re-balances only every 256 calls)
    w.grain_share.assign(share.rbegin(), share.rend());
    compute_forces(m, s, pl, w, true, &out.tally);
  }
  EXPECT_EQ(w.blocks.size(), share.size() + 1);
  EXPECT_EQ(w.grains.size(), share.size() + 1);
  for (size_t t = 0; t < share.size(); ++t)  // the grains cut where the reversed shares say, by 8
    EXPECT_NEAR(static_cast<double>(w.grains[t + 1] - w.grains[t]), share[share.size() - 1 - t] * static_cast<double>(s.n), 8.0);
  out.f = s.f;
  out.torque = s.torque;
  out.history = pl.history;
  return out;
}

// A trajectory's end, bit for bit.
void expect_same_state(const System& got, const System& ref, const std::string& name) {
  EXPECT_EQ(got.x, ref.x) << name;
  EXPECT_EQ(got.v, ref.v) << name;
  EXPECT_EQ(got.omega, ref.omega) << name;
  EXPECT_EQ(got.f, ref.f) << name;
  EXPECT_EQ(got.torque, ref.torque) << name;
  EXPECT_EQ(got.image, ref.image) << name;
  EXPECT_EQ(got.cell.xz, ref.cell.xz) << name;
}

}  // namespace

TEST(ForceSplit, SameBitsForAnyThreadCountAndSplit) {
  const System& s = dense_state();
  ASSERT_GE(s.n / 2048, 3u);
  PairList old, pl;
  build_pairs(s, 0.1, true, old, pl);
  const Forces ref = evaluate(s, pl, 1, {1.0});
  std::printf("N %zu, %zu pairs in %zu blocks, %zu contacts, %zu sliding\n", s.n, pl.size(), pl.block.size() - 1,
              ref.tally.contacts, ref.tally.sliding);
  ASSERT_GT(ref.tally.contacts, s.n);
  ASSERT_GT(ref.tally.sliding, 0u);
  const std::vector<std::vector<double>> splits = {{0.5, 0.5}, {0.1, 0.9}, {0.97, 0.03}, {0.2, 0.3, 0.5}, {0.0, 0.6, 0.4}};
  for (const std::vector<double>& share : splits) {
    const Forces got = evaluate(s, pl, static_cast<int>(share.size()), share);
    EXPECT_EQ(got.f, ref.f) << share.size() << " threads, first share " << share[0];
    EXPECT_EQ(got.torque, ref.torque) << share.size() << " threads, first share " << share[0];
    EXPECT_EQ(got.history, ref.history) << share.size() << " threads, first share " << share[0];
    EXPECT_EQ(got.tally.virial, ref.tally.virial);
    EXPECT_EQ(got.tally.elastic_energy, ref.tally.elastic_energy);
    EXPECT_EQ(got.tally.contacts, ref.tally.contacts);
    EXPECT_EQ(got.tally.max_overlap, ref.tally.max_overlap);
  }
  omp_set_num_threads(1);
}

TEST(ForceSplit, EveryInstructionSetGivesTheBitsOfTheBaseline) {
  // Each vector path this CPU has (distance pass and contact law) against the baseline
  // (the scalar distance loop, SSE2), over evaluations with the grains moved in between,
  // so that contacts form and break (the history of those that break is zeroed in the
  // pass). On the dense list and on one that keeps the pairs of every third grain only,
  // where 8 consecutive pairs often belong to grains 8 or more apart, so that the AVX-512
  // pass's gathers run as well as its loads and shuffles.
  std::vector<Isa> paths = {Isa::baseline};
  for (Isa isa : {Isa::avx2, Isa::avx512})
    if (isa_available(isa)) paths.push_back(isa);
  if (paths.size() == 1) GTEST_SKIP() << "this CPU has no AVX2: only the baseline runs";
  const System& s0 = dense_state();
  PairList dense, sparse, none;
  build_pairs(s0, 0.1, true, none, dense);
  sparse.offset.assign(1, 0);
  for (size_t i = 0; i < s0.n; ++i) {
    for (uint32_t p = dense.offset[i]; p < dense.offset[i + 1] && i % 3 == 0; ++p) {
      sparse.j.push_back(dense.j[p]);
      sparse.shift.insert(sparse.shift.end(), &dense.shift[3 * p], &dense.shift[3 * p] + 3);
    }
    sparse.offset.push_back(static_cast<uint32_t>(sparse.j.size()));
  }
  derive_pair_data(s0, sparse);
  sparse.touching.assign(sparse.size(), 0);
  sparse.history.assign(3 * sparse.size(), 0.0);
  ContactModel m;
  m.gamma_n = 0.3;
  omp_set_num_threads(1);
  for (const PairList* pl0 : {&dense, &sparse}) {
    size_t wide = 0;  // groups of 8 pairs (as the pass takes them, block by block) over 8+ grains
    for (size_t b = 0; b + 1 < pl0->block.size(); ++b)
      for (size_t p = pl0->offset[pl0->block[b]], p1 = pl0->offset[pl0->block[b + 1]]; p < p1; p += 8)
        wide += pl0->i[std::min(p + 7, p1 - 1)] - pl0->i[p] >= 8;
    std::vector<Forces> got;
    size_t broke = 0;
    for (Isa isa : paths) {
      System s = s0;
      PairList pl = *pl0;
      ContactScratch w;
      w.isa = isa;
      Random rng(5);
      Forces out;
      for (int k = 0; k < 4; ++k) {
        const std::vector<uint8_t> before = pl.touching;
        compute_forces(m, s, pl, w, true, &out.tally);
        for (size_t p = 0; p < pl.size() && k > 0; ++p) broke += before[p] && !pl.touching[p];
        for (double& x : s.x) x += 0.01 * rng.normal();
      }
      out.f = s.f;
      out.torque = s.torque;
      out.history = pl.history;
      got.push_back(out);
    }
    std::printf("%zu pairs, %zu groups of 8 over 8 or more grains, %zu contacts broke between evaluations\n",
                pl0->size(), wide, broke / paths.size());
    ASSERT_GT(broke, 100u);
    if (pl0 == &sparse) {
      ASSERT_GT(wide, 100u);
    }
    for (size_t k = 1; k < paths.size(); ++k) {
      EXPECT_EQ(got[k].f, got[0].f) << isa_name(paths[k]);
      EXPECT_EQ(got[k].torque, got[0].torque) << isa_name(paths[k]);
      EXPECT_EQ(got[k].history, got[0].history) << isa_name(paths[k]);
      EXPECT_EQ(got[k].tally.virial, got[0].tally.virial) << isa_name(paths[k]);
      EXPECT_EQ(got[k].tally.contacts, got[0].tally.contacts) << isa_name(paths[k]);
    }
  }
}

TEST(ForceSplit, ShearedTrajectoryIsTheSameForOneTwoAndThreeThreads) {
  // 400 steps at a shear rate of 0.01 with history, damping and re-balancing splits
  // (every 64 evaluations): positions, velocities, spins and forces bit for bit. Each
  // thread count also runs as `generate` does, settling only every 7th step: the other
  // steps leave their last half kick to the next one.
  const System& s0 = dense_state();
  ContactModel m;
  m.gamma_n = 0.3;
  std::vector<System> runs;
  std::vector<std::string> names;
  for (int threads : {1, 2, 3})
    for (bool lazy : {false, true}) {
      omp_set_num_threads(threads);
      System s = s0;
      for (double& r : s.radius) r /= 1.015;
      Engine e(m, 0.01, 0.2, s);
      e.begin_segment(400);
      for (int k = 0; k < 400; ++k) e.step(nullptr, !lazy || k % 7 == 6 || k + 1 == 400);
      EXPECT_GT(e.refilters(), 2) << threads;
      runs.push_back(s);
      names.push_back(std::to_string(threads) + (lazy ? " threads, settled every 7th step" : " threads"));
    }
  omp_set_num_threads(1);
  for (size_t r = 1; r < runs.size(); ++r) expect_same_state(runs[r], runs[0], names[r]);
}

TEST(ForceSplit, AdvanceGivesTheBitsOfSingleStepsThroughFlipsAndRefilters) {
  // Engine::advance keeps one OpenMP region over runs of steps; it must give the bits of
  // step() called once a step, settled as `generate` settles (every 7th step here), for
  // both shear methods and both rebuild rules, across box flips (the tilt starts just
  // short of Lx/2) and the refilters and rebuilds that end its runs, with the non-affine
  // sum tracked.
  const System& s0 = dense_state();
  ContactModel m;
  m.gamma_n = 0.3;
  // The tilt grows by 0.01 Lz dt = 2e-4 Lz a step: the flip falls within a run of
  // advance's steps, or (half a step past 7) on the first step of one.
  using Case = std::pair<ShearMethod, RebuildRule>;
  for (const auto& [method, rule] : {Case{ShearMethod::deform, RebuildRule::sheared},
                                     Case{ShearMethod::lees_edwards, RebuildRule::sheared},
                                     Case{ShearMethod::deform, RebuildRule::lammps}})
    for (double steps_to_flip : {4.5, 7.5}) {
      std::vector<System> runs;
      std::vector<std::vector<double>> nonaffine;
      std::vector<std::string> names;
      for (int threads : {1, 2, 3})
        for (bool advance : {false, true}) {
          omp_set_num_threads(threads);
          System s = s0;
          for (double& r : s.radius) r /= 1.015;
          s.cell.xz = 0.5 * s.cell.L[0] - steps_to_flip * 2e-4 * s.cell.L[2];
          s.offset = s.cell.xz;
          Engine e(m, 0.01, 0.2, s, rule, method);
          e.set_inner_skin(0.05);  // runs of several steps between refilters
          e.begin_segment(200);
          e.track_nonaffine(true);
          for (int k = 0; k < 200; k += 7) {
            const int n = std::min(7, 200 - k);
            if (advance)
              e.advance(n - 1);
            else
              for (int q = 0; q + 1 < n; ++q) e.step(nullptr, false);
            e.step(nullptr, true);
          }
          if (rule == RebuildRule::sheared)
            EXPECT_GT(e.refilters(), 2);
          else
            EXPECT_GT(e.rebuilds(), 3);
          EXPECT_EQ(s.step, 200);
          EXPECT_GE(s.flips, 1) << "the run must pass a flip";
          runs.push_back(s);
          nonaffine.push_back(e.nonaffine());
          names.push_back(std::string(method == ShearMethod::deform ? "deform, " : "lees-edwards, ") +
                          (rule == RebuildRule::sheared ? "" : "lammps rule, ") +
                          "flip after " + std::to_string(steps_to_flip) + " steps, " +
                          std::to_string(threads) + (advance ? " threads, advance" : " threads, step"));
        }
      omp_set_num_threads(1);
      for (size_t r = 1; r < runs.size(); ++r) {
        expect_same_state(runs[r], runs[0], names[r]);
        EXPECT_EQ(nonaffine[r], nonaffine[0]) << names[r];
      }
    }
}
