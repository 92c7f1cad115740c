#include "grantraj/io/temp_names.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstring>

namespace grantraj::io::temp_names {

namespace {
// Fixed slots: a signal handler may neither allocate nor take a lock.
constexpr int kSlots = 16;
struct Slot {
  std::atomic<bool> used{false};
  char path[PATH_MAX] = {};
};
Slot g_slots[kSlots];

extern "C" void on_signal(int sig) {
  for (Slot& s : g_slots)
    if (s.used.load()) ::unlink(s.path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}
}  // namespace

void add(const std::string& path) {
  if (path.size() >= PATH_MAX) return;
  for (Slot& s : g_slots) {
    if (s.used.load()) continue;
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.used.store(true);
    return;
  }
}

void remove(const std::string& path) {
  for (Slot& s : g_slots)
    if (s.used.load() && path == s.path) s.used.store(false);
}

void remove_on_signal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) {
    struct sigaction sa {}, old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: leave it ignored
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

}  // namespace grantraj::io::temp_names
