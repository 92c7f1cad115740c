#include "arrays.hpp"

#include <omp.h>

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
