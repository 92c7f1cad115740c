#include "grantraj/generator/contacts.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/forces.hpp"  // thread_count, ContactScratch::kBlock

namespace grantraj::gen {
namespace {

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The contact state of pairs that touched in `old`; partner lists are short (~5).
// may_swap: `old` may list a pair under its other grain (build_pairs' rule turns when a
// grain crosses the z boundary); then s_ij = -s_ji, as LAMMPS's history flips sign.
void carry_contacts(const PairList& old, bool with_history, bool may_swap, PairList& out) {
  const size_t n = out.offset.size() - 1;
  if (old.offset.size() != n + 1) return;
  // Raw restrict pointers: every store of a byte (touching) could alias the vectors'
  // own pointers, which would then be reloaded after each one.
  const uint32_t* __restrict ooff = out.offset.data();
  const uint32_t* __restrict oj = out.j.data();
  uint8_t* __restrict otouch = out.touching.data();
  double* __restrict ohist = out.history.data();
  const uint32_t* __restrict poff = old.offset.data();
  const uint32_t* __restrict pj = old.j.data();
  const uint8_t* __restrict ptouch = old.touching.data();
  const double* __restrict phist = old.history.data();
#pragma omp parallel for num_threads(thread_count(n)) schedule(static)
  for (size_t i = 0; i < n; ++i)
    for (uint32_t p = ooff[i]; p < ooff[i + 1]; ++p) {
      const uint32_t j = oj[p];
      bool listed = false;
      for (uint32_t q = poff[i]; q < poff[i + 1]; ++q)
        if (pj[q] == j) {
          listed = true;
          if (!ptouch[q]) continue;
          otouch[p] = 1;
          if (with_history)
            for (int k = 0; k < 3; ++k) ohist[3 * p + k] = phist[3 * q + k];
          break;
        }
      if (listed || !may_swap) continue;
      for (uint32_t q = poff[j]; q < poff[j + 1]; ++q)
        if (pj[q] == i && ptouch[q]) {
          otouch[p] = 1;
          if (with_history)
            for (int k = 0; k < 3; ++k) ohist[3 * p + k] = -phist[3 * q + k];
          break;
        }
    }
}

}  // namespace

void build_pairs(const System& s, double skin, bool with_history, const PairList& old, PairList& out) {
  const size_t n = s.n;
  const Cell& c = s.cell;
  double r_max = 0;
  for (double r : s.radius) r_max = std::max(r_max, r);
  const double cutoff = 2 * r_max + skin;
  // Widths across the cell: planes of constant s_x are spanned by b and c.
  const double width[3] = {c.L[0] * c.L[2] / std::hypot(c.L[2], c.xz), c.L[1], c.L[2]};
  int nb[3];
  for (int k = 0; k < 3; ++k) nb[k] = std::max(1, std::min(1024, static_cast<int>(width[k] / cutoff)));
  const HInv hi(c);
  std::vector<int> bin_of(n);
  const size_t nbins = static_cast<size_t>(nb[0]) * nb[1] * nb[2];
  std::vector<uint32_t> start(nbins + 1, 0), members(n);
  for (size_t i = 0; i < n; ++i) {
    double lam[3];
    hi.to_lamda(c, &s.x[3 * i], lam);
    int b[3];
    for (int k = 0; k < 3; ++k) b[k] = std::clamp(static_cast<int>(std::floor(lam[k] * nb[k])), 0, nb[k] - 1);
    bin_of[i] = (b[2] * nb[1] + b[1]) * nb[0] + b[0];
    ++start[bin_of[i] + 1];
  }
  for (size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) members[fill[bin_of[i]]++] = static_cast<uint32_t>(i);
  }

  // Each thread lists the pairs of a contiguous range of grains; the lists, joined in
  // thread order, are the serial list (the same for any thread count).
  const int nt = thread_count(n);
  std::vector<std::vector<uint32_t>> part_j(static_cast<size_t>(nt));
  std::vector<std::vector<int8_t>> part_shift(static_cast<size_t>(nt));
  out.offset.assign(n + 1, 0);
#pragma omp parallel num_threads(nt)
  {
    const auto t = static_cast<size_t>(omp_get_thread_num());
    std::vector<uint32_t>& pj = part_j[t];
    std::vector<int8_t>& ps = part_shift[t];
    const size_t i0 = n * t / static_cast<size_t>(nt), i1 = n * (t + 1) / static_cast<size_t>(nt);
    for (size_t i = i0; i < i1; ++i) {
      const size_t before = pj.size();
      const int b = bin_of[i];
      const int bx = b % nb[0], by = (b / nb[0]) % nb[1], bz = b / (nb[0] * nb[1]);
      const double* xi = &s.x[3 * i];
      const double ri = s.radius[i];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int cx = bx + dx, cy = by + dy, cz = bz + dz;
            const int sx = floor_div(cx, nb[0]), sy = floor_div(cy, nb[1]), sz = floor_div(cz, nb[2]);
            const int nbin = ((cz - sz * nb[2]) * nb[1] + (cy - sy * nb[1])) * nb[0] + (cx - sx * nb[0]);
            const double shx = sx * c.L[0] + sz * c.xz, shy = sy * c.L[1], shz = sz * c.L[2];
            for (uint32_t m = start[nbin]; m < start[nbin + 1]; ++m) {
              const uint32_t j = members[m];
              // Each pair once: under the smaller index, but under the larger one
              // through the z boundary. Grains are numbered roughly by height, so a
              // thread's run of grains is a slab and each slab lists the pairs with only
              // one neighbouring slab (the lowest, not both): the cross-thread pairs,
              // costly on VMs, fall evenly on the threads.
              if (j == i || (sz == 0) != (j > i)) continue;
              const double ddx = xi[0] - (s.x[3 * j] + shx);
              const double ddy = xi[1] - (s.x[3 * j + 1] + shy);
              const double ddz = xi[2] - (s.x[3 * j + 2] + shz);
              const double cut = ri + s.radius[j] + skin;
              if (ddx * ddx + ddy * ddy + ddz * ddz <= cut * cut) {
                pj.push_back(j);
                ps.push_back(static_cast<int8_t>(sx));
                ps.push_back(static_cast<int8_t>(sy));
                ps.push_back(static_cast<int8_t>(sz));
              }
            }
          }
      out.offset[i + 1] = static_cast<uint32_t>(pj.size() - before);
    }
  }
  for (size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.j.clear();
  out.shift.clear();
  for (size_t t = 0; t < part_j.size(); ++t) {
    out.j.insert(out.j.end(), part_j[t].begin(), part_j[t].end());
    out.shift.insert(out.shift.end(), part_shift[t].begin(), part_shift[t].end());
  }

  const size_t np = out.j.size();
  derive_pair_data(s, out);
  out.touching.assign(np, 0);
  out.history.assign(with_history ? 3 * np : 0, 0.0);
  carry_contacts(old, with_history, true, out);
}

void filter_pairs(const System& s, const PairList& outer, double delta, const PairList& old, PairList& out,
                  bool outer_rebuilt) {
  const size_t n = s.n;
  const double* __restrict x = s.x.data();
  const double lx = s.cell.L[0], ly = s.cell.L[1], lz = s.cell.L[2], xz = s.cell.xz;
  const int nt = thread_count(n);
  const uint32_t* __restrict ooff = outer.offset.data();
  const uint32_t* __restrict oj = outer.j.data();
  const int8_t* __restrict oshift = outer.shift.data();
  const uint8_t* __restrict ocode = outer.code.data();
  const double* __restrict orad = outer.radsum.data();
  // Two parallel passes (count, then fill at the prefix sums): the same list as a
  // serial filter, for any thread count. Raw restrict pointers throughout: each byte
  // store (keep, shift, code) could otherwise alias every vector's own pointers.
  std::vector<uint8_t> kept(outer.size());
  uint8_t* __restrict keep = kept.data();
  out.offset.assign(n + 1, 0);
  uint32_t* __restrict off = out.offset.data();
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t i = 0; i < n; ++i) {
    uint32_t count = 0;
    for (uint32_t p = ooff[i]; p < ooff[i + 1]; ++p) {
      const uint32_t j = oj[p];
      const int sx = oshift[3 * p], sy = oshift[3 * p + 1], sz = oshift[3 * p + 2];
      const double dx = x[3 * i] - (x[3 * j] + (sx * lx + sz * xz));
      const double dy = x[3 * i + 1] - (x[3 * j + 1] + sy * ly);
      const double dz = x[3 * i + 2] - (x[3 * j + 2] + sz * lz);
      const double cut = orad[p] + delta;
      const bool k = dx * dx + dy * dy + dz * dz <= cut * cut;
      keep[p] = k;
      count += k;
    }
    off[i + 1] = count;
  }
  for (size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  const size_t np = off[n];
  const bool with_history = !old.history.empty();
  out.j.resize(np);
  out.i.resize(np);
  out.shift.resize(3 * np);
  out.code.resize(np);
  out.radsum.resize(np);
  out.touching.resize(np);
  out.history.resize(with_history ? 3 * np : 0);
  uint32_t* __restrict nj = out.j.data();
  uint32_t* __restrict ni = out.i.data();
  int8_t* __restrict nshift = out.shift.data();
  uint8_t* __restrict ncode = out.code.data();
  double* __restrict nrad = out.radsum.data();
  uint8_t* __restrict ntouch = out.touching.data();
  double* __restrict nhist = out.history.data();
  // The kept pairs in order, their contact state cleared (the carry below sets it).
#pragma omp parallel for num_threads(nt) schedule(static)
  for (size_t i = 0; i < n; ++i) {
    uint32_t q = off[i];
    for (uint32_t p = ooff[i]; p < ooff[i + 1]; ++p) {
      if (!keep[p]) continue;
      nj[q] = oj[p];
      ni[q] = static_cast<uint32_t>(i);
      for (int k = 0; k < 3; ++k) nshift[3 * q + k] = oshift[3 * p + k];
      ncode[q] = ocode[p];
      nrad[q] = orad[p];
      ntouch[q] = 0;
      if (with_history)
        for (int k = 0; k < 3; ++k) nhist[3 * q + k] = 0.0;
      ++q;
    }
  }
  out.uniform = outer.uniform;
  out.radsum0 = outer.radsum0;
  out.meff0 = outer.meff0;
  // From one outer list, a pair keeps its grain: the search under the other one is
  // needed only across a rebuild.
  carry_contacts(old, with_history, outer_rebuilt, out);
  make_blocks(out);
}

void make_blocks(PairList& pl) {
  if (pl.offset.empty()) return;
  const size_t n = pl.offset.size() - 1;
  // Blocks of whole grains, as many as fit in ContactScratch::kBlock pairs.
  pl.block.assign(1, 0);
  for (size_t g = 0; g < n; ++g) {
    if (pl.offset[g + 1] - pl.offset[g] > ContactScratch::kBlock)
      throw std::runtime_error("a grain has more than " + std::to_string(ContactScratch::kBlock) +
                               " neighbours: the skin is far too large");
    if (pl.offset[g + 1] - pl.offset[pl.block.back()] > ContactScratch::kBlock) pl.block.push_back(static_cast<uint32_t>(g));
  }
  if (n > 0) pl.block.push_back(static_cast<uint32_t>(n));
}

void derive_pair_data(const System& s, PairList& pl) {
  const size_t np = pl.j.size();
  pl.i.resize(np);
  pl.code.resize(np);
  pl.radsum.resize(np);
  const size_t n = pl.offset.empty() ? 0 : pl.offset.size() - 1;
#pragma omp parallel for num_threads(thread_count(n)) schedule(static)
  for (size_t i = 0; i < n; ++i)
    for (uint32_t p = pl.offset[i]; p < pl.offset[i + 1]; ++p) {
      const uint32_t j = pl.j[p];
      pl.i[p] = static_cast<uint32_t>(i);
      pl.code[p] = static_cast<uint8_t>((pl.shift[3 * p] + 1) + 3 * (pl.shift[3 * p + 1] + 1) + 9 * (pl.shift[3 * p + 2] + 1));
      pl.radsum[p] = s.radius[i] + s.radius[j];
    }
  pl.uniform = s.n > 0 && std::all_of(s.radius.begin(), s.radius.end(), [&](double r) { return r == s.radius[0]; }) &&
               std::all_of(s.mass.begin(), s.mass.end(), [&](double m) { return m == s.mass[0]; });
  pl.radsum0 = pl.uniform ? 2 * s.radius[0] : 0;
  pl.meff0 = pl.uniform ? s.mass[0] * s.mass[0] / (s.mass[0] + s.mass[0]) : 0;
  make_blocks(pl);
}

size_t count_contacts_brute_force(const System& s) {
  size_t count = 0;
  const Cell& c = s.cell;
  for (size_t i = 0; i < s.n; ++i)
    for (size_t j = i + 1; j < s.n; ++j)
      for (int sz = -1; sz <= 1; ++sz)
        for (int sy = -1; sy <= 1; ++sy)
          for (int sx = -1; sx <= 1; ++sx) {
            const double dx = s.x[3 * i] - s.x[3 * j] - (sx * c.L[0] + sz * c.xz);
            const double dy = s.x[3 * i + 1] - s.x[3 * j + 1] - sy * c.L[1];
            const double dz = s.x[3 * i + 2] - s.x[3 * j + 2] - sz * c.L[2];
            const double rs = s.radius[i] + s.radius[j];
            if (dx * dx + dy * dy + dz * dz < rs * rs) ++count;
          }
  return count;
}

}  // namespace grantraj::gen
