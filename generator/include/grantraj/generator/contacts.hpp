// The half neighbour list (pairs within r_i + r_j + skin, each once: under the smaller
// index, or the larger through the z boundary; the periodic
// image of j fixed at build time) and the tangential contact history it carries.
// Like LAMMPS's size-based half lists + fix NEIGH_HISTORY: history follows the pair of
// grains across rebuilds, keyed by their indices, and flips sign when i and j swap.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct PairList {
  std::vector<uint32_t> offset;  //!< [N+1]: pairs of grain i are offset[i] .. offset[i+1]
  std::vector<uint32_t> j;       //!< partner
  std::vector<uint32_t> i;       //!< [P]: the grain each pair belongs to (a flat loop needs no offsets)
  std::vector<int8_t> shift;     //!< [P][3]: j's image is x_j + sx a + sy b + sz c
  std::vector<uint8_t> code;     //!< [P]: (sx+1) + 3 (sy+1) + 9 (sz+1), an index into the step's shift table
  std::vector<double> radsum;    //!< [P]: r_i + r_j
  std::vector<double> history;   //!< [P][3]: tangential displacement s (length); empty without friction
  std::vector<uint8_t> touching; //!< [P]: in contact at the last force evaluation
  std::vector<uint32_t> src;     //!< [P]: an inner list's pair's index in the outer list it was filtered from
  std::vector<uint32_t> block;   //!< [B+1]: block b is grains block[b] .. block[b+1] (ContactScratch::kBlock pairs at most)
  bool uniform = false;          //!< all grains alike: radsum0 and meff0 hold for every pair
  double radsum0 = 0, meff0 = 0;
  size_t size() const { return j.size(); }
};

//! build_pairs' and filter_pairs' working memory, kept between calls by a caller that
//! makes them often: on a VM each fresh page costs a fault of several microseconds.
struct ListScratch {
  std::vector<int> bin_of;
  std::vector<uint32_t> start, members, fill;
  std::vector<double> x, radius;  // the members' positions and radii, in bin order
  std::vector<std::vector<uint32_t>> j;  // per thread: its grains' pairs
  std::vector<std::vector<int8_t>> shift;
  std::vector<uint32_t> kept;  // filter_pairs: the outer indices of the kept pairs
};

//! Bins the cell in fractional coordinates (bins at least `cutoff` wide across) and
//! lists every pair closer than r_i + r_j + skin; x must be wrapped into the cell.
//! Carries history (and touching) from `old` where the same grains were in contact.
void build_pairs(const System& s, double skin, bool with_history, const PairList& old, PairList& out,
                 ListScratch& scratch);
void build_pairs(const System& s, double skin, bool with_history, const PairList& old, PairList& out);

//! The pairs of `outer` closer than r_i + r_j + delta at the current positions and cell
//! (an inner list, rebuilt far more often than the binned outer one), carrying the
//! contact state of `old` as build_pairs does. outer_rebuilt: `old` was filtered from an
//! outer list before `outer`, which may list a pair under its other grain.
void filter_pairs(const System& s, const PairList& outer, double delta, const PairList& old, PairList& out,
                  bool outer_rebuilt, ListScratch& scratch);

//! Fills inner.src, inner being filtered from outer (a restored checkpoint needs it):
//! each pair is matched to the next outer pair of its grain with its partner and image.
//! False if inner is not a part of outer.
bool link_to_outer(const PairList& outer, PairList& inner);

//! Fills i, code, radsum and the uniform-size fields from j, shift and the grains
//! (build_pairs does it; a restored checkpoint needs it).
void derive_pair_data(const System& s, PairList& pl);
//! Fills block from offset (derive_pair_data and filter_pairs do it).
void make_blocks(PairList& pl);

}  // namespace grantraj::gen
