// --region LO,HI (header only): the command-line side of grantraj::Region, along the
// gradient axis (io::region_axis: unshear's, else the walls' normal, else z).
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/region.hpp"

namespace grantraj::cli {

struct RegionOption {
  std::string text;
  std::vector<double> bounds;  //!< after get(): LO, HI, or empty

  void add(CLI::App& app, const std::string& what) {
    app.add_option("--region", text, "LO,HI: only grains with LO <= coordinate <= HI along the gradient (unshear's axis, else the walls' "
                    "normal, else z) [length] " + what);
  }
  //! The region given (one string, so that a positional INPUT after it is not taken as a value).
  std::optional<Region> get(int axis = 2) {
    if (text.empty()) return std::nullopt;
    const size_t comma = text.find(',');
    try {
      size_t a = 0, b = 0;
      const double lo = std::stod(text.substr(0, comma), &a);
      const double hi = comma == std::string::npos ? 0 : std::stod(text.substr(comma + 1), &b);
      if (comma == std::string::npos || a != comma || b != text.size() - comma - 1) throw std::invalid_argument("");
      if (!(hi > lo)) throw UsageError("--region LO,HI needs HI > LO, got '" + text + "'");
      bounds = {lo, hi};
    } catch (const std::logic_error&) {
      throw UsageError("--region: '" + text + "' is not LO,HI (two numbers)");
    }
    return Region{axis, bounds[0], bounds[1]};
  }
};

}  // namespace grantraj::cli
