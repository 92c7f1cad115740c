#include "grantraj/generator/run.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/forces.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/version.hpp"

namespace grantraj::gen {
namespace fs = std::filesystem;

namespace {

constexpr const char* kObs = "/observables/generator";
constexpr const char* kNonaffine = "nonaffine_displacement_exact";
constexpr const char* kCheckpointFormat = "grantraj generate checkpoint 1";
constexpr int64_t kCheckEvery = 100;  // blow-up checks at least this often (steps)

const UnitSystem kUnits{};

// ---------------------------------------------------------------------------------
// Per-frame observables: one column each; in the finished file one H5MD element each,
// /observables/NAME (in the in-progress file and checkpoints, datasets of kObs).

struct Column {
  const char* name;
  const char* unit;
  hsize_t width;  // 1, or 9 for a [3][3] tensor
  const char* description;
  bool on;
  std::vector<double> values;
};

struct Observables {
  std::vector<int64_t> step;
  std::vector<Column> cols;
  explicit Observables(const Scene& sc) {
    const bool st = sc.record_stress, ct = sc.record_contacts;
    cols = {
        {"time", "tau", 1, "time of the frame", true, {}},
        {"strain", "1", 1, "cumulative shear strain (tilt unwrapped across flips / Lz)", true, {}},
        {"pressure_virial",
         "m/(d*tau^2)",
         9,
         "contact (virial) part of the pressure tensor: sum over contacts of del (x) F / V (LAMMPS compute "
         "pressure NULL virial)",
         st,
         {}},
        {"pressure_kinetic",
         "m/(d*tau^2)",
         9,
         "kinetic part of the pressure tensor: sum m dv (x) dv / V, dv = v - shear_rate (z - zlo) x",
         st,
         {}},
        {"kinetic_energy",
         "m*d^2/tau^2",
         1,
         "translational kinetic energy of the fluctuations: sum m |dv|^2 / 2",
         st,
         {}},
        {"kinetic_energy_lab",
         "m*d^2/tau^2",
         1,
         "translational kinetic energy with the mean flow: sum m |v|^2 / 2",
         st,
         {}},
        {"rotational_energy", "m*d^2/tau^2", 1, "sum I |omega|^2 / 2, I = 0.4 m r^2", st, {}},
        {"elastic_energy", "m*d^2/tau^2", 1, "sum over contacts of kn delta^2 / 2 + kt |s|^2 / 2", st, {}},
        {"coordination", "1", 1, "2 contacts / N", ct, {}},
        {"sliding_fraction", "1", 1, "fraction of contacts at the Coulomb limit", ct, {}},
        {"max_overlap", "1", 1, "largest overlap (r_i + r_j - r) / (r_i + r_j)", true, {}},
    };
  }
  size_t rows() const { return step.size(); }
};

struct Row {
  int64_t step = 0;
  std::vector<double> values;  // the enabled columns' values, concatenated
};

std::array<double, 9> sym(const std::array<double, 6>& v, double scale) {
  // LAMMPS order xx yy zz xy xz yz -> row-major 3x3
  return {v[0] * scale, v[3] * scale, v[4] * scale, v[3] * scale, v[1] * scale,
          v[5] * scale, v[4] * scale, v[5] * scale, v[2] * scale};
}

Row measure(const Observables& obs, const System& s, const ContactTally& t, double rate) {
  const double V = s.cell.volume();
  const double zlo = s.cell.lo[2];
  std::array<double, 9> pk{};
  double ke = 0, ke_lab = 0, erot = 0;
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
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < a; ++b) pk[static_cast<size_t>(3 * a + b)] = pk[static_cast<size_t>(3 * b + a)];
  for (double& x : pk) x /= V;
  const std::array<double, 9> pv = sym(t.virial, 1 / V);
  const double n = static_cast<double>(s.n);
  Row r;
  r.step = s.step;
  for (const Column& c : obs.cols) {
    if (!c.on) continue;
    const std::string nm = c.name;
    if (nm == "time")
      r.values.push_back(s.time);
    else if (nm == "strain")
      r.values.push_back(s.offset / s.cell.L[2]);
    else if (nm == "pressure_virial")
      r.values.insert(r.values.end(), pv.begin(), pv.end());
    else if (nm == "pressure_kinetic")
      r.values.insert(r.values.end(), pk.begin(), pk.end());
    else if (nm == "kinetic_energy")
      r.values.push_back(0.5 * ke);
    else if (nm == "kinetic_energy_lab")
      r.values.push_back(0.5 * ke_lab);
    else if (nm == "rotational_energy")
      r.values.push_back(0.5 * erot);
    else if (nm == "elastic_energy")
      r.values.push_back(t.elastic_energy);
    else if (nm == "coordination")
      r.values.push_back(n > 0 ? 2.0 * static_cast<double>(t.contacts) / n : 0.0);
    else if (nm == "sliding_fraction")
      r.values.push_back(t.contacts ? static_cast<double>(t.sliding) / static_cast<double>(t.contacts) : 0.0);
    else if (nm == "max_overlap")
      r.values.push_back(t.max_overlap);
  }
  return r;
}

void add_row(Observables& obs, const Row& r) {
  obs.step.push_back(r.step);
  size_t at = 0;
  for (Column& c : obs.cols) {
    if (!c.on) continue;
    c.values.insert(c.values.end(), r.values.begin() + static_cast<std::ptrdiff_t>(at),
                    r.values.begin() + static_cast<std::ptrdiff_t>(at + c.width));
    at += c.width;
  }
}

std::vector<hsize_t> row_dims(const Column& c) {
  return c.width == 9 ? std::vector<hsize_t>{3, 3} : std::vector<hsize_t>{};
}

void describe(hid_t loc, const std::string& name, const std::string& text) {
  h5::Handle d = h5::open_dataset(loc, name);
  h5::write_attr(d, "description", text);
}

//! The observables as fixed datasets (the finished file, and checkpoints).
void write_observables(hid_t loc, const Observables& obs) {
  const hsize_t t = obs.rows();
  h5::write_dataset(loc, "step", obs.step, {t});
  for (const Column& c : obs.cols) {
    if (!c.on) continue;
    std::vector<hsize_t> dims{t};
    for (hsize_t d : row_dims(c)) dims.push_back(d);
    h5::write_dataset(loc, c.name, c.values, dims, c.unit);
    describe(loc, c.name, c.description);
  }
}

//! The finished file's observables as H5MD elements /observables/NAME/{step, time, value}
//! (what H5MD readers such as MDAnalysis expect); the first holds step and time, the
//! others hard-link to them.
void write_observable_elements(hid_t file, const Observables& obs) {
  const hsize_t t = obs.rows();
  const auto time = std::find_if(obs.cols.begin(), obs.cols.end(), [](const Column& c) { return c.name == std::string("time"); });
  h5::Handle root = h5::require_group(file, "/observables");
  std::string first;
  for (const Column& c : obs.cols) {
    if (!c.on || &c == &*time) continue;
    h5::Handle g = h5::create_group(root, c.name);
    if (first.empty()) {
      h5::write_dataset(g, "step", obs.step, {t});
      h5::write_dataset(g, "time", time->values, {t}, time->unit);
      first = c.name;
    } else {
      h5::hard_link(root, first + "/step", std::string(c.name) + "/step");
      h5::hard_link(root, first + "/time", std::string(c.name) + "/time");
    }
    std::vector<hsize_t> dims{t};
    for (hsize_t d : row_dims(c)) dims.push_back(d);
    h5::write_dataset(g, "value", c.values, dims, c.unit);
    describe(g, "value", c.description);
  }
}

void read_observables(hid_t loc, Observables& obs, size_t rows, const std::string& where) {
  obs.step = h5::read_dataset<int64_t>(loc, "step");
  if (obs.step.size() != rows) throw DataError("the checkpoint's observables do not match its frames", where);
  for (Column& c : obs.cols) {
    if (!c.on) continue;
    c.values = h5::read_dataset<double>(loc, c.name);
    if (c.values.size() != rows * c.width) throw DataError(std::string("bad observable ") + c.name, where);
  }
}

// ---------------------------------------------------------------------------------
// /parameters: the scene (canonical text, hash, every field) and the packing.

double mean_diameter(const System& s) {
  double sum = 0;
  for (double r : s.radius) sum += 2 * r;
  return s.n ? sum / static_cast<double>(s.n) : 0.0;
}

struct RunFacts {
  size_t grains = 0;
  double mean_diameter = 0;
  PackingReport packing;
};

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
  auto num = [](hid_t loc, const char* name, double v, const char* unit) {
    h5::write_scalar<double>(loc, name, v, unit);
  };
  auto flag = [](hid_t loc, const char* name, bool v) {
    h5::write_scalar<int32_t>(loc, name, v ? 1 : 0, "1");
  };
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
  {
    h5::Handle r = h5::create_group(g, "record");
    flag(r, "velocity", sc.record_velocity);
    flag(r, "angular_velocity", sc.record_angular_velocity);
    flag(r, "force", sc.record_force);
    flag(r, "contacts", sc.record_contacts);
    flag(r, "stress", sc.record_stress);
    flag(r, "nonaffine", sc.record_nonaffine);
  }
  {
    h5::Handle p = h5::create_group(g, "packing");
    h5::write_attr(p, "description",
                   std::string("the initial state (initial_state.hpp): achieved solid fraction, "
                               "smallest gap (r - r_i - r_j) / (r_i + r_j), growth stages, global Q6 "
                               "(12 nearest; fcc 0.5745, disorder ~1.3/sqrt(12 N)); the prepared "
                               "state's Q6 is that of frame 0: grantraj q6 --frames 0:1"));
    num(p, "phi", facts.packing.phi, "1");
    num(p, "min_gap", facts.packing.min_gap, "1");
    h5::write_scalar<int64_t>(p, "stages", facts.packing.stages, "1");
    h5::write_scalar<int64_t>(p, "iterations", facts.packing.iterations, "1");
    num(p, "Q6", facts.packing.q6, "1");
  }
  // The names other tools read (ktcompare): achieved phi, e_n, mean diameter, rate, dt.
  h5::write_scalar<int64_t>(g, "grains", static_cast<int64_t>(facts.grains), "1");
  num(g, "phi", facts.packing.phi, "1");
  num(g, "restitution", sc.en, "1");
  num(g, "diameter", facts.mean_diameter, "d");
  num(g, "shear_rate", sc.shear_rate, "1/tau");
  num(g, "dt", sc.dt, "tau");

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

// ---------------------------------------------------------------------------------
// The in-progress file: a crash-safe H5MD trajectory plus observables, flushed per frame.

ParticleProperties properties(const System& s) {
  ParticleProperties p;
  for (size_t i = 0; i < s.n; ++i) {
    p.id.push_back(static_cast<int64_t>(i + 1));
    p.species.push_back(1);
    p.diameter.push_back(2 * s.radius[i]);
    p.mass.push_back(s.mass[i]);
  }
  return p;
}

Fields fields_of(const Scene& sc) {
  Fields f;
  f.velocity = sc.record_velocity;
  f.force = sc.record_force;
  f.angular_velocity = sc.record_angular_velocity;
  return f;
}

ShearHistory shear_meta(const Scene& sc) {
  ShearHistory h;
  h.nominal_rate = sc.shear_rate;
  return h;
}

//! A write the system refused outside HDF5, with its reason.
struct SystemWriteError : DataError {
  SystemWriteError(const std::string& what, const std::string& why, const std::string& where)
      : DataError(what + ": " + why, where), reason(why) {}
  std::string reason;
};

class PartFile {
 public:
  PartFile(const std::string& path, const Scene& sc, const RunFacts& facts, const Plan& plan,
           const ParticleProperties& props, const Observables& obs)
      : path_(path) {
    h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
    const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    if (id < 0) throw h5::write_error("cannot create the in-progress trajectory", path);
    file_ = h5::Handle(id);
    guarded([&] { start(sc, facts, plan, props, obs); });
  }
  void append(const Frame& f, const io::ShearSample& sh, const std::vector<double>* nonaffine,
              const Row& row) {
    guarded([&] {
      traj_->append(f, sh);
      if (nonaffine_) nonaffine_->append(nonaffine->data());
      step_->append(&row.step);
      size_t at = 0;
      for (size_t k = 0; k < cols_.size(); ++k) {
        cols_[k].append(row.values.data() + at);
        at += widths_[k];
      }
      flush();
    });
  }
  void mark(const std::string& status) {
    guarded([&] {
      h5::Handle g = h5::open_group(file_, kObs);
      h5::write_attr(g, "incomplete", status);
      flush();
    });
  }
  void close() {
    cols_.clear();
    step_.reset();
    nonaffine_.reset();
    if (traj_) guarded([&] { flush(); });
    traj_.reset();
    file_.reset();
  }
  const std::string& path() const { return path_; }

 private:
  void start(const Scene& sc, const RunFacts& facts, const Plan& plan, const ParticleProperties& props,
             const Observables& obs) {
    traj_ = std::make_unique<io::TrajectoryWriter>(file_, props, fields_of(sc), kUnits);
    traj_->write_incrementally(shear_meta(sc));
    if (sc.record_nonaffine) {
      nonaffine_ = std::make_unique<io::ElementWriter>(file_, kNonaffine, H5T_NATIVE_DOUBLE, props.size(),
                                                       kUnits.length, io::Chunking{});
      nonaffine_->link_time(file_);
    }
    write_parameters(file_, sc, facts, plan);
    h5::Handle g = h5::require_group(file_, kObs);
    h5::write_attr(g, "incomplete", std::string("a run in progress (or interrupted): see docs/scenes.md"));
    step_ = std::make_unique<io::SeriesWriter>(g, "step", H5T_NATIVE_INT64, std::vector<hsize_t>{}, "");
    for (const Column& c : obs.cols)
      if (c.on) {
        cols_.emplace_back(g, c.name, H5T_NATIVE_DOUBLE, row_dims(c), c.unit);
        widths_.push_back(c.width);
      }
    flush();
  }
  //! The file grows to its allocated end first: HDF5's flush writes the superblock (with
  //! that end) before it extends the file, so an extension refused there (EFBIG) would
  //! leave a file that no reader opens ("truncated file"); refused here, the file keeps
  //! the last flush's frames.
  void flush() {
    haddr_t end = 0;
    void* fd = nullptr;
    struct stat st {};
    if (H5Fget_eoa(file_, &end) >= 0 && H5Fget_vfd_handle(file_, H5P_DEFAULT, &fd) >= 0 &&
        ::fstat(*static_cast<int*>(fd), &st) == 0 && static_cast<haddr_t>(st.st_size) < end &&
        ::ftruncate(*static_cast<int*>(fd), static_cast<off_t>(end)) != 0)
      throw SystemWriteError("cannot extend the in-progress trajectory", std::strerror(errno), path_);
    traj_->flush();
  }
  //! A failed write abandons the file instead of closing it: a close would write a
  //! superblock counting space the failed writes never filled ("truncated file" to any
  //! reader), while what the last flush wrote stays readable, and resumable.
  template <class F>
  void guarded(F&& write) {
    try {
      write();
    } catch (...) {
      static_cast<void>(file_.release());
      throw;
    }
  }

  std::string path_;
  h5::Handle file_;
  std::unique_ptr<io::TrajectoryWriter> traj_;
  std::unique_ptr<io::ElementWriter> nonaffine_;
  std::unique_ptr<io::SeriesWriter> step_;
  std::vector<io::SeriesWriter> cols_;
  std::vector<hsize_t> widths_;
};

// ---------------------------------------------------------------------------------
// Checkpoints: a small HDF5 file, replaced atomically.

struct Checkpoint {
  std::vector<char> engine;
  size_t grains = 0;
  int64_t step = 0;
  size_t frames = 0;
  int64_t last_frame_step = -1;
  PackingReport packing;
};

void fill_checkpoint(hid_t f, const Scene& sc, const Checkpoint& c, const Observables& obs,
                     const std::string& where) {
  h5::Handle root = h5::open_group(f, "/");
  h5::write_attr(root, "format", std::string(kCheckpointFormat));
  h5::write_attr(root, "scene_hash", scene_hash(sc));
  h5::write_attr(root, "grantraj_version", std::string(kVersion) + " (" + kGitRevision + ")");
  h5::write_string(f, "scene", to_toml(sc));
  h5::write_scalar<int64_t>(f, "grains", static_cast<int64_t>(c.grains));
  h5::write_scalar<int64_t>(f, "step", c.step);
  h5::write_scalar<int64_t>(f, "frames", static_cast<int64_t>(c.frames));
  h5::write_scalar<int64_t>(f, "last_frame_step", c.last_frame_step);
  h5::write_scalar<double>(f, "packing_phi", c.packing.phi);
  h5::write_scalar<double>(f, "packing_min_gap", c.packing.min_gap);
  h5::write_scalar<int64_t>(f, "packing_stages", c.packing.stages);
  h5::write_scalar<int64_t>(f, "packing_iterations", c.packing.iterations);
  h5::write_scalar<double>(f, "packing_q6", c.packing.q6);
  const hsize_t nb = c.engine.size();
  h5::Handle space(H5Screate_simple(1, &nb, nullptr));
  h5::Handle dcpl = h5::dataset_creation();
  h5::Handle d(H5Dcreate2(f, "engine_state", H5T_NATIVE_UINT8, space, H5P_DEFAULT, dcpl, H5P_DEFAULT));
  if (!d.valid() ||
      (nb && H5Dwrite(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.engine.data()) < 0))
    throw h5::write_error("cannot write checkpoint", where);
  h5::Handle g = h5::create_group(f, "observables");
  write_observables(g, obs);
}

void write_checkpoint(const std::string& path, const Scene& sc, const Checkpoint& c, const Observables& obs) {
  const fs::path target(path);
  const std::string tmp =
      (target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid())))
          .string();
  try {
    h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
    const hid_t id = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    if (id < 0) throw h5::write_error("cannot create checkpoint", tmp);
    h5::Handle f(id);
    fill_checkpoint(f, sc, c, obs, tmp);
    // Its objects are closed: this close writes the file (or says it could not).
    if (H5Fclose(f.release()) < 0) throw h5::write_error("cannot write checkpoint", tmp);
  } catch (...) {
    ::unlink(tmp.c_str());  // the previous checkpoint stays
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw DataError(std::string("cannot rename the checkpoint into place: ") + std::strerror(errno), path);
  }
}

Checkpoint read_checkpoint(const std::string& path, const Scene& sc, Observables& obs) {
  auto in = io::InputDocument::open(path);
  const hid_t f = in.file();
  h5::Handle root = h5::open_group(f, "/");
  if (!h5::has_attr(root, "format") || h5::read_attr_string(root, "format") != kCheckpointFormat)
    throw DataError("not a checkpoint of this version of grantraj generate", path);
  const std::string hash = h5::read_attr_string(root, "scene_hash");
  if (hash != scene_hash(sc))
    throw DataError(
        "the checkpoint is of another scene (hash " + hash + ", the scene's " + scene_hash(sc) +
            "): resume with the scene the run started with, or remove the checkpoint to start again",
        path);
  const std::string version = h5::read_attr_string(root, "grantraj_version");
  if (version != std::string(kVersion) + " (" + kGitRevision + ")")
    warn("the checkpoint was written by grantraj " + version +
         ": the result may differ from an uninterrupted run of this version");
  auto i64 = [&](const char* name) { return h5::read_dataset<int64_t>(f, name).at(0); };
  Checkpoint c;
  c.grains = static_cast<size_t>(i64("grains"));
  c.step = i64("step");
  c.frames = static_cast<size_t>(i64("frames"));
  c.last_frame_step = i64("last_frame_step");
  c.packing.phi = h5::read_dataset<double>(f, "packing_phi").at(0);
  c.packing.min_gap = h5::read_dataset<double>(f, "packing_min_gap").at(0);
  c.packing.stages = static_cast<int>(i64("packing_stages"));
  c.packing.iterations = i64("packing_iterations");
  c.packing.q6 = h5::read_dataset<double>(f, "packing_q6").at(0);
  h5::Handle d = h5::open_dataset(f, "engine_state");
  const auto dims = h5::shape(d);
  if (dims.size() != 1) throw DataError("corrupt checkpoint (engine_state)", path);
  c.engine.resize(dims[0]);
  if (dims[0] && H5Dread(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.engine.data()) < 0)
    throw DataError("cannot read the checkpoint's engine state", path);
  h5::Handle g = h5::open_group(f, "observables");
  read_observables(g, obs, c.frames, path);
  return c;
}

// ---------------------------------------------------------------------------------
// Blow-up checks.

struct BlowUp {
  std::string what;
};

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::optional<BlowUp> check_health(const Engine& e, const System& s, const ContactTally& t, const Scene& sc,
                                   double d_mean, double r_max) {
  for (size_t i = 0; i < s.n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const size_t a = 3 * i + static_cast<size_t>(k);
      const char* what = !std::isfinite(s.x[a])       ? "position"
                         : !std::isfinite(s.v[a])     ? "velocity"
                         : !std::isfinite(s.omega[a]) ? "angular velocity"
                         : !std::isfinite(s.f[a])     ? "force"
                                                      : nullptr;
      if (what) return BlowUp{"grain " + std::to_string(i + 1) + " has a non-finite " + what};
    }
  }
  const double bound = kBlowUpOverlap * d_mean;
  if (t.max_overlap * 2 * r_max > bound) {
    // Find the pair: the tally only has the largest relative overlap.
    const PairList& p = e.pairs();
    const Cell& c = s.cell;
    double worst = 0;
    size_t wi = 0, wj = 0;
    for (size_t i = 0; i < s.n; ++i)
      for (uint32_t q = p.offset[i]; q < p.offset[i + 1]; ++q) {
        const size_t j = p.j[q];
        const double sx = p.shift[3 * q], sy = p.shift[3 * q + 1], sz = p.shift[3 * q + 2];
        const double dx = s.x[3 * i] - (s.x[3 * j] + sx * c.L[0] + sz * c.xz);
        const double dy = s.x[3 * i + 1] - (s.x[3 * j + 1] + sy * c.L[1]);
        const double dz = s.x[3 * i + 2] - (s.x[3 * j + 2] + sz * c.L[2]);
        const double ov = s.radius[i] + s.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
        if (ov > worst) {
          worst = ov;
          wi = i;
          wj = j;
        }
      }
    if (worst > bound)
      return BlowUp{"grains " + std::to_string(std::min(wi, wj) + 1) + " and " +
                    std::to_string(std::max(wi, wj) + 1) + " overlap by " + fmt(worst, 3) + " d (more than " +
                    fmt(bound, 3) + " d, half a mean diameter)"};
  }
  const double vmax = kBlowUpSpeed * sc.shear_rate * sc.L;
  double worst = 0;
  size_t wi = 0;
  for (size_t i = 0; i < s.n; ++i) {
    const double dvx = s.v[3 * i] - sc.shear_rate * (s.x[3 * i + 2] - s.cell.lo[2]);
    const double v2 = dvx * dvx + s.v[3 * i + 1] * s.v[3 * i + 1] + s.v[3 * i + 2] * s.v[3 * i + 2];
    if (v2 > worst) {
      worst = v2;
      wi = i;
    }
  }
  if (std::sqrt(worst) > vmax)
    return BlowUp{"grain " + std::to_string(wi + 1) + " moves at " + fmt(std::sqrt(worst), 3) +
                  " d/tau relative to the imposed flow (more than " + fmt(kBlowUpSpeed, 6) +
                  " shear_rate L = " + fmt(vmax, 3) + " d/tau)"};
  return std::nullopt;
}

// ---------------------------------------------------------------------------------

std::string temp_part_path() {
  return (fs::temp_directory_path() / ("grantraj-generate-" + std::to_string(::getpid()) + ".h5.part"))
      .string();
}

void remove_file(const std::string& p) {
  if (!p.empty()) ::unlink(p.c_str());
}

//! Hands frames [0, frames) of an in-progress file to `append(frame, shear sample, u)`,
//! u = the exact non-affine displacement (null unless `nonaffine`).
template <class Append>
void copy_frames(const io::TrajectoryReader& r, size_t frames, bool nonaffine, Append append) {
  std::vector<double> u;
  for (size_t k = 0; k < frames; ++k) {
    Frame f = r.frame(k);
    const ShearHistory& h = r.shear();
    const io::ShearSample sh{h.offset.at(k), h.strain.at(k), h.rate.at(k), h.flips.at(k)};
    if (nonaffine) {
      u.resize(3 * r.particles());
      r.read_frame(kNonaffine, k, u.data());
    }
    append(f, sh, nonaffine ? &u : nullptr);
  }
}

//! The finished document, written afresh from the in-progress file: the bytes depend only
//! on the content, not on how the .part was appended.
void write_final(const std::string& part, const RunOptions& opt, const Scene& sc, const RunFacts& facts,
                 const Plan& plan, const Observables& obs, int64_t rebuilds) {
  auto in = io::InputDocument::open(part);
  io::TrajectoryReader r(in.file(), part);
  if (r.frames() != obs.rows())
    throw DataError("the in-progress file has " + std::to_string(r.frames()) + " frames, the run wrote " +
                        std::to_string(obs.rows()),
                    part);
  auto out = io::OutputDocument::create(opt.output);
  {
    io::TrajectoryWriter w(out.file(), r.properties(), fields_of(sc), kUnits);
    std::unique_ptr<io::ElementWriter> na;
    if (sc.record_nonaffine)
      na = std::make_unique<io::ElementWriter>(out.file(), kNonaffine, H5T_NATIVE_DOUBLE, r.particles(),
                                               kUnits.length, io::Chunking{});
    copy_frames(r, r.frames(), sc.record_nonaffine,
                [&](const Frame& f, const io::ShearSample&, const std::vector<double>* u) {
                  w.append(f);
                  if (na) na->append(u->data());
                });
    ShearHistory h = r.shear();
    h.nominal_rate = sc.shear_rate;
    w.finish(h);
    if (na) {
      na->link_time(out.file());
      h5::Handle v = h5::open_dataset(out.file(), std::string("/particles/all/") + kNonaffine + "/value");
      h5::write_attr(
          v, "description",
          std::string("u(t) = x_u(t) - x_u(t0) - x shear_rate int (z_u - zlo) dt, integrated every "
                      "step (exact for the generator's stepping); t0 = the first frame. `unshear` "
                      "writes its quadrature from the frames as nonaffine_displacement"));
    }
  }
  write_parameters(out.file(), sc, facts, plan);
  write_observable_elements(out.file(), obs);
  h5::write_scalar<int64_t>(h5::open_group(out.file(), "/parameters/generator"), "neighbour_list_rebuilds",
                            rebuilds, "1");
  if (opt.commit)
    opt.commit(out);
  else
    out.commit();
}

}  // namespace

std::string part_path(const std::string& out) { return out == "-" ? std::string() : out + ".part"; }
std::string checkpoint_path(const std::string& out) { return out == "-" ? std::string() : out + ".ckpt"; }

namespace {

//! What the run is writing, for the message of a failed write.
enum class Stage { none, part, checkpoint, output };

//! A failed write as one line naming the output, with what stays on disk for the user.
DataError write_failure(const DataError& e, Stage stage, const std::string& output) {
  const auto* sys = dynamic_cast<const SystemWriteError*>(&e);
  const std::string reason = sys ? sys->reason : h5::system_error_message();
  if (stage == Stage::none || reason.empty()) return e;
  if (output == "-") {  // the temporary .part goes
    const std::string what = stage == Stage::part ? temp_part_path() : "the trajectory";
    return DataError("cannot write " + what + ": " + reason, "stdout");
  }
  const std::string part = part_path(output), ckpt = checkpoint_path(output);
  const std::string resume = fs::exists(ckpt) ? "; --resume continues from the last checkpoint" : "";
  const std::string kept = " keeps the frames written so far" + resume + "): " + reason;
  if (stage == Stage::part) return DataError("cannot write " + part + " (it" + kept, output);
  if (stage == Stage::checkpoint) return DataError("cannot write " + ckpt + " (" + part + kept, output);
  return DataError("cannot write the trajectory (" + part + " keeps the whole run" + resume + "): " + reason,
                   output);
}

RunReport run_stages(const Scene& sc, const RunOptions& opt, Stage& stage) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  const std::string where = opt.source.empty() ? sc.name : opt.source;
  const bool to_file = opt.output != "-";
  RunReport rep;
  rep.part_path = to_file ? part_path(opt.output) : temp_part_path();
  rep.checkpoint_path = to_file ? checkpoint_path(opt.output) : std::string();
  const std::string& part = rep.part_path;
  const std::string& ckpt = rep.checkpoint_path;
  if (to_file) {
    const fs::path target(opt.output);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir)) throw DataError("output directory does not exist", dir.string());
    if (fs::is_directory(target)) throw DataError("the output is a directory", opt.output);
  } else if (sc.checkpoint_every > 0) {
    warn("run.checkpoint_every is ignored: checkpoints need a file output (-o FILE)");
  }
  bool resume = opt.resume && to_file;
  if (resume && !fs::exists(ckpt)) {
    warn("no checkpoint " + ckpt + ": starting from step 0");
    resume = false;
  }
  if (!resume && to_file && fs::exists(ckpt))
    throw DataError(
        "a checkpoint of an interrupted run is here: continue it with --resume, or remove it and " + part +
            " to start again",
        ckpt);

  const Plan plan = make_plan(sc);
  rep.total_steps = plan.total();
  rep.prep_steps = plan.prep_steps;
  Observables obs(sc);
  RunFacts facts;
  System s;
  size_t frames = 0;
  int64_t last_frame_step = -1;
  Checkpoint loaded;
  if (resume) {
    loaded = read_checkpoint(ckpt, sc, obs);
    s.n = loaded.grains;
    facts.packing = loaded.packing;
    frames = loaded.frames;
    last_frame_step = loaded.last_frame_step;
    rep.resumed = true;
  } else {
    s = make_initial_state(sc, &facts.packing);
  }
  rep.packing = facts.packing;
  const ContactModel model{sc.kn, sc.kn * sc.kt_over_kn, sc.damping(), sc.mu, sc.dt};
  if (resume) {
    // The engine derives things from the grains when it is constructed (the largest
    // radius, for its rebuild rule): construct the real one on the checkpoint's grains.
    System probe_system;
    probe_system.n = loaded.grains;
    Engine probe(model, sc.shear_rate, sc.skin, probe_system, RebuildRule::sheared, sc.method);
    probe.load_state(loaded.engine, ckpt);
    s = std::move(probe_system);
  }
  Engine e(model, sc.shear_rate, sc.skin, s, RebuildRule::sheared, sc.method);
  if (resume) e.load_state(loaded.engine, ckpt);
  facts.grains = s.n;
  facts.mean_diameter = mean_diameter(s);
  rep.grains = s.n;
  rep.first_step = s.step;
  const double r_max = s.n ? *std::max_element(s.radius.begin(), s.radius.end()) : 0.0;
  const ParticleProperties props = properties(s);

  // The in-progress file: fresh, or (resume) rebuilt from the frames the checkpoint
  // counts (frames written after the checkpoint are dropped) and renamed into place
  // while it stays open for appending.
  std::unique_ptr<PartFile> pf;
  stage = Stage::part;
  if (resume) {
    const std::string fresh = part + ".resume";
    struct Discard {  // the rebuilt file, until it is renamed into place
      std::string path;
      ~Discard() { remove_file(path); }
    } discard{fresh};
    auto old = io::InputDocument::open(part);
    io::TrajectoryReader r(old.file(), part);
    if (r.frames() < frames)
      throw DataError("holds " + std::to_string(r.frames()) + " frames, fewer than the checkpoint's " +
                          std::to_string(frames) + ": it does not belong to the checkpoint",
                      part);
    for (size_t k = 0; k < frames; ++k)
      if (r.step()[k] != obs.step[k])
        throw DataError("frame " + std::to_string(k) + " is of step " + std::to_string(r.step()[k]) +
                            ", the checkpoint's of step " + std::to_string(obs.step[k]) +
                            ": it does not belong to the checkpoint",
                        part);
    pf = std::make_unique<PartFile>(fresh, sc, facts, plan, props, obs);
    size_t k = 0;
    copy_frames(r, frames, sc.record_nonaffine,
                [&](const Frame& f, const io::ShearSample& sh, const std::vector<double>* u) {
                  Row row;
                  row.step = obs.step[k];
                  for (const Column& c : obs.cols)
                    if (c.on)
                      row.values.insert(row.values.end(),
                                        c.values.begin() + static_cast<std::ptrdiff_t>(k * c.width),
                                        c.values.begin() + static_cast<std::ptrdiff_t>((k + 1) * c.width));
                  pf->append(f, sh, u, row);
                  ++k;
                });
    if (std::rename(fresh.c_str(), part.c_str()) != 0)
      throw DataError(std::string("cannot rename into place: ") + std::strerror(errno), part);
    discard.path.clear();
  } else {
    pf = std::make_unique<PartFile>(part, sc, facts, plan, props, obs);
  }
  // A stdout run's temporary .part goes when the run ends (kept only after a blow-up).
  struct Cleanup {
    std::string path;
    bool keep = false;
    explicit Cleanup(std::string p) : path(std::move(p)) {}
    Cleanup(const Cleanup&) = delete;
    Cleanup& operator=(const Cleanup&) = delete;
    ~Cleanup() {
      if (!keep) remove_file(path);
    }
  } temp_guard(to_file ? std::string() : part);

  const auto checkpoint = [&] {
    e.settle();
    Checkpoint c;
    c.engine = e.save_state();
    c.grains = s.n;
    c.step = s.step;
    c.frames = frames;
    c.last_frame_step = last_frame_step;
    c.packing = facts.packing;
    stage = Stage::checkpoint;
    write_checkpoint(ckpt, sc, c, obs);
    stage = Stage::part;
    ++rep.checkpoints;
  };
  const auto write_frame = [&](const ContactTally& t) {
    if (frames == 0 && sc.record_nonaffine) e.track_nonaffine(true);  // u = 0 at the first frame
    Frame f;
    f.step = s.step;
    f.time = s.time;
    const Cell& c = s.cell;
    f.box = Box::from_lammps(c.lo[0], c.lo[0] + c.L[0], c.lo[1], c.lo[1] + c.L[1], c.lo[2], c.lo[2] + c.L[2],
                             0, c.xz, 0);
    f.position = s.x;
    f.image = s.image;
    if (sc.method == ShearMethod::lees_edwards)
      for (size_t i = 0; i < s.n; ++i) wrap_orthogonal(c, &f.position[3 * i], &f.image[3 * i]);
    if (sc.record_velocity) f.velocity = s.v;
    if (sc.record_force) f.force = s.f;
    if (sc.record_angular_velocity) f.angular_velocity = s.omega;
    const io::ShearSample sh{s.offset, s.offset / c.L[2], sc.shear_rate, s.flips};
    const Row row = measure(obs, s, t, sc.shear_rate);
    pf->append(f, sh, sc.record_nonaffine ? &e.nonaffine() : nullptr, row);
    add_row(obs, row);
    ++frames;
    last_frame_step = s.step;
  };
  const auto blow_up = [&](const BlowUp& b) {
    const std::string status = "the run blew up at step " + std::to_string(s.step) + ": " + b.what;
    pf->mark(status + "; the frames before it are good");
    pf->close();
    temp_guard.keep = true;
    remove_file(ckpt);  // resuming would only repeat it
    throw DataError(status + " (strain " + fmt(s.offset / s.cell.L[2], 6) + ")" + "; " +
                        std::to_string(frames) + " good frame(s) kept in " + part + "; try a smaller run.dt",
                    where);
  };

  Progress progress("generate");
  const int64_t every = sc.snapshot_every;
  const double total_strain = sc.prep_strain + sc.prod_strain;
  const auto t_loop = clock::now();
  int64_t steps_run = 0;
  for (const Segment& seg : plan.segments) {
    const int64_t end = seg.begin + seg.steps;
    if (s.step >= end) continue;  // before the checkpoint
    if (s.step == seg.begin) {
      e.begin_segment(seg.steps);  // LAMMPS `run`: setup wraps, rebuilds and evaluates forces
      if (seg.record && s.step % every == 0 && s.step != last_frame_step) {
        // A frame at a run's setup (LAMMPS dumps there too): the setup's contact sums,
        // evaluated on copies so that the engine's state is untouched.
        System copy = s;
        PairList pairs = e.pairs();
        ContactTally t;
        compute_forces(e.model(), copy, pairs, false, &t);
        if (auto b = check_health(e, s, t, sc, facts.mean_diameter, r_max)) blow_up(*b);
        write_frame(t);
      }
    }
    // else: resuming inside this segment, whose setup already ran (a second one would
    // change the trajectory).
    while (s.step < end) {
      const int64_t next = s.step + 1;
      const bool frame = seg.record && next % every == 0;
      const bool check = frame || next % kCheckEvery == 0;
      ContactTally t;
      if (check || opt.after_step) {
        e.step(check ? &t : nullptr, true);
        ++steps_run;
      } else {
        // Unobserved steps, through the next progress report or checkpoint and up to the
        // next observed step, in one go (Engine::advance; each leaves its last half kick
        // to the next one).
        const auto after = [&](int64_t m) { return (s.step / m + 1) * m; };  // the next multiple of m
        int64_t last = std::min({end, after(kCheckEvery) - 1, after(64)});
        if (seg.record) last = std::min(last, after(every) - 1);
        if (sc.checkpoint_every > 0) last = std::min(last, after(sc.checkpoint_every));
        steps_run += last - s.step;
        e.advance(last - s.step);
      }
      if (opt.after_step) opt.after_step(s);
      if (check)
        if (auto b = check_health(e, s, t, sc, facts.mean_diameter, r_max)) blow_up(*b);
      if (frame) write_frame(t);
      if ((s.step & 63) == 0 && progress.enabled()) {
        const double el = std::chrono::duration<double>(clock::now() - t_loop).count();
        char buf[160];
        std::snprintf(buf, sizeof buf, "strain %.4g of %.4g (%s), %.3g atom-steps/s",
                      static_cast<double>(s.step) * sc.shear_rate * sc.dt, total_strain,
                      s.step <= plan.prep_steps ? "preparation" : "production",
                      el > 0 ? static_cast<double>(s.n) * static_cast<double>(steps_run) / el : 0.0);
        progress.update(static_cast<double>(s.step) / static_cast<double>(plan.total()), buf);
      }
      const bool stop = opt.stop && *opt.stop;
      if (to_file && s.step < plan.total() &&
          (stop || (sc.checkpoint_every > 0 && s.step % sc.checkpoint_every == 0)))
        checkpoint();
      if (stop) {
        progress.finish();
        pf->close();
        rep.stopped_by_signal = static_cast<int>(*opt.stop);
        rep.last_step = s.step;
        rep.frames = frames;
        rep.rebuilds = e.rebuilds();
        rep.stepping_seconds = std::chrono::duration<double>(clock::now() - t_loop).count();
        rep.wall_seconds = std::chrono::duration<double>(clock::now() - t_start).count();
        rep.atom_steps_per_second =
            rep.stepping_seconds > 0
                ? static_cast<double>(s.n) * static_cast<double>(steps_run) / rep.stepping_seconds
                : 0.0;
        return rep;  // the .part stays (temporary one of a stdout run: removed by the guard)
      }
    }
  }
  e.settle();
  progress.finish();
  rep.stepping_seconds = std::chrono::duration<double>(clock::now() - t_loop).count();
  pf->close();
  pf.reset();
  stage = Stage::output;
  write_final(part, opt, sc, facts, plan, obs, e.rebuilds());
  stage = Stage::none;
  remove_file(part);
  temp_guard.keep = true;
  remove_file(ckpt);
  rep.last_step = s.step;
  rep.frames = frames;
  rep.rebuilds = e.rebuilds();
  rep.wall_seconds = std::chrono::duration<double>(clock::now() - t_start).count();
  rep.atom_steps_per_second =
      rep.stepping_seconds > 0
          ? static_cast<double>(s.n) * static_cast<double>(steps_run) / rep.stepping_seconds
          : 0.0;
  return rep;
}

}  // namespace

RunReport run_scene(const Scene& sc, const RunOptions& opt) {
  h5::silence_library_errors();  // the .part and checkpoints are written before any document
  Stage stage = Stage::none;
  try {
    return run_stages(sc, opt, stage);
  } catch (const DataError& e) {
    throw write_failure(e, stage, opt.output);
  }
}

}  // namespace grantraj::gen
