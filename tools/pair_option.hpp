// LO,HI option values (header only). Taken as one string, so that a positional INPUT
// after the option is not read as a third value (CLI11 counts "1,2" as one argument).
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "grantraj/error.hpp"

namespace grantraj::cli {

//! "LO,HI" as {LO, HI}; empty text gives {}; UsageError naming `option` otherwise.
inline std::vector<double> parse_lo_hi(const std::string& option, const std::string& text) {
  if (text.empty()) return {};
  const size_t comma = text.find(',');
  try {
    size_t a = 0, b = 0;
    const double lo = std::stod(text.substr(0, comma), &a);
    const double hi = comma == std::string::npos ? 0 : std::stod(text.substr(comma + 1), &b);
    if (comma == std::string::npos || a != comma || b != text.size() - comma - 1) throw std::invalid_argument("");
    return {lo, hi};
  } catch (const std::logic_error&) {
    throw UsageError(option + ": '" + text + "' is not LO,HI (two numbers)");
  }
}

}  // namespace grantraj::cli
