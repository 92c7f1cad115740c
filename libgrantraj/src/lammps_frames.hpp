// The frames an import reads (private to lammps_import.cpp): which frames the
// selection keeps, and a read-ahead thread that shares their parsing with the caller.
#pragma once
#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "grantraj/io/lammps_dump.hpp"
#include "grantraj/lammps_import.hpp"

namespace grantraj {

//! The frames ImportSelection keeps; asked once per frame, in the dump's order.
class FrameFilter {
 public:
  explicit FrameFilter(const ImportSelection& s) : s_(s) {}
  bool wants(const io::DumpHeader& h) {
    if (h.index < s_.first || past(h) || (s_.step_lo && h.step < *s_.step_lo)) return false;
    return candidates_++ % std::max<size_t>(s_.every, 1) == 0;
  }
  //! No later frame can be wanted (indices grow; timesteps must, or the import stops).
  bool past(const io::DumpHeader& h) const { return (s_.last && h.index >= *s_.last) || (s_.step_hi && h.step > *s_.step_hi); }

 private:
  const ImportSelection& s_;
  size_t candidates_ = 0;
};

//! The next frame `filter` wants: its header in h; false at the end of the dump or of
//! the selection. The frames in between are read past without parsing.
bool next_wanted(io::DumpReader& reader, FrameFilter& filter, io::DumpHeader& h, io::AtomLines& scratch);

// Reads frames on a second thread, two ahead, while the caller sorts, unwraps and
// writes. Parsing, most of an import, is shared: the reader parses the first part of
// each frame's lines and the caller the rest, and the split follows whichever side
// waited, so both cores stay busy whatever the input (gzip, short or long lines).
// The parsed values do not depend on the split. Errors surface in file order.
class FramePipeline {
 public:
  //! Parses the columns `select` (`integral`: read as integers) of each wanted frame;
  //! `threaded` false reads and parses on the caller's thread.
  FramePipeline(io::DumpReader& reader, FrameFilter& filter, std::vector<int> select, std::vector<bool> integral,
                bool threaded);
  ~FramePipeline();
  //! The next frame's header and parsed columns; false at the end of the dump.
  bool next(io::DumpHeader& h, std::vector<double>& raw);

 private:
  static constexpr double kShareStep = 1.0 / 64;
  struct Slot {
    io::DumpHeader header;
    io::AtomLines lines;
    std::vector<double> raw;
    size_t parsed = 0;         //!< lines [0, parsed) are parsed
    std::exception_ptr error;  //!< from parsing them
  };
  struct Buffers {
    io::AtomLines lines;
    std::vector<double> raw;
  };
  void produce();
  io::DumpReader& reader_;
  FrameFilter& filter_;
  io::AtomLines skipped_;  //!< the lines of frames not imported
  std::vector<int> select_;
  std::vector<bool> integral_;
  bool threaded_;
  std::thread worker_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Slot> ready_;
  std::vector<Buffers> free_;
  double share_ = 0.5;  //!< fraction of each frame's lines the reader parses
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
};

}  // namespace grantraj
