#include "grantraj/generator/lammps_deck.hpp"

#include <cstdio>
#include <fstream>
#include <numbers>

#include "grantraj/error.hpp"
#include "grantraj/generator/forces.hpp"

namespace grantraj::gen {
namespace {

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void write_data(const System& s, const Scene& sc, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw DataError("cannot write", path);
  const Cell& c = s.cell;
  o << "grantraj initial state of scene " << sc.name << " (hash " << scene_hash(sc) << ")\n\n"
    << s.n << " atoms\n1 atom types\n\n"
    << g17(c.lo[0]) << ' ' << g17(c.lo[0] + c.L[0]) << " xlo xhi\n"
    << g17(c.lo[1]) << ' ' << g17(c.lo[1] + c.L[1]) << " ylo yhi\n"
    << g17(c.lo[2]) << ' ' << g17(c.lo[2] + c.L[2]) << " zlo zhi\n"
    << "0 " << g17(c.xz) << " 0 xy xz yz\n\n"
    << "Atoms # sphere: id type diameter density x y z ix iy iz\n\n";
  for (size_t i = 0; i < s.n; ++i) {
    const double d = 2 * s.radius[i];
    // The density that makes LAMMPS's rmass = 4 pi/3 r^3 density equal our mass.
    const double density = s.mass[i] / (4.0 * std::numbers::pi / 3.0 * s.radius[i] * s.radius[i] * s.radius[i]);
    o << i + 1 << " 1 " << g17(d) << ' ' << g17(density) << ' ' << g17(s.x[3 * i]) << ' ' << g17(s.x[3 * i + 1])
      << ' ' << g17(s.x[3 * i + 2]) << ' ' << s.image[3 * i] << ' ' << s.image[3 * i + 1] << ' '
      << s.image[3 * i + 2] << '\n';
  }
  o << "\nVelocities # id vx vy vz wx wy wz\n\n";
  for (size_t i = 0; i < s.n; ++i)
    o << i + 1 << ' ' << g17(s.v[3 * i]) << ' ' << g17(s.v[3 * i + 1]) << ' ' << g17(s.v[3 * i + 2]) << ' '
      << g17(s.omega[3 * i]) << ' ' << g17(s.omega[3 * i + 1]) << ' ' << g17(s.omega[3 * i + 2]) << '\n';
  if (!o.flush()) throw DataError("write failed", path);
}

}  // namespace

void write_lammps_deck(const Scene& sc, const System& s, const Plan& plan, const std::string& dir,
                       const DeckOptions& opt) {
  write_data(s, sc, dir + "/data.grantraj");
  const std::string path = dir + "/in.lammps";
  std::ofstream o(path);
  if (!o) throw DataError("cannot write", path);
  const int64_t every = sc.snapshot_every;
  const ContactModel m = contact_model(sc);
  o << "# LAMMPS input written by grantraj lammps-deck for scene \"" << sc.name << "\" (hash " << scene_hash(sc)
    << ").\n# Run it with:  lmp -in in.lammps   or   mpirun -np 4 lmp -in in.lammps\n"
    << "# The same model as `grantraj generate`: pair gran/hooke/history, fix nve/sphere,\n"
    << "# fix deform xz erate ... remap v flip yes (docs/scenes.md).\n\n"
    << "units lj\natom_style sphere\ndimension 3\nboundary p p p\ncomm_modify vel yes\n"
    << "read_data data.grantraj\n\n"
    << "# kn kt gamma_n gamma_t mu dampflag (gamma_n derived from e_n = " << g17(sc.en) << ")\n"
    << "pair_style gran/hooke/history " << g17(m.kn) << ' ' << g17(m.kt) << ' ' << g17(m.gamma_n) << " 0 "
    << g17(m.mu) << " 0\npair_coeff * *\n"
    << "neighbor " << g17(sc.skin) << " bin\nneigh_modify delay 0 every 1 check yes\n"
    << "timestep " << g17(sc.dt) << "\n\n"
    << "fix integrate all nve/sphere\n"
    << "fix shear all deform 1 xz erate " << g17(sc.shear_rate) << " remap v flip yes\n\n"
    << "compute pvir all pressure NULL virial\n"
    << "compute cn all contact/atom\ncompute cnmean all reduce ave c_cn\n"
    << "thermo " << every << "\nthermo_style custom step time ke c_cnmean\n\n"
    << "# LAMMPS 2021/2022 loses the remap-v velocity shift of grains that a box flip wraps\n"
    << "# across z (grantraj docs/physics.md a.11). Workaround: each `run` below starts a few steps\n"
    << "# before a flip, so that its setup wraps those grains (with the shift) first; there\n"
    << "# is no write_restart mid-run for the same reason. `grantraj generate` follows the\n"
    << "# same segments.\n";
  bool dumping = false;
  for (const Segment& seg : plan.segments) {
    if (seg.record && !dumping) {
      o << "\n# production: strain " << g17(sc.prod_strain) << ", a frame every " << every << " steps\n"
        << "dump frames all custom " << every << ' ' << opt.dump_file
        << " id type radius mass x y z ix iy iz vx vy vz omegax omegay omegaz fx fy fz\n"
        << "dump_modify frames sort id format float %.17g time yes units yes\n"
        << "fix observables all ave/time " << every << " 1 " << every
        << " c_pvir[1] c_pvir[2] c_pvir[3] c_pvir[4] c_pvir[5] c_pvir[6] c_cnmean file " << opt.observables_file
        << " format \" %.17g\"\n";
      dumping = true;
    }
    o << "run " << seg.steps;
    // The last run's box schedule spans to the next cut, as a longer run's would.
    if (seg.span != seg.steps) o << " start " << seg.begin << " stop " << seg.begin + seg.span;
    o << "   # steps " << seg.begin << " .. " << seg.begin + seg.steps << (seg.record ? "" : " (preparation)")
      << '\n';
  }
  if (!o.flush()) throw DataError("write failed", path);
}

}  // namespace grantraj::gen
