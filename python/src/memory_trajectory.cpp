#include "memory_trajectory.hpp"

#include <pybind11/numpy.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "arrays.hpp"
#include "grantraj/error.hpp"
#include "grantraj/image_flags.hpp"
#include "grantraj/input_checks.hpp"
#include "grantraj/strain_history.hpp"

namespace grantraj::python {

namespace {

// Exact at the right angles MDAnalysis writes for orthogonal edges (cos 90 deg = 0, not 6e-17).
double cos_deg(double a) { return a == 90.0 ? 0.0 : std::cos(a * M_PI / 180.0); }
double sin_deg(double a) { return a == 90.0 ? 1.0 : std::sin(a * M_PI / 180.0); }

std::vector<Box> boxes_of(const In<double>& edges, const In<double>& origin, size_t t) {
  std::vector<Box> boxes(t);
  static const double zero[3] = {0, 0, 0};
  for (size_t k = 0; k < t; ++k) {
    boxes[k] = box_at(edges.data + 9 * k, origin.data ? origin.data + 3 * k : zero);
    require_restricted(boxes[k], k);
  }
  return boxes;
}

In<double> edges_input(const py::handle& obj, py::ssize_t t) {
  const py::array a = as_array_of(obj, "edges", py::dtype::of<double>(), "(T, 3, 3)");
  require(!(a.ndim() >= 1 && a.shape(a.ndim() - 1) == 6),
          "edges: expected [T][3][3] edge rows, got 6 numbers a frame: for MDAnalysis's dimensions [a, b, c, alpha, "
          "beta, gamma] pass grantraj.edges_from_dimensions(dimensions)");
  return input<double>(a, "edges", {t, 3, 3});
}

std::vector<double> times_of(const ArraysIn& in, size_t t, std::vector<int64_t>& step) {
  const auto T = static_cast<py::ssize_t>(t);
  const auto st = optional_input<int64_t>(in.step, "step", {T});
  step.resize(t);
  for (size_t k = 0; k < t; ++k) step[k] = st.data ? st.data[k] : static_cast<int64_t>(k);
  const auto time = optional_input<double>(in.time, "time", {T});
  require(!(time.data && !in.dt.is_none()), "give one of time ([T]) and dt (the MD time step, with step)");
  if (time.data) return std::vector<double>(time.data, time.data + t);
  require(!in.dt.is_none() && st.data,
          "time: give time=[T] (each frame's time), or step=[T] (MD steps) and dt= (the MD time step)");
  const double dt = number(in.dt, "dt");
  require(dt > 0, "dt (the MD time step) must be positive");
  std::vector<double> times(t);
  for (size_t k = 0; k < t; ++k) times[k] = static_cast<double>(step[k]) * dt;  // as import-lammps --dt
  return times;
}

//! The shear history from a given strain: checked against the cells, the flips counted.
ShearHistory shear_from_strain(const std::vector<Box>& boxes, const std::vector<double>& strain,
                               const std::vector<double>& times, int flow, int gradient) {
  check_strain_history(boxes, strain, flow, gradient);
  ShearHistory sh;
  sh.flow_axis = flow;
  sh.gradient_axis = gradient;
  sh.strain = strain;
  for (size_t k = 0; k < boxes.size(); ++k) {
    const Eigen::Matrix3d& e = boxes[k].edges;
    sh.offset.push_back(strain[k] * e(gradient, gradient));
    sh.flips.push_back(std::llround((sh.offset.back() - e(gradient, flow)) / e(flow, flow)));
  }
  sh.rate = frame_rates(times, strain);
  sh.nominal_rate = boxes.size() > 1 ? least_squares_slope(times, strain) : 0.0;
  if (sh.rate.empty()) sh.rate.assign(boxes.size(), sh.nominal_rate);
  return sh;
}

//! A number is the nominal rate (strain_history took it), an array each frame's rate.
void set_rates(ShearHistory& sh, const py::handle& rate_in, size_t t) {
  if (rate_in.is_none()) return;
  if (PyFloat_Check(rate_in.ptr()) || PyLong_Check(rate_in.ptr())) {
    sh.nominal_rate = number(rate_in, "shear_rate");
    return;
  }
  const std::vector<double> rate = rate_series(rate_in, "shear_rate", t);
  const bool number_given = std::all_of(rate.begin(), rate.end(), [&](double r) { return r == rate[0]; });
  sh.nominal_rate = number_given ? rate[0] : std::accumulate(rate.begin(), rate.end(), 0.0) / static_cast<double>(t);
  sh.rate = rate;
}

std::vector<int32_t> images_of(const py::handle& image_in, const In<double>& x, const std::vector<Box>& boxes) {
  const size_t t = x.dim(0), n = x.dim(1);
  if (!image_in.is_none()) {
    const auto img = input<int32_t>(image_in, "image", {static_cast<py::ssize_t>(t), static_cast<py::ssize_t>(n), 3});
    return std::vector<int32_t>(img.data, img.data + img.size());
  }
  std::vector<int32_t> image(t * n * 3);
  ImageRebuilder rebuild(n);
  for (size_t k = 0; k < t; ++k) rebuild.add(boxes[k], x.data + k * n * 3, image.data() + k * n * 3);
  return image;
}

}  // namespace

MemoryTrajectory trajectory_from_arrays(const ArraysIn& in) {
  MemoryTrajectory m;
  const auto x = input<double>(in.position, "position", {-1, -1, 3});
  const size_t t = x.dim(0), n = x.dim(1);
  const auto T = static_cast<py::ssize_t>(t), N = static_cast<py::ssize_t>(n);
  require(t >= 1 && n >= 1, "position: no frames or no particles");
  require(in.flow >= 0 && in.flow < 3 && in.gradient >= 0 && in.gradient < 3 && in.flow != in.gradient,
          "flow_axis and gradient_axis: two different axes 0, 1, 2");
  const auto edges = edges_input(in.edges, T);
  const auto origin = optional_input<double>(in.origin, "origin", {T, 3});
  m.name = in.name;
  m.frames = t;
  m.particles = n;
  m.boxes = boxes_of(edges, origin, t);
  m.time = times_of(in, t, m.step);
  m.fields["position"].assign(x.data, x.data + x.size());
  const auto v = optional_input<double>(in.velocity, "velocity", {T, N, 3});
  if (v.data) m.fields["velocity"].assign(v.data, v.data + v.size());
  const auto strain = optional_input<double>(in.strain, "strain", {T});
  std::optional<double> given;
  if (PyFloat_Check(in.shear_rate.ptr()) || PyLong_Check(in.shear_rate.ptr()))  // a number also predicts flips
    given = number(in.shear_rate, "shear_rate");
  m.shear = strain.data ? shear_from_strain(m.boxes, std::vector<double>(strain.data, strain.data + t), m.time,
                                            in.flow, in.gradient)
                        : strain_history(m.boxes, m.time, given, in.flow, in.gradient);
  set_rates(m.shear, in.shear_rate, t);
  m.image = images_of(in.image, x, m.boxes);
  const auto mass = optional_input<double>(in.mass, "mass", {N});
  m.props.mass = mass.data ? std::vector<double>(mass.data, mass.data + n) : std::vector<double>(n, 1.0);
  for (double w : m.props.mass) require(w > 0, "mass: every mass must be positive");
  const auto diameter = optional_input<double>(in.diameter, "diameter", {N});
  if (diameter.data) m.props.diameter.assign(diameter.data, diameter.data + n);
  const auto id = optional_input<int64_t>(in.id, "id", {N});
  m.props.id.resize(n);
  for (size_t i = 0; i < n; ++i) m.props.id[i] = id.data ? id.data[i] : static_cast<int64_t>(i);
  return m;
}

MemoryTrajectory trajectory_from_mdanalysis(const py::object& universe, const py::handle& dt, const py::handle& mass,
                                            const py::handle& diameter, const py::handle& shear_rate, int flow,
                                            int gradient) {
  require(py::hasattr(universe, "trajectory") && py::hasattr(universe, "atoms"),
          "universe: expected an MDAnalysis Universe");
  const py::module_ np = py::module_::import("numpy");
  const py::object traj = universe.attr("trajectory");
  py::list pos, vel, dims, steps;
  bool velocities = true;
  const size_t frames = py::len(traj);
  for (size_t k = 0; k < frames; ++k) {  // by index: the reader's own iteration protocol rewinds at its end
    const py::object ts = traj[py::int_(k)];
    pos.append(np.attr("array")(ts.attr("positions"), py::arg("dtype") = "float64"));
    velocities = velocities && ts.attr("has_velocities").cast<bool>();
    if (velocities) vel.append(np.attr("array")(ts.attr("velocities"), py::arg("dtype") = "float64"));
    const py::object data = ts.attr("data");
    steps.append(data.attr("get")("step", ts.attr("frame")));
    require(!ts.attr("dimensions").is_none(), "universe: a frame without box dimensions");
    dims.append(np.attr("array")(ts.attr("dimensions"), py::arg("dtype") = "float64"));
  }
  require(py::len(pos) > 0, "universe: no frames");
  const std::string format = py::str(traj.attr("format"));
  ArraysIn in;
  const py::object position = np.attr("stack")(pos), edges = edges_from_dimensions(np.attr("stack")(dims));
  const py::object step = np.attr("array")(steps, py::arg("dtype") = "int64");
  py::object velocity = py::none(), time = py::none(), masses = py::reinterpret_borrow<py::object>(mass);
  if (velocities) velocity = np.attr("stack")(vel);
  if (dt.is_none()) {
    require(format.find("LAMMPS") == std::string::npos,
            "dt: a LAMMPS dump's frames carry MD steps, not times: pass dt= (the MD time step, LAMMPS's timestep)");
    py::list times;
    for (size_t k = 0; k < frames; ++k) times.append(traj[py::int_(k)].attr("time"));
    time = np.attr("array")(times, py::arg("dtype") = "float64");
  }
  if (mass.is_none()) {  // MDAnalysis's guessed masses where they are all positive, else 1
    const py::array guessed = np.attr("asarray")(universe.attr("atoms").attr("masses"), py::arg("dtype") = "float64");
    masses = np.attr("all")(np.attr("greater")(guessed, 0.0)).cast<bool>() ? py::object(guessed) : py::object(py::none());
  }
  const py::object ids = np.attr("asarray")(universe.attr("atoms").attr("ids"), py::arg("dtype") = "int64");
  in.position = position;
  in.edges = edges;
  in.step = step;
  in.dt = dt;
  in.time = time;
  in.velocity = velocity;
  in.mass = masses;
  in.diameter = diameter;
  in.shear_rate = shear_rate;
  in.id = ids;
  in.flow = flow;
  in.gradient = gradient;
  in.name = "MDAnalysis: " + std::string(py::str(traj.attr("filename")));
  return trajectory_from_arrays(in);
}

py::array edges_from_dimensions(const py::handle& dimensions) {
  const py::array a = as_array_of(dimensions, "dimensions", py::dtype::of<double>(), "(T, 6)");
  require(a.ndim() >= 1 && a.ndim() <= 2 && a.shape(a.ndim() - 1) == 6,
          "dimensions: expected [a, b, c, alpha, beta, gamma] (lengths, angles in degrees) or [T][6]");
  const auto t = a.ndim() == 2 ? a.shape(0) : 1;
  const auto d = input<double>(a, "dimensions", a.ndim() == 2 ? std::initializer_list<py::ssize_t>{t, 6}
                                                              : std::initializer_list<py::ssize_t>{6});
  std::vector<double> e(static_cast<size_t>(t) * 9, 0.0);
  for (py::ssize_t k = 0; k < t; ++k) {
    const double* p = d.data + 6 * k;
    double* r = e.data() + 9 * k;
    require(p[0] > 0 && p[1] > 0 && p[2] > 0 && p[3] > 0 && p[4] > 0 && p[5] > 0 && p[3] < 180 && p[4] < 180 && p[5] < 180,
            "dimensions: frame " + std::to_string(k) + ": lengths must be positive and angles in (0, 180) degrees");
    r[0] = p[0];
    r[3] = p[1] * cos_deg(p[5]);
    r[4] = p[1] * sin_deg(p[5]);
    r[6] = p[2] * cos_deg(p[4]);
    r[7] = p[2] * (cos_deg(p[3]) - cos_deg(p[4]) * cos_deg(p[5])) / sin_deg(p[5]);
    r[8] = std::sqrt(p[2] * p[2] - r[6] * r[6] - r[7] * r[7]);
  }
  if (a.ndim() == 1) return copy(e, {3, 3});
  return copy(e, {t, 3, 3});
}

py::array strain_history_of(const py::handle& edges_in, const py::handle& time_in, const py::handle& rate_in, int flow,
                            int gradient) {
  const py::array a = as_array_of(edges_in, "edges", py::dtype::of<double>(), "(T, 3, 3)");
  const auto t = a.ndim() == 3 ? a.shape(0) : 0;
  const auto edges = edges_input(a, t);
  const auto time = optional_input<double>(time_in, "time", {t});
  std::optional<double> rate;
  if (!rate_in.is_none()) rate = number(rate_in, "shear_rate");
  require(!rate || time.data, "shear_rate (which predicts the flips between frames) needs time");
  const std::vector<Box> boxes = boxes_of(edges, {}, static_cast<size_t>(t));
  const std::vector<double> times = time.data ? std::vector<double>(time.data, time.data + t) : std::vector<double>{};
  return copy(strain_history(boxes, times, rate, flow, gradient).strain, {t});
}

}  // namespace grantraj::python
