#include "grantraj/steinhardt.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <numbers>
#include <stdexcept>
#include <string>

#include "grantraj/cell_list.hpp"
#include "grantraj/error.hpp"

namespace grantraj {

SphericalHarmonics::SphericalHarmonics(int l) : l_(l) {
  if (l < 0 || l > 128) throw std::invalid_argument("SphericalHarmonics: l must be in 0..128");
  const size_t w = static_cast<size_t>(l) + 1;
  pmm_.resize(w);
  a_.assign(w * w, 0);
  b_.assign(w * w, 0);
  double prod = 1;  // prod_{i=1..m} (2i-1)/(2i), accumulated without factorials
  for (int m = 0; m <= l; ++m) {
    if (m > 0) prod *= (2.0 * m - 1) / (2.0 * m);
    pmm_[m] = (m % 2 ? -1.0 : 1.0) * std::sqrt((2.0 * m + 1) / (4 * std::numbers::pi) * prod);
    // a_k = sqrt((4k^2-1)/(k^2-m^2)); p_k = a_k (x p_{k-1} - p_{k-2}/a_{k-1}), a_{m+1} = sqrt(2m+3).
    double prev = 0;
    for (int k = m + 1; k <= l; ++k) {
      const double a =
          std::sqrt((4.0 * k * k - 1) / (static_cast<double>(k) * k - static_cast<double>(m) * m));
      a_[m * w + k] = a;
      b_[m * w + k] = k == m + 1 ? 0 : a / prev;
      prev = a;
    }
  }
}

void SphericalHarmonics::evaluate(const Eigen::Vector3d& r, std::complex<double>* out) const {
  std::fill(out, out + l_ + 1, std::complex<double>(0, 0));
  accumulate(r, out);
}

void SphericalHarmonics::accumulate(const Eigen::Vector3d& r, std::complex<double>* out) const {
  const double inv = 1 / r.norm();
  const double x = r.z() * inv;                            // cos(theta)
  const std::complex<double> w(r.x() * inv, r.y() * inv);  // sin(theta) e^{i phi}
  std::complex<double> wm(1, 0);
  const size_t width = static_cast<size_t>(l_) + 1;
  for (int m = 0; m <= l_; ++m) {
    const double* a = &a_[m * width];
    const double* b = &b_[m * width];
    double pk2 = 0, pk1 = pmm_[m];  // p_{k-2}, p_{k-1}, from k - 1 = m upwards
    for (int k = m + 1; k <= l_; ++k) {
      const double p = a[k] * x * pk1 - b[k] * pk2;
      pk2 = pk1;
      pk1 = p;
    }
    out[m] += pk1 * wm;
    wm *= w;
  }
}

double steinhardt_norm(int l, const std::complex<double>* qlm) {
  double s = std::norm(qlm[0]);
  for (int m = 1; m <= l; ++m) s += 2 * std::norm(qlm[m]);
  return std::sqrt(4 * std::numbers::pi / (2.0 * l + 1) * s);
}

namespace {

// sum over bonded pairs of (w_ij +- w_ji)^2, w_ij = 1/N_b(i) when j is a partner of i:
// counted^2 E[Q_l^2] when the bond directions are uniform and independent. A bond i-j in
// both lists enters q_lm twice, with Y(-r) = (-1)^l Y(r). Row order: the same bits always.
double random_bond_q2(const std::vector<std::vector<uint32_t>>& partners, const std::vector<uint32_t>& nb, int l) {
  const double sign = l % 2 == 0 ? 1.0 : -1.0;
  double e = 0;
  for (size_t i = 0; i < partners.size(); ++i)
    for (const uint32_t j : partners[i]) {
      const auto& pj = partners[j];
      const bool mutual = std::binary_search(pj.begin(), pj.end(), static_cast<uint32_t>(i));
      if (mutual && j < i) continue;  // the pair once
      const double w = 1.0 / nb[i] + (mutual ? sign / nb[j] : 0.0);
      e += w * w;
    }
  return e;
}

}  // namespace

SteinhardtResult steinhardt(const Box& box, const double* positions, size_t n, const SteinhardtOptions& opt) {
  if (opt.l < 0 || opt.l > 128) throw std::invalid_argument("steinhardt: l must be in 0..128");
  const bool by_cutoff = opt.cutoff > 0;
  if (!by_cutoff && opt.neighbours == 0) throw std::invalid_argument("steinhardt: no neighbours requested");
  SteinhardtResult res;
  res.l = opt.l;
  if (n == 0) return res;
  const double volume = std::abs(box.edges.determinant());
  if (!(volume > 0) || !std::isfinite(volume))
    throw DataError(
        "the cell is degenerate (zero volume or non-finite edges); q_l needs a 3-D periodic cell");

  // Nearest-neighbour mode: bins sized so that a sphere holding ~1.5 N_b particles at
  // the mean density fits the 27 bins around a particle; sparser spots grow the radius.
  double bin_radius = opt.cutoff;
  if (!by_cutoff) {
    const double density = static_cast<double>(n) / volume;
    bin_radius = std::cbrt(3 * 1.5 * static_cast<double>(opt.neighbours) / (4 * std::numbers::pi * density));
  }
  const CellList cells(box, positions, n, bin_radius);
  const SphericalHarmonics ylm(opt.l);
  const size_t w = static_cast<size_t>(opt.l) + 1;
  std::vector<std::complex<double>> qlm(n * w);
  res.q.assign(n, std::numeric_limits<double>::quiet_NaN());
  res.bonds.assign(n, 0);
  std::vector<std::vector<uint32_t>> partners(n);  // for the random baseline
  std::atomic<size_t> coincident{n};  // lowest row with a zero-length bond

  // Threads only where they pay: waking them costs more than a small frame's work.
  // An exception must not leave the parallel region: the first is kept and rethrown.
  std::exception_ptr failure;
#pragma omp parallel if (n >= 4096)
  {
    std::vector<Bond> bonds;
#pragma omp for schedule(dynamic, 256)
    for (size_t slot = 0; slot < n; ++slot) {
      const size_t i = cells.order()[slot];  // bin order: cache-friendly queries
      try {
        if (by_cutoff) {
          bonds.clear();
          cells.within(i, opt.cutoff, bonds);
        } else {
          cells.nearest(i, opt.neighbours, bonds);
        }
        std::complex<double>* out = &qlm[i * w];
        bool zero = false;
        for (const Bond& bd : bonds) {
          if (bd.r2 == 0)
            zero = true;
          else
            ylm.accumulate(bd.r, out);
        }
        if (zero) {
          size_t cur = coincident.load();
          while (i < cur && !coincident.compare_exchange_weak(cur, i)) {
          }
          continue;
        }
        res.bonds[i] = static_cast<uint32_t>(bonds.size());
        if (bonds.empty()) continue;
        partners[i].reserve(bonds.size());
        for (const Bond& bd : bonds) partners[i].push_back(static_cast<uint32_t>(bd.j));
        std::sort(partners[i].begin(), partners[i].end());
        const double inv = 1.0 / static_cast<double>(bonds.size());
        for (size_t m = 0; m < w; ++m) out[m] *= inv;
        res.q[i] = steinhardt_norm(opt.l, out);
      } catch (...) {
#pragma omp critical(grantraj_steinhardt_failure)
        if (!failure) failure = std::current_exception();
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (coincident.load() < n) {
    const size_t i = coincident.load();
    std::vector<Bond> bonds;
    cells.within(i, by_cutoff ? opt.cutoff : bin_radius, bonds);
    size_t j = i;
    for (const Bond& bd : bonds)
      if (bd.r2 == 0) j = bd.j;
    const auto name = [&](size_t r) {
      return opt.ids ? "id " + std::to_string(opt.ids[r]) : "row " + std::to_string(r);
    };
    throw DataError("particles " + name(i) + " and " + name(j) +
                    " are at the same position (a zero-length bond has no direction)");
  }

  // The averages, serially in row order: the same bits for any thread count.
  std::vector<std::complex<double>> sum(w);
  double qs = 0, bs = 0;
  for (size_t i = 0; i < n; ++i) {
    if (res.bonds[i] == 0) {
      ++res.isolated;
      continue;
    }
    ++res.counted;
    for (size_t m = 0; m < w; ++m) sum[m] += qlm[i * w + m];
    qs += res.q[i];
    bs += res.bonds[i];
  }
  if (res.counted > 0) {
    const double c = static_cast<double>(res.counted);
    for (auto& s : sum) s /= c;
    res.Q = steinhardt_norm(opt.l, sum.data());
    res.q_mean = qs / c;
    res.bonds_mean = bs / c;
    double v = 0;
    for (size_t i = 0; i < n; ++i)
      if (res.bonds[i] > 0) v += (res.q[i] - res.q_mean) * (res.q[i] - res.q_mean);
    res.q_std = res.counted > 1 ? std::sqrt(v / (c - 1)) : 0.0;
    res.Q_random = std::sqrt(random_bond_q2(partners, res.bonds, opt.l)) / c;
  }
  if (opt.keep_qlm) res.qlm = std::move(qlm);
  return res;
}

}  // namespace grantraj
