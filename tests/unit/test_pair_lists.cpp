// The neighbour lists: the binned build against brute force, and the inner list's
// filter (its pairs, and the contact state it carries from the last inner list) against
// a direct evaluation, for several thread counts.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/contacts.hpp"
#include "grantraj/generator/initial_state.hpp"
#include "generator_fixtures.hpp"

using namespace grantraj::gen;

namespace {

// A polydisperse packing of some 7200 grains (3 threads' worth: one per 2048), tilted,
// so that pairs cross every face of the cell.
System make_state() {
  Scene sc;
  sc.L = 19;
  sc.phi = 0.55;
  sc.seed = 4;
  System s = make_initial_state(sc);
  s.cell.xz = 0.3 * s.cell.L[0];
  const HInv hi(s.cell);
  for (size_t i = 0; i < s.n; ++i) {  // into the tilted cell
    double lam[3];
    hi.to_lamda(s.cell, &s.x[3 * i], lam);
    for (double& l : lam) l -= std::floor(l);
    from_lamda(s.cell, lam, &s.x[3 * i]);
  }
  return s;
}

const System& state() {
  static const System s = make_state();
  return s;
}

using Key = std::tuple<uint32_t, uint32_t, int, int, int>;  // i, j, image

Key key(const PairList& pl, uint32_t i, uint32_t p) {
  return {i, pl.j[p], pl.shift[3 * p], pl.shift[3 * p + 1], pl.shift[3 * p + 2]};
}

double distance2(const System& s, const Key& k) {
  const auto [i, j, sx, sy, sz] = k;
  const Cell& c = s.cell;
  const double dx = s.x[3 * i] - (s.x[3 * j] + (sx * c.L[0] + sz * c.xz));
  const double dy = s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]);
  const double dz = s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2]);
  return dx * dx + dy * dy + dz * dz;
}

// The grains moved by up to `a` at random (wrapped back into the cell by x only: the
// lists' images stay valid for the small moves used here).
System moved(const System& s0, double a, uint64_t seed) {
  System s = s0;
  Random rng(seed);
  for (double& x : s.x) x += a * (2 * rng.uniform() - 1);
  return s;
}

}  // namespace

TEST(PairLists, BinnedBuildListsEveryPairWithinTheCutOnceAndNothingElse) {
  const System& s = state();
  const double skin = 0.2;
  PairList none, pl;
  build_pairs(s, skin, false, none, pl);
  // Brute force over the 27 images: each pair within r_i + r_j + skin, once.
  const size_t expected = fixtures::count_pairs_brute_force(s, skin, true);
  std::printf("N %zu: %zu pairs within the cut\n", s.n, expected);
  ASSERT_GT(expected, 3 * s.n);
  EXPECT_EQ(pl.size(), expected);
  std::map<std::tuple<uint32_t, uint32_t>, int> seen;
  for (uint32_t i = 0; i < s.n; ++i)
    for (uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const Key k = key(pl, i, p);
      const double cut = s.radius[i] + s.radius[pl.j[p]] + skin;
      EXPECT_LE(distance2(s, k), cut * cut) << i << " " << pl.j[p];
      // Under the smaller index, or the larger through the z boundary.
      EXPECT_EQ(pl.j[p] > i, std::get<4>(k) == 0) << i << " " << pl.j[p];
      ++seen[{std::min<uint32_t>(i, pl.j[p]), std::max<uint32_t>(i, pl.j[p])}];
    }
  for (const auto& [pair, times] : seen) EXPECT_EQ(times, 1) << std::get<0>(pair) << " " << std::get<1>(pair);
}

TEST(PairLists, FilterKeepsThePairsWithinTheInnerCutAndCarriesTheirContactState) {
  const System& s0 = state();
  PairList none, outer;
  build_pairs(s0, 0.3, false, none, outer);
  const double delta = 0.02;
  ListScratch w;
  // The first inner list, then an invented contact state: every third pair touching,
  // each with its own history.
  PairList inner0;
  filter_pairs(s0, outer, delta, none, inner0, true, w);
  inner0.history.assign(3 * inner0.size(), 0.0);
  std::map<Key, std::vector<double>> state0;
  for (uint32_t i = 0; i < s0.n; ++i)
    for (uint32_t p = inner0.offset[i]; p < inner0.offset[i + 1]; ++p) {
      inner0.touching[p] = p % 3 == 0;
      for (int k = 0; k < 3; ++k) inner0.history[3 * p + k] = 1e-3 * (3.0 * p + k + 1);
      if (inner0.touching[p]) state0[key(inner0, i, p)] = {&inner0.history[3 * p], &inner0.history[3 * p] + 3};
    }
  ASSERT_GT(state0.size(), s0.n / 3);
  // Moved by more than delta: pairs enter and leave the inner list.
  const System s = moved(s0, 0.03, 9);
  ASSERT_GE(s.n / 2048, 3u);
  PairList ref;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    PairList inner;
    filter_pairs(s, outer, delta, inner0, inner, false, w);
    size_t expected = 0, carried = 0;
    for (uint32_t i = 0; i < s.n; ++i)
      for (uint32_t p = outer.offset[i]; p < outer.offset[i + 1]; ++p) {
        const double cut = outer.radsum[p] + delta;
        expected += distance2(s, key(outer, i, p)) <= cut * cut;
      }
    EXPECT_EQ(inner.size(), expected) << threads;
    for (uint32_t i = 0; i < s.n; ++i)
      for (uint32_t p = inner.offset[i]; p < inner.offset[i + 1]; ++p) {
        const Key k = key(inner, i, p);
        EXPECT_LE(distance2(s, k), std::pow(inner.radsum[p] + delta, 2));
        EXPECT_EQ(inner.i[p], i);
        EXPECT_EQ(key(outer, i, inner.src[p]), k);
        const auto it = state0.find(k);
        ASSERT_EQ(inner.touching[p], it != state0.end()) << threads << ": " << i << " " << inner.j[p];
        const std::vector<double> h(&inner.history[3 * p], &inner.history[3 * p] + 3);
        EXPECT_EQ(h, it != state0.end() ? it->second : std::vector<double>(3, 0.0));
        carried += it != state0.end();
      }
    EXPECT_GT(carried, state0.size() / 2) << threads;
    EXPECT_LT(carried, state0.size()) << threads << ": some touching pairs must have left";
    if (threads == 1) {
      ref = inner;
    } else {
      EXPECT_EQ(inner.j, ref.j) << threads;
      EXPECT_EQ(inner.offset, ref.offset) << threads;
      EXPECT_EQ(inner.history, ref.history) << threads;
      EXPECT_EQ(inner.block, ref.block) << threads;
    }
  }
  // The search (an old list without its outer indices, as across a rebuild) carries the same.
  PairList unlinked = inner0, searched;
  unlinked.src.clear();
  filter_pairs(s, outer, delta, unlinked, searched, false, w);
  EXPECT_EQ(searched.touching, ref.touching);
  EXPECT_EQ(searched.history, ref.history);
  omp_set_num_threads(1);
}

TEST(PairLists, LinkToOuterRecoversTheFilterIndicesAndRejectsAForeignList) {
  const System& s = state();
  PairList none, outer, inner;
  build_pairs(s, 0.3, false, none, outer);
  ListScratch w;
  filter_pairs(s, outer, 0.02, none, inner, true, w);
  PairList linked = inner;
  linked.src.assign(inner.size(), 0);
  ASSERT_TRUE(link_to_outer(outer, linked));
  EXPECT_EQ(linked.src, inner.src);
  // A pair the outer list does not hold (another image of a listed one).
  PairList foreign = inner;
  foreign.shift[0] = static_cast<int8_t>(foreign.shift[0] == 1 ? -1 : foreign.shift[0] + 1);
  EXPECT_FALSE(link_to_outer(outer, foreign));
  // An old list whose outer indices are wrong is refused, not silently mismatched.
  PairList broken = inner;
  for (uint32_t& p : broken.src) p = p + 1 < outer.size() ? p + 1 : p;
  broken.touching.assign(broken.size(), 1);
  broken.history.assign(3 * broken.size(), 0.0);
  PairList out;
  EXPECT_THROW(filter_pairs(s, outer, 0.02, broken, out, false, w), std::logic_error);
}
