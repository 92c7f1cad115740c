// Trajectories as the analyses see them (frames, boxes, strain, per-frame rates): from
// a grantraj file (io::AnalysisInput, as every tool opens it) or built in memory from
// numpy arrays or an MDAnalysis Universe (memory_trajectory.hpp).
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "memory_trajectory.hpp"

namespace grantraj::python {

namespace {

template <class Vec>
py::array series(const Vec& v) {
  return copy(v, {static_cast<py::ssize_t>(v.size())});
}

class Trajectory {
 public:
  explicit Trajectory(const std::string& path) : in_(std::make_unique<io::AnalysisInput>(path)) {}
  explicit Trajectory(MemoryTrajectory m) : mem_(std::make_unique<MemoryTrajectory>(std::move(m))) {}

  size_t frames() const { return mem_ ? mem_->frames : reader().frames(); }
  size_t particles() const { return mem_ ? mem_->particles : reader().particles(); }
  std::string name() const { return mem_ ? mem_->name : in_->name(); }
  bool has(const std::string& f) const { return mem_ ? f == "image" || mem_->fields.count(f) > 0 : reader().has(f); }
  std::string unit(const std::string& f) const { return mem_ ? std::string() : reader().unit(f); }
  const std::vector<Box>& boxes() const { return mem_ ? mem_->boxes : reader().boxes(); }
  const ShearHistory& shear() const { return mem_ ? mem_->shear : reader().shear(); }
  const ParticleProperties& props() const { return mem_ ? mem_->props : reader().properties(); }
  std::array<bool, 3> periodic() const { return mem_ ? mem_->periodic : reader().periodic(); }
  std::vector<double> time() const { return mem_ ? mem_->time : reader().time(); }
  std::vector<int64_t> step() const { return mem_ ? mem_->step : reader().step(); }

  //! Frames [start, stop) every `step` of a [T][N][3] element.
  py::array read(const std::string& field, size_t start, std::optional<size_t> stop, size_t step) const {
    if (!has(field)) throw DataError("no such element", name() + ": /particles/all/" + field);
    require(step >= 1, "step must be >= 1");
    const size_t last = std::min(stop.value_or(frames()), frames());
    const size_t count = last > start ? (last - start + step - 1) / step : 0;
    const size_t n = particles();
    const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count), static_cast<py::ssize_t>(n), 3};
    if (field == "image") {
      py::array_t<int32_t> a(shape);
      for (size_t i = 0; i < count; ++i) {
        int32_t* out = a.mutable_data() + i * n * 3;
        if (mem_)
          std::copy_n(mem_->image.data() + (start + i * step) * n * 3, n * 3, out);
        else
          reader().read_frame(field, start + i * step, out);
      }
      return a;
    }
    py::array_t<double> a(shape);
    if (count == 0) return a;
    if (!mem_) {
      reader().read_particles(field, start, count, step, 0, n, a.mutable_data());
      return a;
    }
    const std::vector<double>& v = mem_->fields.at(field);
    for (size_t i = 0; i < count; ++i)
      std::copy_n(v.data() + (start + i * step) * n * 3, n * 3, a.mutable_data() + i * n * 3);
    return a;
  }

  py::array edges() const {
    const auto& b = boxes();
    std::vector<double> v(b.size() * 9);
    for (size_t k = 0; k < b.size(); ++k)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) v[k * 9 + static_cast<size_t>(3 * r + c)] = b[k].edges(r, c);
    return copy(v, {static_cast<py::ssize_t>(b.size()), 3, 3});
  }
  py::array origin() const {
    const auto& b = boxes();
    std::vector<double> v(b.size() * 3);
    for (size_t k = 0; k < b.size(); ++k)
      for (int a = 0; a < 3; ++a) v[k * 3 + static_cast<size_t>(a)] = b[k].origin[a];
    return copy(v, {static_cast<py::ssize_t>(b.size()), 3});
  }
  //! Frame k's rate as the tools take it: its own if finite, else the nominal one, else 0.
  py::array shear_rate() const {
    std::vector<double> v(frames());
    const ShearHistory& sh = shear();
    for (size_t k = 0; k < v.size(); ++k) {
      if (!mem_) {
        v[k] = in_->shear_rate(k);
        continue;
      }
      const double own = k < sh.rate.size() ? sh.rate[k] : std::nan("");
      v[k] = std::isfinite(own) ? own : std::isfinite(sh.nominal_rate) ? sh.nominal_rate : 0.0;
    }
    return series(v);
  }
  py::array masses() const { return series(mem_ ? mem_->props.mass : in_->masses()); }
  double mean_diameter() const { return mem_ ? io::mean_diameter(mem_->props.diameter) : in_->mean_diameter(); }

 private:
  const io::TrajectoryReader& reader() const { return in_->reader(); }
  std::unique_ptr<io::AnalysisInput> in_;
  std::unique_ptr<MemoryTrajectory> mem_;
};

Trajectory from_arrays(const py::handle& position, const py::handle& edges, const py::handle& origin,
                       const py::handle& image, const py::handle& time, const py::handle& step, const py::handle& dt,
                       const py::handle& velocity, const py::handle& strain, const py::handle& shear_rate,
                       const py::handle& mass, const py::handle& diameter, const py::handle& id, int flow, int gradient) {
  ArraysIn in{position, edges, origin, image, time, step, dt, velocity, strain, shear_rate, mass, diameter, id, flow,
              gradient, "arrays"};
  return Trajectory(trajectory_from_arrays(in));
}

const char* kFromArrays = R"(Trajectory.from_arrays(position, edges, origin=None, image=None, time=None,
    step=None, dt=None, velocity=None, strain=None, shear_rate=None, mass=None,
    diameter=None, id=None, flow_axis=0, gradient_axis=2)
A trajectory from numpy arrays (any float dtype: float32 is converted, a copy), built as
import-lammps builds its file, for every class to take as a grantraj file:
  position [T][N][3] (length), edges [T][3][3] cell edge rows a, b, c, restricted
  (LAMMPS's form; MDAnalysis's [a, b, c, alpha, beta, gamma]: edges_from_dimensions),
  origin [T][3] (default 0).
  image [T][N][3] image flags; default: rebuilt by minimum image between consecutive
  frames in the sheared lattice (flips followed), refused where a grain moved more than
  a quarter of the cell between frames (too far apart to tell).
  time [T], or step [T] (MD steps) and dt (the MD time step): time = step * dt.
  strain [T]; default: grantraj.strain_history(edges), the tilt unwrapped across flips
  over L_gradient; a given one is checked against the tilts (modulo L_flow) and for
  flips left in it.
  shear_rate: a number, the imposed rate (nominal_shear_rate; it also counts the flips
  between distant frames), or [T], each frame's; default: nominal the least-squares
  slope of strain on time. Each frame's rate is otherwise from the strain's differences
  (as import-lammps, with or without --shear-rate).
  mass [N] (default 1), diameter [N] (length), id [N] (default 0..N-1).
DataError (naming the frame) for a cell that is not restricted (edges as columns), a
strain that contradicts the tilts or holds flips, an image rebuild that cannot tell.)";

const char* kFromMdanalysis = R"(Trajectory.from_mdanalysis(universe, dt=None, mass=None, diameter=None,
    shear_rate=None, flow_axis=0, gradient_axis=2)
A trajectory from an MDAnalysis Universe (every frame of universe.trajectory; slice the
Universe's trajectory first to select): positions and velocities (float32, converted),
the cell from ts.dimensions (edges_from_dimensions: MDAnalysis keeps no origin, and its
LAMMPS reader puts positions relative to the cell's corner), the MD steps from
ts.data["step"], times step * dt: dt is the MD time step (LAMMPS's timestep), needed
for a LAMMPS dump. Image flags are rebuilt by minimum image (MDAnalysis 2.4 reads and
drops the dump's; do not use its unwrap_images=True, wrong for a tilted cell), the
strain from the tilts (Trajectory.from_arrays). mass [N]: default universe.atoms.masses
where all are positive, else 1 (MDAnalysis guesses masses from LAMMPS type names: pass
the dump's); diameter [N] (length), none by default.)";

}  // namespace

void bind_trajectory(py::module_& m) {
  using T = Trajectory;
  py::class_<T>(m, "Trajectory", R"(An H5MD trajectory as grantraj's analyses read it.

Trajectory(path): a file written by `grantraj generate`, `import-lammps` or `unshear`
(or any H5MD file with /particles/all/position). Arrays are copies, read on demand.
Trajectory.from_arrays(...) and Trajectory.from_mdanalysis(universe, ...) build one in
memory from numpy arrays or an MDAnalysis Universe (see their docstrings).)")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_static("from_arrays", &from_arrays, py::arg("position"), py::arg("edges"), py::arg("origin") = py::none(),
                  py::arg("image") = py::none(), py::arg("time") = py::none(), py::arg("step") = py::none(),
                  py::arg("dt") = py::none(), py::arg("velocity") = py::none(), py::arg("strain") = py::none(),
                  py::arg("shear_rate") = py::none(), py::arg("mass") = py::none(), py::arg("diameter") = py::none(),
                  py::arg("id") = py::none(), py::arg("flow_axis") = 0, py::arg("gradient_axis") = 2, kFromArrays)
      .def_static("from_mdanalysis",
                  [](const py::object& u, const py::handle& dt, const py::handle& mass, const py::handle& diameter,
                     const py::handle& rate, int flow, int gradient) {
                    return T(trajectory_from_mdanalysis(u, dt, mass, diameter, rate, flow, gradient));
                  },
                  py::arg("universe"), py::arg("dt") = py::none(), py::arg("mass") = py::none(),
                  py::arg("diameter") = py::none(), py::arg("shear_rate") = py::none(), py::arg("flow_axis") = 0,
                  py::arg("gradient_axis") = 2, kFromMdanalysis)
      .def_property_readonly("frames", &T::frames, "number of frames T (1)")
      .def_property_readonly("particles", &T::particles, "number of particles N (1)")
      .def_property_readonly("name", &T::name, "the file's name (or where the arrays came from)")
      .def("has", &T::has, py::arg("field"), "True if /particles/all/FIELD exists (velocity, nonaffine_displacement, ...)")
      .def("unit", &T::unit, py::arg("field"), "FIELD's unit attribute ('' for arrays)")
      .def("read", &T::read, py::arg("field") = "position", py::arg("start") = 0, py::arg("stop") = py::none(),
           py::arg("step") = 1,
           R"(Frames start:stop:step of /particles/all/FIELD as [T][N][3] (float64; int32 for
"image"), in the element's unit (unit(field)).)")
      .def_property_readonly("step", [](const T& t) { return series(t.step()); }, "[T] MD step (1)")
      .def_property_readonly("time", [](const T& t) { return series(t.time()); }, "[T] time (time: tau)")
      .def_property_readonly("edges", &T::edges, "[T][3][3] cell edge vectors a, b, c as rows (length)")
      .def_property_readonly("origin", &T::origin, "[T][3] cell origin (xlo, ylo, zlo) (length)")
      .def_property_readonly("strain", [](const T& t) { return series(t.shear().strain); },
                             "[T] cumulative box strain, unwrapped across flips (1; empty if unsheared)")
      .def_property_readonly("offset", [](const T& t) { return series(t.shear().offset); },
                             "[T] cumulative tilt, unwrapped across flips (length)")
      .def_property_readonly("flips", [](const T& t) { return series(t.shear().flips); }, "[T] box flips so far (1)")
      .def_property_readonly("shear_rate", &T::shear_rate,
                             "[T] each frame's shear rate as the tools take it: its own, else the nominal one, "
                             "else 0 (1/time)")
      .def_property_readonly("nominal_shear_rate", [](const T& t) { return t.shear().nominal_rate; },
                             "the imposed (or fitted) shear rate, NaN if none (1/time)")
      .def_property_readonly("flow_axis", [](const T& t) { return t.shear().flow_axis; }, "the flow axis (0 = x)")
      .def_property_readonly("gradient_axis", [](const T& t) { return t.shear().gradient_axis; },
                             "the gradient axis (2 = z)")
      .def_property_readonly("periodic", &T::periodic, "(x, y, z): which directions are periodic (box@boundary; False: walls)")
      .def_property_readonly("id", [](const T& t) { return series(t.props().id); }, "[N] particle ids, ascending (1)")
      .def_property_readonly("species", [](const T& t) { return series(t.props().species); }, "[N] LAMMPS atom type (1)")
      .def_property_readonly("diameter", [](const T& t) { return series(t.props().diameter); },
                             "[N] diameters (length; empty where none are recorded)")
      .def_property_readonly("mass", &T::masses, "[N] masses, 1 where none are recorded (mass)")
      .def_property_readonly("mean_diameter", &T::mean_diameter, "mean grain diameter (length; 1 where none recorded)");
  m.def("edges_from_dimensions", &edges_from_dimensions, py::arg("dimensions"),
        R"(MDAnalysis's box [a, b, c, alpha, beta, gamma] (lengths; angles in degrees), [6] or [T][6],
as restricted edge rows [3][3] or [T][3][3] (length): a = (a, 0, 0), b in the xy plane,
LAMMPS's form (right angles exact: cos 90 = 0). The origin is not in it.)");
  m.def("strain_history", &strain_history_of, py::arg("edges"), py::arg("time") = py::none(),
        py::arg("shear_rate") = py::none(), py::arg("flow_axis") = 0, py::arg("gradient_axis") = 2,
        R"(The cumulative box strain [T] (1) of restricted cells edges [T][3][3]: the tilt
edges[:, gradient, flow] unwrapped across box flips over L_gradient, as import-lammps
computes it. A flip moves the tilt by L_flow, so the strain by L_flow/L_gradient (not 1
unless the box is cubic). Consecutive frames must be under half a flip apart, unless
shear_rate (a number, the imposed rate) and time [T] are given: the flips are then
counted from the predicted tilt.)");
}

}  // namespace grantraj::python
