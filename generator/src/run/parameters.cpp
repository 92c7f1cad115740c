#include "parameters.hpp"

#include <string>
#include <vector>

#include "grantraj/generator/run.hpp"
#include "grantraj/hdf5/h5.hpp"

namespace grantraj::gen::run {
namespace {

void num(hid_t loc, const char* name, double v, const char* unit) {
  h5::write_scalar<double>(loc, name, v, unit);
}
void flag(hid_t loc, const char* name, bool v) { h5::write_scalar<int32_t>(loc, name, v ? 1 : 0, "1"); }

//! The scene's fields, one group per TOML table.
void write_scene_fields(hid_t g, const Scene& sc) {
  {
    h5::Handle b = h5::create_group(g, "box");
    num(b, "L", sc.L, "d");
  }
  {
    h5::Handle p = h5::create_group(g, "particles");
    num(p, "phi", sc.phi, "1");
    num(p, "d_min", sc.d_min, "d");
    num(p, "d_max", sc.d_max, "d");
    num(p, "density", sc.density, "m/d^3");
  }
  {
    h5::Handle c = h5::create_group(g, "contact");
    num(c, "kn", sc.kn, "m/tau^2");
    num(c, "kt_over_kn", sc.kt_over_kn, "1");
    num(c, "en", sc.en, "1");
    num(c, "gamma_n", sc.damping(), "1/tau");
    h5::write_attr(h5::open_dataset(c, "gamma_n"), "source",
                   std::string(sc.gamma_n >= 0 ? "given" : "derived from en (docs/scenes.md)"));
    num(c, "mu", sc.mu, "1");
  }
  {
    h5::Handle r = h5::create_group(g, "run");
    num(r, "dt", sc.dt, "tau");
    num(r, "shear_rate", sc.shear_rate, "1/tau");
    h5::write_string(r, "method", sc.method == ShearMethod::deform ? "deform" : "lees-edwards");
    num(r, "prep_strain", sc.prep_strain, "1");
    num(r, "prod_strain", sc.prod_strain, "1");
    h5::write_scalar<int64_t>(r, "snapshot_every", sc.snapshot_every, "steps");
    h5::write_scalar<int64_t>(r, "checkpoint_every", sc.checkpoint_every, "steps");
    num(r, "skin", sc.skin, "d");
    h5::write_scalar<int64_t>(r, "seed", static_cast<int64_t>(sc.seed), "1");
  }
  h5::Handle r = h5::create_group(g, "record");
  flag(r, "velocity", sc.record_velocity);
  flag(r, "angular_velocity", sc.record_angular_velocity);
  flag(r, "force", sc.record_force);
  flag(r, "contacts", sc.record_contacts);
  flag(r, "stress", sc.record_stress);
  flag(r, "nonaffine", sc.record_nonaffine);
  if (sc.record_energy_balance) flag(r, "energy_balance", true);  // absent when off: other files unchanged
}

void write_packing(hid_t g, const PackingReport& packing) {
  h5::Handle p = h5::create_group(g, "packing");
  h5::write_attr(p, "description",
                 std::string("the initial state (initial_state.hpp; stages 0: read by generate --initial, "
                             "initial_file.hpp): achieved solid fraction, smallest gap (r - r_i - r_j) / "
                             "(r_i + r_j), negative where grains overlap, FIRE stages and iterations, global Q6 "
                             "(12 nearest; fcc 0.5745, disorder ~1.3/sqrt(12 N)); the prepared "
                             "state's Q6 is that of frame 0: grantraj q6 --frames 0:1"));
  num(p, "phi", packing.phi, "1");
  num(p, "min_gap", packing.min_gap, "1");
  h5::write_scalar<int64_t>(p, "stages", packing.stages, "1");
  h5::write_scalar<int64_t>(p, "iterations", packing.iterations, "1");
  num(p, "Q6", packing.q6, "1");
}

void write_plan(hid_t file, const Scene& sc, const RunFacts& facts, const Plan& plan) {
  h5::Handle r = h5::require_group(file, "/parameters/generator");
  h5::write_attr(r, "description",
                 std::string(sc.method == ShearMethod::deform
                                 ? "the run plan of `grantraj generate` (plan.hpp): LAMMPS-like `run` "
                                   "segments that start one step before each box flip"
                                 : "the run plan of `grantraj generate` (plan.hpp): preparation and "
                                   "production (Lees-Edwards needs no segments at flips)"));
  h5::write_scalar<int64_t>(r, "prep_steps", plan.prep_steps, "steps");
  h5::write_scalar<int64_t>(r, "prod_steps", plan.prod_steps, "steps");
  std::vector<int64_t> begins;
  for (const Segment& s : plan.segments) begins.push_back(s.begin);
  h5::write_dataset(r, "segment_begin", begins, {begins.size()}, "steps");
  h5::write_scalar<double>(r, "blow_up_speed_bound", kBlowUpSpeed * sc.shear_rate * sc.L, "d/tau");
  h5::write_scalar<double>(r, "blow_up_overlap_bound", kBlowUpOverlap * facts.mean_diameter, "d");
}

}  // namespace

double mean_diameter(const System& s) {
  double sum = 0;
  for (double r : s.radius) sum += 2 * r;
  return s.n ? sum / static_cast<double>(s.n) : 0.0;
}

void write_parameters(hid_t file, const Scene& sc, const RunFacts& facts, const Plan& plan) {
  h5::Handle g = h5::require_group(file, "/parameters/scene");
  h5::write_attr(
      g, "description",
      std::string("the scene of `grantraj generate` (docs/scenes.md): its canonical TOML, hash, every "
                  "field by table, the packing, and the names ktcompare reads"));
  h5::write_string(g, "toml", to_toml(sc));
  h5::write_string(g, "hash", scene_hash(sc));
  h5::write_string(g, "name", sc.name);
  h5::write_string(g, "source_format", "grantraj generate");
  write_scene_fields(g, sc);
  write_packing(g, facts.packing);
  // The names other tools read (ktcompare): achieved phi, e_n, mean diameter, rate, dt.
  h5::write_scalar<int64_t>(g, "grains", static_cast<int64_t>(facts.grains), "1");
  num(g, "phi", facts.packing.phi, "1");
  num(g, "restitution", sc.en, "1");
  num(g, "diameter", facts.mean_diameter, "d");
  num(g, "shear_rate", sc.shear_rate, "1/tau");
  num(g, "dt", sc.dt, "tau");
  write_plan(file, sc, facts, plan);
}

}  // namespace grantraj::gen::run
