// A trajectory held in memory, built from numpy arrays (Trajectory.from_arrays) or an
// MDAnalysis Universe (Trajectory.from_mdanalysis): what import-lammps would have
// written, image flags and strain history included, checked as the analyses need it.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/box.hpp"
#include "grantraj/trajectory.hpp"

namespace grantraj::python {

struct MemoryTrajectory {
  std::string name;
  size_t frames = 0, particles = 0;
  std::map<std::string, std::vector<double>> fields;  //!< "position", "velocity": [T][N][3]
  std::vector<int32_t> image;                         //!< [T][N][3]
  std::vector<Box> boxes;
  std::vector<double> time;
  std::vector<int64_t> step;
  ShearHistory shear;
  ParticleProperties props;
  std::array<bool, 3> periodic{true, true, true};
};

//! The arguments of Trajectory.from_arrays (docstring in bind_document.cpp).
struct ArraysIn {
  pybind11::handle position{Py_None}, edges{Py_None}, origin{Py_None}, image{Py_None}, time{Py_None}, step{Py_None},
      dt{Py_None}, velocity{Py_None}, strain{Py_None}, shear_rate{Py_None}, mass{Py_None}, diameter{Py_None},
      id{Py_None};
  int flow = 0, gradient = 2;
  std::string name = "arrays";
};
MemoryTrajectory trajectory_from_arrays(const ArraysIn& in);

//! Iterates universe.trajectory (frames start:stop:step) into ArraysIn: positions and
//! velocities (float32, converted), edges from ts.dimensions, ts.data["step"]; masses
//! and diameters from the arguments (MDAnalysis guesses masses from LAMMPS types).
MemoryTrajectory trajectory_from_mdanalysis(const pybind11::object& universe, const pybind11::handle& dt,
                                            const pybind11::handle& mass, const pybind11::handle& diameter,
                                            const pybind11::handle& shear_rate, int flow, int gradient);

//! [T][6] or [6] a, b, c, alpha, beta, gamma (degrees; MDAnalysis's dimensions) to
//! [T][3][3] (or [3][3]) restricted edge rows (LAMMPS's form: a along x, b in the xy plane).
pybind11::array edges_from_dimensions(const pybind11::handle& dimensions);

//! The strain history of edges [T][3][3] (strain_history.hpp): returns the strain [T].
pybind11::array strain_history_of(const pybind11::handle& edges, const pybind11::handle& time,
                                  const pybind11::handle& shear_rate, int flow, int gradient);

}  // namespace grantraj::python
