// --frames, --every and --skip-strain (header only): the command-line side of
// io::FrameSelection; the library's messages get the names of the options given.
// --skip-strain auto takes the strain where the run becomes steady (docs/physics.md m).
#pragma once
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/io/steady_state.hpp"

namespace grantraj::cli {

struct FrameOptions {
  io::FrameSelection sel;

  void add_frames(CLI::App& app) {
    app.add_option("--frames", sel.range, "frames A:B to use (0-based, B excluded; default all)");
  }
  CLI::Option* add_every(CLI::App& app, const std::string& help) {
    every_ = true;
    return app.add_option("--every", sel.every, help)->check(CLI::PositiveNumber);
  }
  void add_skip_strain(CLI::App& app) {
    app.add_option("--skip-strain", skip_text_,
                   "ignore frames whose |strain| since the first frame is below this (transients); auto: "
                   "where the last of pressure, kinetic energy and coordination becomes steady (docs/physics.md m)")
        ->check(CLI::Validator(
            [](std::string& v) {
              return v == "auto" || CLI::NonNegativeNumber(v).empty() ? std::string() : "not a strain >= 0 or auto: " + v;
            },
            ""))
        ->type_name("STRAIN|auto");
    skip_strain_ = true;
    tool_ = app.get_name();
  }
  //! As below, with --skip-strain auto first decided on this input (sel.skip_strain set).
  io::SelectedFrames select(const io::AnalysisInput& in) {
    if (skip_strain_ && !skip_text_.empty()) sel.skip_strain = skip_text_ == "auto" ? auto_skip_strain(in) : std::stod(skip_text_);
    skip_text_.clear();
    return std::as_const(*this).select(in);
  }
  //! in.select(sel), its messages naming the options that chose the frames.
  io::SelectedFrames select(const io::AnalysisInput& in) const {
    try {
      return in.select(sel);
    } catch (const UsageError& e) {
      throw UsageError("--frames: " + std::string(e.what()));
    } catch (const DataError& e) {
      if (sel.skip_strain > 0 && !in.has_strain_history())
        throw DataError("--skip-strain: " + std::string(e.what()), e.where());
      const std::string by = every_ ? "--frames and --every" : skip_strain_ ? "--frames and --skip-strain" : "--frames";
      throw DataError(std::string(e.what()) + "; the frames are chosen by " + by, e.where());
    }
  }

 private:
  // The strain since frame 0 of the latest t0 of the deciding series, said on stderr.
  double auto_skip_strain(const io::AnalysisInput& in) const {
    std::vector<io::SteadyState> states;
    try {
      states = io::deciding_steady_states(in.document().file());
    } catch (const DataError& e) {
      throw DataError("--skip-strain auto: " + std::string(e.what()), in.name() + ": " + e.where());
    }
    const auto last = io::latest(states);
    const auto& strain = in.reader().shear().strain;
    if (!in.has_strain_history())
      throw DataError("--skip-strain auto: the trajectory has no strain per frame; choose frames with --frames A:B",
                      in.name());
    if (!last) {
      char tenth[32];
      std::snprintf(tenth, sizeof tenth, "%.3g", std::abs(strain.back() - strain.front()) / 10);
      throw DataError("--skip-strain auto: no pressure, kinetic_energy or coordination series in /observables "
                      "(a generated run records them, an imported dump does not); give a strain, e.g. "
                      "--skip-strain " + std::string(tenth) + " skips the first tenth of this run",
                      in.name());
    }
    if (last->frames != strain.size())
      throw DataError("--skip-strain auto: " + last->name + " has " + std::to_string(last->frames) +
                          " values for " + std::to_string(strain.size()) + " frames",
                      in.name());
    const double skip = std::abs(strain[last->eq.t0] - strain.front());
    if (!quiet()) {
      std::string others;
      for (const auto& s : states) others += ", " + s.name + " " + std::to_string(s.eq.t0);
      std::fprintf(stderr, "%s: --skip-strain auto: %.6g, frame %zu of %zu, decided by %s (t0 of%s)\n",
                   tool_.c_str(), skip, last->eq.t0, strain.size(), last->name.c_str(), others.substr(1).c_str());
    }
    return skip;
  }

  bool every_ = false, skip_strain_ = false;
  std::string skip_text_, tool_;
};

}  // namespace grantraj::cli
