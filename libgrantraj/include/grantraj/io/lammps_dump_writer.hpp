// Frames as a LAMMPS text dump (`dump custom` layout, triclinic box): what OVITO, VMD,
// MDAnalysis and LAMMPS itself (rerun, read_dump) read, and what import-lammps reads
// back. Numbers are written as the shortest decimal that reads back as the same double
// (std::to_chars), so a round trip through text loses no bit.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj::io {

//! One ATOMS column: value i is f[i * stride + offset] (or i[...] for an integer column).
struct DumpColumn {
  std::string name;
  const double* f = nullptr;
  const int32_t* i = nullptr;
  const int64_t* l = nullptr;
  size_t stride = 1, offset = 0;
};

//! Appends one frame to `out`: ITEM: TIME (if given), TIMESTEP, NUMBER OF ATOMS, BOX
//! BOUNDS (LAMMPS's restricted triclinic bounds "xy xz yz pp pp pp", or the general
//! "abc origin" form for a box that is not lower-triangular), and ATOMS with `columns`
//! for `n` particles.
void append_dump_frame(std::string& out, int64_t step, std::optional<double> time, const Box& box, size_t n,
                       const std::vector<DumpColumn>& columns);

}  // namespace grantraj::io
