// The run plan shared by `generate` and `lammps-deck`: preparation then production,
// cut into segments (LAMMPS `run` commands) that start a few steps before each box flip.
// LAMMPS 2021/2022 loses the remap-v shift for grains wrapped at a flip (docs/physics.md
// a.11) unless a run's setup wrapped them just before; the generator follows the same
// plan, so that both codes do the same setup evaluations on the same steps.
#pragma once
#include <cstdint>
#include <vector>

#include "grantraj/generator/scene.hpp"

namespace grantraj::gen {

struct Segment {
  int64_t begin = 0;   //!< step at which the segment's setup runs
  int64_t steps = 0;
  //! Steps the box schedule of the segment spans (LAMMPS `run steps start begin stop
  //! begin+span`): `steps`, except for the last segment, which spans to the cut a longer
  //! run would make next, so that the schedule, hence every bit of the trajectory, does
  //! not depend on where the production ends (an extended run equals a longer one).
  int64_t span = 0;
  bool record = false; //!< production (frames are written)
};

struct Plan {
  int64_t prep_steps = 0, prod_steps = 0;
  std::vector<Segment> segments;
  int64_t total() const { return prep_steps + prod_steps; }
};

//! Steps of each phase from the strains, and the segments, for a cubic box starting at
//! tilt xz0 at step 0. `lead` steps before each flip a new segment starts.
Plan make_plan(const Scene& scene, double xz0 = 0, int lead = 1);

}  // namespace grantraj::gen
