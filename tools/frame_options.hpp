// --frames, --every and --skip-strain (header only): the command-line side of
// io::FrameSelection; the library's messages get the names of the options given.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"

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
    app.add_option("--skip-strain", sel.skip_strain,
                   "ignore frames whose |strain| since the first frame is below this (transients)")
        ->check(CLI::NonNegativeNumber);
    skip_strain_ = true;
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
  bool every_ = false, skip_strain_ = false;
};

}  // namespace grantraj::cli
