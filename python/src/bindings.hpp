// One function per concern adds its classes and functions to the module (module.cpp).
#pragma once
#include <pybind11/pybind11.h>

namespace grantraj::python {

void bind_document(pybind11::module_& m);
void bind_trajectory(pybind11::module_& m);
void bind_unshear(pybind11::module_& m);
void bind_msd(pybind11::module_& m);
void bind_velocity(pybind11::module_& m);
void bind_kinetic_theory(pybind11::module_& m);
void bind_field(pybind11::module_& m);
void bind_steinhardt(pybind11::module_& m);
void bind_equilibration(pybind11::module_& m);

}  // namespace grantraj::python
