// MSD: the MSD tensor over all time origins, D_ij with block errors and alpha(lag), as
// `grantraj msd-tensor` computes them.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/byte_size.hpp"
#include "grantraj/diffusion.hpp"
#include "grantraj/error.hpp"
#include "grantraj/msd.hpp"

namespace grantraj::python {

namespace {

using Window = std::optional<std::array<double, 2>>;

struct MsdCompute {
  msd::Options opt;
  // Results.
  size_t frames = 0, particles = 0;
  double dt = 0, rate = 0;
  std::vector<int64_t> lag;
  std::vector<double> value, alpha, block_value;
  diffusion::LagAxis axis, window;  //!< of the lags kept, of the fit window's two ends
  size_t block_frames = 0;
  diffusion::Fit fit;

  MsdCompute(size_t blocks, const std::string& method, const py::object& memory, int threads) {
    require(blocks >= 2 && blocks <= 1000, "blocks must be in 2..1000");
    require(method == "fft" || method == "direct", "method must be 'fft' or 'direct', got '" + method + "'");
    opt.blocks = blocks;
    opt.direct = method == "direct";
    opt.threads = threads;
    require(threads >= 0, "threads must be >= 0 (0 = all cores)");
    if (py::isinstance<py::str>(memory)) {
      try {
        opt.memory_bytes = parse_byte_size(memory.cast<std::string>());
      } catch (const std::invalid_argument& e) {
        throw py::value_error(std::string("memory: ") + e.what());
      }
    } else {
      opt.memory_bytes = memory.cast<size_t>();
    }
  }

  //! A (lo, hi) pair, None for none; ValueError in one line otherwise.
  static Window pair_of(const py::handle& obj, const char* name) {
    if (obj.is_none()) return std::nullopt;
    const auto v = input<double>(obj, name, {2});
    require(v.data[1] > v.data[0], std::string(name) + ": expected (lo, hi) with lo < hi");
    return std::array<double, 2>{v.data[0], v.data[1]};
  }

  void compute(const py::handle& u_in, const py::handle& dt_in, const py::handle& time_in, const py::handle& rate_in,
               const py::handle& fit_strain_obj, const py::handle& fit_time_obj, size_t log_lags,
               std::array<bool, 3> periodic) {
    const auto u = input<double>(u_in, "u", {-1, -1, 3});
    const size_t t = u.dim(0), n = u.dim(1);
    const auto time = optional_input<double>(time_in, "time", {static_cast<py::ssize_t>(t)});
    require(dt_in.is_none() != (time.data == nullptr), "give exactly one of dt (the frame interval) and time ([T])");
    require(t >= 4, "need at least 4 frames, got " + std::to_string(t));
    const Window fit_strain_in = pair_of(fit_strain_obj, "fit_strain"), fit_time_in = pair_of(fit_time_obj, "fit_time");
    // shear_rate: a number or each frame's rates (Trajectory.shear_rate); lag strain uses their mean.
    const std::vector<double> rates = rate_series(rate_in, "shear_rate", t);
    double shear_rate = rates[0];  // a number keeps its bits; varying rates give their mean
    if (std::any_of(rates.begin(), rates.end(), [&](double r) { return r != rates[0]; }))
      shear_rate = std::accumulate(rates.begin(), rates.end(), 0.0) / static_cast<double>(t);
    require(fit_time_in || std::abs(shear_rate) > 0,
            "shear_rate is 0: pass shear_rate= (a number or Trajectory.shear_rate) for a sheared run, or fit_time=(lo, hi) "
            "in lag time for an unsheared one");
    dt = !dt_in.is_none() ? number(dt_in, "dt") : diffusion::frame_interval(std::vector<double>(time.data, time.data + t));
    require(dt > 0 && std::isfinite(dt), "the frame interval must be positive");
    rate = std::abs(shear_rate);
    frames = t;
    particles = n;
    msd::Result r;
    {
      py::gil_scoped_release release;
      auto read = [&](size_t p0, size_t p1, double* out) {
        const size_t w = (p1 - p0) * 3;
        for (size_t k = 0; k < t; ++k) std::memcpy(out + k * w, u.data + (k * n + p0) * 3, w * sizeof(double));
      };
      r = msd::compute(t, n, read, opt);
    }
    std::array<size_t, 2> ends{};
    try {
      ends = diffusion::window_lags(diffusion::window_time(fit_time_in, fit_strain_in, rate), dt, r.block_frames, t);
    } catch (const DataError& e) {  // msd-tensor's hint, in the module's words
      throw DataError(std::string(e.what()) + ": use a longer run, fewer blocks, or fit_strain=/fit_time=", e.where());
    }
    const auto [lo, hi] = ends;
    fit = diffusion::fit(r, dt, lo, hi);
    diffusion::check_window(diffusion::window_exponent(r.full, lo, hi), periodic);  // msd-tensor's guard
    window = diffusion::lag_axis({lo, hi}, t, dt, rate);
    const auto lags = diffusion::lags(t, log_lags);
    lag.assign(lags.begin(), lags.end());
    axis = diffusion::lag_axis(lags, t, dt, rate);
    value = diffusion::tensors_at(r.full, lags);
    alpha = diffusion::alpha(r.full, t, lags);
    block_frames = r.block_frames;
    block_value.clear();
    std::vector<size_t> all(block_frames);
    for (size_t m = 0; m < block_frames; ++m) all[m] = m;
    for (const auto& b : r.blocks) {
      const auto v = diffusion::tensors_at(b, all);
      block_value.insert(block_value.end(), v.begin(), v.end());
    }
  }
};

}  // namespace

void bind_msd(py::module_& m) {
  using M = MsdCompute;
  auto L = [](const M& c) { return static_cast<py::ssize_t>(c.lag.size()); };
  auto self_of = [](py::object& self) -> const M& { return self.cast<const M&>(); };
  py::class_<M>(m, "MSD", R"(The MSD tensor over all time origins and the self-diffusion tensor.

MSD(blocks=8, method='fft', memory='512M', threads=0)
compute(u, dt=None, time=None, shear_rate=0.0, fit_strain=None, fit_time=None, log_lags=0,
        periodic=(True, True, True))
  u [T][N][3] non-affine displacements (Unshear.displacement), frames evenly spaced:
  the frame interval dt (the time between frames, not the MD time step), or time [T]
  (checked to be even, as msd-tensor does). shear_rate: a number or [T] (each frame's,
  Trajectory.shear_rate; their mean sets the lag strain). Arrays of another dtype
  (float32) or layout are converted (a copy).
  M_ij(lag) = <(u_i(t+lag) - u_i(t)) (u_j(t+lag) - u_j(t))> over all origins and grains,
  by FFT in double precision ('direct': the O(T^2) sum). D_ij = slope of M_ij against
  lag time / 2 over the diffusive window: fit_time (LO, HI), or fit_strain (LO, HI)
  over |shear_rate|, or by default lag strain 1 to 2 (the campaign's window,
  docs/tradeoffs.md; msd-tensor's default too, whatever `blocks`). Errors: the run is cut into
  `blocks` time blocks and D fitted in each, error = std/sqrt(blocks)
  (docs/physics.md d, e). log_lags = K keeps about K log-spaced lags in the outputs.
  Warns (GrantrajWarning) as msd-tensor does: M_ii growing faster than lag^1.6 across
  the window (advective: the mean flow left in u), or slower than lag^0.85 along a
  direction that `periodic` (Trajectory.periodic: box@boundary) marks bounded by walls;
  else one above 1.25 (not yet diffusive: fit a later window).)")
      .def(py::init<size_t, const std::string&, const py::object&, int>(), py::arg("blocks") = 8,
           py::arg("method") = "fft", py::arg("memory") = "512M", py::arg("threads") = 0)
      .def("compute", returns_self(&M::compute), py::arg("u"), py::arg("dt") = py::none(),
           py::arg("time") = py::none(), py::arg("shear_rate") = 0.0, py::arg("fit_strain") = py::none(),
           py::arg("fit_time") = py::none(), py::arg("log_lags") = 0,
           py::arg("periodic") = std::array<bool, 3>{true, true, true}, "computes; returns self")
      .def_property_readonly("lag", [=](py::object self) { return view(self_of(self).lag, {L(self_of(self))}, self); }, "[L] lags in frames (1)")
      .def_property_readonly("lag_time", [=](py::object self) { return view(self_of(self).axis.time, {L(self_of(self))}, self); },
                             "[L] lag time (time)")
      .def_property_readonly("lag_strain", [=](py::object self) { return view(self_of(self).axis.strain, {L(self_of(self))}, self); },
                             "[L] lag strain |rate| lag time (1)")
      .def_property_readonly("n_origins", [=](py::object self) { return view(self_of(self).axis.origins, {L(self_of(self))}, self); }, "[L] time origins averaged over (1)")
      .def_property_readonly("msd", [=](py::object self) { return view(self_of(self).value, {L(self_of(self)), 3, 3}, self); },
                             "[L][3][3] the MSD tensor (length^2)")
      .def_property_readonly("alpha", [=](py::object self) { return view(self_of(self).alpha, {L(self_of(self)), 3}, self); },
                             "[L][3] local exponent d ln M_ii / d ln lag (NaN where undefined)")
      .def_property_readonly("block_msd", [=](py::object self) {
        const M& c = self_of(self);
        const auto bf = static_cast<py::ssize_t>(c.block_frames);
        return view(c.block_value, {bf > 0 ? static_cast<py::ssize_t>(c.block_value.size()) / (9 * bf) : 0, bf, 3, 3}, self);
      }, "[B][T/B][3][3] the MSD tensor of each time block (length^2)")
      .def_property_readonly("D", [](const M& c) { return copy(diffusion::row_major(c.fit.D), {3, 3}); },
                             "[3][3] self-diffusion tensor (length^2/time)")
      .def_property_readonly("D_error", [](const M& c) { return copy(diffusion::row_major(c.fit.D_error), {3, 3}); },
                             "[3][3] block error of D (length^2/time)")
      .def_property_readonly("eigenvalues", [](const M& c) {
        return copy(std::vector<double>(c.fit.eigenvalues.data(), c.fit.eigenvalues.data() + 3), {3});
      }, "[3] eigenvalues of D, descending (length^2/time)")
      .def_property_readonly("eigenvalues_error", [](const M& c) {
        return copy(std::vector<double>(c.fit.eigenvalues_error.data(), c.fit.eigenvalues_error.data() + 3), {3});
      }, "[3] block errors of the eigenvalues (length^2/time)")
      .def_property_readonly("eigenvectors", [](const M& c) { return copy(diffusion::row_major(c.fit.eigenvectors), {3, 3}); }, "[3][3] eigenvectors as columns, matching eigenvalues (1)")
      .def_property_readonly("anisotropy", [](const M& c) { return c.fit.anisotropy; }, "anisotropy of D (1)")
      .def_property_readonly("anisotropy_error", [](const M& c) { return c.fit.anisotropy_error; }, "block error of the anisotropy (1)")
      .def_property_readonly("fit_lags", [](const M& c) { return std::make_pair(c.fit.lag_lo, c.fit.lag_hi); },
                             "(lo, hi) the window in frames, inclusive")
      .def_property_readonly("fit_time", [=](py::object self) { return view(self_of(self).window.time, {2}, self); }, "[2] the window in lag time (time)")
      .def_property_readonly("fit_strain", [=](py::object self) { return view(self_of(self).window.strain, {2}, self); }, "[2] the window in lag strain (1)")
      .def_readonly("frame_interval", &M::dt, "dt (time)")
      .def_property_readonly("blocks", [](const M& c) { return c.fit.blocks; }, "time blocks the errors came from (1)");
}

}  // namespace grantraj::python
