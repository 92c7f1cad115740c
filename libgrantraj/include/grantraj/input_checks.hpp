// Checks of a trajectory handed to the analyses as arrays (the Python module's
// Trajectory.from_arrays and Unshear): inputs that are physically wrong but would
// otherwise pass, and give wrong numbers without a word. Each throws DataError saying
// what is wrong, where (the frame) and what to pass instead.
#pragma once
#include <cstddef>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

//! The cell must be restricted (rows a = (Lx,0,0), b = (xy,Ly,0), c = (xz,yz,Lz): the
//! tilts are then the shear); a cell whose transpose is restricted was given as columns.
void require_restricted(const Box& box, size_t frame);

//! The strain against the cells: strain x L_gradient equal to the tilt edges(gradient,
//! flow) modulo the period L_flow (to 1e-5 of it), and unwrapped across flips: no step
//! between frames off the median step by half a flip (L_flow / L_gradient) or more.
void check_strain_history(const std::vector<Box>& boxes, const std::vector<double>& strain, int flow,
                          int gradient);

//! The width of the cell across axis `axis`: volume / |the other two edges' cross product|.
double cell_width(const Box& box, int axis);

}  // namespace grantraj
