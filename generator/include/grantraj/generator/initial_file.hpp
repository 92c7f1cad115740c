// A user's initial state for `generate --initial` and `lammps-deck --initial`: one frame of
// a grantraj document (HDF5), of a LAMMPS text dump, or a LAMMPS data file (atom_style
// sphere, as lammps-deck writes it). The file gives the grains (positions, image flags,
// diameters, masses, velocities and angular velocities where it has them) and the box,
// tilt included; the scene gives everything else (docs/scenes.md, "Starting from a file").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "grantraj/generator/initial_state.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct InitialSource {
  std::string path;
  int64_t frame = -1;  //!< frame of a dump or document (0-based; negative counts from the end)
};

struct InitialState {
  System system;
  PackingReport packing;              //!< phi, min_gap (< 0: the state has contacts), q6
  std::string format;                 //!< "grantraj document", "LAMMPS dump", "LAMMPS data file"
  std::vector<std::string> warnings;  //!< for the tool to issue
};

//! Reads and checks the state: the box cubic with edge box.L and no xy or yz tilt,
//! |xz| <= L/2; finite positive diameters and masses; no overlap above 0.5 d (the blow-up
//! bound). Without velocities the packing's (stream profile plus noise, from the seed);
//! without masses density * pi d^3 / 6; without angular velocities zero. Errors
//! (DataError) name the file and the line or frame.
InitialState read_initial_state(const InitialSource& source, const Scene& scene);

}  // namespace grantraj::gen
