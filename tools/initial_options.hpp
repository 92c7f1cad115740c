// --initial FILE [--frame K] (header only): the state `generate` and `lammps-deck` start
// from instead of the scene's packing (generator/include/grantraj/generator/initial_file.hpp).
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "grantraj/generator/initial_file.hpp"

namespace grantraj::cli {

struct InitialOptions {
  gen::InitialSource source;

  void add(CLI::App& app) {
    CLI::Option* initial = app.add_option(
        "--initial", source.path,
        "start from this state: a grantraj document, a LAMMPS dump or a LAMMPS data file (atom_style "
        "sphere); the file gives grains, box and tilt, the scene the rest");
    app.add_option("--frame", source.frame, "the frame of --initial's dump or document (0-based; -1 = the last)")
        ->default_val(-1)
        ->needs(initial);
  }
  bool given() const { return !source.path.empty(); }
  //! The options as a command line takes them (for "continue with: ..."); "" without --initial.
  std::string arguments() const {
    return given() ? " --initial " + source.path + " --frame " + std::to_string(source.frame) : std::string();
  }
  //! The state, its warnings issued through warn; nullopt without --initial.
  template <class Warn>
  std::optional<gen::InitialState> load(const gen::Scene& scene, Warn warn) const {
    if (!given()) return std::nullopt;
    gen::InitialState st = gen::read_initial_state(source, scene);
    for (const std::string& w : st.warnings) warn(w);
    return st;
  }
};

}  // namespace grantraj::cli
