// Shared by `spectrum` and `integral-length` (header only): their common options, the
// grid and whether it fits in memory, and the loop over frames (the input itself is
// io::AnalysisInput's).
#pragma once
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <CLI/CLI.hpp>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "frame_options.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/spectrum.hpp"

namespace grantraj::cli::field_input {

//! --grid "N" or "N1,N2,N3".
inline std::array<size_t, 3> parse_grid(const std::string& s) {
  std::vector<size_t> v;
  size_t pos = 0;
  while (pos <= s.size()) {
    const size_t comma = std::min(s.find(',', pos), s.size());
    size_t x = 0;
    const auto [p, ec] = std::from_chars(s.data() + pos, s.data() + comma, x);
    if (ec != std::errc() || p != s.data() + comma || x == 0)
      throw UsageError("--grid wants N or N1,N2,N3 (positive integers), got '" + s + "'");
    v.push_back(x);
    pos = comma + 1;
  }
  if (v.size() == 1) return {v[0], v[0], v[0]};
  if (v.size() != 3) throw UsageError("--grid wants N or N1,N2,N3, got '" + s + "'");
  return {v[0], v[1], v[2]};
}

//! MemAvailable from /proc/meminfo, else the physical memory (bytes).
inline double available_memory() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0;
}

inline std::string gib(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

//! Refuses (exit 1) a grid whose buffers would not fit: estimated before anything is allocated.
inline void check_memory(const std::array<size_t, 3>& g, size_t particles, const std::string& where) {
  // The field's grids and transforms, plus per grain: position, velocity, dv and a
  // frame's copy of the positions (4 x 3 doubles), the packed grain of the deposition
  // (80 bytes) and its sort index.
  const double need = velocity_field_bytes(g) + static_cast<double>(particles) * (12 * 8 + 80 + 8);
  const double have = available_memory();
  if (have > 0 && need > have) {
    std::ostringstream os;
    os << "the grid " << g[0] << "x" << g[1] << "x" << g[2] << " needs about " << gib(need)
       << ", more than the " << gib(have)
       << " of memory available; choose a coarser --grid or a larger --cell";
    throw DataError(os.str(), where);
  }
}

//! The options both tools take: input, grid, kernel, frames.
struct GridOptions {
  std::string input = "-";
  std::string grid;
  double cell = 0;
  std::string assignment = "cic";
  FrameOptions frames;

  void add(CLI::App& app, const std::string& cell_default) {
    app.add_option("INPUT", input, "trajectory document (- = stdin)")->capture_default_str();
    app.add_option("--grid", grid, "N or N1,N2,N3 grid nodes (default: cells of about --cell)");
    app.add_option("--cell", cell, "target cell size (length; default " + cell_default + ", d = mean diameter)")
        ->check(CLI::PositiveNumber);
    app.add_option("--assignment", assignment, "deposition kernel: ngp, cic or tsc")
        ->check(CLI::IsMember({"ngp", "cic", "tsc"}))
        ->capture_default_str();
    frames.add_frames(app);
    frames.add_every(app, "use every K-th frame of those");
  }
};

//! dv's source, as the output's `source` attribute says it.
inline std::string field_source(const io::AnalysisInput& in) {
  return in.fluctuation_stored() ? "/particles/all/fluctuation_velocity"
                                 : "velocity and position, dv = v - rate (z - z0) x per frame";
}

//! The input of one run of either tool, opened and checked: the command line first
//! (exit 2 before any input is read), then frames, grains, grid and its memory.
struct FieldRun {
  FieldRun(const GridOptions& o, double cell_in_d, size_t blocks)
      : given(o.grid.empty() ? std::nullopt : std::optional(parse_grid(o.grid))),
        assignment(parse_assignment(o.assignment)),
        in(o.input),
        use(o.frames.select(in).index) {
    if (in.particles() == 0)
      throw DataError("the trajectory has no particles: there is no velocity field", in.name());
    in.require_periodic("the field's Fourier modes and correlations need a periodic cell");
    in.open_fluctuation();
    mass = in.masses();
    d = in.mean_diameter();
    grid = given ? *given : grid_for_cell(in.reader().boxes()[use[0]], o.cell > 0 ? o.cell : cell_in_d * d);
    check_memory(grid, in.particles(), in.name());
    if (use.size() < 2)
      warn("one frame: the error bars are undefined (NaN)");
    else if (use.size() < blocks)
      warn("only " + std::to_string(use.size()) + " frames for " + std::to_string(blocks) +
           " blocks: one frame per block");
  }
  //! Loads each selected frame's grains in turn (those of `share`, default all) and
  //! calls f(k), k the frame's index.
  template <class F>
  void each_frame(const std::string& label, F&& f, std::optional<parallel::Share> share = std::nullopt) {
    const parallel::Share s = share ? *share : parallel::Share{0, use.size()};
    Progress progress(label);
    for (size_t i = s.begin; i < s.end; ++i) {
      in.load_grains(use[i]);
      f(use[i]);
      progress.update(static_cast<double>(i + 1 - s.begin) / static_cast<double>(s.size()), "frame " + std::to_string(use[i]));
    }
    progress.finish();
  }
  //! Deposits every selected frame on the grid and hands the field to est.add. Under
  //! mpirun each rank takes a contiguous share of the frames, and est gathers them.
  template <class Estimator>
  void add_frames(Estimator& est, int threads, const std::string& label) {
    VelocityField field(grid, assignment, threads);
    const parallel::Comm& comm = parallel::world();
    if (comm.size() > 1) share(est, comm);
    each_frame(label, [&](size_t k) {
      field.compute(in.reader().boxes()[k], in.position(), in.fluctuation(), mass.data(), in.particles());
      est.add(field);
    }, comm.share(use.size()));
    if (comm.size() > 1) est.gather();
  }
  void share(SpectrumEstimator& est, const parallel::Comm& comm) const { est.share(comm, in.reader().boxes()[use[0]]); }
  template <class Estimator>
  void share(Estimator& est, const parallel::Comm& comm) const { est.share(comm, in.reader().boxes()[use[0]], grid); }

  std::optional<std::array<size_t, 3>> given;
  Assignment assignment;
  io::AnalysisInput in;
  std::vector<size_t> use;
  std::vector<double> mass;
  double d = 0;
  std::array<size_t, 3> grid{};
};

}  // namespace grantraj::cli::field_input
