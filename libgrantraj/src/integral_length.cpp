#include "grantraj/integral_length.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace grantraj {

double integral_to_first_zero(const double* R, size_t n, double dr, double* crossing) {
  if (crossing) *crossing = std::nan("");
  if (n == 0 || !(R[0] > 0)) return std::nan("");
  double sum = 0;
  for (size_t j = 1; j < n; ++j) {
    const double a = R[j - 1] / R[0], b = R[j] / R[0];
    if (!std::isfinite(b)) return std::nan("");
    if (b <= 0) {
      // Linear between the samples: the crossing at a/(a - b) of the step.
      const double t = a / (a - b);
      sum += 0.5 * a * t * dr;
      if (crossing) *crossing = (static_cast<double>(j - 1) + t) * dr;
      return sum;
    }
    sum += 0.5 * (a + b) * dr;
  }
  return sum;
}

CorrelationEstimator::CorrelationEstimator(const CorrelationOptions& opt, size_t frames)
    : opt_(opt), frames_(frames), blocks_(std::max<size_t>(1, std::min(opt.blocks, frames))) {
  if (frames == 0) throw std::invalid_argument("CorrelationEstimator: no frames");
  lines_.resize(blocks_);
  iso_.assign(blocks_, {0, 0});
  block_frames_.assign(blocks_, 0);
}

void CorrelationEstimator::setup(const Box& box, const std::array<size_t, 3>& grid) {
  // The cell's extent along each axis: Lx, Ly, Lz of a LAMMPS (restricted) cell, else
  // the edge lengths.
  std::array<double, 3> len{};
  for (int i = 0; i < 3; ++i) len[i] = box.is_restricted() ? box.edges(i, i) : box.edges.row(i).norm();
  dr_ = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) dr_ = std::min(dr_, len[i] / static_cast<double>(grid[i]));
  for (int i = 0; i < 3; ++i) {
    r_max_[i] = len[i] / 2;
    nr_ = std::max(nr_, static_cast<size_t>(std::floor(r_max_[i] / dr_ * (1 + 1e-12))) + 1);
  }
}

void CorrelationEstimator::add(const VelocityField& field) {
  if (added_ >= frames_) throw std::logic_error("CorrelationEstimator: more frames than announced");
  if (nr_ == 0) setup(field.box(), field.grid());
  // The floor from the first frame's cell (under MPI every rank's first; gather() keeps rank 0's).
  if (added_ == 0) field.correlation_lines(opt_.field, dr_, nr_, white_, white_iso_, true);
  std::vector<double> lines;
  std::array<double, 2> iso{};
  field.correlation_lines(opt_.field, dr_, nr_, lines, iso);
  if (!comm_) return accumulate(lines.data(), lines.size(), iso);
  records_.insert(records_.end(), lines.begin(), lines.end());
  records_.insert(records_.end(), iso.begin(), iso.end());
  ++added_;
}

void CorrelationEstimator::accumulate(const double* lines, size_t n, const std::array<double, 2>& iso) {
  const size_t b = added_ * blocks_ / frames_;
  if (lines_[b].empty()) lines_[b].assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) lines_[b][i] += lines[i];
  iso_[b][0] += iso[0];
  iso_[b][1] += iso[1];
  ++block_frames_[b];
  ++added_;
}

IntegralLengthResult CorrelationEstimator::result() const {
  if (added_ == 0) throw std::logic_error("CorrelationEstimator: no frames added");
  IntegralLengthResult res;
  const size_t nr = nr_;
  res.dr = dr_;
  res.frames = added_;
  res.r_max = r_max_;
  res.r.resize(nr);
  for (size_t j = 0; j < nr; ++j) res.r[j] = static_cast<double>(j) * dr_;
  // Samples of direction i up to its own half box.
  std::array<size_t, 3> n_of{};
  for (int i = 0; i < 3; ++i)
    n_of[i] = std::min(nr, static_cast<size_t>(std::floor(r_max_[i] / dr_ * (1 + 1e-12))) + 1);

  std::vector<double> total(9 * nr, 0.0);
  double iso0 = 0, iso1 = 0;
  std::vector<std::vector<double>> block_mean;  // per block: mean [3][3][nr]
  std::vector<double> block_iso;
  for (size_t b = 0; b < blocks_; ++b) {
    if (block_frames_[b] == 0) continue;
    for (size_t i = 0; i < 9 * nr; ++i) total[i] += lines_[b][i];
    iso0 += iso_[b][0];
    iso1 += iso_[b][1];
    std::vector<double> m(lines_[b]);
    for (double& v : m) v /= static_cast<double>(block_frames_[b]);
    block_mean.push_back(std::move(m));
    block_iso.push_back(0.75 * std::numbers::pi * iso_[b][0] / iso_[b][1]);
  }
  res.blocks = block_mean.size();
  for (double& v : total) v /= static_cast<double>(added_);
  res.isotropic = 0.75 * std::numbers::pi * iso0 / iso1;
  res.isotropic_error = block_stats(block_iso).second;

  res.correlation.assign(9 * nr, std::nan(""));
  res.correlation_error.assign(9 * nr, std::nan(""));
  res.coefficient.assign(9 * nr, std::nan(""));
  std::vector<double> x(block_mean.size());
  for (size_t i = 0; i < 3; ++i)
    for (size_t a = 0; a < 3; ++a) {
      const size_t line = (i * 3 + a) * nr, n = n_of[i];
      for (size_t j = 0; j < n; ++j) {
        const size_t out = (j * 3 + i) * 3 + a;
        res.correlation[out] = total[line + j];
        res.coefficient[out] = total[line + j] / total[line];
        for (size_t b = 0; b < x.size(); ++b) x[b] = block_mean[b][line + j];
        res.correlation_error[out] = block_stats(x).second;
      }
      double r0 = 0;
      res.length[i * 3 + a] = integral_to_first_zero(&total[line], n, dr_, &r0);
      res.crossing[i * 3 + a] = r0;
      for (size_t b = 0; b < x.size(); ++b) x[b] = integral_to_first_zero(&block_mean[b][line], n, dr_);
      res.length_error[i * 3 + a] = block_stats(x).second;
      res.white_noise_length[i * 3 + a] = integral_to_first_zero(&white_[line], n, dr_);
    }
  res.white_noise_isotropic = 0.75 * std::numbers::pi * white_iso_[0] / white_iso_[1];
  return res;
}

}  // namespace grantraj
