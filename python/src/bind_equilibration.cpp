// Equilibration detection on one per-frame series, as `grantraj show` reports it
// (docs/physics.md m): pymbar 3.1's statisticalInefficiency and detectEquilibration.
#include <pybind11/stl.h>

#include <tuple>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/equilibration.hpp"

namespace grantraj::python {

namespace {

// NaN and infinities pass through, so that the library names them (grantraj.DataError).
std::vector<double> series_of(const py::handle& obj) {
  const auto in = input<double>(obj, "series", {-1}, false);
  return {in.data, in.data + in.size()};
}

}  // namespace

void bind_equilibration(py::module_& m) {
  m.def(
      "statistical_inefficiency",
      [](const py::handle& series, bool fast, size_t mintime) {
        return statistical_inefficiency(series_of(series), InefficiencyOptions{fast, mintime});
      },
      py::arg("series"), py::arg("fast") = false, py::arg("mintime") = 3,
      R"(g = 1 + 2 sum_t C(t) (1 - t/N) over lags up to the first t > mintime with C(t) <= 0,
at least 1 (pymbar 3.1's statisticalInefficiency; fast: lags 1, 2, 4, 7, ... weighted
by their steps). series: float64 [T], T >= 2. A constant series gives 1.)");
  m.def(
      "detect_equilibration",
      [](const py::handle& series, bool fast, size_t nskip, size_t mintime) {
        const Equilibration e = detect_equilibration(series_of(series), EquilibrationOptions{fast, nskip, mintime});
        return std::make_tuple(e.t0, e.g, e.n_eff);
      },
      py::arg("series"), py::arg("fast") = true, py::arg("nskip") = 1, py::arg("mintime") = 3,
      R"((t0, g, n_eff): the first steady frame t0, chosen as pymbar 3.1's detectEquilibration
chooses it (the origin maximising (T - t0 + 1)/g(t0), g(t0) the statistical inefficiency
of series[t0:], origins 0, nskip, 2 nskip, ...), g = g(t0) in double precision and
n_eff = (T - t0)/g. A constant series gives (0, 1.0, 1.0). docs/physics.md m.)");
}

}  // namespace grantraj::python
