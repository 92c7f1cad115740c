// A real LAMMPS run (tests/lammps/flip_crosscheck.in: a sheared triclinic granular box
// through 4 flips, dumped as x y z ix iy iz and as xu yu zu at %.17g). After import,
// the unwrapped positions must equal LAMMPS's own xu in every frame. Tolerance 1e-9:
// both sides are x + i.L sums of %.17g numbers of magnitude <= ~30 d, so they agree to
// ~1e-14; an error in the flip or box inversion logic shows up as ~0.1-10 d.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "grantraj/io/h5md.hpp"
#include "synthetic_dump.hpp"

using namespace grantraj;
namespace fs = std::filesystem;

namespace {

struct LammpsRun {
  fs::path dir;
  LammpsRun() {
    dir = fs::temp_directory_path() / ("grantraj-lammps-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string lmp = GRANTRAJ_LMP;
    if (lmp.empty()) return;
    const std::string cmd = "cd '" + dir.string() + "' && '" + lmp + "' -in '" GRANTRAJ_SOURCE_DIR
                            "/tests/lammps/flip_crosscheck.in' -var outdir . -log none -screen none";
    rc = std::system(cmd.c_str());
  }
  ~LammpsRun() { fs::remove_all(dir); }
  int rc = -1;
};

const LammpsRun& run() {
  static LammpsRun r;
  return r;
}

synth::Imported import_file(const fs::path& p, const ImportOptions& opt) {
  synth::Imported r;
  r.file = synth::memory_file();
  io::DumpReader reader(io::LineReader(io::open_byte_source(p.string(), true), p.string()));
  r.report = import_lammps(reader, r.file, opt);
  return r;
}

ImportOptions opt_dt() {
  ImportOptions o;
  o.dt = 0.02;
  return o;
}

}  // namespace

TEST(LammpsCrossCheck, UnwrappedPositionsEqualLammpsXuAcrossFlips) {
  ASSERT_FALSE(std::string(GRANTRAJ_LMP).empty()) << "lmp not found: install Debian's lammps package";
  ASSERT_EQ(run().rc, 0) << "lmp failed";
  const auto img = import_file(run().dir / "dump.image.txt", opt_dt());
  const auto xu = import_file(run().dir / "dump.xu.txt", opt_dt());
  ASSERT_EQ(img.report.frames, 201u);
  EXPECT_GE(img.report.shear.flips.back(), 3);
  EXPECT_EQ(img.report.shear.flips.back(), xu.report.shear.flips.back());
  EXPECT_NEAR(img.report.shear.strain.back() - img.report.shear.strain.front(), 4.0, 1e-9);
  EXPECT_NEAR(img.report.shear.nominal_rate, 0.02, 1e-9);

  // LAMMPS's xu, straight from the dump text (ids are sorted by dump_modify sort id).
  io::DumpReader raw(io::LineReader(io::open_byte_source((run().dir / "dump.xu.txt").string(), false), "xu"));
  io::TrajectoryReader r(img.file, "image import");
  io::TrajectoryReader ru(xu.file, "xu import");
  io::DumpHeader h;
  std::vector<double> cols;
  double worst = 0, worst_xu_form = 0;
  size_t k = 0;
  while (raw.next_header(h)) {
    raw.read_atoms(h, {0, 2, 3, 4}, {true, false, false, false}, cols);
    const Frame f = r.frame(k);
    const Frame fu = ru.frame(k);
    for (size_t i = 0; i < h.atoms; ++i) {
      ASSERT_EQ(static_cast<int64_t>(cols[4 * i]), r.properties().id[i]);
      const Eigen::Vector3d want(cols[4 * i + 1], cols[4 * i + 2], cols[4 * i + 3]);
      auto unwrapped = [&](const Frame& g) {
        return g.box.unwrap({g.position[3 * i], g.position[3 * i + 1], g.position[3 * i + 2]},
                            {g.image[3 * i], g.image[3 * i + 1], g.image[3 * i + 2]});
      };
      worst = std::max(worst, (unwrapped(f) - want).cwiseAbs().maxCoeff());
      worst_xu_form = std::max(worst_xu_form, (unwrapped(fu) - want).cwiseAbs().maxCoeff());
    }
    ++k;
  }
  EXPECT_EQ(k, 201u);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_xu_form, 1e-9);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", worst);
  RecordProperty("max_abs_error_x_plus_image", buf);
}

TEST(LammpsCrossCheck, RadiusAndMassColumnsBecomeDiameterAndMass) {
  ASSERT_EQ(run().rc, 0) << "lmp failed";
  const auto img = import_file(run().dir / "dump.image.txt", opt_dt());
  io::TrajectoryReader r(img.file, "image import");
  const auto& p = r.properties();
  ASSERT_EQ(p.size(), 240u);
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.diameter[i], 0.9);
    EXPECT_LE(p.diameter[i], 1.1);
    EXPECT_NEAR(p.mass[i], std::pow(p.diameter[i], 3), 1e-12);  // density 6/pi
  }
}
