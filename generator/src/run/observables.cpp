#include "observables.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"

namespace grantraj::gen::run {
namespace {

bool always(const Scene&) { return true; }
bool stress(const Scene& sc) { return sc.record_stress; }
bool contacts(const Scene& sc) { return sc.record_contacts; }
bool energy(const Scene& sc) { return sc.record_energy_balance; }

// The regime of dense granular rheology (docs/physics.md): p = tr(P_virial + P_kinetic)/3.
double pressure(const FrameSums& f) {
  return (f.pv[0] + f.pv[4] + f.pv[8] + f.pk[0] + f.pk[4] + f.pk[8]) / 3;
}
double inertial_number(const FrameSums& f) {
  const double p = pressure(f);
  return p > 0 ? std::abs(f.rate) * f.d / std::sqrt(p / f.density) : std::nan("");
}

// The table, in the order the datasets are written (the files' bytes depend on it).
constexpr ObservableColumn kColumns[] = {
    {"time", "tau", 1, "time of the frame", always, [](const FrameSums& f, double* o) { *o = f.s.time; }},
    {"strain", "1", 1, "cumulative shear strain (tilt unwrapped across flips / Lz)", always,
     [](const FrameSums& f, double* o) { *o = f.s.offset / f.s.cell.L[2]; }},
    {"pressure_virial", "m/(d*tau^2)", 9,
     "contact (virial) part of the pressure tensor: sum over contacts of del (x) F / V (LAMMPS compute "
     "pressure NULL virial)",
     stress, [](const FrameSums& f, double* o) { std::copy(f.pv.begin(), f.pv.end(), o); }},
    {"pressure_kinetic", "m/(d*tau^2)", 9,
     "kinetic part of the pressure tensor: sum m dv (x) dv / V, dv = v - shear_rate (z - zlo) x", stress,
     [](const FrameSums& f, double* o) { std::copy(f.pk.begin(), f.pk.end(), o); }},
    {"kinetic_energy", "m*d^2/tau^2", 1, "translational kinetic energy of the fluctuations: sum m |dv|^2 / 2",
     stress, [](const FrameSums& f, double* o) { *o = 0.5 * f.ke; }},
    {"kinetic_energy_lab", "m*d^2/tau^2", 1,
     "translational kinetic energy with the mean flow: sum m |v|^2 / 2", stress,
     [](const FrameSums& f, double* o) { *o = 0.5 * f.ke_lab; }},
    {"rotational_energy", "m*d^2/tau^2", 1, "sum I |omega|^2 / 2, I = 0.4 m r^2", stress,
     [](const FrameSums& f, double* o) { *o = 0.5 * f.erot; }},
    {"elastic_energy", "m*d^2/tau^2", 1, "sum over contacts of kn delta^2 / 2 + kt |s|^2 / 2", stress,
     [](const FrameSums& f, double* o) { *o = f.t.elastic_energy; }},
    {"coordination", "1", 1, "2 contacts / N", contacts,
     [](const FrameSums& f, double* o) {
       const double n = static_cast<double>(f.s.n);
       *o = n > 0 ? 2.0 * static_cast<double>(f.t.contacts) / n : 0.0;
     }},
    {"sliding_fraction", "1", 1, "fraction of contacts at the Coulomb limit", contacts,
     [](const FrameSums& f, double* o) {
       *o = f.t.contacts ? static_cast<double>(f.t.sliding) / static_cast<double>(f.t.contacts) : 0.0;
     }},
    {"max_overlap", "1", 1, "largest overlap (r_i + r_j - r) / (r_i + r_j)", always,
     [](const FrameSums& f, double* o) { *o = f.t.max_overlap; }},
    {"mean_overlap", "1", 1, "mean overlap (r_i + r_j - r) / (r_i + r_j) over touching pairs (0 without any)",
     always, [](const FrameSums& f, double* o) {
       *o = f.t.contacts ? f.t.overlap_sum / static_cast<double>(f.t.contacts) : 0.0;
     }},
    {"pressure", "m/(d*tau^2)", 1, "p = trace of the pressure tensor (virial + kinetic) / 3", stress,
     [](const FrameSums& f, double* o) { *o = pressure(f); }},
    {"inertial_number", "1", 1, "I = shear_rate d / sqrt(p / density), d the mean diameter", stress,
     [](const FrameSums& f, double* o) { *o = inertial_number(f); }},
    {"stiffness_number", "1", 1, "kappa = p d / kn: the typical overlap over d that the pressure imposes",
     stress, [](const FrameSums& f, double* o) { *o = pressure(f) * f.d / f.kn; }},
    {"scaled_pressure", "1", 1, "p / (density d^2 shear_rate^2) = 1 / I^2: rate-independent in Bagnold flow",
     stress, [](const FrameSums& f, double* o) {
       *o = f.rate != 0 ? pressure(f) / (f.density * f.d * f.d * f.rate * f.rate) : std::nan("");
     }},
    // The energy balance (docs/physics.md), each since step 0.
    {"energy", "m*d^2/tau^2", 1, "E = KE of the fluctuations + rotational + elastic energy (settled velocities)",
     energy, [](const FrameSums& f, double* o) { *o = f.energy->energy; }},
    {"shear_work", "m*d^2/tau^2", 1,
     "W: work of the shear since step 0, -shear_rate V sum dt (P_virial,zx + P_kinetic,xz) by Verlet's trapezoid",
     energy, [](const FrameSums& f, double* o) { *o = f.energy->work; }},
    {"dissipation_damping", "m*d^2/tau^2", 1, "energy lost to the normal damping since step 0", energy,
     [](const FrameSums& f, double* o) { *o = f.energy->damping; }},
    {"dissipation_sliding", "m*d^2/tau^2", 1, "spring energy removed by the Coulomb cap since step 0", energy,
     [](const FrameSums& f, double* o) { *o = f.energy->sliding; }},
    {"dissipation_projection", "m*d^2/tau^2", 1,
     "spring energy removed by projecting the history onto the tangent plane since step 0", energy,
     [](const FrameSums& f, double* o) { *o = f.energy->projection; }},
    {"dissipation_contact_ends", "m*d^2/tau^2", 1,
     "energy lost in the steps in which contacts open and separate (the spring energy discarded with a history "
     "included) since step 0",
     energy, [](const FrameSums& f, double* o) { *o = f.energy->contact_ends; }},
    {"verlet_energy", "m*d^2/tau^2", 1,
     "dt^2/8 sum (|F|^2/m + |T|^2/I): E - this is what velocity Verlet balances exactly", energy,
     [](const FrameSums& f, double* o) { *o = f.energy->verlet; }},
    {"energy_residual", "1", 1, "(E - E(step 0) - (W - D)) / W, D the four dissipations", energy,
     [](const FrameSums& f, double* o) { *o = f.energy->residual(); }},
};
// The H5MD elements share the time column's values.
static_assert(std::string_view(kColumns[0].name) == "time");

std::array<double, 9> sym(const std::array<double, 6>& v, double scale) {
  // LAMMPS order xx yy zz xy xz yz -> row-major 3x3
  return {v[0] * scale, v[3] * scale, v[4] * scale, v[3] * scale, v[1] * scale,
          v[5] * scale, v[4] * scale, v[5] * scale, v[2] * scale};
}

void describe(hid_t loc, const std::string& name, const std::string& text) {
  h5::Handle d = h5::open_dataset(loc, name);
  h5::write_attr(d, "description", text);
}

std::vector<hsize_t> dims_of(const ObservableColumn& c, hsize_t rows) {
  std::vector<hsize_t> dims{rows};
  for (hsize_t d : row_dims(c)) dims.push_back(d);
  return dims;
}

}  // namespace

FrameSums::FrameSums(const System& sys, const ContactTally& tally, double shear_rate, const Scene& sc,
                     const EnergyBalance* balance)
    : s(sys), t(tally), energy(balance), rate(shear_rate), kn(sc.kn), density(sc.density) {
  const double V = s.cell.volume();
  const double zlo = s.cell.lo[2];
  for (size_t i = 0; i < s.n; ++i) {
    const double m = s.mass[i];
    const double* v = &s.v[3 * i];
    const double dv[3] = {v[0] - rate * (s.x[3 * i + 2] - zlo), v[1], v[2]};
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) pk[static_cast<size_t>(3 * a + b)] += m * dv[a] * dv[b];
    ke += m * (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
    ke_lab += m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double* w = &s.omega[3 * i];
    erot += 0.4 * m * s.radius[i] * s.radius[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    d += 2 * s.radius[i];
  }
  if (s.n) d /= static_cast<double>(s.n);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < a; ++b) pk[static_cast<size_t>(3 * a + b)] = pk[static_cast<size_t>(3 * b + a)];
  for (double& x : pk) x /= V;
  pv = sym(t.virial, 1 / V);
}

std::vector<hsize_t> row_dims(const ObservableColumn& c) {
  return c.width == 9 ? std::vector<hsize_t>{3, 3} : std::vector<hsize_t>{};
}

Observables::Observables(const Scene& sc) : sc_(sc) {
  for (const ObservableColumn& c : kColumns)
    if (c.recorded(sc)) cols_.push_back(&c);
  values_.resize(cols_.size());
}

Row Observables::measure(const System& s, const ContactTally& t, double shear_rate,
                         const EnergyBalance* energy) const {
  const FrameSums sums(s, t, shear_rate, sc_, energy);
  Row r;
  r.step = s.step;
  for (const ObservableColumn* c : cols_) {
    const size_t at = r.values.size();
    r.values.resize(at + c->width);
    c->measure(sums, &r.values[at]);
  }
  return r;
}

Row Observables::row(size_t k) const {
  Row r;
  r.step = step_.at(k);
  for (size_t c = 0; c < cols_.size(); ++c) {
    const auto w = static_cast<std::ptrdiff_t>(cols_[c]->width), at = static_cast<std::ptrdiff_t>(k) * w;
    r.values.insert(r.values.end(), values_[c].begin() + at, values_[c].begin() + at + w);
  }
  return r;
}

void Observables::add(const Row& r) {
  step_.push_back(r.step);
  auto at = r.values.begin();
  for (size_t c = 0; c < cols_.size(); ++c) {
    const auto w = static_cast<std::ptrdiff_t>(cols_[c]->width);
    values_[c].insert(values_[c].end(), at, at + w);
    at += w;
  }
}

void Observables::write(hid_t loc) const {
  const hsize_t t = rows();
  h5::write_dataset(loc, "step", step_, {t});
  for (size_t c = 0; c < cols_.size(); ++c) {
    h5::write_dataset(loc, cols_[c]->name, values_[c], dims_of(*cols_[c], t), cols_[c]->unit);
    describe(loc, cols_[c]->name, cols_[c]->description);
  }
}

void Observables::write_elements(hid_t file) const {
  const hsize_t t = rows();
  const ObservableColumn& time = *cols_.front();
  h5::Handle root = h5::require_group(file, "/observables");
  std::string first;
  for (size_t c = 1; c < cols_.size(); ++c) {
    const std::string name = cols_[c]->name;
    h5::Handle g = h5::create_group(root, name);
    if (first.empty()) {
      h5::write_dataset(g, "step", step_, {t});
      h5::write_dataset(g, "time", values_.front(), {t}, time.unit);
      first = name;
    } else {
      h5::hard_link(root, first + "/step", name + "/step");
      h5::hard_link(root, first + "/time", name + "/time");
    }
    h5::write_dataset(g, "value", values_[c], dims_of(*cols_[c], t), cols_[c]->unit);
    describe(g, "value", cols_[c]->description);
  }
}

void Observables::read(hid_t loc, size_t rows, const std::string& where) {
  step_ = h5::read_dataset<int64_t>(loc, "step");
  if (step_.size() != rows) throw DataError("the checkpoint's observables do not match its frames", where);
  for (size_t c = 0; c < cols_.size(); ++c) {
    values_[c] = h5::read_dataset<double>(loc, cols_[c]->name);
    if (values_[c].size() != rows * cols_[c]->width)
      throw DataError(std::string("bad observable ") + cols_[c]->name, where);
  }
}

void Observables::read_elements(hid_t file, size_t rows, const std::string& where) {
  if (cols_.size() < 2) throw DataError("no observables to read back", where);
  const std::string first = std::string("/observables/") + cols_[1]->name;
  auto read = [&](const std::string& name, size_t width) {
    if (!h5::exists(file, name)) throw DataError(name + " is missing: not a run of this scene", where);
    std::vector<double> v = h5::read_dataset<double>(file, name);
    if (v.size() != rows * width)
      throw DataError(name + " holds " + std::to_string(v.size()) + " values, expected " +
                          std::to_string(rows * width),
                      where);
    return v;
  };
  if (!h5::exists(file, first + "/step")) throw DataError(first + "/step is missing", where);
  step_ = h5::read_dataset<int64_t>(file, first + "/step");
  if (step_.size() != rows) throw DataError("the observables do not match the frames", where);
  values_.front() = read(first + "/time", 1);
  for (size_t c = 1; c < cols_.size(); ++c)
    values_[c] = read(std::string("/observables/") + cols_[c]->name + "/value", cols_[c]->width);
}

}  // namespace grantraj::gen::run
