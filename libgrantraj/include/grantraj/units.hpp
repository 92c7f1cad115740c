// The names of a trajectory's units: reduced granular (d, m, tau) by default, or those
// of a LAMMPS `units` style (its documentation's table), attached to every dataset.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace grantraj {

//! Names of the simulation's units, attached to every dataset as `unit`.
struct UnitSystem {
  std::string length = "d";  //!< grain diameter
  std::string time = "tau";  //!< sqrt(m / k_n)
  std::string mass = "m";    //!< mass of a grain of diameter d
  //! Where force is not mass*length/time^2 as a name (real: kcal/mol/Angstrom).
  std::string force_name;
  std::string velocity() const { return length + "/" + time; }
  std::string force() const { return force_name.empty() ? mass + "*" + length + "/" + time + "^2" : force_name; }
  std::string angular_velocity() const { return "1/" + time; }
  std::string rate() const { return "1/" + time; }
};

//! The LAMMPS unit styles with names here: lj (reduced: our granular d, m, tau), si,
//! cgs, micro, nano, real, metal.
const std::vector<std::string>& lammps_unit_styles();
//! The names of a LAMMPS unit style; nullopt for one not in lammps_unit_styles().
std::optional<UnitSystem> lammps_unit_system(const std::string& style);

}  // namespace grantraj
