// Overlap removal by energy minimisation: FIRE (Bitzek et al., PRL 97, 170201, 2006) on
// the harmonic overlap energy sum (r_i + r_j - r)^2 / 2 of grains of unit mass. Below
// jamming (phi_J ~ 0.64 for these packings) the energy's minimum is zero, reached in a
// few hundred iterations whatever N (docs/physics.md j.7), so the cost is O(N).
// Deterministic: serial sums in a fixed order over the pair list build_pairs makes.
#pragma once
#include <cstdint>
#include <string>

#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct RelaxReport {
  int64_t iterations = 0;  //!< force evaluations
  int64_t rebuilds = 0;    //!< neighbour-list builds
};

//! Moves s.x (s.radius as given) until no pair overlaps by more than tol (r_i + r_j);
//! x ends wrapped into the cell. Throws DataError naming `where` after max_iterations.
RelaxReport relax_overlaps(System& s, double tol, double skin, int64_t max_iterations, const std::string& where);

}  // namespace grantraj::gen
