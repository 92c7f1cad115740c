// The gridded velocity field: Spectrum (E(k) in |k| shells) and IntegralLength (R_aa(r)
// and L_ia), as `grantraj spectrum` and `grantraj integral-length` compute them.
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/integral_length.hpp"
#include "grantraj/spectrum.hpp"

namespace grantraj::python {

namespace {

using Grid = std::optional<std::array<size_t, 3>>;

//! The frames of one compute(): checked arrays, and the grid for the first frame's cell.
struct FieldFrames {
  In<double> edges, origin, x, dv, mass_in;
  size_t t = 0, n = 0;
  std::vector<double> mass;

  FieldFrames(const py::handle& e, const py::handle& o, const py::handle& p, const py::handle& v, const py::handle& m) {
    x = input<double>(p, "position", {-1, -1, 3});
    t = x.dim(0);
    n = x.dim(1);
    const auto T = static_cast<py::ssize_t>(t), N = static_cast<py::ssize_t>(n);
    edges = input<double>(e, "edges", {T, 3, 3});
    origin = input<double>(o, "origin", {T, 3});
    dv = input<double>(v, "dv", {T, N, 3});
    mass_in = optional_input<double>(m, "mass", {N});
    require(t >= 1 && n >= 1, "need at least one frame and one grain");
    mass = mass_in.data ? std::vector<double>(mass_in.data, mass_in.data + n) : std::vector<double>(n, 1.0);
  }
  Box box(size_t k) const { return box_at(edges.data + k * 9, origin.data + k * 3); }
  std::array<size_t, 3> grid(const Grid& given, double cell) const {
    if (given) return *given;
    require(cell > 0 && std::isfinite(cell), "cell must be positive (length)");
    return grid_for_cell(box(0), cell);
  }
  //! Deposits every frame and hands the field to est.add (the GIL released).
  template <class Estimator>
  void add_frames(const std::array<size_t, 3>& g, Assignment a, int threads, Estimator& est) const {
    py::gil_scoped_release release;
    VelocityField field(g, a, threads);
    for (size_t k = 0; k < t; ++k) {
      field.compute(box(k), x.data + k * n * 3, dv.data + k * n * 3, mass.data(), n);
      est.add(field);
    }
  }
};

FieldOptions field_options(const std::string& assignment, bool deconvolve, bool subtract) {
  FieldOptions f;
  f.assignment = parse_assignment(assignment);
  f.deconvolve = deconvolve;
  f.subtract_shot_noise = subtract;
  return f;
}

//! One compute object of either tool: deposits every frame and hands it to Estimator.
template <class Estimator, class Options, class Result>
struct FieldCompute {
  Options opt;
  Grid given;
  double cell = 0;
  int threads = 0;
  std::array<size_t, 3> grid{};
  Result r;

  FieldCompute(Grid g, double c, size_t blocks, int th, const FieldOptions& field)
      : given(g), cell(c), threads(th) {
    require(!g || ((*g)[0] > 0 && (*g)[1] > 0 && (*g)[2] > 0), "grid: three positive node counts");
    require(blocks >= 2, "blocks must be >= 2");
    require(threads >= 0, "threads must be >= 0 (0 = all cores)");
    opt.field = field;
    opt.blocks = blocks;
  }
  void compute(const py::handle& e, const py::handle& o, const py::handle& p, const py::handle& v,
               const py::handle& m) {
    const FieldFrames f(e, o, p, v, m);
    grid = f.grid(given, cell);
    Estimator est(opt, f.t);
    f.add_frames(grid, opt.field.assignment, threads, est);
    r = est.result();
  }
};

using SpectrumCompute = FieldCompute<SpectrumEstimator, SpectrumOptions, SpectrumResult>;
using LengthCompute = FieldCompute<CorrelationEstimator, CorrelationOptions, IntegralLengthResult>;

SpectrumCompute make_spectrum(Grid g, double cell, const std::string& assignment, bool deconvolve, bool subtract,
                              const std::string& shells, double dk, size_t blocks, double k_trusted, int threads) {
  SpectrumCompute s(g, cell, blocks, threads, field_options(assignment, deconvolve, subtract));
  require(shells == "sum" || shells == "mode-mean", "shells must be 'sum' or 'mode-mean'");
  require(dk >= 0 && std::isfinite(dk), "dk must be >= 0 (0: 2 pi / the longest edge)");
  s.opt.shells = shells == "mode-mean" ? ShellNorm::mode_mean : ShellNorm::sum;
  s.opt.dk = dk;
  s.opt.k_trusted = k_trusted;
  return s;
}

LengthCompute make_length(Grid g, double cell, const std::string& assignment, bool deconvolve, bool subtract,
                          size_t blocks, int threads) {
  return LengthCompute(g, cell, blocks, threads, field_options(assignment, deconvolve, subtract));
}

const char* kFrames = R"(compute(edges, origin, position, dv, mass=None)
  edges [T][3][3] cell edge rows, origin [T][3], position [T][N][3] (wrapped or not),
  dv [T][N][3] fluctuation velocities, mass [N] (default 1).
  grid (N1, N2, N3), or cells of about `cell` along each edge of the first frame's cell;
  assignment 'ngp', 'cic' or 'tsc'. Errors: `blocks` contiguous blocks of frames.)";

template <class C>
py::array vec(const C& c, py::object self, std::vector<py::ssize_t> shape) {
  return view(c, std::move(shape), self);
}

void bind_spectrum(py::module_& m) {
  using S = SpectrumCompute;
  auto K = [](const S& s) { return static_cast<py::ssize_t>(s.r.k.size()); };
  auto self_of = [](py::object& o) -> const S& { return o.cast<const S&>(); };
  py::class_<S>(m, "Spectrum", (std::string(R"(The energy spectrum E(k) of the velocity fluctuations, as `grantraj spectrum`.

Spectrum(grid=None, cell=0.5, assignment='cic', deconvolve=True,
         subtract_shot_noise=True, shells='sum', dk=0.0, blocks=10, k_trusted=inf, threads=0)
)") + kFrames + R"(
  u = (1/rho) sum m_i dv_i W(x - x_i) on the grid in fractional coordinates, FFT,
  k = 2 pi H^-T m; E(k_n) = sum over the shell of (1/2) mbar P(m) / dk, in energy per
  grain per unit k (docs/physics.md f). The CLI's defaults: cell = d/2, k_trusted = pi/d.)")
                             .c_str())
      .def(py::init(&make_spectrum),
           py::arg("grid") = py::none(), py::arg("cell") = 0.5, py::arg("assignment") = "cic",
           py::arg("deconvolve") = true, py::arg("subtract_shot_noise") = true, py::arg("shells") = "sum",
           py::arg("dk") = 0.0, py::arg("blocks") = 10,
           py::arg("k_trusted") = std::numeric_limits<double>::infinity(), py::arg("threads") = 0)
      .def("compute", returns_self(&S::compute), py::arg("edges"), py::arg("origin"), py::arg("position"),
           py::arg("dv"), py::arg("mass") = py::none(), "computes; returns self")
      .def_property_readonly("grid", [](const S& s) { return s.grid; }, "grid nodes (N1, N2, N3) (1)")
      .def_property_readonly("dk", [](const S& s) { return s.r.dk; }, "shell width (1/length)")
      .def_property_readonly("k_trusted", [](const S& s) { return s.r.k_trusted; }, "the largest trusted |k|, pi/d (1/length)")
      .def_property_readonly("k", [=](py::object o) { return vec(self_of(o).r.k, o, {K(self_of(o))}); }, "[K] shell centres (1/length)")
      .def_property_readonly("k_mean", [=](py::object o) { return vec(self_of(o).r.k_mean, o, {K(self_of(o))}); }, "[K] mean |k| of each shell's modes (1/length)")
      .def_property_readonly("n_modes", [=](py::object o) { return vec(self_of(o).r.n_modes, o, {K(self_of(o))}); }, "[K] modes per shell, mean over frames (1)")
      .def_property_readonly("E", [=](py::object o) { return vec(self_of(o).r.E, o, {K(self_of(o))}); },
                             "[K] energy per grain per unit k (mass velocity^2 length)")
      .def_property_readonly("E_error", [=](py::object o) { return vec(self_of(o).r.E_error, o, {K(self_of(o))}); }, "[K] block error of E (mass velocity^2 length)")
      .def_property_readonly("E_component", [=](py::object o) { return vec(self_of(o).r.E_component, o, {3, K(self_of(o))}); }, "[3][K] E_x, E_y, E_z (mass velocity^2 length)")
      .def_property_readonly("E_component_error",
                             [=](py::object o) { return vec(self_of(o).r.E_component_error, o, {3, K(self_of(o))}); }, "[3][K] their block errors (mass velocity^2 length)")
      .def_property_readonly("E_normalised", [=](py::object o) { return vec(self_of(o).r.E_normalised, o, {K(self_of(o))}); },
                             "[K] E / E(k = dk)")
      .def_property_readonly("E_normalised_error",
                             [=](py::object o) { return vec(self_of(o).r.E_normalised_error, o, {K(self_of(o))}); }, "[K] block error of E_normalised (1)")
      .def_property_readonly("E_raw", [=](py::object o) { return vec(self_of(o).r.E_raw, o, {K(self_of(o))}); }, "[K] E without any correction, Parseval's (mass velocity^2 length)")
      .def_property_readonly("shot_noise", [=](py::object o) { return vec(self_of(o).r.shot_noise, o, {K(self_of(o))}); }, "[K] the white self-term level removed (or kept) (mass velocity^2 length)")
      .def_property_readonly("trusted", [=](py::object o) { return vec(self_of(o).r.trusted, o, {K(self_of(o))}); }, "[K] 1 for the shells with centre <= k_trusted, else 0 (1)")
      .def_property_readonly("energy_spectrum", [](const S& s) { return s.r.energy_spectrum; }, "sum E dk (mass velocity^2)")
      .def_property_readonly("energy_raw", [](const S& s) { return s.r.energy_raw; }, "sum E_raw dk (mass velocity^2)")
      .def_property_readonly("energy_field", [](const S& s) { return s.r.energy_field; }, "(1/2) mbar <|u|^2> over the grid, mean over frames (mass velocity^2)")
      .def_property_readonly("energy_mean", [](const S& s) { return s.r.energy_mean; }, "(1/2) mbar |u_hat(0)|^2, the mean flow's share, mean over frames (mass velocity^2)")
      .def_property_readonly("energy_particles", [](const S& s) { return s.r.energy_particles; }, "(1/2) <m dv^2> over grains, mean over frames (mass velocity^2)")
      .def_property_readonly("empty_cell_fraction", [](const S& s) { return s.r.empty_cell_fraction; }, "fraction of grid cells without mass, mean over frames (1)")
      .def_property_readonly("blocks", [](const S& s) { return s.r.blocks; }, "contiguous blocks of frames the errors came from (1)");
}

void bind_length(py::module_& m) {
  using L = LengthCompute;
  auto R = [](const L& l) { return static_cast<py::ssize_t>(l.r.r.size()); };
  auto self_of = [](py::object& o) -> const L& { return o.cast<const L&>(); };
  auto nine = [](const std::array<double, 9>& a) { return copy(a, {3, 3}); };
  py::class_<L>(m, "IntegralLength", (std::string(R"(Velocity correlations and integral lengths, as `grantraj integral-length`.

IntegralLength(grid=None, cell=1.0, assignment='cic', deconvolve=False,
               subtract_shot_noise=False, blocks=10, threads=0)
)") + kFrames + R"(
  R_aa(r e_i) by Wiener-Khinchin along the physical axes; L_ia = integral of R/R(0) to
  its first zero; isotropic (3 pi/4) int E/k / int E (docs/physics.md f). The CLI's
  default cell is d (the mean diameter).)")
                                          .c_str())
      .def(py::init(&make_length), py::arg("grid") = py::none(),
           py::arg("cell") = 1.0, py::arg("assignment") = "cic", py::arg("deconvolve") = false,
           py::arg("subtract_shot_noise") = false, py::arg("blocks") = 10, py::arg("threads") = 0)
      .def("compute", returns_self(&L::compute), py::arg("edges"), py::arg("origin"), py::arg("position"),
           py::arg("dv"), py::arg("mass") = py::none(), "computes; returns self")
      .def_property_readonly("grid", [](const L& l) { return l.grid; }, "grid nodes (N1, N2, N3) (1)")
      .def_property_readonly("dr", [](const L& l) { return l.r.dr; }, "sample spacing (length)")
      .def_property_readonly("r", [=](py::object o) { return vec(self_of(o).r.r, o, {R(self_of(o))}); }, "[R] (length)")
      .def_property_readonly("r_max", [](const L& l) { return copy(l.r.r_max, {3}); }, "[3] half box along x, y, z (length)")
      .def_property_readonly("correlation", [=](py::object o) { return vec(self_of(o).r.correlation, o, {R(self_of(o)), 3, 3}); },
                             "[R][3][3] R_aa(r_j e_i) at [j][i][a] (velocity^2)")
      .def_property_readonly("correlation_error",
                             [=](py::object o) { return vec(self_of(o).r.correlation_error, o, {R(self_of(o)), 3, 3}); }, "[R][3][3] block error of correlation (velocity^2)")
      .def_property_readonly("coefficient", [=](py::object o) { return vec(self_of(o).r.coefficient, o, {R(self_of(o)), 3, 3}); },
                             "[R][3][3] R / R(0)")
      .def_property_readonly("length", [=](const L& l) { return nine(l.r.length); }, "[3][3] L_ia, i direction, a component (length)")
      .def_property_readonly("length_error", [=](const L& l) { return nine(l.r.length_error); }, "[3][3] block error of L_ia (length)")
      .def_property_readonly("crossing", [=](const L& l) { return nine(l.r.crossing); }, "[3][3] first zero crossing (length)")
      .def_property_readonly("isotropic", [](const L& l) { return l.r.isotropic; }, "(length)")
      .def_property_readonly("isotropic_error", [](const L& l) { return l.r.isotropic_error; }, "block error of the isotropic estimate (length)")
      .def_property_readonly("white_noise_length", [=](const L& l) { return nine(l.r.white_noise_length); },
                             "[3][3] what uncorrelated grains give on this grid (length)")
      .def_property_readonly("white_noise_isotropic", [](const L& l) { return l.r.white_noise_isotropic; }, "the isotropic estimate of a white field on this grid, the floor (length)")
      .def_property_readonly("blocks", [](const L& l) { return l.r.blocks; }, "contiguous blocks of frames the errors came from (1)");
}

}  // namespace

void bind_field(py::module_& m) {
  bind_spectrum(m);
  bind_length(m);
}

}  // namespace grantraj::python
