// Turns a LAMMPS text dump into an H5MD trajectory: atoms sorted by id, positions
// wrapped with image flags (from ix iy iz, or derived from xu/xsu), image flags that
// LAMMPS wrapped at +-512 repaired, the cumulative strain unwrapped across box flips,
// the shear rate given or read off the tilt history, and the remap-v velocity defect
// of LAMMPS at flips (docs/physics.md a.11) detected and optionally repaired.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/lammps_dump.hpp"

namespace grantraj {

//! Which frames and atoms to import. Frames: dump frames [first, last) by 0-based index
//! and timesteps [step_lo, step_hi], then every `every`-th of those. Atoms: of the
//! `types` only (all if empty).
struct ImportSelection {
  size_t first = 0;
  std::optional<size_t> last;
  std::optional<int64_t> step_lo, step_hi;
  size_t every = 1;
  std::vector<int32_t> types;
};

struct ImportOptions {
  std::optional<double> dt;          //!< time per step, if the dump has no ITEM: TIME
  std::optional<double> shear_rate;  //!< imposed rate (1/time); else fitted from the tilts
  //! The LAMMPS unit style (lammps_unit_styles()), for a dump without ITEM: UNITS (LIGGGHTS
  //! writes none); one that contradicts the dump's ITEM: UNITS is an ImportError.
  std::optional<std::string> units;
  //! Fields that must be present: "image", "velocity", "force", "angular_velocity",
  //! "diameter", "mass". Everything present is imported either way.
  std::vector<std::string> require;
  bool repair_flip_velocities = false;
  ImportSelection select;
  bool parse_thread = true;  //!< parse the next frames on a second thread
  io::Chunking chunking;
  std::function<void(double fraction, size_t frames)> progress;  //!< may be empty
};

//! One atom whose velocity lost the remap-v shift at a flip.
struct FlipVelocityDefect {
  int64_t id;
  size_t frame;
  int64_t step;
  double jump;      //!< measured jump of delta v_x (velocity)
  double expected;  //!< +-shear_rate * Lz * (change of iz)
};

//! A data problem that a different request gets around; `remedy` says which request
//! (the library names no option: a tool adds its own).
class ImportError : public DataError {
 public:
  enum class Remedy {
    wider_selection,     //!< no frame of the dump is in ImportSelection
    constant_atoms,      //!< the atom count changes: select frames or types where it does not
    time_information,    //!< no ITEM: TIME and neither ImportOptions::dt nor shear_rate
    shear_rate_sign,     //!< the tilt does not grow with the sign of ImportOptions::shear_rate
    unit_style,          //!< ImportOptions::units contradicts the dump's ITEM: UNITS
  };
  ImportError(Remedy remedy, const std::string& what, std::string where)
      : DataError(what, std::move(where)), remedy_(remedy) {}
  Remedy remedy() const noexcept { return remedy_; }

 private:
  Remedy remedy_;
};

struct ImportReport {
  size_t frames = 0;
  size_t atoms = 0;
  std::string position_columns;  //!< e.g. "x y z + ix iy iz"
  std::vector<std::string> fields;
  std::string units;             //!< the unit style: ITEM: UNITS or ImportOptions::units, or empty
  UnitSystem unit_system;        //!< the names every dataset carries
  ShearHistory shear;
  double dt = std::nan("");
  //! The slope of strain against time, where it differs from ImportOptions::shear_rate
  //! by more than 1e-3 of it.
  std::optional<double> disagreeing_rate;
  size_t image_overflow_repairs = 0;
  std::vector<FlipVelocityDefect> flip_defects;
};

//! Reads every frame of `reader` and writes the trajectory into `file`.
ImportReport import_lammps(io::DumpReader& reader, hid_t file, const ImportOptions& opt);

//! Repairs a flag that LAMMPS stores in 10 bits: the change since the previous frame
//! is taken modulo 1024 into [-512, 512). 64-bit so no input can overflow it.
inline int64_t unwrap_image_flag(int64_t previous_corrected, int64_t previous_raw, int64_t raw) {
  int64_t d = (raw - previous_raw) % 1024;
  if (d >= 512) d -= 1024;
  if (d < -512) d += 1024;
  return previous_corrected + d;
}

}  // namespace grantraj
