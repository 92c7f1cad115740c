// grantraj import-lammps: a LAMMPS text dump (plain or gzip) -> H5MD trajectory.
#include <algorithm>
#include <climits>
#include <optional>
#include <sstream>
#include <tuple>

#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/lammps_import.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/units.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class ImportLammps final : public Tool {
 public:
  std::string name() const override { return "import-lammps"; }
  bool carries_input() const override { return false; }
  std::string summary() const override { return "LAMMPS text dump (plain or .gz) -> H5MD trajectory"; }
  std::string description() const override {
    return R"(
Reads `dump custom` text dumps in any column order: positions as x y z + ix iy iz
(exact), xs ys zs + ix iy iz, xu yu zu or xsu ysu zsu; vx vy vz, fx fy fz,
omegax omegay omegaz, diameter or radius, mass, id, type. Orthogonal, tilted
(`BOX BOUNDS xy xz yz`, bounding-box values) and `abc origin` boxes. Atoms are sorted
by id; frames are streamed (memory of one frame). Image flags that LAMMPS wrapped at
+-512 are repaired; the cumulative strain is unwrapped across box flips.

Time: ITEM: TIME if the dump has it, else step * --dt, else dt inferred from
--shear-rate and the tilt history. Shear rate: --shear-rate, else the slope of
strain = cumulative tilt / Lz against time. Units are those of the simulation: the
dump's ITEM: UNITS, else --units (LIGGGHTS writes no ITEM: UNITS), named in every
dataset's `unit`: si m, s, kg; cgs cm, s, g; micro um, us, pg; nano nm, ns, ag; real
Angstrom, fs, g/mol; metal Angstrom, ps, g/mol; lj (or neither) the reduced granular
d, m, tau = sqrt(m/k_n). --units that contradicts ITEM: UNITS is an error.

Selections: --frames A:B imports dump frames A..B-1 (0-based; either end may be left
out), --steps A:B the frames with timesteps A..B, --every K every K-th of those;
--type T[,T..] only the atoms of those types (walls, tracers). The other frames are
read past without parsing. A dump whose atom count changes (fix pour, lost atoms) is
refused with the frame where it changes: select frames or types where it is constant.

LAMMPS 2021/2022 loses the remap-v velocity shift of atoms wrapped at a box flip
(v_x off by +-shear_rate*Lz). Such atoms are reported with their ids and frames;
--repair-flip-velocities subtracts the lost shift in the frame where it is seen.

Example:
  grantraj import-lammps dump.sheared.gz -o run.h5
  grantraj import-lammps dump.sheared.gz | grantraj show
  grantraj import-lammps dump.couette --units si --dt 5e-6 --type 1 -o run.h5
  grantraj import-lammps dump.pour.gz --steps 200000: --every 10 --type 1 -o run.h5)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "LAMMPS text dump, plain or gzip (- = stdin)")->capture_default_str();
    app.add_option("OUTPUT", positional_output_, "same as -o");
    app.add_option("--dt", dt_, "time step (time per LAMMPS step), when the dump has no ITEM: TIME")
        ->check(CLI::PositiveNumber);
    app.add_option("--shear-rate", shear_rate_, "imposed shear rate (1/time); default: fitted to the tilt history");
    app.add_option("--units", units_, "LAMMPS unit style, when the dump has no ITEM: UNITS")
        ->check(CLI::IsMember(lammps_unit_styles()));
    app.add_option("--require", require_,
                   "comma-separated fields the dump must have: image,velocity,force,angular_velocity,diameter,mass");
    app.add_flag("--repair-flip-velocities", repair_, "subtract the lost remap-v shift where it is detected");
    app.add_option("--frames", frames_, "dump frames A:B (0-based, B excluded; A: or :B)");
    app.add_option("--steps", steps_, "frames with timesteps A:B (both included; A: or :B)");
    app.add_option("--every", every_, "every K-th of the selected frames")->check(CLI::PositiveNumber);
    app.add_option("--type", types_text_, "only atoms of these types: T[,T..]");
    app.add_option("--chunk-frames", chunk_frames_, "HDF5 chunk: frames per chunk (default: measured rule)");
    app.add_option("--chunk-particles", chunk_particles_, "HDF5 chunk: particles per chunk (default: measured rule)");
  }
  void run() override {
    if (!positional_output_.empty()) {
      if (common_.output != "-") throw UsageError("give the output either as OUTPUT or with -o, not both");
      common_.output = positional_output_;
    }
    ImportOptions opt;
    if (dt_ > 0) opt.dt = dt_;
    if (shear_rate_set()) opt.shear_rate = shear_rate_;
    if (!units_.empty()) opt.units = units_;
    for (size_t a = 0, b; a < require_.size(); a = b + 1) {
      b = std::min(require_.find(',', a), require_.size());
      if (b > a) opt.require.push_back(require_.substr(a, b - a));
    }
    opt.repair_flip_velocities = repair_;
    if (!frames_.empty()) {
      const auto [a, b] = parse_range(frames_, "--frames");
      if ((a && *a < 0) || (b && *b < 0)) throw UsageError("--frames: frame numbers start at 0, got '" + frames_ + "'");
      opt.select.first = a ? static_cast<size_t>(*a) : 0;
      if (b) opt.select.last = static_cast<size_t>(*b);
    }
    if (!steps_.empty()) std::tie(opt.select.step_lo, opt.select.step_hi) = parse_range(steps_, "--steps");
    opt.select.every = every_;
    for (size_t a = 0, b; !types_text_.empty() && a <= types_text_.size(); a = b + 1) {
      b = std::min(types_text_.find(',', a), types_text_.size());
      const auto t = integer(types_text_.substr(a, b - a));
      if (!t || *t < INT32_MIN || *t > INT32_MAX)
        throw UsageError("--type: expected atom types like 1 or 1,3, got '" + types_text_ + "'");
      opt.select.types.push_back(static_cast<int32_t>(*t));
    }
    opt.chunking = {chunk_frames_, chunk_particles_};
    opt.parse_thread = common_.threads != 1;
    Progress progress("import-lammps");
    opt.progress = [&](double f, size_t frames) { progress.update(f, "frame " + std::to_string(frames)); };

    auto out = io::OutputDocument::create(common_.output);
    ImportReport rep;
    try {
      rep = import_into(out, opt, progress);
    } catch (const ImportError& e) {
      with_remedy(e);
    } catch (const DataError& e) {
      throw h5::as_write_error(e, out.name());  // a full disk: one line naming the output
    }
    report(rep);
  }

 private:
  ImportReport import_into(io::OutputDocument& out, const ImportOptions& opt, Progress& progress) const {
    const bool read_ahead = common_.threads != 1;
    io::DumpReader reader(io::LineReader(io::open_byte_source(input_, read_ahead), input_ == "-" ? "stdin" : input_));
    const ImportReport rep = import_lammps(reader, out.file(), opt);
    if (rep.disagreeing_rate && *rep.disagreeing_rate == 0)
      warn("--shear-rate " + std::to_string(*opt.shear_rate) +
           " is given, but the box does not tilt (its tilt history gives a rate of 0): nothing imposes that "
           "rate, so unshear removes no shear from this trajectory; for a wall-driven flow use "
           "unshear --mean-flow profile");
    else if (rep.disagreeing_rate)
      warn("the tilt history gives a shear rate of " + std::to_string(*rep.disagreeing_rate) + ", --shear-rate says " +
           std::to_string(*opt.shear_rate));
    progress.finish();

    h5::Handle scene = h5::require_group(out.file(), "/parameters/scene");
    h5::write_string(scene, "source", input_ == "-" ? "stdin" : input_);
    h5::write_string(scene, "source_format", "lammps text dump");
    h5::write_string(scene, "position_columns", rep.position_columns);
    h5::write_string(scene, "lammps_units", rep.units.empty() ? "unknown (no ITEM: UNITS)" : rep.units);
    h5::write_scalar<double>(scene, "dt", rep.dt, rep.unit_system.time);
    h5::write_scalar<double>(scene, "shear_rate", rep.shear.nominal_rate, rep.unit_system.rate());
    h5::write_string(scene, "shear_rate_source", opt.shear_rate ? "--shear-rate" : "fitted to the tilt history");
    h5::write_scalar<int64_t>(scene, "image_flag_overflow_repairs", static_cast<int64_t>(rep.image_overflow_repairs));
    h5::write_scalar<int64_t>(scene, "flip_velocity_defects", static_cast<int64_t>(rep.flip_defects.size()));
    h5::write_scalar<int32_t>(scene, "flip_velocity_defects_repaired", repair_ ? 1 : 0);
    if (!rep.flip_defects.empty()) {
      std::vector<int64_t> table;
      for (const auto& d : rep.flip_defects) table.insert(table.end(), {d.id, static_cast<int64_t>(d.frame), d.step});
      h5::write_dataset(scene, "flip_velocity_defect_id_frame_step", table, {rep.flip_defects.size(), 3});
    }
    finish_output(out, input_ == "-" ? "stdin" : input_);
    return rep;
  }
  //! The library names no option: the remedy in this tool's.
  [[noreturn]] static void with_remedy(const ImportError& e) {
    const std::string what = e.what();
    switch (e.remedy()) {
      case ImportError::Remedy::wider_selection:
        throw DataError(what + " (--frames, --steps, --every)", e.where());
      case ImportError::Remedy::constant_atoms:
        throw DataError(what + "; import a range of frames where it is constant (--frames A:B, --steps A:B), "
                               "or only the atom types present throughout (--type)",
                        e.where());
      case ImportError::Remedy::time_information:
        throw UsageError("cannot tell the time of each frame: " + e.where() +
                         " has no ITEM: TIME; pass --dt (the time step) or --shear-rate");
      case ImportError::Remedy::unit_style:
        throw DataError(what + " (--units): drop --units, or give the dump's", e.where());
      case ImportError::Remedy::shear_rate_sign:
        throw DataError("cannot infer the time step from --shear-rate: the tilt does not grow with that sign",
                        e.where());
    }
    throw e;
  }
  void report(const ImportReport& rep) const {
    if (rep.image_overflow_repairs)
      warn("repaired " + std::to_string(rep.image_overflow_repairs) + " image flags that LAMMPS wrapped at +-512");
    if (!rep.flip_defects.empty()) {
      std::ostringstream os;
      os << rep.flip_defects.size() << " atom(s) lost the remap-v shift at a box flip (LAMMPS defect, v_x off by "
         << "+-shear_rate*Lz)" << (repair_ ? ", repaired" : "; --repair-flip-velocities corrects them") << ": id@frame";
      for (size_t i = 0; i < rep.flip_defects.size() && i < 20; ++i)
        os << ' ' << rep.flip_defects[i].id << '@' << rep.flip_defects[i].frame;
      if (rep.flip_defects.size() > 20) os << " ...";
      warn(os.str());
    }
  }
  bool shear_rate_set() const { return shear_rate_ == shear_rate_; }
  //! The whole of `t` as an integer; nullopt if it is not one.
  static std::optional<int64_t> integer(const std::string& t) {
    size_t used = 0;
    try {
      const int64_t v = std::stoll(t, &used);
      if (used == t.size()) return v;
    } catch (const std::exception&) {
    }
    return std::nullopt;
  }
  //! "A:B", "A:" or ":B" (integers).
  static std::pair<std::optional<int64_t>, std::optional<int64_t>> parse_range(const std::string& s, const char* flag) {
    const size_t colon = s.find(':');
    if (colon == std::string::npos) throw UsageError(std::string(flag) + ": expected A:B, A: or :B, got '" + s + "'");
    auto end = [&](const std::string& t) -> std::optional<int64_t> {
      if (t.empty()) return std::nullopt;
      if (const auto v = integer(t)) return v;
      throw UsageError(std::string(flag) + ": expected A:B with integers, got '" + s + "'");
    };
    auto range = std::make_pair(end(s.substr(0, colon)), end(s.substr(colon + 1)));
    if (range.first && range.second && *range.second < *range.first)
      throw UsageError(std::string(flag) + ": the range '" + s + "' is empty");
    return range;
  }
  std::string input_ = "-";
  std::string positional_output_;
  double dt_ = 0;
  double shear_rate_ = std::nan("");
  std::string require_, frames_, steps_, units_;
  size_t every_ = 1;
  std::string types_text_;
  bool repair_ = false;
  hsize_t chunk_frames_ = 0, chunk_particles_ = 0;
};

}  // namespace

std::unique_ptr<Tool> make_import_lammps() { return std::make_unique<ImportLammps>(); }

}  // namespace grantraj::cli
