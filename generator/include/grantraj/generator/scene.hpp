// A scene: the state point and run plan the generator executes, read from TOML.
// Units throughout: length d (mean grain diameter... see docs/scenes.md), mass m of a grain
// of diameter 1 at density 6/pi, time tau = sqrt(m/k_n) when k_n = 1.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace grantraj::gen {

enum class ShearMethod { deform, lees_edwards };

struct Scene {
  std::string name = "scene";
  // [box]
  double L = 10;  //!< cubic box edge (length)
  // [particles]
  double phi = 0.57;                            //!< solid fraction
  double d_min = 0.9;                           //!< uniform diameter distribution [d_min, d_max] (length)
  double d_max = 1.1;                           //!< d_min == d_max: monodisperse
  double density = 6 / 3.14159265358979323846;  //!< mass / volume (mass/length^3)
  // [contact]  (LAMMPS pair gran/hooke/history)
  double kn = 1;                //!< normal stiffness (force/length)
  double kt_over_kn = 2.0 / 7;  //!< tangential stiffness ratio
  double en = 0.7;              //!< normal restitution of a head-on pair of unit grains (gamma_n derived)
  double gamma_n = -1;          //!< normal damping (1/time); < 0: derived from en
  double mu = 0.5;              //!< Coulomb friction coefficient
  // [run]
  double dt = 0.02;          //!< time step (time)
  double shear_rate = 1e-3;  //!< imposed xz shear rate (1/time)
  ShearMethod method = ShearMethod::deform;
  double prep_strain = 5;        //!< strain sheared before recording (1)
  double prod_strain = 20;       //!< strain recorded (1)
  int64_t snapshot_every = 500;  //!< steps between recorded frames
  int64_t checkpoint_every = 0;  //!< steps between checkpoints (0: only on SIGINT/SIGTERM)
  double skin = 0.2;             //!< neighbour-list skin (length)
  uint64_t seed = 1;
  // [record]
  bool record_velocity = true;
  bool record_angular_velocity = false;
  bool record_force = false;
  bool record_contacts = true;    //!< per-frame coordination number
  bool record_stress = true;      //!< per-frame stress tensor and energies
  bool record_nonaffine = false;  //!< exact non-affine displacement, integrated every step
  bool record_energy_balance = false;  //!< shear work, dissipations and residual, accumulated every step

  bool monodisperse() const { return d_min == d_max; }
  bool frictional() const { return mu > 0; }
  //! gamma_n (1/time): the given one, or the one that gives restitution en to a head-on pair of
  //! grains of diameter 1 (m_eff = m(1)/2, docs/physics.md j.2); 0 when en = 1.
  double damping() const;

  bool operator==(const Scene&) const = default;  //!< field by field (round trips, resume checks)
};

//! One key of the scene file replaced before validation, e.g. {"run.prod_strain", "20"}; the
//! value is TOML (a bare word is taken as a string). Errors about the key name `where`.
struct SceneOverride {
  std::string key, value, where;
};

//! Parses and validates a scene; errors name the file and the key (DataError).
Scene load_scene(const std::string& path, const std::vector<SceneOverride>& overrides = {});
Scene parse_scene(const std::string& toml_text, const std::string& where,
                  const std::vector<SceneOverride>& overrides = {});
//! Canonical TOML of every field (what /parameters/scene stores) and its hash.
std::string to_toml(const Scene& s);
std::string scene_hash(const Scene& s);  //!< hex FNV-1a 64 of to_toml(s)

}  // namespace grantraj::gen
