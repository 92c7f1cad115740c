// Steinhardt: per-particle q_l and global Q_l of one frame, as `grantraj q6` per frame.
#include <pybind11/complex.h>

#include <cmath>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/steinhardt.hpp"

namespace grantraj::python {

namespace {

struct SteinhardtCompute {
  SteinhardtOptions opt;
  int threads = 0;
  SteinhardtResult r;

  SteinhardtCompute(int l, size_t neighbours, double cutoff, bool keep_qlm, int th) : threads(th) {
    require(th >= 0, "threads must be >= 0 (0 = all cores)");
    require(l >= 0 && l <= 128, "l must be in 0..128");
    require(cutoff >= 0 && std::isfinite(cutoff), "cutoff must be >= 0 (0: the nearest `neighbours`)");
    require(cutoff > 0 || neighbours >= 1, "neighbours must be >= 1");
    opt.l = l;
    opt.neighbours = neighbours;
    opt.cutoff = cutoff;
    opt.keep_qlm = keep_qlm;
  }
  void compute(const py::handle& edges_in, const py::handle& origin_in, const py::handle& position) {
    const auto e = input<double>(edges_in, "edges", {3, 3});
    const auto o = input<double>(origin_in, "origin", {3});
    const auto x = input<double>(position, "position", {-1, 3});
    const size_t n = x.dim(0);
    require(n >= 1, "need at least one particle");
    require(opt.cutoff > 0 || n >= opt.neighbours + 1,
            std::to_string(opt.neighbours) + " nearest neighbours need at least " +
                std::to_string(opt.neighbours + 1) + " particles, got " + std::to_string(n));
    const Box box = box_at(e.data, o.data);
    const Threads scope(threads);
    py::gil_scoped_release release;
    r = steinhardt(box, x.data, n, opt);
  }
};

}  // namespace

void bind_steinhardt(py::module_& m) {
  using S = SteinhardtCompute;
  py::class_<S>(m, "Steinhardt", R"(Steinhardt bond order of one frame, as `grantraj q6` computes it per frame.

Steinhardt(l=6, neighbours=12, cutoff=0.0, keep_qlm=False, threads=0)
compute(edges, origin, position)
  edges [3][3] cell edge rows, origin [3], position [N][3]. Bonds to the `neighbours`
  nearest (periodic images included), or to all within `cutoff` (length) if > 0.
  q_l(i) = sqrt(4 pi/(2l+1) sum_m |q_lm(i)|^2), Q_l from the particle mean of q_lm;
  Q_random: its level for uniform random bond directions (docs/physics.md h). The same
  bits for any number of threads.)")
      .def(py::init<int, size_t, double, bool, int>(), py::arg("l") = 6, py::arg("neighbours") = 12,
           py::arg("cutoff") = 0.0, py::arg("keep_qlm") = false, py::arg("threads") = 0)
      .def("compute", returns_self(&S::compute), py::arg("edges"), py::arg("origin"), py::arg("position"),
           "computes; returns self")
      .def_property_readonly("q", [](py::object o) {
        const S& s = o.cast<const S&>();
        return view(s.r.q, {static_cast<py::ssize_t>(s.r.q.size())}, o);
      }, "[N] q_l(i) (NaN for a particle without neighbours)")
      .def_property_readonly("bonds", [](py::object o) {
        const S& s = o.cast<const S&>();
        return view(s.r.bonds, {static_cast<py::ssize_t>(s.r.bonds.size())}, o);
      }, "[N] bonds N_b(i)")
      .def_property_readonly("qlm", [](py::object o) {
        const S& s = o.cast<const S&>();
        const auto l1 = static_cast<py::ssize_t>(s.r.l + 1);
        return view(s.r.qlm, {static_cast<py::ssize_t>(s.r.qlm.size()) / l1, l1}, o);
      }, "[N][l+1] q_lm(i), m = 0..l (complex; with keep_qlm)")
      .def_property_readonly("Q", [](const S& s) { return s.r.Q; }, "global Q_l (1)")
      .def_property_readonly("Q_random", [](const S& s) { return s.r.Q_random; }, "Q_l of random bond directions over these neighbour lists (1)")
      .def_property_readonly("q_mean", [](const S& s) { return s.r.q_mean; }, "mean of the per-particle q_l over counted particles (1)")
      .def_property_readonly("q_std", [](const S& s) { return s.r.q_std; }, "standard deviation of the per-particle q_l (1)")
      .def_property_readonly("bonds_mean", [](const S& s) { return s.r.bonds_mean; }, "mean neighbours per counted particle (1)")
      .def_property_readonly("counted", [](const S& s) { return s.r.counted; }, "particles with a neighbour (1)")
      .def_property_readonly("isolated", [](const S& s) { return s.r.isolated; }, "particles without (cutoff only)");
}

}  // namespace grantraj::python
