#include "lammps_frames.hpp"

#include <omp.h>

#include <algorithm>

namespace grantraj {

bool next_wanted(io::DumpReader& reader, FrameFilter& filter, io::DumpHeader& h, io::AtomLines& scratch) {
  while (reader.next_header(h)) {
    if (filter.past(h)) return false;
    if (filter.wants(h)) return true;
    reader.read_atom_lines(h, scratch);
  }
  return false;
}

FramePipeline::FramePipeline(io::DumpReader& reader, FrameFilter& filter, std::vector<int> select,
                             std::vector<bool> integral, bool threaded)
    : reader_(reader), filter_(filter), select_(std::move(select)), integral_(std::move(integral)), threaded_(threaded) {
  if (threaded_) worker_ = std::thread([this] { produce(); });
}

FramePipeline::~FramePipeline() {
  if (!threaded_) return;
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

bool FramePipeline::next(io::DumpHeader& h, std::vector<double>& raw) {
  if (!threaded_) {
    if (!next_wanted(reader_, filter_, h, skipped_)) return false;
    reader_.read_atoms(h, select_, integral_, raw);
    return true;
  }
  std::unique_lock<std::mutex> lk(m_);
  const bool waited = ready_.empty() && !done_;
  cv_.wait(lk, [this] { return !ready_.empty() || done_; });
  if (ready_.empty()) {
    if (error_) std::rethrow_exception(error_);
    return false;
  }
  Slot s = std::move(ready_.front());
  ready_.pop_front();
  share_ = std::clamp(share_ + (waited ? -kShareStep : kShareStep), 0.0, 1.0);
  lk.unlock();
  if (s.error) std::rethrow_exception(s.error);
  h = std::move(s.header);
  const int threads = std::max(1, omp_get_max_threads() - 1);  // the reader is the other one
  io::parse_atom_lines(h, s.lines, select_, integral_, s.raw.data(), s.parsed, s.lines.size(), threads);
  std::swap(raw, s.raw);
  lk.lock();
  free_.push_back({std::move(s.lines), std::move(s.raw)});  // the reader reuses the buffers
  lk.unlock();
  cv_.notify_all();
  return true;
}

void FramePipeline::produce() {
  try {
    for (;;) {
      Slot s;
      double share = 0;
      {
        std::unique_lock<std::mutex> lk(m_);
        cv_.wait(lk, [this] { return ready_.size() < 2 || stop_; });
        if (stop_) return;
        if (!free_.empty()) {
          s.lines = std::move(free_.back().lines);
          s.raw = std::move(free_.back().raw);
          free_.pop_back();
        }
        share = share_;
      }
      if (!next_wanted(reader_, filter_, s.header, skipped_)) break;
      reader_.read_atom_lines(s.header, s.lines);
      const size_t n = s.lines.size();
      s.raw.resize(n * select_.size());
      s.parsed = static_cast<size_t>(share * static_cast<double>(n));
      try {
        io::parse_atom_lines(s.header, s.lines, select_, integral_, s.raw.data(), 0, s.parsed, 1);
      } catch (...) {
        s.error = std::current_exception();
      }
      std::lock_guard<std::mutex> lk(m_);
      ready_.push_back(std::move(s));
      cv_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lk(m_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lk(m_);
  done_ = true;
  cv_.notify_all();
}

}  // namespace grantraj
