// SpectrumEstimator and CorrelationEstimator over MPI ranks that each added a
// contiguous share of the frames: the frames' sums, kept by add(), are gathered in rank
// order (the frame order) and summed as one process sums them, so the bits are its.
#include <stdexcept>

#include "grantraj/integral_length.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/spectrum.hpp"

namespace grantraj {

void SpectrumEstimator::share(const parallel::Comm& comm, const Box& first) {
  comm_ = &comm;
  dk_ = opt_.dk > 0 ? opt_.dk : default_dk(first);
}

void SpectrumEstimator::gather() {
  if (!comm_) return;
  const std::vector<double> all = comm_->all_gather(records_);
  comm_ = nullptr;
  records_.clear();
  added_ = 0;
  for (size_t at = 0; at < all.size();) {
    const auto k = static_cast<size_t>(all[at++]);
    ShellSums s;
    s.dk = dk_;
    for (auto [v, n] : {std::pair{&s.n_modes, k}, {&s.k_sum, k}, {&s.energy, 3 * k}, {&s.raw, 3 * k}, {&s.shot, k}}) {
      v->assign(all.begin() + static_cast<std::ptrdiff_t>(at), all.begin() + static_cast<std::ptrdiff_t>(at + n));
      at += n;
    }
    const std::array<double, 4> scalars{all[at], all[at + 1], all[at + 2], all[at + 3]};
    at += 4;
    accumulate(s, scalars);
  }
  if (added_ != frames_) throw std::logic_error("SpectrumEstimator: the ranks' frames do not add up");
}

void CorrelationEstimator::share(const parallel::Comm& comm, const Box& first, const std::array<size_t, 3>& grid) {
  comm_ = &comm;
  setup(first, grid);
}

void CorrelationEstimator::gather() {
  if (!comm_) return;
  const std::vector<double> all = comm_->all_gather(records_);
  std::vector<double> white = white_;
  white.insert(white.end(), white_iso_.begin(), white_iso_.end());
  comm_->broadcast(white);
  white_iso_ = {white[white.size() - 2], white.back()};
  white.resize(white.size() - 2);
  white_ = std::move(white);
  comm_ = nullptr;
  records_.clear();
  added_ = 0;
  const size_t n = 9 * nr_, rec = n + 2;
  if (all.size() != frames_ * rec) throw std::logic_error("CorrelationEstimator: the ranks' frames do not add up");
  for (size_t at = 0; at < all.size(); at += rec) accumulate(&all[at], n, {all[at + n], all[at + n + 1]});
}

}  // namespace grantraj
