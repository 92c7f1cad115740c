#include "arrays.hpp"

#include <omp.h>

#include <algorithm>
#include <numeric>

namespace grantraj::python {

Box box_at(const double* edges, const double* origin) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.origin[a] = origin[a];
    for (int c = 0; c < 3; ++c) b.edges(a, c) = edges[3 * a + c];
  }
  return b;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw py::value_error(message);
}

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::ostringstream os;
  os << "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) os << ", ";
    if (shape[i] < 0)
      os << "any";
    else
      os << shape[i];
  }
  os << (shape.size() == 1 ? ",)" : ")");
  return os.str();
}

py::array as_array_of(const py::handle& obj, const char* name, const py::dtype& want, const std::string& shape) {
  const std::string expect = std::string(name) + ": expected an array of " + std::string(py::str(want.attr("name"))) +
                             " with shape " + shape;
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  require(a && !obj.is_none(), expect + ", got " + std::string(py::str(py::type::of(obj).attr("__name__"))));
  if (a.dtype().is(want) && (a.flags() & py::array::c_style) != 0) return a;
  const bool to_int = want.kind() == 'i';
  require(a.dtype().kind() == 'f' || a.dtype().kind() == 'i' || a.dtype().kind() == 'u' || a.dtype().kind() == 'b',
          expect + ", got dtype " + std::string(py::str(a.dtype())));
  require(!to_int || a.dtype().kind() != 'f', expect + " (integers), got dtype " + std::string(py::str(a.dtype())));
  // A converted copy (numpy's astype): float32 positions from MDAnalysis, a transposed view.
  return a.attr("astype")(want, py::arg("order") = "C").cast<py::array>();
}

std::vector<double> rate_series(const py::handle& obj, const char* name, size_t frames) {
  if (obj.is_none()) return {};
  require(!py::isinstance<py::str>(obj) && !py::isinstance<py::bytes>(obj),
          std::string(name) + ": expected a number or an array of shape (" + std::to_string(frames) +
              ",) (each frame's rate), got str");
  const py::array probe = py::array::ensure(obj);
  if (!probe) PyErr_Clear();
  if (PyFloat_Check(obj.ptr()) || PyLong_Check(obj.ptr()) || (probe && probe.ndim() == 0)) {  // numpy scalars too
    const double r = number(obj, name);
    return std::vector<double>(frames, r);
  }
  const auto t = static_cast<py::ssize_t>(frames);
  py::array a = as_array_of(obj, name, py::dtype::of<double>(), "(" + std::to_string(t) + ",)");
  require(a.ndim() == 1 && a.shape(0) == t, std::string(name) + ": expected a number or an array of shape (" +
                                                std::to_string(t) + ",) (each frame's rate), got shape " +
                                                shape_text(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())));
  const double* p = static_cast<const double*>(a.data());
  std::vector<double> v(p, p + frames);
  for (size_t k = 0; k < frames; ++k)
    require(std::isfinite(v[k]), std::string(name) + ": element " + std::to_string(k) + " is not a finite number");
  return v;
}

double rate_value(const py::handle& obj, const char* name) {
  const py::array probe = py::array::ensure(obj);
  if (!probe) PyErr_Clear();
  if (!probe || probe.ndim() == 0 || py::isinstance<py::str>(obj)) return number(obj, name);
  const py::array a = as_array_of(obj, name, py::dtype::of<double>(), "(T,)");
  require(a.ndim() <= 1 && a.size() >= 1, std::string(name) + ": expected a number or an array of shape (T,)");
  const std::vector<double> v = rate_series(obj, name, static_cast<size_t>(a.size()));
  if (std::all_of(v.begin(), v.end(), [&](double r) { return r == v[0]; })) return v[0];
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double number(const py::handle& obj, const char* name) {
  double v = std::nan("");
  try {
    v = py::float_(py::reinterpret_borrow<py::object>(obj)).cast<double>();
  } catch (const py::error_already_set&) {
    throw py::value_error(std::string(name) + ": expected a number, got " +
                          std::string(py::str(py::type::of(obj).attr("__name__"))));
  }
  require(std::isfinite(v), std::string(name) + " must be finite");
  return v;
}

py::array read_only(py::array a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

Threads::Threads(int threads) : previous_(omp_get_max_threads()) {
  require(threads >= 0, "threads must be >= 0 (0 = all cores)");
  if (threads > 0) omp_set_num_threads(threads);
}
Threads::~Threads() { omp_set_num_threads(previous_); }

}  // namespace grantraj::python
