// grantraj export-lammps: a trajectory and its per-particle results as a LAMMPS text dump.
#include <cstdio>
#include <optional>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/layout.hpp"
#include "grantraj/io/lammps_dump_writer.hpp"
#include "text_output.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class ExportLammps final : public Tool {
 public:
  std::string name() const override { return "export-lammps"; }
  std::string summary() const override { return "a trajectory with its per-particle results as a LAMMPS text dump"; }
  std::string description() const override {
    return R"(
Writes a LAMMPS `dump custom` text file (OVITO, VMD, MDAnalysis, LAMMPS rerun and
read_dump read it; so does grantraj import-lammps, which gets back the same positions,
images and velocities bit for bit: every number is the shortest decimal that reads
back as the same double). Columns, where the document has them:
  id type x y z ix iy iz          position in the box and image flags
  vx vy vz  fx fy fz  omegax omegay omegaz
  radius mass
  ux uy uz       non-affine displacement (grantraj unshear) [length]
  dvx dvy dvz    velocity fluctuation v - shear_rate (z - zlo) x (grantraj unshear) [length/time]
  q6             Steinhardt q6 per grain (grantraj q6 --per-particle; only its frames)
Each frame starts with ITEM: TIME. The box is written as LAMMPS writes a triclinic
box (bounds of the tilted cell, then xy xz yz).

Examples:
  grantraj export-lammps u.h5 -o u.dump            # then: ovito u.dump
  grantraj export-lammps q.h5 --q6 --every 10 | gzip > q6.dump.gz)";
  }
  bool writes_document() const override { return false; }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "trajectory document (- = stdin)")->capture_default_str();
    app.add_option("-o,--output", output_, "dump file, or - for stdout")->capture_default_str();
    app.add_option("--every", every_, "every K-th frame")->check(CLI::PositiveNumber)->capture_default_str();
    app.add_flag("--q6", q6_, "add per-grain q6 (from q6 --per-particle) and write only the frames it has");
  }
  void run() override;

 private:
  std::string input_ = "-", output_ = "-";
  size_t every_ = 1;
  bool q6_ = false;
};

void ExportLammps::run() {
  auto in = io::InputDocument::open(input_);
  io::TrajectoryReader tr(in.file(), in.name());
  const size_t n = tr.particles(), t = tr.frames();
  const auto& props = tr.properties();
  std::vector<double> radius(n);
  for (size_t i = 0; i < n; ++i) radius[i] = props.diameter[i] / 2;
  // The frames and, with --q6, the row of q6's per-particle dataset for each.
  std::vector<std::pair<size_t, size_t>> frames;
  h5::Handle q6_value;
  if (q6_) {
    const std::string g = io::result_group(in.file(), "q6");
    if (!h5::exists(in.file(), g + "/per_particle/value"))
      throw DataError("no per-particle q6: run `grantraj q6 --per-particle` first", in.name() + ":" + g);
    const auto used = h5::read_dataset<int64_t>(in.file(), g + "/frame");
    for (size_t r = 0; r < used.size(); r += every_) frames.emplace_back(static_cast<size_t>(used[r]), r);
    q6_value = h5::Handle(H5Dopen2(in.file(), (g + "/per_particle/value").c_str(), h5::dataset_access()));
  } else {
    for (size_t k = 0; k < t; k += every_) frames.emplace_back(k, 0);
  }
  std::vector<double> u(3 * n), dv(3 * n), q6(n);
  const bool has_u = tr.has("nonaffine_displacement"), has_dv = tr.has("fluctuation_velocity");
  TextOutput out(output_);
  std::string text;
  for (const auto& [k, row] : frames) {
    const Frame f = tr.frame(k);
    std::vector<io::DumpColumn> cols = {{"id", nullptr, nullptr, props.id.data()},
                                        {"type", nullptr, props.species.data()}};
    const char* axes = "xyz";
    for (size_t d = 0; d < 3; ++d) cols.push_back({std::string(1, axes[d]), f.position.data(), nullptr, nullptr, 3, d});
    for (size_t d = 0; d < 3; ++d) cols.push_back({std::string("i") + axes[d], nullptr, f.image.data(), nullptr, 3, d});
    auto vector = [&](const std::string& prefix, const std::vector<double>& v) {
      if (v.empty()) return;
      for (size_t d = 0; d < 3; ++d) cols.push_back({prefix + axes[d], v.data(), nullptr, nullptr, 3, d});
    };
    vector("v", f.velocity);
    vector("f", f.force);
    vector("omega", f.angular_velocity);
    cols.push_back({"radius", radius.data()});
    cols.push_back({"mass", props.mass.data()});
    if (has_u) {
      tr.read_frame("nonaffine_displacement", k, u.data());
      vector("u", u);
    }
    if (has_dv) {
      tr.read_frame("fluctuation_velocity", k, dv.data());
      vector("dv", dv);
    }
    if (q6_) {
      h5::read_slab(q6_value, {row, 0}, {1, n}, q6.data());
      cols.push_back({"q6", q6.data()});
    }
    text.clear();
    io::append_dump_frame(text, f.step, f.time, f.box, n, cols);
    out.write(text);
  }
  out.commit();
}

}  // namespace

std::unique_ptr<Tool> make_export_lammps() { return std::make_unique<ExportLammps>(); }

}  // namespace grantraj::cli
