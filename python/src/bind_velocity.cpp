// VelocityStats: moments, excess kurtosis, PDFs and exponential tails of the fluctuation
// velocity, with block errors over frames, as `grantraj vpdf` computes them.
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/velocity_stats.hpp"

namespace grantraj::python {

namespace {

struct VelocityCompute {
  size_t blocks;
  DistributionOptions opt;
  VelocityMomentsResult moments;
  VelocityDistributionResult distribution;
  std::array<double, 3> scaled{};

  VelocityCompute(size_t b, size_t bins, double range, double tail) : blocks(b) {
    require(b >= 2, "blocks must be >= 2 (the CLI takes >= 5)");
    require(bins >= 2, "bins must be >= 2");
    require(range > 0 && std::isfinite(range), "range must be positive (units of sigma)");
    require(tail >= 0 && std::isfinite(tail), "tail_threshold must be >= 0 (units of sigma)");
    opt.bins = bins;
    opt.range = range;
    opt.tail_threshold = tail;
    scaled.fill(std::numeric_limits<double>::quiet_NaN());
  }

  void compute(const py::handle& dv_in, const py::handle& rate_in, std::optional<double> diameter) {
    const auto dv = input<double>(dv_in, "dv", {-1, -1, 3});
    const size_t t = dv.dim(0), n = dv.dim(1);
    require(t >= 1, "need at least one frame");
    std::optional<double> rate;  // a number or each frame's rates
    if (!rate_in.is_none()) rate = rate_value(rate_in, "shear_rate");
    py::gil_scoped_release release;
    VelocityMoments mom(blocks);
    for (size_t k = 0; k < t; ++k) mom.add(dv.data + k * n * 3, n);
    moments = mom.result();
    VelocityDistribution dist(moments, opt);
    for (size_t k = 0; k < t; ++k) dist.add(dv.data + k * n * 3, n);
    distribution = dist.result();
    if (rate && diameter) scaled = variance_over_shear_scale(moments.variance, *rate, *diameter);
  }
};

//! The PDF's arrays as a dict (bin_center, bin_lower, bin_upper, density, count), as
//! /analysis/velocity/pdf holds them.
py::dict pdf(const Histogram& h) {
  const auto k = static_cast<py::ssize_t>(h.size());
  py::dict d;
  d["bin_center"] = copy(h.center, {k});
  d["bin_lower"] = copy(std::vector<double>(h.edges.begin(), h.edges.end() - 1), {k});
  d["bin_upper"] = copy(std::vector<double>(h.edges.begin() + 1, h.edges.end()), {k});
  d["density"] = copy(h.density, {k, 3});
  d["count"] = copy(std::vector<int64_t>(h.count.begin(), h.count.end()), {k, 3});
  return d;
}

}  // namespace

void bind_velocity(py::module_& m) {
  using V = VelocityCompute;
  auto three = [](const std::array<double, 3>& a) { return copy(a, {3}); };
  py::class_<V>(m, "VelocityStats", R"(Statistics of the fluctuation velocity dv, as `grantraj vpdf`.

VelocityStats(blocks=10, bins=101, range=8.0, tail_threshold=2.0)
compute(dv, shear_rate=None, diameter=None)
  shear_rate: a number or [T] (each frame's: their mean).
  dv [T][N][3] (Unshear.fluctuation_velocity), each component pooling all grains of all
  frames. variance (ddof 1), excess kurtosis G2 (scipy.stats.kurtosis(bias=False)),
  T = mean variance; errors by `blocks` contiguous blocks of frames, std/sqrt(B). PDFs
  of (dv_i - mean_i)/sigma_i over [-range, range]; tail slope: the MLE of
  exp(-beta |x|) above tail_threshold (1/sigma). With shear_rate and diameter:
  variance / (rate d)^2. Units: the velocity's (docs/physics.md i).)")
      .def(py::init<size_t, size_t, double, double>(), py::arg("blocks") = 10, py::arg("bins") = 101,
           py::arg("range") = 8.0, py::arg("tail_threshold") = 2.0)
      .def("compute", returns_self(&V::compute), py::arg("dv"), py::arg("shear_rate") = py::none(),
           py::arg("diameter") = py::none(), "computes; returns self")
      .def_property_readonly("mean", [=](const V& v) { return three(v.moments.mean); }, "[3] (velocity)")
      .def_property_readonly("variance", [=](const V& v) { return three(v.moments.variance); }, "[3] (velocity^2)")
      .def_property_readonly("variance_error", [=](const V& v) { return three(v.moments.variance_error); }, "[3] block error of variance (velocity^2)")
      .def_property_readonly("excess_kurtosis", [=](const V& v) { return three(v.moments.excess_kurtosis); },
                             "[3] G2 (1)")
      .def_property_readonly("excess_kurtosis_error", [=](const V& v) { return three(v.moments.excess_kurtosis_error); }, "[3] block error of excess_kurtosis (1)")
      .def_property_readonly("T", [](const V& v) { return v.moments.temperature; }, "granular temperature (velocity^2)")
      .def_property_readonly("T_error", [](const V& v) { return v.moments.temperature_error; }, "block error of T (velocity^2)")
      .def_property_readonly("n_samples", [](const V& v) { return v.moments.n_samples; }, "samples per component (1)")
      .def_property_readonly("n_frames", [](const V& v) { return v.moments.frames; }, "frames the statistics are over (1)")
      .def_property_readonly("variance_over_shear_scale", [=](const V& v) { return three(v.scaled); },
                             "[3] variance / (shear_rate diameter)^2 (NaN unless both were given)")
      .def_property_readonly("tail_slope", [=](const V& v) { return three(v.distribution.tail_slope); },
                             "[3] beta (1/sigma)")
      .def_property_readonly("tail_slope_error", [=](const V& v) { return three(v.distribution.tail_slope_error); }, "[3] error of tail_slope (1/velocity)")
      .def_property_readonly("n_tail", [](const V& v) { return copy(v.distribution.n_tail, {3}); }, "[3] samples in the exponential-tail fit (1)")
      .def_property_readonly("n_outside", [](const V& v) { return copy(v.distribution.linear.outside, {3}); }, "[3] samples beyond +-range of the linear pdf (1)")
      .def_property_readonly("pdf", [](const V& v) { return pdf(v.distribution.linear); },
                             "dict of the linear PDF (bin_center, bin_lower, bin_upper [K] in sigma; density, count [K][3])")
      .def_property_readonly("pdf_log", [](const V& v) { return pdf(v.distribution.log); },
                             "dict of the log-binned PDF (tails), as pdf");
}

}  // namespace grantraj::python
