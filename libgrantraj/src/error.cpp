#include "grantraj/error.hpp"

#include <cstdio>

namespace grantraj {
namespace {
std::string g_prefix = "grantraj";
bool g_quiet = false;
}  // namespace

void warn(const std::string& message) {
  if (!g_quiet) std::fprintf(stderr, "%s: warning: %s\n", g_prefix.c_str(), message.c_str());
}
void set_warning_prefix(std::string prefix) { g_prefix = std::move(prefix); }
void set_quiet(bool q) { g_quiet = q; }
bool quiet() { return g_quiet; }

}  // namespace grantraj
