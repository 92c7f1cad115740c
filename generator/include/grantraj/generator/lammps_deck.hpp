// The LAMMPS input for a scene and an initial state: `DIR/in.lammps` + `DIR/data.grantraj`,
// running the same plan (plan.hpp) with pair gran/hooke/history, fix nve/sphere and fix
// deform, dumping what import-lammps reads losslessly (%.17g, image flags, sorted ids).
#pragma once
#include <string>

#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct DeckOptions {
  std::string dump_file = "dump.lammps";          //!< relative to DIR
  std::string observables_file = "observables.lammps";  //!< virial pressure, coordination, per snapshot
};

//! Writes DIR/in.lammps and DIR/data.grantraj (DIR must exist). gamma_n as the scene derives it.
void write_lammps_deck(const Scene& scene, const System& initial, const Plan& plan, const std::string& dir,
                       const DeckOptions& opt = {});

}  // namespace grantraj::gen
