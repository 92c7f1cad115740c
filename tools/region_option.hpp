// --region LO,HI (header only): the command-line side of grantraj::Region, along the
// gradient axis (io::region_axis: unshear's, else the walls' normal, else z).
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/region.hpp"
#include "pair_option.hpp"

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
    bounds = parse_lo_hi("--region", text);
    if (!(bounds[1] > bounds[0])) throw UsageError("--region LO,HI needs HI > LO, got '" + text + "'");
    return Region{axis, bounds[0], bounds[1]};
  }
};

}  // namespace grantraj::cli
