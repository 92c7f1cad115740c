#include "grantraj/progress.hpp"

#include <unistd.h>

#include <cstdio>

#include "grantraj/error.hpp"

namespace grantraj {

Progress::Progress(std::string label)
    : label_(std::move(label)), enabled_(::isatty(2) && !quiet()),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(double fraction, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  drawn_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (fraction > 0 && fraction <= 1) {
    const double eta = elapsed * (1 - fraction) / fraction;
    std::fprintf(stderr, "\r%s: %3.0f%% %s, ETA %.0f s   ", label_.c_str(), 100 * fraction, detail.c_str(), eta);
  } else {
    std::fprintf(stderr, "\r%s: %s, %.0f s   ", label_.c_str(), detail.c_str(), elapsed);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
}

}  // namespace grantraj
