// The Python module `grantraj`: libgrantraj's analyses on numpy arrays (docs/python.md).
#include <pybind11/pybind11.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/version.hpp"

namespace py = pybind11;

namespace {

// grantraj.DataError(ValueError), with the library's `what` and `where` as attributes.
PyObject* data_error_type = nullptr;

void raise_data_error(const grantraj::DataError& e) {
  const std::string message = e.where().empty() ? e.what() : std::string(e.what()) + ": " + e.where();
  py::object err = py::reinterpret_borrow<py::object>(data_error_type)(message);
  err.attr("what") = std::string(e.what());
  err.attr("where") = e.where();
  PyErr_SetObject(data_error_type, err.ptr());
}

// grantraj.GrantrajWarning(UserWarning), and the library's warnings waiting for the GIL.
PyObject* warning_type = nullptr;
std::mutex pending_mutex;
std::vector<std::string> pending;

void queue_warning(const std::string& message) {
  const std::lock_guard<std::mutex> lock(pending_mutex);
  pending.push_back(message);
}

}  // namespace

namespace grantraj::python {
void issue_warnings() {
  std::vector<std::string> now;
  {
    const std::lock_guard<std::mutex> lock(pending_mutex);
    now.swap(pending);
  }
  for (const std::string& message : now)
    if (PyErr_WarnEx(warning_type, message.c_str(), 1) != 0) throw py::error_already_set();
}
}  // namespace grantraj::python

PYBIND11_MODULE(grantraj, m) {
  m.doc() = R"(grantraj: self-diffusion and velocity statistics of sheared granular flows.

The analyses of the `grantraj` command-line tools on numpy arrays, computed by the same
library code (so the numbers are the CLI's): documents (Document, Trajectory), Unshear,
MSD, VelocityStats, kinetic theory (g0, kt_diffusivity, KineticTheory), Spectrum,
IntegralLength, Steinhardt and equilibration detection
(detect_equilibration, statistical_inefficiency); Trajectory.from_arrays and
Trajectory.from_mdanalysis for arrays from elsewhere. Arrays in: C-contiguous float64
(image flags int32) is read in place, other numeric dtypes (float32) and layouts are
converted (a copy); arrays out are read-only views. shear_rate is a number or [T].
Units are those of the inputs: reduced units d (length), tau (time), m (mass) for
grantraj's generator. Errors in the data raise grantraj.DataError (a ValueError) with
`.what` and `.where`; a bad array or argument raises ValueError. The CLI's guard
rails warn through Python's `warnings` as grantraj.GrantrajWarning.
See docs/python.md.)";
  m.attr("__version__") = grantraj::kVersion;
  m.attr("revision") = grantraj::kGitRevision;
  grantraj::h5::silence_library_errors();

  data_error_type = PyErr_NewExceptionWithDoc("grantraj.DataError",
                                              "The data or a file is wrong; .what says what, .where where "
                                              "(file, dataset, frame).",
                                              PyExc_ValueError, nullptr);
  m.attr("DataError") = py::handle(data_error_type);
  warning_type = PyErr_NewExceptionWithDoc("grantraj.GrantrajWarning",
                                           "A result that is computed but suspect (the library's guard rails: "
                                           "an advective MSD, a profile slope far from the imposed rate, ...).",
                                           PyExc_UserWarning, nullptr);
  m.attr("GrantrajWarning") = py::handle(warning_type);
  grantraj::set_warning_handler(queue_warning);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const grantraj::DataError& e) {
      raise_data_error(e);
    } catch (const grantraj::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  grantraj::python::bind_document(m);
  grantraj::python::bind_trajectory(m);
  grantraj::python::bind_unshear(m);
  grantraj::python::bind_msd(m);
  grantraj::python::bind_velocity(m);
  grantraj::python::bind_kinetic_theory(m);
  grantraj::python::bind_field(m);
  grantraj::python::bind_steinhardt(m);
  grantraj::python::bind_equilibration(m);
}
