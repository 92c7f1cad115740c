// Unshear: non-affine displacements and fluctuation velocities of a sheared trajectory,
// frame by frame as `grantraj unshear` computes them.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/input_checks.hpp"
#include "grantraj/shear_flow.hpp"
#include "grantraj/unshear.hpp"

namespace grantraj::python {

namespace {

struct UnshearCompute {
  Quadrature quadrature = Quadrature::trapezoid;
  bool remove_drift = true;
  bool measured = false;
  size_t slabs = 0;
  int flow = 0, gradient = 2;
  // Results.
  size_t frames = 0, particles = 0;
  double z0_integral = 0;
  std::vector<double> displacement, drift, fluctuation, z0, slope;
  double slope_ratio = std::nan("");  //!< mean measured slope / imposed rate

  UnshearCompute(const std::string& q, bool drift_off, const std::string& mean_flow, size_t slab_count, int f, int g)
      : remove_drift(drift_off), slabs(slab_count), flow(f), gradient(g) {
    require(q == "trapezoid" || q == "hermite", "quadrature must be 'trapezoid' or 'hermite', got '" + q + "'");
    require(mean_flow == "imposed" || mean_flow == "measured",
            "mean_flow must be 'imposed' or 'measured', got '" + mean_flow + "'");
    require(f >= 0 && f < 3 && g >= 0 && g < 3 && f != g, "flow_axis and gradient_axis: two different axes 0, 1, 2");
    quadrature = q == "hermite" ? Quadrature::hermite : Quadrature::trapezoid;
    measured = mean_flow == "measured";
    require(!measured || slabs >= 1, "mean_flow='measured' needs slabs >= 1 (the CLI's default: round(Lz / 2d))");
    require(measured || slabs == 0, "slabs needs mean_flow='measured'");
  }

  static Frame frame_at(size_t k, size_t n, const In<double>& x, const In<int32_t>& img, const In<double>& edges,
                        const In<double>& origin, const In<double>& time, const In<double>& v) {
    Frame f;
    f.position.assign(x.data + k * n * 3, x.data + (k + 1) * n * 3);
    f.image.assign(img.data + k * n * 3, img.data + (k + 1) * n * 3);
    f.box = box_at(edges.data + k * 9, origin.data + k * 3);
    f.time = time.data ? time.data[k] : 0.0;
    if (v.data) f.velocity.assign(v.data + k * n * 3, v.data + (k + 1) * n * 3);
    return f;
  }

  //! A sheared run's cells must be restricted and its strain the tilts' (input_checks.hpp).
  void check_cells(const In<double>& edges, const In<double>& origin, const In<double>& strain, size_t t) const {
    const std::vector<double> s(strain.data, strain.data + t);
    if (std::all_of(s.begin(), s.end(), [](double x) { return x == 0; })) return;  // unsheared
    std::vector<Box> boxes(t);
    for (size_t k = 0; k < t; ++k) {
      boxes[k] = box_at(edges.data + k * 9, origin.data + k * 3);
      require_restricted(boxes[k], k);
    }
    check_strain_history(boxes, s, flow, gradient);
  }

  void compute(const py::handle& position, const py::handle& image, const py::handle& edges_in,
               const py::handle& origin_in, const py::handle& strain_in, const py::handle& time_in,
               const py::handle& velocity_in, const py::handle& rate_in, const py::handle& mass_in,
               std::optional<double> z0_given) {
    const auto x = input<double>(position, "position", {-1, -1, 3});
    const size_t t = x.dim(0), n = x.dim(1);
    const auto T = static_cast<py::ssize_t>(t), N = static_cast<py::ssize_t>(n);
    const auto img = input<int32_t>(image, "image", {T, N, 3});
    const auto edges = input<double>(edges_in, "edges", {T, 3, 3});
    const auto origin = input<double>(origin_in, "origin", {T, 3});
    const auto strain = input<double>(strain_in, "strain", {T});
    const auto time = optional_input<double>(time_in, "time", {T});
    const auto v = optional_input<double>(velocity_in, "velocity", {T, N, 3});
    const std::vector<double> rate = rate_series(rate_in, "shear_rate", t);
    const auto mass = optional_input<double>(mass_in, "mass", {N});
    require(quadrature != Quadrature::hermite || v.data, "quadrature='hermite' needs velocity");
    require(!measured || v.data, "mean_flow='measured' needs velocity");
    require(!v.data || !rate.empty(),
            "velocity needs shear_rate (a number or [T], each frame's: Trajectory.shear_rate) for the fluctuation velocity");
    check_cells(edges, origin, strain, t);
    ParticleProperties props;
    props.mass = mass.data ? std::vector<double>(mass.data, mass.data + n) : std::vector<double>(n, 1.0);
    props.id.resize(n);
    for (size_t i = 0; i < n; ++i) props.id[i] = static_cast<int64_t>(i);
    z0_integral = z0_given.value_or(t > 0 ? origin.data[gradient] : 0.0);
    frames = t;
    particles = n;
    displacement.assign(t * n * 3, 0.0);
    fluctuation.assign(v.data ? t * n * 3 : 0, 0.0);
    z0.assign(v.data ? t : 0, 0.0);
    slope.assign(v.data ? t : 0, 0.0);
    py::gil_scoped_release release;
    Unshear un(props, flow, gradient, z0_integral, quadrature, remove_drift);
    std::vector<double> u, flow_rms;
    for (size_t k = 0; k < t; ++k) {
      const Frame f = frame_at(k, n, x, img, edges, origin, time, v);
      un.add(f, strain.data[k], u);
      std::copy(u.begin(), u.end(), displacement.begin() + static_cast<std::ptrdiff_t>(k * n * 3));
      if (!v.data) continue;
      FluctuationFrame fl = fluctuation_velocity(f, rate[k], flow, gradient);
      if (measured) remove_slab_means(f, slabs, fl.velocity, gradient);
      std::copy(fl.velocity.begin(), fl.velocity.end(), fluctuation.begin() + static_cast<std::ptrdiff_t>(k * n * 3));
      z0[k] = fl.z0;
      slope[k] = fl.profile_slope;
      flow_rms.push_back(fl.flow_rms);
    }
    drift = un.drift();
    // unshear's guard: the measured profile against the imposed rate (a GrantrajWarning).
    if (v.data && t > 0)
      slope_ratio = check_profile_slope(slope, rate, flow_rms,
                                        edges.data[4 * static_cast<size_t>(gradient)]);
  }
};

}  // namespace

void bind_unshear(py::module_& m) {
  using U = UnshearCompute;
  auto T = [](const U& u) { return static_cast<py::ssize_t>(u.frames); };
  auto N = [](const U& u) { return static_cast<py::ssize_t>(u.particles); };
  py::class_<U>(m, "Unshear", R"(Removes the mean shear flow, as `grantraj unshear` does.

Unshear(quadrature='trapezoid', remove_drift=True, mean_flow='imposed', slabs=0,
        flow_axis=0, gradient_axis=2)
compute(position, image, edges, origin, strain, time=None, velocity=None,
        shear_rate=None, mass=None, z0=None)
  position [T][N][3] wrapped positions, image [T][N][3] image flags (x + image . edges
  unwrapped), edges [T][3][3] cell edge rows a, b, c (restricted: LAMMPS's form; from
  MDAnalysis's dimensions, grantraj.edges_from_dimensions), origin [T][3], strain [T]
  cumulative box strain (unwrapped across flips: grantraj.strain_history(edges)), time
  [T] (hermite only), velocity [T][N][3] and shear_rate (a number or [T], each frame's)
  for the fluctuation velocity, mass [N] for the centre-of-mass drift (default 1;
  the CLI uses the trajectory's masses: pass Trajectory.mass to match it),
  z0 the gradient coordinate where the imposed stream vanishes (default: origin[0]
  along the gradient axis, LAMMPS's zlo).
  u(t) = x_u(t) - x_u(0) - e_flow int rate (z_u - z0) dt', minus the drift; dv = v -
  rate (z - z0') e_flow with z0' making <dv_flow> = 0 per frame (docs/physics.md c).
  Arrays of another dtype (float32) or layout are converted (a copy). Refused
  (grantraj.DataError, naming the frame): a sheared cell that is not restricted (edges
  given as columns), a strain that is not the tilt over L_z modulo L_x/L_z or not
  unwrapped across flips, a grain whose non-affine step between frames exceeds half
  the cell (wrapped positions with wrong or zero image flags).
  With velocity it warns (GrantrajWarning) as unshear does: a mean profile slope more
  than 20 % from the imposed rate, or a mean flow larger than the fluctuations across a
  box that imposes none (rate 0: a wall-driven flow).)")
      .def(py::init<const std::string&, bool, const std::string&, size_t, int, int>(),
           py::arg("quadrature") = "trapezoid", py::arg("remove_drift") = true, py::arg("mean_flow") = "imposed",
           py::arg("slabs") = 0, py::arg("flow_axis") = 0, py::arg("gradient_axis") = 2)
      .def("compute", returns_self(&U::compute), py::arg("position"), py::arg("image"), py::arg("edges"), py::arg("origin"),
           py::arg("strain"), py::arg("time") = py::none(), py::arg("velocity") = py::none(),
           py::arg("shear_rate") = py::none(), py::arg("mass") = py::none(), py::arg("z0") = py::none(),
           "computes; returns self")
      .def_property_readonly("displacement", [=](py::object self) {
        const U& u = self.cast<const U&>();
        return view(u.displacement, {T(u), N(u), 3}, self);
      }, "[T][N][3] non-affine displacement u (length)")
      .def_property_readonly("drift", [=](py::object self) {
        const U& u = self.cast<const U&>();
        return view(u.drift, {static_cast<py::ssize_t>(u.drift.size() / 3), 3}, self);
      }, "[T][3] the centre-of-mass drift removed (length)")
      .def_property_readonly("fluctuation_velocity", [=](py::object self) {
        const U& u = self.cast<const U&>();
        return view(u.fluctuation, {u.fluctuation.empty() ? 0 : T(u), N(u), 3}, self);
      }, "[T][N][3] dv (velocity); empty without velocity")
      .def_property_readonly("z0", [](py::object self) {
        const U& u = self.cast<const U&>();
        return view(u.z0, {static_cast<py::ssize_t>(u.z0.size())}, self);
      }, "[T] per-frame z0' of dv (length)")
      .def_property_readonly("profile_slope", [](py::object self) {
        const U& u = self.cast<const U&>();
        return view(u.slope, {static_cast<py::ssize_t>(u.slope.size())}, self);
      }, "[T] least-squares d<v_flow>/dz per frame (1/time)")
      .def_readonly("z0_integral", &U::z0_integral, "z0 of the displacement integral (length)")
      .def_readonly("slope_over_shear_rate", &U::slope_ratio,
                    "mean of profile_slope / shear_rate (1; NaN without velocity, inf where the rate is 0)");
}

}  // namespace grantraj::python
