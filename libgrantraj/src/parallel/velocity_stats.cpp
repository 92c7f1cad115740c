// VelocityMoments and VelocityDistribution over MPI ranks that each added a contiguous
// share of the frames: per-frame sums are gathered in rank order (the serial frame
// order) and combined as one process combines them, so the results are its bits.
#include "grantraj/parallel/comm.hpp"
#include "grantraj/velocity_stats.hpp"

namespace grantraj {
namespace {

constexpr size_t kSumsDoubles = 1 + 12 + 3 + 3;  // count, raw[3][4], min[3], max[3]

void append(std::vector<double>& v, const VelocityMoments::Sums& s) {
  v.push_back(s.count);
  for (const auto& r : s.raw) v.insert(v.end(), r.begin(), r.end());
  v.insert(v.end(), s.min.begin(), s.min.end());
  v.insert(v.end(), s.max.begin(), s.max.end());
}

VelocityMoments::Sums sums_at(const double* p) {
  VelocityMoments::Sums s;
  s.count = *p++;
  for (auto& r : s.raw)
    for (double& x : r) x = *p++;
  for (double& x : s.min) x = *p++;
  for (double& x : s.max) x = *p++;
  return s;
}

}  // namespace

void VelocityMoments::share_reference(const parallel::Comm& comm) {
  std::vector<double> ref{have_reference_ ? 1.0 : 0.0, reference_[0], reference_[1], reference_[2]};
  comm.broadcast(ref);
  if (comm.root() || ref[0] == 0) return;  // rank 0 had no grain: each rank keeps its own
  have_reference_ = true;
  reference_ = {ref[1], ref[2], ref[3]};
}

void VelocityMoments::gather(const parallel::Comm& comm) {
  if (comm.size() == 1) return;
  std::vector<double> mine;
  mine.reserve(frames_.size() * kSumsDoubles);
  for (const Sums& s : frames_) append(mine, s);
  const std::vector<double> all = comm.all_gather(mine);
  frames_.clear();
  for (size_t at = 0; at + kSumsDoubles <= all.size(); at += kSumsDoubles) frames_.push_back(sums_at(&all[at]));
}

void VelocityDistribution::gather(const parallel::Comm& comm) {
  if (comm.size() == 1) return;
  for (Histogram* h : {&linear_, &log_}) {
    comm.sum(h->count);
    std::vector<uint64_t> out(h->outside.begin(), h->outside.end());
    comm.sum(out);
    std::copy(out.begin(), out.end(), h->outside.begin());
  }
  std::vector<uint64_t> nt(n_tail_.begin(), n_tail_.end());
  comm.sum(nt);
  std::copy(nt.begin(), nt.end(), n_tail_.begin());
  std::vector<double> mine;
  for (const auto& t : frame_tail_) mine.insert(mine.end(), t.begin(), t.end());
  const std::vector<double> all = comm.all_gather(mine);
  frame_tail_.clear();
  tail_sum_ = {};
  for (size_t at = 0; at + 3 <= all.size(); at += 3) {
    frame_tail_.push_back({all[at], all[at + 1], all[at + 2]});
    for (int c = 0; c < 3; ++c) tail_sum_[c] += all[at + static_cast<size_t>(c)];
  }
}

}  // namespace grantraj
