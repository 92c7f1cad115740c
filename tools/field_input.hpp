// Shared by `spectrum` and `integral-length` (header only): their common options, which
// frames, the grid and whether it fits in memory, each frame's grains (position,
// fluctuation velocity, mass) read from a trajectory, and the loop over frames.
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

#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/shear_flow.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/spectrum.hpp"
#include "tool.hpp"

namespace grantraj::cli::field_input {

inline constexpr const char* kFluctuation = "/particles/all/fluctuation_velocity/value";

//! --frames "A:B" (0-based, B excluded, either may be left out) and --every K.
inline std::vector<size_t> select_frames(const std::string& spec, size_t every, size_t total) {
  const auto [first, last] = grantraj::cli::parse_frames(spec, total);
  std::vector<size_t> use;
  for (size_t k = first; k < last; k += every) use.push_back(k);
  return use;
}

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

//! Cells of about `cell` along each cell axis (Lx, Ly, Lz of the first frame).
inline std::array<size_t, 3> default_grid(const Box& box, double cell) {
  std::array<size_t, 3> g{};
  for (int i = 0; i < 3; ++i) {
    const double len = box.is_restricted() ? box.edges(i, i) : box.edges.row(i).norm();
    g[i] = static_cast<size_t>(std::max(1.0, std::round(len / cell)));
  }
  return g;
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

//! Each frame's grains: position, fluctuation velocity (stored by `unshear`, else
//! computed as `unshear` does), mass.
class Grains {
 public:
  Grains(const io::InputDocument& in, const io::TrajectoryReader& tr)
      : tr_(tr), where_(in.name()), n_(tr.particles()) {
    if (n_ == 0) throw DataError("the trajectory has no particles: there is no velocity field", in.name());
    stored_ = h5::exists(in.file(), kFluctuation);
    if (stored_) {
      dv_set_ = h5::open_dataset(in.file(), kFluctuation);
      const auto dims = h5::shape(dv_set_);
      if (dims.size() != 3 || dims[0] != tr.frames() || dims[1] != n_ || dims[2] != 3)
        throw DataError("fluctuation_velocity is not a [T][N][3] element of this trajectory",
                        in.name() + ":" + kFluctuation);
      if (h5::has_attr(dv_set_, "unit")) velocity_unit_ = h5::read_attr_string(dv_set_, "unit");
    } else {
      if (!tr.has("velocity"))
        throw DataError("the trajectory has no velocities; dump vx vy vz in LAMMPS and import again",
                        in.name() + ":/particles/all/velocity");
      velocity_unit_ = tr.unit("velocity");
      const ShearHistory& sh = tr.shear();
      if (sh.strain.empty() && !std::isfinite(sh.nominal_rate))
        warn("no shear history (/particles/all/lees_edwards): dv = v - <v> per frame");
    }
    if (velocity_unit_.empty()) velocity_unit_ = UnitSystem{}.velocity();
    length_unit_ = tr.unit("position");
    if (length_unit_.empty()) length_unit_ = UnitSystem{}.length;
    mass_ = tr.properties().mass;
    if (mass_.size() != n_) mass_.assign(n_, 1.0);
    for (double m : mass_)
      if (!(m > 0) || !std::isfinite(m))
        throw DataError("a particle mass is not positive (" + std::to_string(m) + ")",
                        in.name() + ":/particles/all/mass");
    const auto& d = tr.properties().diameter;
    mean_diameter_ = 1;
    if (d.size() == n_) {
      double s = 0;
      for (double v : d) s += v;
      mean_diameter_ = s / static_cast<double>(n_);
    }
    position_.resize(3 * n_);
    dv_.resize(3 * n_);
  }
  //! Reads frame k into position() and dv(); refuses non-finite values (exit 1).
  void load(size_t k) {
    read(k);
    for (size_t i = 0; i < 3 * n_; ++i)
      if (!std::isfinite(position_[i]) || !std::isfinite(dv_[i]))
        throw DataError(std::string("a ") + (std::isfinite(position_[i]) ? "velocity" : "position") +
                            " is not finite (particle row " + std::to_string(i / 3) + ")",
                        where_ + ", frame " + std::to_string(k));
  }
  size_t size() const { return n_; }
  bool stored() const { return stored_; }
  const std::string& source() const {
    static const std::string s = "/particles/all/fluctuation_velocity",
                             c = "velocity and position, dv = v - rate (z - z0) x per frame";
    return stored_ ? s : c;
  }
  const double* position() const { return position_.data(); }
  const double* dv() const { return dv_.data(); }
  const double* mass() const { return mass_.data(); }
  double mean_diameter() const { return mean_diameter_; }
  const std::string& velocity_unit() const { return velocity_unit_; }
  const std::string& length_unit() const { return length_unit_; }

 private:
  void read(size_t k) {
    tr_.read_frame("position", k, position_.data());
    if (stored_) {
      h5::read_slab(dv_set_.get(), {k, 0, 0}, {1, n_, 3}, dv_.data());
      return;
    }
    const ShearHistory& sh = tr_.shear();
    double rate = std::isfinite(sh.nominal_rate) ? sh.nominal_rate : 0.0;
    if (k < sh.rate.size() && std::isfinite(sh.rate[k])) rate = sh.rate[k];
    Frame f;
    f.position = position_;
    f.velocity.resize(3 * n_);
    tr_.read_frame("velocity", k, f.velocity.data());
    dv_ = fluctuation_velocity(f, rate, sh.flow_axis, sh.gradient_axis).velocity;
  }
  const io::TrajectoryReader& tr_;
  std::string where_;
  size_t n_;
  bool stored_ = false;
  h5::Handle dv_set_;
  std::string velocity_unit_, length_unit_;
  std::vector<double> mass_, position_, dv_;
  double mean_diameter_ = 1;
};

//! The options both tools take: input, grid, kernel, frames.
struct GridOptions {
  std::string input = "-";
  std::string grid;
  double cell = 0;
  std::string assignment = "cic";
  std::string frames = ":";
  size_t every = 1;

  void add(CLI::App& app, const std::string& cell_default) {
    app.add_option("INPUT", input, "trajectory document (- = stdin)")->capture_default_str();
    app.add_option("--grid", grid, "N or N1,N2,N3 grid nodes (default: cells of about --cell)");
    app.add_option("--cell", cell, "target cell size (length; default " + cell_default + ", d = mean diameter)")
        ->check(CLI::PositiveNumber);
    app.add_option("--assignment", assignment, "deposition kernel: ngp, cic or tsc")
        ->check(CLI::IsMember({"ngp", "cic", "tsc"}))
        ->capture_default_str();
    app.add_option("--frames", frames, "frames A:B to use (0-based, B excluded; default all)");
    app.add_option("--every", every, "use every K-th frame of those")->check(CLI::PositiveNumber);
  }
};

//! The input of one run of either tool, opened and checked: the command line first
//! (exit 2 before any input is read), then frames, grains, grid and its memory.
struct FieldRun {
  FieldRun(const GridOptions& o, double cell_in_d, size_t blocks)
      : given(o.grid.empty() ? std::nullopt : std::optional(parse_grid(o.grid))),
        assignment(parse_assignment(o.assignment)),
        in(io::InputDocument::open(o.input)),
        tr(in.file(), in.name()),
        use(select_frames(o.frames, o.every, tr.frames())),
        grains(in, tr) {
    if (use.empty())
      throw DataError("no frames left to analyse (" + std::to_string(tr.frames()) + " frames; --frames '" + o.frames +
                          "', --every " + std::to_string(o.every) + ")",
                      in.name());
    d = grains.mean_diameter();
    grid = given ? *given : default_grid(tr.boxes()[use[0]], o.cell > 0 ? o.cell : cell_in_d * d);
    check_memory(grid, grains.size(), in.name());
    if (use.size() < 2)
      warn("one frame: the error bars are undefined (NaN)");
    else if (use.size() < blocks)
      warn("only " + std::to_string(use.size()) + " frames for " + std::to_string(blocks) +
           " blocks: one frame per block");
  }
  //! Deposits every selected frame on the grid and hands the field to est.add.
  template <class Estimator>
  void accumulate(Estimator& est, int threads, const std::string& label) {
    VelocityField field(grid, assignment, threads);
    Progress progress(label);
    for (size_t i = 0; i < use.size(); ++i) {
      grains.load(use[i]);
      field.compute(tr.boxes()[use[i]], grains.position(), grains.dv(), grains.mass(), grains.size());
      est.add(field);
      progress.update(static_cast<double>(i + 1) / static_cast<double>(use.size()), "frame " + std::to_string(use[i]));
    }
    progress.finish();
  }

  std::optional<std::array<size_t, 3>> given;
  Assignment assignment;
  io::InputDocument in;
  io::TrajectoryReader tr;
  std::vector<size_t> use;
  Grains grains;
  double d = 0;
  std::array<size_t, 3> grid{};
};

}  // namespace grantraj::cli::field_input
