// The importer on synthetic dumps with known answers: flips, image-flag overflow,
// faces, ordering, tiny systems, the remap-v defect and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "grantraj/error.hpp"
#include "synthetic_dump.hpp"

using namespace grantraj;
using synth::Atom;

namespace {

// A box sheared along x with gradient z as LAMMPS `fix deform xz erate R flip yes`
// leaves it: tilt = R*Lz*t folded into (-Lx/2, Lx/2] by flips.
Box sheared_box(double rate, double t, double L = 10.0) {
  double tilt = rate * L * t;
  tilt -= L * std::floor(tilt / L + 0.5);
  if (tilt <= -L / 2) tilt += L;
  return Box::from_lammps(-L / 2, L / 2, -4, 4, -L / 2, L / 2, 0, tilt, 0);
}

struct Walker {
  Eigen::Vector3d u;  // unwrapped position at the current time
};

// Frames of atoms advected by the mean flow plus a random walk; x, image from the
// current (flipped) box so that x + image . edges = the unwrapped position.
std::vector<synth::Frame> sheared_frames(size_t n_atoms, size_t n_frames, double rate, double frame_dt, unsigned seed,
                                         std::vector<std::vector<Eigen::Vector3d>>* unwrapped = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 0.05);
  std::uniform_real_distribution<double> u(-5, 5);
  std::vector<Walker> w(n_atoms);
  for (auto& a : w) a.u = {u(rng), u(rng) * 0.8, u(rng)};
  std::vector<synth::Frame> frames;
  for (size_t k = 0; k < n_frames; ++k) {
    const double t = frame_dt * static_cast<double>(k);
    synth::Frame f;
    f.step = static_cast<int64_t>(k) * 10;
    f.box = sheared_box(rate, t);
    if (unwrapped) unwrapped->emplace_back();
    for (size_t i = 0; i < n_atoms; ++i) {
      if (k > 0) {
        w[i].u.x() += rate * (w[i].u.z() - f.box.origin.z()) * frame_dt + g(rng);
        w[i].u.y() += g(rng);
        w[i].u.z() += g(rng);
      }
      Eigen::Vector3d x = w[i].u;
      const auto im = f.box.wrap(x);
      Atom a;
      a.id = static_cast<int64_t>(i + 1);
      a.x = {x.x(), x.y(), x.z()};
      a.image = im;
      a.v = {rate * (x.z() - f.box.origin.z()), 0, 0};
      f.atoms.push_back(a);
      if (unwrapped) unwrapped->back().push_back(w[i].u);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

// Max |unwrap(imported) - expected| over all frames and atoms.
double max_unwrap_error(hid_t file, const std::vector<std::vector<Eigen::Vector3d>>& expected) {
  io::TrajectoryReader r(file, "mem");
  double err = 0;
  for (size_t k = 0; k < r.frames(); ++k) {
    const Frame f = r.frame(k);
    for (size_t i = 0; i < r.particles(); ++i) {
      const Eigen::Vector3d x(f.position[3 * i], f.position[3 * i + 1], f.position[3 * i + 2]);
      const Eigen::Vector3d xu = f.box.unwrap(x, {f.image[3 * i], f.image[3 * i + 1], f.image[3 * i + 2]});
      err = std::max(err, (xu - expected[k][i]).cwiseAbs().maxCoeff());
    }
  }
  return err;
}

const std::vector<std::string> kImageColumns = {"id", "type", "x", "y", "z", "ix", "iy", "iz", "vx", "vy", "vz"};

ImportOptions with_dt(double dt) {
  ImportOptions o;
  o.dt = dt;
  return o;
}

}  // namespace

TEST(Import, FlipsKeepUnwrappedPositionsContinuous) {
  std::vector<std::vector<Eigen::Vector3d>> expect;
  const double rate = 0.01, frame_dt = 12.5;  // strain 0.125 per frame, 8 frames per flip
  const auto frames = sheared_frames(20, 60, rate, frame_dt, 1, &expect);
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), with_dt(frame_dt / 10));
  EXPECT_LT(max_unwrap_error(imp.file, expect), 1e-12);
  const auto& sh = imp.report.shear;
  EXPECT_EQ(sh.flips.back(), static_cast<int64_t>(std::floor(rate * 10 * 59 * frame_dt / 10 + 0.5)));
  EXPECT_NEAR(sh.strain.back(), rate * 59 * frame_dt, 1e-12);
  EXPECT_NEAR(sh.nominal_rate, rate, 1e-12);
  for (double r : sh.rate) EXPECT_NEAR(r, rate, 1e-10);
}

TEST(Import, TenThousandFlipsRebuildTheCumulativeTilt) {
  // Three frames per flip through 10^4 flips; the cumulative tilt must follow R*Lz*t.
  const double rate = 1e-3, frame_dt = 1000.0 / 3.0;
  const size_t n_frames = 30001;
  std::vector<std::vector<Eigen::Vector3d>> expect;
  const auto frames = sheared_frames(2, n_frames, rate, frame_dt, 2, &expect);
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), with_dt(frame_dt / 10));
  const auto& sh = imp.report.shear;
  const double t_end = frame_dt * static_cast<double>(n_frames - 1);
  EXPECT_EQ(sh.flips.back(), 10000);
  EXPECT_NEAR(sh.offset.back() / (rate * 10 * t_end), 1.0, 1e-12);
  double worst = 0;
  for (size_t k = 0; k < n_frames; ++k)
    worst = std::max(worst, std::abs(sh.offset[k] - rate * 10 * frame_dt * static_cast<double>(k)));
  EXPECT_LT(worst, 1e-9);
  // Unwrapped x reaches ~5e4 d: still exact to round-off of the wrapped value.
  EXPECT_LT(max_unwrap_error(imp.file, expect), 1e-8);
}

TEST(Import, KnownShearRateCountsSeveralFlipsBetweenFrames) {
  // 2.7 flips between frames: only the imposed rate can tell how many happened.
  const double rate = 1e-3, frame_dt = 2700;
  std::vector<std::vector<Eigen::Vector3d>> expect;
  const auto frames = sheared_frames(3, 12, rate, frame_dt, 3, &expect);
  ImportOptions opt = with_dt(frame_dt / 10);
  opt.shear_rate = rate;
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), opt);
  EXPECT_NEAR(imp.report.shear.strain.back(), rate * frame_dt * 11, 1e-9);
  EXPECT_EQ(imp.report.shear.flips.back(), static_cast<int64_t>(std::floor(rate * frame_dt * 11 + 0.5)));
}

TEST(Import, ShearRateAloneGivesTheTimeStep) {
  const auto frames = sheared_frames(3, 10, 2e-3, 50.0, 4);
  ImportOptions opt;
  opt.shear_rate = 2e-3;
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), opt);
  EXPECT_NEAR(imp.report.dt, 5.0, 1e-9);  // 50 time units per 10 steps
  io::TrajectoryReader r(imp.file, "mem");
  EXPECT_NEAR(r.time().back(), 450.0, 1e-7);
}

TEST(Import, NoTimeInformationAsksForATimeStepOrRate) {
  const auto frames = sheared_frames(2, 3, 1e-3, 10.0, 5);
  try {
    synth::import_text(synth::write_dump(frames, kImageColumns));
    ADD_FAILURE() << "a dump without times was imported";
  } catch (const ImportError& e) {
    EXPECT_EQ(e.remedy(), ImportError::Remedy::time_information);
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();  // no option named
  }
}

// Unit names: reduced granular without a style; a LAMMPS style's own names from
// ITEM: UNITS or ImportOptions::units; the two contradicting each other is refused.
TEST(Import, UnitStyleNamesEveryDataset) {
  const std::string text = synth::write_dump(sheared_frames(3, 4, 1e-3, 10.0, 6), kImageColumns);
  auto names = [](const synth::Imported& imp) {
    const UnitSystem u = io::units_of(imp.file);
    io::TrajectoryReader r(imp.file, "mem");
    return u.length + " " + u.time + " " + u.mass + " " + r.unit("velocity");
  };
  EXPECT_EQ(names(synth::import_text(text, with_dt(1))), "d tau m d/tau");
  ImportOptions si = with_dt(1);
  si.units = "si";
  const auto imp = synth::import_text(text, si);
  EXPECT_EQ(names(imp), "m s kg m/s");
  EXPECT_EQ(imp.report.units, "si");
  EXPECT_EQ(names(synth::import_text("ITEM: UNITS\nreal\n" + text, with_dt(1))), "Angstrom fs g/mol Angstrom/fs");
  EXPECT_EQ(names(synth::import_text("ITEM: UNITS\nlj\n" + text, with_dt(1))), "d tau m d/tau");
  EXPECT_EQ(names(synth::import_text("ITEM: UNITS\nsi\n" + text, si)), "m s kg m/s");  // agreeing: fine
  try {
    synth::import_text("ITEM: UNITS\nlj\n" + text, si);
    ADD_FAILURE() << "--units si was taken for a dump that says lj";
  } catch (const ImportError& e) {
    EXPECT_EQ(e.remedy(), ImportError::Remedy::unit_style);
    EXPECT_NE(std::string(e.what()).find("'lj'"), std::string::npos) << e.what();
    EXPECT_NE(e.where().find("synthetic.dump:"), std::string::npos) << e.where();
  }
}

TEST(Import, ImageFlagsWrappedAt512AreRepaired) {
  // An atom crossing the x boundary 3000 times; LAMMPS stores ix in 10 bits.
  std::vector<synth::Frame> frames;
  const double L = 10, speed = 5;  // half a box per frame
  std::vector<int> true_ix;
  for (int k = 0; k < 6000; ++k) {
    synth::Frame f;
    f.step = k;
    f.box = Box::from_lammps(0, L, 0, L, 0, L);
    Eigen::Vector3d x(0.3 + speed * k, 5, 5);
    const auto im = f.box.wrap(x);
    true_ix.push_back(im[0]);
    Atom a;
    a.x = {x.x(), x.y(), x.z()};
    a.image = {((im[0] + 512) & 1023) - 512, 0, 0};
    f.atoms.push_back(a);
    frames.push_back(f);
  }
  const auto imp = synth::import_text(synth::write_dump(frames, {"id", "x", "y", "z", "ix", "iy", "iz"}), with_dt(1));
  io::TrajectoryReader r(imp.file, "mem");
  std::vector<int32_t> ix(r.frames() * 3);
  r.read_particles("image", 0, 1, ix.data());
  for (size_t k = 0; k < r.frames(); ++k) ASSERT_EQ(ix[3 * k], true_ix[k]) << "frame " << k;
  EXPECT_EQ(true_ix.back(), 2999);
  EXPECT_GE(imp.report.image_overflow_repairs, 2u);
}

TEST(Import, AtomsExactlyOnFaces) {
  synth::Frame f;
  f.box = Box::from_lammps(-5, 5, -5, 5, -5, 5, 0, 2.0, 0);
  Atom a;  // wrapped form exactly at the upper x face and lower z face: kept as dumped
  a.id = 1;
  a.x = {5.0, 0, -5.0};
  a.image = {1, 0, -2};
  Atom b;  // unwrapped form exactly at zhi: wraps to zlo with iz = 1, as LAMMPS remap does
  b.id = 2;
  b.x = {0, 0, 5.0};
  f.atoms = {a, b};
  const auto wrapped = synth::import_text(synth::write_dump({f}, {"id", "x", "y", "z", "ix", "iy", "iz"}));
  io::TrajectoryReader r(wrapped.file, "mem");
  const Frame g = r.frame(0);
  EXPECT_DOUBLE_EQ(g.position[0], 5.0);
  EXPECT_EQ(g.image[2], -2);
  const auto unwrapped = synth::import_text(synth::write_dump({f}, {"id", "xu", "yu", "zu"}));
  io::TrajectoryReader ru(unwrapped.file, "mem");
  const Frame h = ru.frame(0);
  EXPECT_DOUBLE_EQ(h.position[5], -5.0);
  EXPECT_EQ(h.image[5], 1);
  EXPECT_DOUBLE_EQ(h.position[3], -2.0);  // x shifted by -xz with the wrap through z
  const Eigen::Vector3d xu = h.box.unwrap({h.position[3], h.position[4], h.position[5]}, {h.image[3], h.image[4], h.image[5]});
  EXPECT_NEAR((xu - Eigen::Vector3d(0, 0, 5)).norm(), 0, 1e-15);
}

TEST(Import, UnsortedAtomsAreSortedById) {
  std::vector<std::vector<Eigen::Vector3d>> expect;
  auto frames = sheared_frames(9, 4, 1e-2, 10.0, 6, &expect);
  std::mt19937 rng(7);
  for (auto& f : frames) {
    for (auto& a : f.atoms) a.id = 100 - 7 * a.id;  // sparse, descending ids
    std::shuffle(f.atoms.begin(), f.atoms.end(), rng);
  }
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), with_dt(1));
  io::TrajectoryReader r(imp.file, "mem");
  const auto& ids = r.properties().id;
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  EXPECT_EQ(ids.front(), 100 - 7 * 9);
  // Row i holds original atom (100 - id)/7 at every frame.
  std::vector<std::vector<Eigen::Vector3d>> by_row(expect.size());
  for (size_t k = 0; k < expect.size(); ++k)
    for (int64_t id : ids) by_row[k].push_back(expect[k][static_cast<size_t>((100 - id) / 7 - 1)]);
  EXPECT_LT(max_unwrap_error(imp.file, by_row), 1e-12);
}

TEST(Import, OneParticleAndTwoFrames) {
  std::vector<std::vector<Eigen::Vector3d>> expect;
  const auto frames = sheared_frames(1, 2, 1e-2, 10.0, 8, &expect);
  const auto imp = synth::import_text(synth::write_dump(frames, kImageColumns), with_dt(1));
  EXPECT_EQ(imp.report.frames, 2u);
  EXPECT_EQ(imp.report.atoms, 1u);
  EXPECT_NEAR(imp.report.shear.nominal_rate, 1e-2, 1e-12);
  EXPECT_LT(max_unwrap_error(imp.file, expect), 1e-12);
}

TEST(Import, ScaledAndGeneralBoxFormsAgreeWithCartesian) {
  std::vector<std::vector<Eigen::Vector3d>> expect;
  const auto frames = sheared_frames(6, 5, 1e-2, 30.0, 9, &expect);
  const auto scaled = synth::import_text(synth::write_dump(frames, {"id", "xs", "ys", "zs", "ix", "iy", "iz"}), with_dt(1));
  EXPECT_LT(max_unwrap_error(scaled.file, expect), 1e-12);
  const auto general = synth::import_text(synth::write_dump(frames, kImageColumns, true), with_dt(1));
  EXPECT_LT(max_unwrap_error(general.file, expect), 1e-12);
  EXPECT_NEAR(general.report.shear.strain.back(), scaled.report.shear.strain.back(), 1e-12);
  const auto xu = synth::import_text(synth::write_dump(frames, {"id", "xu", "yu", "zu"}), with_dt(1));
  // Positions derived from xu: the dumped xu themselves (written above from the walkers).
  std::vector<std::vector<Eigen::Vector3d>> from_xu = expect;
  for (size_t k = 0; k < frames.size(); ++k)
    for (size_t i = 0; i < frames[k].atoms.size(); ++i) {
      const auto& a = frames[k].atoms[i];
      from_xu[k][i] = Eigen::Vector3d(a.x[0], a.x[1], a.x[2]);
    }
  EXPECT_LT(max_unwrap_error(xu.file, from_xu), 1e-12);
}

TEST(Import, DetectsAndRepairsTheRemapVDefectAtFlips) {
  // Frames at t = 0, 40, 80 with rate 0.01 and Lz = 10: the box flips between 40 and 80.
  const double rate = 0.01, L = 10;
  std::vector<synth::Frame> frames;
  for (int k = 0; k < 3; ++k) {
    synth::Frame f;
    f.step = 40 * k;
    f.box = sheared_box(rate, 40.0 * k);
    for (int id = 1; id <= 3; ++id) {
      Atom a;
      a.id = id;
      const bool crossed = k == 2 && id <= 2;  // atoms 1 and 2 leave through the top at the flip
      const double z = crossed ? -L / 2 + 0.01 : L / 2 - 0.01 - 0.001 * k;
      a.x = {0.5 * id, 0, z};
      a.image = {0, 0, crossed ? 1 : 0};
      double vx = rate * (L - 0.01);  // stream velocity near the top
      if (crossed && id == 2) vx -= rate * L;  // atom 2 got the remap-v shift; atom 1 did not
      if (id == 3) vx = rate * (z + L / 2);
      a.v = {vx, 0, 0};
      f.atoms.push_back(a);
    }
    frames.push_back(f);
  }
  const std::string text = synth::write_dump(frames, kImageColumns);
  ASSERT_EQ(frames[2].box.xz() < 0, true) << "the deck must flip between frames 1 and 2";
  const auto found = synth::import_text(text, with_dt(1));
  ASSERT_EQ(found.report.flip_defects.size(), 1u);
  const auto& d = found.report.flip_defects[0];
  EXPECT_EQ(d.id, 1);
  EXPECT_EQ(d.frame, 2u);
  EXPECT_NEAR(d.expected, rate * L, 1e-12);
  EXPECT_NEAR(d.jump, rate * L, 1e-3);

  ImportOptions opt = with_dt(1);
  opt.repair_flip_velocities = true;
  const auto repaired = synth::import_text(text, opt);
  io::TrajectoryReader r(repaired.file, "mem");
  const Frame f2 = r.frame(2);
  EXPECT_NEAR(f2.velocity[0], rate * (L - 0.01) - rate * L, 1e-12);  // now like atom 2
  EXPECT_NEAR(f2.velocity[3], f2.velocity[0], 1e-12);
}

TEST(Import, AFlipInTheFirstIntervalWithAnInferredRateRepairsOnlyWhatIsWrong) {
  // Frames at t = 30 and 70 (strain 0.3 and 0.7, rate 0.01, Lz = 10): the box flips in
  // the first interval, and with --dt alone the rate is known only from frame 1 on.
  // Atoms 1 and 2 leave through the top (diz = +1, expected shift rate*Lz = 0.1) with
  // delta v_x = +0.06, more than half the shift: measured from 0 instead of from frame
  // 0's delta v_x, atom 1's correct wrap looked like a missed shift.
  const double rate = 0.01, L = 10, dv = 0.06;
  std::vector<synth::Frame> frames;
  for (int k = 0; k < 2; ++k) {
    synth::Frame f;
    f.step = 30 + 40 * k;
    f.box = sheared_box(rate, 30.0 + 40.0 * k);
    for (int id = 1; id <= 3; ++id) {
      Atom a;
      a.id = id;
      const bool crossed = k == 1 && id <= 2;
      const double z = crossed ? -L / 2 + 0.01 : L / 2 - 0.01;
      a.x = {0.5 * id, 0, z};
      a.image = {0, 0, crossed ? 1 : 0};
      double vx = rate * (L - 0.01) + dv;  // stream velocity near the top plus dv
      if (crossed && id == 1) vx -= rate * L;  // atom 1 got the remap-v shift; atom 2 did not
      if (id == 3) vx = rate * (z + L / 2);
      a.v = {vx, 0, 0};
      f.atoms.push_back(a);
    }
    frames.push_back(f);
  }
  ASSERT_GT(frames[0].box.xz(), 0.0);
  ASSERT_LT(frames[1].box.xz(), 0.0) << "the deck must flip between frames 0 and 1";
  const std::string text = synth::write_dump(frames, kImageColumns);
  const auto found = synth::import_text(text, with_dt(1));
  ASSERT_EQ(found.report.flip_defects.size(), 1u);
  EXPECT_EQ(found.report.flip_defects[0].id, 2);
  EXPECT_EQ(found.report.flip_defects[0].frame, 1u);
  EXPECT_NEAR(found.report.flip_defects[0].jump, rate * L, 3 * rate * 0.01);  // less its z travel

  ImportOptions opt = with_dt(1);
  opt.repair_flip_velocities = true;
  const auto repaired = synth::import_text(text, opt);
  io::TrajectoryReader r(repaired.file, "mem");
  const Frame f1 = r.frame(1);
  EXPECT_EQ(f1.velocity[0], frames[1].atoms[0].v[0]);  // right as dumped: untouched, bit for bit
  EXPECT_NEAR(f1.velocity[3], frames[1].atoms[1].v[0] - rate * L, 1e-12);  // now like atom 1
  EXPECT_EQ(f1.velocity[6], frames[1].atoms[2].v[0]);
}

TEST(Import, SelectsFramesByIndexStepAndStrideAndAtomsByType) {
  std::vector<std::vector<Eigen::Vector3d>> expect;
  auto frames = sheared_frames(6, 8, 1e-2, 10.0, 21, &expect);  // steps 0, 10, ..., 70
  for (auto& f : frames)
    for (auto& a : f.atoms) a.type = a.id % 2 == 0 ? 2 : 1;
  const std::string text = synth::write_dump(frames, kImageColumns);
  auto steps_of = [](const synth::Imported& imp) { return io::TrajectoryReader(imp.file, "mem").step(); };
  ImportOptions opt = with_dt(1);
  opt.select.first = 2;
  opt.select.last = 7;
  opt.select.every = 2;
  const auto strided = synth::import_text(text, opt);
  EXPECT_EQ(steps_of(strided), (std::vector<int64_t>{20, 40, 60}));
  const std::vector<std::vector<Eigen::Vector3d>> expect_strided = {expect[2], expect[4], expect[6]};
  EXPECT_LT(max_unwrap_error(strided.file, expect_strided), 1e-12);

  opt = with_dt(1);
  opt.select.step_lo = 30;
  opt.select.step_hi = 50;
  EXPECT_EQ(steps_of(synth::import_text(text, opt)), (std::vector<int64_t>{30, 40, 50}));

  opt = with_dt(1);
  opt.select.types = {2};
  const auto typed = synth::import_text(text, opt);
  io::TrajectoryReader r(typed.file, "mem");
  EXPECT_EQ(r.properties().id, (std::vector<int64_t>{2, 4, 6}));
  std::vector<std::vector<Eigen::Vector3d>> expect_typed;
  for (const auto& frame : expect) expect_typed.push_back({frame[1], frame[3], frame[5]});
  EXPECT_LT(max_unwrap_error(typed.file, expect_typed), 1e-12);

  opt = with_dt(1);
  opt.select.first = 8;
  try {
    synth::import_text(text, opt);
    ADD_FAILURE() << "an empty selection was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame of the dump is in the selection"), std::string::npos) << e.what();
  }
}

TEST(Import, AGrowingAtomCountNamesTheSelectionsThatImportIt) {
  // Frames 0-1 hold the 3 type-1 grains; from frame 2 on, 3 poured type-2 grains join.
  auto frames = sheared_frames(6, 5, 1e-2, 10.0, 22);
  for (size_t k = 0; k < frames.size(); ++k) {
    for (auto& a : frames[k].atoms) a.type = a.id > 3 ? 2 : 1;
    if (k < 2) frames[k].atoms.resize(3);
  }
  const std::string text = synth::write_dump(frames, kImageColumns);
  try {
    synth::import_text(text, with_dt(1));
    ADD_FAILURE() << "a growing dump was accepted";
  } catch (const ImportError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("frame 2 (timestep 20) has 6 atoms"), std::string::npos) << m;
    EXPECT_EQ(e.remedy(), ImportError::Remedy::constant_atoms);  // the tool names its options
  }
  ImportOptions after = with_dt(1);
  after.select.first = 2;
  EXPECT_EQ(io::TrajectoryReader(synth::import_text(text, after).file, "mem").particles(), 6u);
  ImportOptions first_type = with_dt(1);
  first_type.select.types = {1};
  const auto typed = synth::import_text(text, first_type);
  EXPECT_EQ(io::TrajectoryReader(typed.file, "mem").frames(), 5u);
  EXPECT_EQ(io::TrajectoryReader(typed.file, "mem").properties().id, (std::vector<int64_t>{1, 2, 3}));
}

TEST(Import, BadInputNamesTheProblem) {
  const auto frames = sheared_frames(3, 3, 1e-2, 10.0, 10);
  auto message = [](const std::string& text, ImportOptions opt) {
    try {
      synth::import_text(text, opt);
    } catch (const DataError& e) {
      return std::string(e.what()) + " @ " + e.where();
    }
    return std::string("no error");
  };
  ImportOptions need_force = with_dt(1);
  need_force.require = {"force"};
  EXPECT_EQ(message(synth::write_dump(frames, kImageColumns), need_force),
            "the dump lacks column(s) fx fy fz needed for force @ synthetic.dump:1");
  auto fewer = frames;
  fewer[2].atoms.pop_back();
  EXPECT_NE(message(synth::write_dump(fewer, kImageColumns), with_dt(1)).find("frame 2 (timestep 20) has 2 atoms, frame 0 (timestep 0) had 3"),
            std::string::npos);
  auto back = frames;
  back[2].step = 5;
  EXPECT_NE(message(synth::write_dump(back, kImageColumns), with_dt(1)).find("timesteps must increase"), std::string::npos);
  auto dup = frames;
  dup[1].atoms[1].id = dup[1].atoms[0].id;
  EXPECT_NE(message(synth::write_dump(dup, kImageColumns), with_dt(1)).find("duplicate atom id 1 in frame 1"), std::string::npos);
  EXPECT_NE(message(synth::write_dump(frames, {"id", "vx", "vy", "vz"}), with_dt(1)).find("no positions"), std::string::npos);
  EXPECT_NE(message(synth::write_dump(frames, {"x", "y", "z"}), with_dt(1)).find("no 'id' column"), std::string::npos);
}
