// Kinetic theory: g0 models, D_KT, xi and the scaled tensors, as `grantraj ktcompare`.
#include <pybind11/stl.h>

#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/kinetic_theory.hpp"

namespace grantraj::python {

namespace {

kt::G0 contact(const std::string& model, double phi_c) {
  kt::G0 g;
  g.phi_c = phi_c;
  if (model == "torquato")
    g.model = kt::G0Model::torquato;
  else if (model == "carnahan-starling")
    g.model = kt::G0Model::carnahan_starling;
  else if (model == "chialvo-sundaresan")
    g.model = kt::G0Model::chialvo_sundaresan;
  else
    throw py::value_error("model must be 'torquato', 'carnahan-starling' or 'chialvo-sundaresan', got '" + model + "'");
  return g;
}

std::array<double, 9> tensor9(const py::handle& obj, const char* name) {
  const auto in = input<double>(obj, name, {3, 3}, false);
  std::array<double, 9> out{};
  std::copy(in.data, in.data + 9, out.begin());
  return out;
}

struct KineticTheory {
  kt::StatePoint state;
  kt::Comparison result;

  KineticTheory(double phi, double restitution, double diameter, const std::string& model, double phi_c)
      : state{phi, restitution, diameter, contact(model, phi_c)} {}

  void compute(const py::handle& D, const py::handle& D_error, double T, double T_error, const py::handle& rate_in) {
    const double shear_rate = rate_value(rate_in, "shear_rate");  // a number or each frame's
    kt::TensorEstimate d;
    d.value = tensor9(D, "D");
    d.error = tensor9(D_error, "D_error");
    result = kt::compare(state, d, kt::Estimate{T, T_error}, shear_rate);
    kt::check_empirical_ratio(result.empirical.value);  // ktcompare's guard: a GrantrajWarning
  }
};

}  // namespace

void bind_kinetic_theory(py::module_& m) {
  m.def("g0", [](double phi, const std::string& model, double phi_c) { return kt::g0(phi, contact(model, phi_c)); },
        py::arg("phi"), py::arg("model") = "torquato", py::arg("phi_c") = kt::kRandomClosePacking,
        R"(Radial distribution at contact g0(phi): 'torquato' (the paper's), 'carnahan-starling'
or 'chialvo-sundaresan'; singular at phi_c (default 0.64, random close packing).)");
  m.def("kt_diffusivity",
        [](double phi, double restitution, double temperature, double diameter, const std::string& model,
           double phi_c) {
          return kt::kt_diffusivity(kt::StatePoint{phi, restitution, diameter, contact(model, phi_c)}, temperature);
        },
        py::arg("phi"), py::arg("restitution"), py::arg("temperature"), py::arg("diameter") = 1.0,
        py::arg("model") = "torquato", py::arg("phi_c") = kt::kRandomClosePacking,
        "D_KT = sqrt(pi) / (8 (1 + e)) d / (phi g0(phi)) sqrt(T), in units of d sqrt(T)");
  m.def("solid_fraction",
        [](const py::handle& diameters, double volume) {
          const auto d = input<double>(diameters, "diameters", {-1});
          return kt::solid_fraction(std::vector<double>(d.data, d.data + d.size()), volume);
        },
        py::arg("diameters"), py::arg("volume"), "sum(pi d^3 / 6) / volume");

  using K = KineticTheory;
  auto t9 = [](const std::array<double, 9>& a) { return copy(a, {3, 3}); };
  py::class_<K>(m, "KineticTheory", R"(The kinetic-theory comparison of `grantraj ktcompare`.

KineticTheory(phi, restitution, diameter=1.0, model='torquato', phi_c=0.64)
compute(D, D_error, T, T_error, shear_rate)
  shear_rate: a number or [T] (each frame's: their mean).
  D, D_error [3][3] (MSD.D, MSD.D_error), T, T_error (VelocityStats.T, T_error).
  D_KT = sqrt(pi)/(8(1+e)) d/(phi g0) sqrt(T); xi = D_yy/D_KT with first-order errors;
  D/(|rate| d^2), D/(d sqrt(T)) and (tr D/3)/(0.05 |rate| d^2) (docs/physics.md g).
  Warns (GrantrajWarning) where (tr D/3)/(0.05 |rate| d^2) is outside 0.1..10, as ktcompare.)")
      .def(py::init<double, double, double, const std::string&, double>(), py::arg("phi"), py::arg("restitution"),
           py::arg("diameter") = 1.0, py::arg("model") = "torquato", py::arg("phi_c") = kt::kRandomClosePacking)
      .def("compute", returns_self(&K::compute), py::arg("D"), py::arg("D_error"), py::arg("T"), py::arg("T_error"),
           py::arg("shear_rate"), "computes; returns self")
      .def_property_readonly("g0", [](const K& k) { return k.result.g0; }, "radial distribution at contact g0(phi) used (1)")
      .def_property_readonly("D_KT", [](const K& k) { return k.result.d_kt.value; }, "(length^2/time)")
      .def_property_readonly("D_KT_error", [](const K& k) { return k.result.d_kt.error; }, "error of D_KT from T's (length^2/time)")
      .def_property_readonly("xi", [](const K& k) { return k.result.xi.value; }, "D_yy / D_KT (1)")
      .def_property_readonly("xi_error", [](const K& k) { return k.result.xi.error; }, "error of xi from D_yy's and T's (1)")
      .def_property_readonly("empirical_ratio", [](const K& k) { return k.result.empirical.value; },
                             "(tr D / 3) / (0.05 |rate| d^2) (1)")
      .def_property_readonly("empirical_ratio_error", [](const K& k) { return k.result.empirical.error; }, "error of empirical_ratio (1)")
      .def_property_readonly("D_over_shear_scale", [=](const K& k) { return t9(k.result.over_shear.value); }, "[3][3] (1)")
      .def_property_readonly("D_over_shear_scale_error", [=](const K& k) { return t9(k.result.over_shear.error); }, "[3][3] error of D_over_shear_scale (1)")
      .def_property_readonly("D_over_temperature_scale", [=](const K& k) { return t9(k.result.over_temperature.value); },
                             "[3][3] (1)")
      .def_property_readonly("D_over_temperature_scale_error",
                             [=](const K& k) { return t9(k.result.over_temperature.error); }, "[3][3] error of D_over_temperature_scale (1)");
}

}  // namespace grantraj::python
