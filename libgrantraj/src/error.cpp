#include "grantraj/error.hpp"

#include <cstdio>
#include <mutex>

namespace grantraj {
namespace {
std::string g_prefix = "grantraj";
bool g_quiet = false;
std::mutex g_mutex;  // warn() may be called from worker threads
std::vector<std::string> g_issued;
std::function<void(const std::string&)> g_handler;
}  // namespace

void warn(const std::string& message) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_handler) return g_handler(message);
  g_issued.push_back(message);
  if (!g_quiet) std::fprintf(stderr, "%s: warning: %s\n", g_prefix.c_str(), message.c_str());
}
void warn_unrecorded(const std::string& message) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_handler) return g_handler(message);
  if (!g_quiet) std::fprintf(stderr, "%s: warning: %s\n", g_prefix.c_str(), message.c_str());
}
std::vector<std::string> issued_warnings() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  return g_issued;
}
void set_warning_prefix(std::string prefix) { g_prefix = std::move(prefix); }
void set_quiet(bool q) { g_quiet = q; }
bool quiet() { return g_quiet; }
void set_warning_handler(std::function<void(const std::string&)> handler) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_handler = std::move(handler);
}

}  // namespace grantraj
