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

// The periodic shift of a neighbouring bin's index a in [-1, n]: -1, 0 or 1.
int wrap_shift(int a, int n) { return a < 0 ? -1 : (a >= n ? 1 : 0); }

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
  ListScratch scratch;
  build_pairs(s, skin, with_history, old, out, scratch);
}

void build_pairs(const System& s, double skin, bool with_history, const PairList& old, PairList& out,
                 ListScratch& w) {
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
  std::vector<int>& bin_of = w.bin_of;
  bin_of.resize(n);
  const size_t nbins = static_cast<size_t>(nb[0]) * nb[1] * nb[2];
  std::vector<uint32_t>& start = w.start;
  std::vector<uint32_t>& members = w.members;
  start.assign(nbins + 1, 0);
  members.resize(n);
  for (size_t i = 0; i < n; ++i) {
    double lam[3];
    hi.to_lamda(c, &s.x[3 * i], lam);
    int b[3];
    for (int k = 0; k < 3; ++k) b[k] = std::clamp(static_cast<int>(std::floor(lam[k] * nb[k])), 0, nb[k] - 1);
    bin_of[i] = (b[2] * nb[1] + b[1]) * nb[0] + b[0];
    ++start[bin_of[i] + 1];
  }
  uint32_t most = 0;  // the fullest bin
  for (size_t b = 0; b < nbins; ++b) {
    most = std::max(most, start[b + 1]);
    start[b + 1] += start[b];
  }
  // The members' positions and radii in bin order: a bin's candidates are consecutive.
  std::vector<double>& bx = w.x;
  std::vector<double>& br = w.radius;
  bx.resize(3 * n);
  br.resize(n);
  {
    std::vector<uint32_t>& fill = w.fill;
    fill.assign(start.begin(), start.end() - 1);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t m = fill[bin_of[i]]++;
      members[m] = static_cast<uint32_t>(i);
      for (int k = 0; k < 3; ++k) bx[3 * m + k] = s.x[3 * i + k];
      br[m] = s.radius[i];
    }
  }

  // Each thread lists the pairs of a contiguous range of grains; the lists, joined in
  // thread order, are the serial list (the same for any thread count).
  const int nt = thread_count(n);
  std::vector<std::vector<uint32_t>>& part_j = w.j;
  std::vector<std::vector<int8_t>>& part_shift = w.shift;
  part_j.resize(static_cast<size_t>(nt));
  part_shift.resize(static_cast<size_t>(nt));
  out.offset.assign(n + 1, 0);
  const size_t room = 27 * static_cast<size_t>(most);  // one grain's candidates at most
#pragma omp parallel num_threads(nt)
  {
    const auto t = static_cast<size_t>(omp_get_thread_num());
    std::vector<uint32_t>& pj = part_j[t];
    std::vector<int8_t>& ps = part_shift[t];
    const size_t i0 = n * t / static_cast<size_t>(nt), i1 = n * (t + 1) / static_cast<size_t>(nt);
    size_t len = 0;
    pj.resize(pj.capacity());
    ps.resize(3 * pj.size());
    for (size_t i = i0; i < i1; ++i) {
      // Every candidate is written and the kept ones advance the end: no branch on the
      // distance test, which is taken for about one candidate in twenty.
      if (pj.size() < len + room) {
        pj.resize(2 * (len + room));
        ps.resize(3 * pj.size());
      }
      uint32_t* __restrict oj = pj.data();
      int8_t* __restrict os = ps.data();
      const size_t before = len;
      const int b = bin_of[i];
      const int bx0 = b % nb[0], by0 = (b / nb[0]) % nb[1], bz0 = b / (nb[0] * nb[1]);
      const double xi0 = s.x[3 * i], xi1 = s.x[3 * i + 1], xi2 = s.x[3 * i + 2];
      const double ri = s.radius[i];
      const auto ii = static_cast<uint32_t>(i);
      // A row of three bins (dx = -1, 0, 1) away from the x boundary is one run of
      // members; the order of the candidates is that of the three bins in turn.
      const bool whole_row = bx0 >= 1 && bx0 + 1 < nb[0];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy) {
          const int cy = by0 + dy, cz = bz0 + dz;
          const int sy = wrap_shift(cy, nb[1]), sz = wrap_shift(cz, nb[2]);
          const int row = ((cz - sz * nb[2]) * nb[1] + (cy - sy * nb[1])) * nb[0];
          const double shy = sy * c.L[1], shz = sz * c.L[2];
          // Each pair once: under the smaller index, but under the larger one through
          // the z boundary. Grains are numbered roughly by height, so a thread's run of
          // grains is a slab and each slab lists the pairs with only one neighbouring
          // slab (the lowest, not both): the cross-thread pairs, costly on VMs, fall
          // evenly on the threads.
          const bool above = sz == 0;
          const auto scan = [&](uint32_t m0, uint32_t m1, int sx) {
            const double shx = sx * c.L[0] + sz * c.xz;
            for (uint32_t m = m0; m < m1; ++m) {
              const uint32_t j = members[m];
              const double ddx = xi0 - (bx[3 * m] + shx);
              const double ddy = xi1 - (bx[3 * m + 1] + shy);
              const double ddz = xi2 - (bx[3 * m + 2] + shz);
              const double cut = ri + br[m] + skin;
              const bool keep = ((j > ii) == above) & (ddx * ddx + ddy * ddy + ddz * ddz <= cut * cut);
              oj[len] = j;
              os[3 * len] = static_cast<int8_t>(sx);
              os[3 * len + 1] = static_cast<int8_t>(sy);
              os[3 * len + 2] = static_cast<int8_t>(sz);
              len += keep;
            }
          };
          if (whole_row) {
            scan(start[row + bx0 - 1], start[row + bx0 + 2], 0);
          } else {
            for (int dx = -1; dx <= 1; ++dx) {
              const int cx = bx0 + dx, sx = wrap_shift(cx, nb[0]);
              const int b1 = row + cx - sx * nb[0];
              scan(start[b1], start[b1 + 1], sx);
            }
          }
        }
      out.offset[i + 1] = static_cast<uint32_t>(len - before);
    }
    pj.resize(len);
    ps.resize(3 * len);
  }
  for (size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.j.clear();
  out.shift.clear();
  for (size_t t = 0; t < static_cast<size_t>(nt); ++t) {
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
                  bool outer_rebuilt, ListScratch& scratch) {
  const size_t n = s.n;
  const double* __restrict x = s.x.data();
  const double lx = s.cell.L[0], ly = s.cell.L[1], lz = s.cell.L[2], xz = s.cell.xz;
  const int nt = thread_count(n);
  const uint32_t* __restrict ooff = outer.offset.data();
  const uint32_t* __restrict oj = outer.j.data();
  const int8_t* __restrict oshift = outer.shift.data();
  const uint8_t* __restrict ocode = outer.code.data();
  const double* __restrict orad = outer.radsum.data();
  const uint32_t* __restrict oi = outer.i.data();
  const bool with_history = !old.history.empty();
  // From one outer list, the old inner list's pairs are known by their outer index: its
  // contact state is found by merging the two lists' indices. Across a rebuild (or
  // without the indices), by a search.
  const bool merge = !outer_rebuilt && old.offset.size() == n + 1 && old.src.size() == old.size();
  const uint32_t* __restrict poff = old.offset.data();
  const uint32_t* __restrict pj = old.j.data();
  const uint32_t* __restrict psrc = old.src.data();
  const uint8_t* __restrict ptouch = old.touching.data();
  const double* __restrict phist = old.history.data();
  // Room for every outer pair, kept from one filter to the next: each fresh page costs
  // a fault of several microseconds on a VM.
  for (auto* v : {&out.j, &out.i, &out.src}) v->reserve(outer.size());
  out.code.reserve(outer.size());
  out.touching.reserve(outer.size());
  out.radsum.reserve(outer.size());
  out.shift.reserve(3 * outer.size());
  if (with_history) out.history.reserve(3 * outer.size());
  scratch.kept.resize(outer.size());
  uint32_t* __restrict sel = scratch.kept.data();
  out.offset.resize(n + 1);
  uint32_t* __restrict off = out.offset.data();
  off[0] = 0;
  uint32_t total[ContactScratch::kMaxThreads + 1] = {};
  bool lost[ContactScratch::kMaxThreads] = {};  // an old pair that is not its outer pair: the merge's premise broken
  // One region: each thread filters a run of grains (the outer indices it keeps, then
  // the new pairs from its base), so the list is the serial filter's for any thread
  // count. Raw restrict pointers throughout: each byte store could otherwise alias
  // every vector's own pointers.
#pragma omp parallel num_threads(nt)
  {
    const auto t = static_cast<size_t>(omp_get_thread_num()), m = static_cast<size_t>(nt);
    const size_t g0 = n * t / m, g1 = n * (t + 1) / m;
    // Written for every pair and advanced by the kept ones, in the thread's own part
    // of sel (the k-th pair's entry is at most its k-th slot): no branch.
    uint32_t* __restrict mine = sel + ooff[g0];
    uint32_t count = 0;
    for (size_t i = g0; i < g1; ++i) {
      for (uint32_t p = ooff[i]; p < ooff[i + 1]; ++p) {
        const uint32_t j = oj[p];
        const int sx = oshift[3 * p], sy = oshift[3 * p + 1], sz = oshift[3 * p + 2];
        const double dx = x[3 * i] - (x[3 * j] + (sx * lx + sz * xz));
        const double dy = x[3 * i + 1] - (x[3 * j + 1] + sy * ly);
        const double dz = x[3 * i + 2] - (x[3 * j + 2] + sz * lz);
        const double cut = orad[p] + delta;
        mine[count] = p;
        count += dx * dx + dy * dy + dz * dz <= cut * cut;
      }
      off[i + 1] = count;  // within the thread's run; made absolute below
    }
    total[t + 1] = count;
#pragma omp barrier
#pragma omp single
    {
      for (size_t u = 0; u < m; ++u) total[u + 1] += total[u];
      const size_t np = total[m];
      out.j.resize(np);
      out.i.resize(np);
      out.src.resize(np);
      out.shift.resize(3 * np);
      out.code.resize(np);
      out.radsum.resize(np);
      out.touching.resize(np);
      out.history.resize(with_history ? 3 * np : 0);
    }
    const uint32_t base = total[t];
    for (size_t i = g0; i < g1; ++i) off[i + 1] += base;
    uint32_t* __restrict nj = out.j.data() + base;
    uint32_t* __restrict ni = out.i.data() + base;
    uint32_t* __restrict nsrc = out.src.data() + base;
    int8_t* __restrict nshift = out.shift.data() + 3 * size_t{base};
    uint8_t* __restrict ncode = out.code.data() + base;
    double* __restrict nrad = out.radsum.data() + base;
    uint8_t* __restrict ntouch = out.touching.data() + base;
    double* __restrict nhist = out.history.data() + (with_history ? 3 * size_t{base} : 0);
    // The kept pairs, their contact state cleared.
    for (uint32_t q = 0; q < count; ++q) {
      const uint32_t p = mine[q];
      nj[q] = oj[p];
      ni[q] = oi[p];
      nsrc[q] = p;
      for (int k = 0; k < 3; ++k) nshift[3 * q + k] = oshift[3 * p + k];
      ncode[q] = ocode[p];
      nrad[q] = orad[p];
      ntouch[q] = 0;
    }
    if (with_history)
      for (uint32_t q = 0; q < 3 * count; ++q) nhist[q] = 0.0;
    // The touching old pairs of these grains, matched to the new ones by outer index
    // (both ascending).
    if (merge) {
      uint32_t q = 0;
      for (uint32_t r = poff[g0]; r < poff[g1]; ++r) {
        if (!ptouch[r]) continue;
        const uint32_t p = psrc[r];
        if (p >= ooff[g1] || oj[p] != pj[r]) lost[t] = true;
        while (q < count && nsrc[q] < p) ++q;
        if (q == count || nsrc[q] != p) continue;
        ntouch[q] = 1;
        if (with_history)
          for (int k = 0; k < 3; ++k) nhist[3 * q + k] = phist[3 * r + k];
      }
    }
  }
  if (std::any_of(lost, lost + nt, [](bool l) { return l; }))
    throw std::logic_error("filter_pairs: the old inner list's outer indices do not match the outer list");
  out.uniform = outer.uniform;
  out.radsum0 = outer.radsum0;
  out.meff0 = outer.meff0;
  if (!merge) carry_contacts(old, with_history, outer_rebuilt, out);
  make_blocks(out);
}

bool link_to_outer(const PairList& outer, PairList& inner) {
  const size_t n = inner.offset.size() - 1;
  if (inner.offset.empty() || outer.offset.size() != n + 1) return false;
  inner.src.resize(inner.size());
  for (size_t i = 0; i < n; ++i) {
    uint32_t p = outer.offset[i];
    for (uint32_t q = inner.offset[i]; q < inner.offset[i + 1]; ++q, ++p) {
      while (p < outer.offset[i + 1] &&
             (outer.j[p] != inner.j[q] || !std::equal(&outer.shift[3 * p], &outer.shift[3 * p] + 3, &inner.shift[3 * q])))
        ++p;
      if (p == outer.offset[i + 1]) return false;
      inner.src[q] = p;
    }
  }
  return true;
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

}  // namespace grantraj::gen
