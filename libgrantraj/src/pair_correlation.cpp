#include "grantraj/pair_correlation.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "grantraj/cell_list.hpp"
#include "grantraj/error.hpp"
#include "grantraj/spectrum.hpp"

namespace grantraj {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Sums = PairCorrelationEstimator::Sums;
enum Part { kTotal = 0, kLongitudinal = 1, kTransverse = 2 };

// One frame's pair search, shared by its chunks.
struct FrameSearch {
  const CellList& cells;
  const double* dv;
  double dr, radius;  // radius = bins * dr
  size_t bins;
  bool shortest_only;  // radius above half a width: a pair may have several images within it
};

// Keeps each neighbour's shortest image (the minimum image); ties keep the first found.
void keep_shortest_images(std::vector<Bond>& bonds) {
  std::stable_sort(bonds.begin(), bonds.end(),
                   [](const Bond& a, const Bond& b) { return a.j != b.j ? a.j < b.j : a.r2 < b.r2; });
  bonds.erase(
      std::unique(bonds.begin(), bonds.end(), [](const Bond& a, const Bond& b) { return a.j == b.j; }),
      bonds.end());
}

// The unordered pairs (j > i) of the rows in slots [begin, end) of the bin order, into
// out[3][bins]: count, S, S_L.
void sum_rows(const FrameSearch& fs, size_t begin, size_t end, std::vector<Bond>& bonds, double* out) {
  const size_t R = fs.bins;
  for (size_t slot = begin; slot < end; ++slot) {
    const uint32_t i = fs.cells.order()[slot];
    bonds.clear();
    fs.cells.within(i, fs.radius, bonds);
    if (fs.shortest_only) keep_shortest_images(bonds);
    const Eigen::Map<const Eigen::Vector3d> vi(fs.dv + 3 * static_cast<size_t>(i));
    for (const Bond& b : bonds) {
      if (b.j <= i) continue;  // the other order adds the same numbers (r -> -r)
      if (b.r2 == 0)
        throw DataError("grains " + std::to_string(i) + " and " + std::to_string(b.j) +
                        " are at the same place: their pair has no direction");
      const Eigen::Map<const Eigen::Vector3d> vj(fs.dv + 3 * static_cast<size_t>(b.j));
      const size_t bin = std::min(static_cast<size_t>(std::sqrt(b.r2) / fs.dr), R - 1);
      out[bin] += 1;
      out[R + bin] += vi.dot(vj);
      out[2 * R + bin] += vi.dot(b.r) * vj.dot(b.r) / b.r2;
    }
  }
}

// One frame's ordered-pair sums added to s. The rows are cut into chunks that depend on
// n and the bins only; each chunk sums on its own and the chunks are added in order, so
// the bits do not depend on the threads. Exceptions stay inside the parallel region
// (the first chunk's is rethrown: the same message for any thread count).
void add_pairs(const FrameSearch& fs, size_t n, Sums& s) {
  const size_t R = fs.bins, width = 3 * R;
  const size_t max_chunks = std::max<size_t>(1, (size_t{1} << 22) / width);  // partial sums <= 32 MiB
  const size_t chunks = std::clamp<size_t>((n + 255) / 256, 1, max_chunks);
  const size_t rows = (n + chunks - 1) / chunks;
  std::vector<double> part(chunks * width, 0.0);
  std::vector<std::exception_ptr> failed(chunks);
#pragma omp parallel if (n >= 2048)
  {
    std::vector<Bond> bonds;
#pragma omp for schedule(dynamic, 1)
    for (size_t c = 0; c < chunks; ++c) {
      try {
        sum_rows(fs, std::min(n, c * rows), std::min(n, (c + 1) * rows), bonds, &part[c * width]);
      } catch (...) {
        failed[c] = std::current_exception();
      }
    }
  }
  for (const auto& e : failed)
    if (e) std::rethrow_exception(e);
  std::vector<double>* dst[3] = {&s.count, &s.total, &s.longitudinal};
  for (size_t c = 0; c < chunks; ++c)
    for (size_t q = 0; q < 3; ++q)
      for (size_t b = 0; b < R; ++b) (*dst[q])[b] += 2 * part[c * width + q * R + b];
}

// f, f_L or f_T per bin from the sums (NaN without pairs or without fluctuations).
std::vector<double> coefficients(const Sums& s, Part part) {
  const double variance = s.dv2 / s.grains;
  const double norm = part == kTotal ? variance : variance / 3;
  std::vector<double> f(s.count.size(), kNaN);
  if (!(norm > 0)) return f;
  for (size_t b = 0; b < f.size(); ++b) {
    if (!(s.count[b] > 0)) continue;
    const double sum = part == kTotal          ? s.total[b]
                       : part == kLongitudinal ? s.longitudinal[b]
                                               : 0.5 * (s.total[b] - s.longitudinal[b]);
    f[b] = sum / s.count[b] / norm;
  }
  return f;
}

struct Curve {
  std::vector<double>& f;
  std::vector<double>& error;
  double& length;
  double& length_error;
  double& crossing;
};

// One coefficient, its length and their block errors (a bin's error over the blocks
// in which it holds pairs).
// The curve the length integrates: f with the sparse bins left out (bridged like empty
// ones). A bin holding under kSparse of the fullest bin's pairs is the odd overlapping
// pair below contact; a handful of pairs there would set the crossing (at phi 0.52,
// e_n 0.9: f = -0.61 from a bin at 0.875 d, L 0.27 d instead of about 0.7 d).
constexpr double kSparse = 0.01;
std::vector<double> without_sparse(std::vector<double> f, const Sums& all) {
  const double fullest = *std::max_element(all.count.begin(), all.count.end());
  for (size_t b = 0; b < f.size(); ++b)
    if (all.count[b] < kSparse * fullest) f[b] = kNaN;
  return f;
}

void fill_curve(const std::vector<double>& r, const Sums& all, const std::vector<const Sums*>& blocks,
                Part part, Curve out) {
  out.f = coefficients(all, part);
  out.length = integral_from_contact(r, without_sparse(out.f, all), &out.crossing);
  std::vector<std::vector<double>> fb;
  std::vector<double> lb;
  for (const Sums* b : blocks) {
    fb.push_back(coefficients(*b, part));
    lb.push_back(integral_from_contact(r, without_sparse(fb.back(), all)));
  }
  out.length_error = block_stats(lb).second;
  out.error.assign(r.size(), kNaN);
  std::vector<double> x;
  for (size_t k = 0; k < r.size(); ++k) {
    x.clear();
    for (const auto& f : fb)
      if (std::isfinite(f[k])) x.push_back(f[k]);
    out.error[k] = block_stats(x).second;
  }
}

}  // namespace

double integral_from_contact(const std::vector<double>& r, const std::vector<double>& f, double* crossing) {
  if (r.size() != f.size()) throw std::invalid_argument("integral_from_contact: r and f differ in size");
  if (crossing) *crossing = kNaN;
  double r0 = 0, f0 = 1, sum = 0;  // f0 > 0 until the crossing, so t below is in (0, 1]
  bool any = false;
  for (size_t b = 0; b < r.size(); ++b) {
    if (!std::isfinite(f[b])) continue;  // an empty bin: bridged
    any = true;
    const double h = r[b] - r0;
    if (f[b] <= 0) {
      const double t = f0 / (f0 - f[b]);
      if (crossing) *crossing = r0 + t * h;
      return sum + 0.5 * f0 * t * h;
    }
    sum += 0.5 * (f0 + f[b]) * h;
    r0 = r[b];
    f0 = f[b];
  }
  return any ? sum : kNaN;
}

PairCorrelationEstimator::PairCorrelationEstimator(const PairCorrelationOptions& opt, size_t frames)
    : opt_(opt), frames_(frames), blocks_(std::max<size_t>(1, std::min(opt.blocks, frames))) {
  if (frames == 0) throw std::invalid_argument("PairCorrelationEstimator: no frames");
  if (!(opt.r_max > 0) || !std::isfinite(opt.r_max))
    throw DataError("the largest pair separation r_max must be positive and finite, got " +
                    std::to_string(opt.r_max));
  if (!(opt.dr > 0) || !(opt.dr <= opt.r_max))
    throw DataError("the bin width dr must be positive and at most r_max, got dr = " +
                    std::to_string(opt.dr) + " for r_max = " + std::to_string(opt.r_max));
  const double bins = std::floor(opt.r_max / opt.dr * (1 + 1e-12));
  if (bins > 1e7) throw DataError("r_max / dr asks for more than 1e7 bins");
  bins_ = static_cast<size_t>(bins);
  block_.resize(blocks_);
  for (Sums& s : block_) {
    s.count.assign(bins_, 0.0);
    s.total.assign(bins_, 0.0);
    s.longitudinal.assign(bins_, 0.0);
  }
}

void PairCorrelationEstimator::add(const Box& box, const double* x, const double* dv, size_t n) {
  if (added_ >= frames_) throw std::logic_error("PairCorrelationEstimator: more frames than announced");
  if (n > 0 && (x == nullptr || dv == nullptr))
    throw std::invalid_argument("PairCorrelationEstimator: no data");
  double dv2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Map<const Eigen::Vector3d> v(dv + 3 * i);
    if (!v.allFinite())
      throw DataError("the fluctuation velocity of row " + std::to_string(i) + " is not finite");
    dv2 += v.squaredNorm();
  }
  Sums& s = block_[added_ * blocks_ / frames_];
  if (n > 1) {
    const double radius = static_cast<double>(bins_) * opt_.dr;
    // Bins of a quarter of the radius: the 9^3 bins a query visits hold ~4x its sphere.
    const CellList cells(box, x, n, radius / 4);
    const auto w = cells.widths();
    const FrameSearch fs{cells, dv, opt_.dr, radius, bins_, radius > 0.5 * std::min({w[0], w[1], w[2]})};
    add_pairs(fs, n, s);
  }
  s.dv2 += dv2;
  s.grains += static_cast<double>(n);
  ++s.frames;
  ++added_;
}

PairCorrelationEstimator::Sums PairCorrelationEstimator::totals() const {
  Sums all = block_[0];
  for (size_t b = 1; b < block_.size(); ++b) {
    for (size_t k = 0; k < bins_; ++k) {
      all.count[k] += block_[b].count[k];
      all.total[k] += block_[b].total[k];
      all.longitudinal[k] += block_[b].longitudinal[k];
    }
    all.dv2 += block_[b].dv2;
    all.grains += block_[b].grains;
    all.frames += block_[b].frames;
  }
  return all;
}

PairCorrelationResult PairCorrelationEstimator::result() const {
  if (added_ == 0) throw std::logic_error("PairCorrelationEstimator: no frames added");
  PairCorrelationResult res;
  res.dr = opt_.dr;
  res.r_max = static_cast<double>(bins_) * opt_.dr;
  res.frames = added_;
  const Sums all = totals();
  res.variance = all.dv2 / all.grains;
  res.r.resize(bins_);
  res.pairs.resize(bins_);
  for (size_t k = 0; k < bins_; ++k) {
    res.r[k] = (static_cast<double>(k) + 0.5) * opt_.dr;
    res.pairs[k] = all.count[k] / static_cast<double>(added_);
  }
  std::vector<const Sums*> blocks;
  for (const Sums& b : block_)
    if (b.frames > 0) blocks.push_back(&b);
  res.blocks = blocks.size();
  fill_curve(res.r, all, blocks, kTotal, {res.f, res.f_error, res.length, res.length_error, res.crossing});
  fill_curve(res.r, all, blocks, kLongitudinal,
             {res.f_longitudinal, res.f_longitudinal_error, res.length_longitudinal,
              res.length_longitudinal_error, res.crossing_longitudinal});
  fill_curve(res.r, all, blocks, kTransverse,
             {res.f_transverse, res.f_transverse_error, res.length_transverse, res.length_transverse_error,
              res.crossing_transverse});
  return res;
}

}  // namespace grantraj
