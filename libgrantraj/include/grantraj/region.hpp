// A bulk selection for the statistics: the grains whose coordinate along one axis (the
// gradient: z) lies in [lo, hi], in length units, so that walls, the grains glued in
// them and their slip layers stay out of D, the velocity moments and phi.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

namespace grantraj {

struct Region {
  int axis = 2;
  double lo = 0, hi = 0;
  bool contains(double x) const { return x >= lo && x <= hi; }
};

//! The one direction that is not periodic (walls: box@boundary "none"), or -1 when
//! none or several are: the gradient of a wall-driven flow.
int wall_normal(const std::array<bool, 3>& periodic);

//! The rows of `values` ([n][3]) whose `position` ([n][3], as recorded) lies inside,
//! compacted into `out`; returns how many.
size_t rows_inside(const Region& region, const double* position, const double* values, size_t n,
                   std::vector<double>& out);

//! The slab's solid fraction: the volume of each sphere (centre position [n][3], diameter
//! [n]) that lies between lo and hi along the axis (two spherical caps: a grain the edge
//! cuts counts in part, so layering at the edges biases nothing), over area * (hi - lo).
//! `inside` (if given) receives how many centres lie in the slab.
double slab_solid_fraction(const Region& region, const double* position, const std::vector<double>& diameter,
                           double area, size_t* inside = nullptr);

//! One msd group per particle: 0 inside (position [n][3]), -1 (left out) outside.
std::vector<int> region_groups(const Region& region, const std::vector<double>& position);

}  // namespace grantraj
