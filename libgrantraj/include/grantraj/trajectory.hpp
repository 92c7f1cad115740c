// In-memory pieces of a trajectory: fixed per-particle properties, one frame, and the
// shear history. Arrays are row-major [N][3]; an empty vector means "not recorded".
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "grantraj/box.hpp"
#include "grantraj/units.hpp"

namespace grantraj {

struct ParticleProperties {
  std::vector<int64_t> id;        //!< ascending; row i of every array is particle id[i]
  std::vector<int32_t> species;   //!< LAMMPS atom type
  std::vector<double> diameter;   //!< length
  std::vector<double> mass;       //!< mass
  size_t size() const { return id.size(); }
};

//! Which per-frame arrays a trajectory carries (position and image always).
struct Fields {
  bool velocity = false;
  bool force = false;
  bool angular_velocity = false;
};

struct Frame {
  int64_t step = 0;
  double time = 0;
  Box box;
  std::vector<double> position;   //!< wrapped as recorded (may sit just outside the cell)
  std::vector<int32_t> image;     //!< periodic images, so x_u = x + image . edges
  std::vector<double> velocity;
  std::vector<double> force;
  std::vector<double> angular_velocity;
};

//! Simple shear along `flow_axis` with gradient along `gradient_axis` (x = 0, z = 2).
struct ShearHistory {
  int flow_axis = 0;
  int gradient_axis = 2;
  double nominal_rate = std::nan("");  //!< imposed rate, or the fitted one (1/time)
  std::vector<double> offset;   //!< cumulative tilt, unwrapped across flips (length)
  std::vector<double> strain;   //!< offset / L_gradient
  std::vector<double> rate;     //!< per frame, from the strain history (1/time)
  std::vector<int64_t> flips;   //!< cumulative number of box flips
};

}  // namespace grantraj
