#include "grantraj/byte_size.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace grantraj {

size_t parse_byte_size(const std::string& text) {
  const auto bad = [&] { return std::invalid_argument("expected a size like 512M or 2G, got '" + text + "'"); };
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) throw bad();
  const std::string unit(end);
  const double mult = unit.empty() || unit == "B"    ? 1.0
                      : unit == "K" || unit == "KiB" ? 1024.0
                      : unit == "M" || unit == "MiB" ? 1048576.0
                      : unit == "G" || unit == "GiB" ? 1073741824.0
                                                     : -1.0;
  const double bytes = v * mult;
  if (mult < 0 || !(v > 0) || !(bytes < static_cast<double>(std::numeric_limits<size_t>::max()))) throw bad();
  return static_cast<size_t>(bytes);
}

}  // namespace grantraj
