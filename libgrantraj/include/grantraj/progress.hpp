// Progress with an ETA on stderr, only when stderr is a terminal and not quieted;
// redrawn at most five times a second so it costs nothing in a hot loop.
#pragma once
#include <chrono>
#include <string>

namespace grantraj {

class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  //! fraction in [0,1] (negative: unknown total); detail e.g. "frame 120".
  void update(double fraction, const std::string& detail);
  void finish();
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace grantraj
