// numpy arrays in and out of the module. Inputs are read in place: a C-contiguous array
// of exactly the dtype wanted, else ValueError (nothing is converted or copied silently).
// Results are read-only views onto the compute object that owns them.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj::python {

namespace py = pybind11;

//! The cell of one frame from its rows: edges [3][3] (a, b, c as rows) and origin [3].
Box box_at(const double* edges, const double* origin);

//! ValueError unless `ok`.
void require(bool ok, const std::string& message);
//! "(3, any, 3)"
std::string shape_text(const std::vector<py::ssize_t>& shape);
//! Clears NPY_ARRAY_WRITEABLE.
py::array read_only(py::array a);

template <class T>
const char* dtype_name() {
  if constexpr (std::is_same_v<T, double>) return "float64";
  if constexpr (std::is_same_v<T, int32_t>) return "int32";
  if constexpr (std::is_same_v<T, int64_t>) return "int64";
  return "?";
}

//! A checked input: its data and shape; `keep` holds a converted copy alive.
template <class T>
struct In {
  const T* data = nullptr;
  std::vector<py::ssize_t> shape;
  py::object keep;
  size_t dim(size_t i) const { return static_cast<size_t>(shape[i]); }
  size_t size() const {
    size_t n = 1;
    for (py::ssize_t s : shape) n *= static_cast<size_t>(s);
    return n;
  }
};

//! The array `obj` as a C-contiguous array of T: in place where it already is one, else
//! a converted copy (float32 from MDAnalysis, a transposed view, a list); ValueError, in
//! one line naming `name`, where numpy cannot convert it safely (floats to int32 flags).
py::array as_array_of(const py::handle& obj, const char* name, const py::dtype& want, const std::string& shape);

//! `shape` entries of -1 match any extent; `finite` refuses NaN and infinities, naming
//! the first such element.
template <class T>
In<T> input(const py::handle& obj, const char* name, std::initializer_list<py::ssize_t> shape, bool finite = true) {
  const std::vector<py::ssize_t> want(shape);
  const py::array a = as_array_of(obj, name, py::dtype::of<T>(), shape_text(want));
  std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
  bool match = got.size() == want.size();
  for (size_t i = 0; match && i < want.size(); ++i) match = want[i] < 0 || want[i] == got[i];
  require(match, std::string(name) + ": expected shape " + shape_text(want) + ", got " + shape_text(got));
  In<T> in{static_cast<const T*>(a.data()), got, a};
  if constexpr (std::is_floating_point_v<T>) {
    if (finite) {
      const size_t n = in.size();
      for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(in.data[i])) {
          std::ostringstream os;
          os << name << ": element " << i << " (flat index) is " << in.data[i] << ", not a finite number";
          throw py::value_error(os.str());
        }
    }
  }
  return in;
}

//! A rate argument: a number or a [T] array (each frame's), as `shear_rate` everywhere;
//! ValueError in one line otherwise.
std::vector<double> rate_series(const py::handle& obj, const char* name, size_t frames);
//! One rate from a number or an array of each frame's (their mean; the value itself
//! where all are equal, so a constant rate keeps its bits).
double rate_value(const py::handle& obj, const char* name);
//! A number, or ValueError in one line naming `name` (for arguments pybind11 would
//! otherwise reject with a dump of the array passed).
double number(const py::handle& obj, const char* name);

//! As input(), None giving an empty In (data == nullptr).
template <class T>
In<T> optional_input(const py::handle& obj, const char* name, std::initializer_list<py::ssize_t> shape,
                     bool finite = true) {
  if (obj.is_none()) return {};
  return input<T>(obj, name, shape, finite);
}

//! A read-only array over `data` (a vector or std::array), kept alive by `owner`.
template <class Container>
py::array view(const Container& data, std::vector<py::ssize_t> shape, const py::handle& owner) {
  using T = typename Container::value_type;
  return read_only(py::array(py::dtype::of<T>(), std::move(shape), {}, data.data(), owner));
}

//! A new read-only array holding a copy of `data`.
template <class Container>
py::array copy(const Container& data, std::vector<py::ssize_t> shape) {
  using T = typename Container::value_type;
  return read_only(py::array(py::dtype::of<T>(), std::move(shape), {}, data.data()));
}

//! A member `void compute(args...)` bound as a method that returns self (for chaining:
//! `grantraj.MSD().compute(u, dt=0.1).D`).
//! The library's warnings issued since the last call, raised as grantraj.GrantrajWarning
//! through Python's `warnings` (module.cpp queues them: a warning may come from a thread
//! without the GIL). Needs the GIL; throws error_already_set where a filter turns one into
//! an error.
void issue_warnings();

//! A member `void compute(args...)` bound as a method that returns self (for chaining:
//! `grantraj.MSD().compute(u, dt=0.1).D`); the warnings it raised go to `warnings`.
template <class C, class... A>
auto returns_self(void (C::*f)(A...)) {
  return [f](py::object self, A... a) {
    try {
      (self.cast<C&>().*f)(std::forward<A>(a)...);
    } catch (...) {
      try {
        issue_warnings();
      } catch (const py::error_already_set&) {  // the compute's own error is the one to raise
      }
      throw;
    }
    issue_warnings();
    return self;
  };
}

//! Sets OpenMP's thread count for the calling thread while alive (0 keeps the default).
class Threads {
 public:
  explicit Threads(int threads);
  ~Threads();
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;

 private:
  int previous_ = 0;
};

}  // namespace grantraj::python
