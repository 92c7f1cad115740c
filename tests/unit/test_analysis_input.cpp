// io::AnalysisInput: frame selection, the shear-rate rule, where dv comes from, masses,
// mean diameters and the non-finite check, on small trajectories written here.
#include "grantraj/io/analysis_input.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "grantraj/error.hpp"
#include "grantraj/shear_flow.hpp"

using namespace grantraj;
namespace fs = std::filesystem;

namespace {

constexpr size_t kN = 5, kT = 6;

struct Temp {
  fs::path dir = fs::temp_directory_path() / ("grantraj-test-analysis-" + std::to_string(::getpid()));
  Temp() { fs::create_directories(dir); }
  ~Temp() { fs::remove_all(dir); }
};

Frame frame(size_t k) {
  Frame f;
  f.step = static_cast<int64_t>(10 * k);
  f.time = static_cast<double>(k);
  f.box = Box::from_lammps(0, 4, 0, 4, 0, 4, 0, 0, 0);
  for (size_t i = 0; i < 3 * kN; ++i) {
    f.position.push_back(0.3 * static_cast<double>(i % 13) + 0.01 * static_cast<double>(k));
    f.image.push_back(0);
    f.velocity.push_back(0.1 * static_cast<double>((i * 7 + k) % 5) - 0.2);
  }
  return f;
}

//! A trajectory of kT frames; `edit` may change the shear history and properties first.
std::string write(const fs::path& path, const std::function<void(ShearHistory&, ParticleProperties&)>& edit = {}) {
  ParticleProperties p;
  for (size_t i = 0; i < kN; ++i) {
    p.id.push_back(static_cast<int64_t>(i + 1));
    p.species.push_back(1);
    p.diameter.push_back(0.9 + 0.05 * static_cast<double>(i));
    p.mass.push_back(1.0 + static_cast<double>(i));
  }
  ShearHistory sh;
  sh.nominal_rate = 0.5;
  for (size_t k = 0; k < kT; ++k) {
    sh.offset.push_back(0.4 * static_cast<double>(k));
    sh.strain.push_back(0.1 * static_cast<double>(k));
    sh.rate.push_back(0.25 + 0.01 * static_cast<double>(k));
    sh.flips.push_back(0);
  }
  if (edit) edit(sh, p);
  auto out = io::OutputDocument::create(path.string());
  Fields fields;
  fields.velocity = true;
  io::TrajectoryWriter w(out.file(), p, fields);
  for (size_t k = 0; k < kT; ++k) w.append(frame(k));
  w.finish(sh);
  out.commit();
  return path.string();
}

}  // namespace

TEST(ParseFrames, BoundsClippedAndMalformedRefused) {
  EXPECT_EQ(io::parse_frames(":", 10), (std::pair<size_t, size_t>{0, 10}));
  EXPECT_EQ(io::parse_frames("3:", 10), (std::pair<size_t, size_t>{3, 10}));
  EXPECT_EQ(io::parse_frames(":40", 10), (std::pair<size_t, size_t>{0, 10}));
  EXPECT_EQ(io::parse_frames("2:5", 10), (std::pair<size_t, size_t>{2, 5}));
  for (const char* bad : {"3", "3-7", "a:b", "1:2:3", "-1:4", " 1:4"}) {
    try {
      io::parse_frames(bad, 10);
      ADD_FAILURE() << bad;
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();  // names no flag
    }
  }
}

TEST(AnalysisInput, SelectsRangeEveryAndStrain) {
  Temp t;
  io::AnalysisInput in(write(t.dir / "a.h5"));
  EXPECT_EQ(in.select({"1:", 2, 0}).index, (std::vector<size_t>{1, 3, 5}));
  const io::SelectedFrames s = in.select({":9", 1, 0.25});
  EXPECT_EQ(s.index, (std::vector<size_t>{3, 4, 5}));  // |strain| = 0.1 k >= 0.25
  EXPECT_EQ(s.range(), "0:6");
  try {
    in.select({"7:", 1, 0});
    ADD_FAILURE();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no frames left"), std::string::npos);
    EXPECT_EQ(e.where(), in.name());
  }
  EXPECT_THROW(in.select({"x", 1, 0}), UsageError);
}

TEST(AnalysisInput, ShearRateFallsBackToNominalThenZero) {
  Temp t;
  io::AnalysisInput a(write(t.dir / "a.h5", [](ShearHistory& sh, ParticleProperties&) {
    sh.rate[2] = std::nan("");
    sh.rate[3] = INFINITY;
  }));
  EXPECT_EQ(a.shear_rate(1), 0.25 + 0.01 * 1.0);
  EXPECT_EQ(a.shear_rate(2), 0.5);
  EXPECT_EQ(a.shear_rate(3), 0.5);
  io::AnalysisInput b(write(t.dir / "b.h5", [](ShearHistory& sh, ParticleProperties&) {
    sh.rate[2] = std::nan("");
    sh.nominal_rate = std::nan("");
  }));
  EXPECT_EQ(b.shear_rate(2), 0.0);
}

TEST(AnalysisInput, ComputedFluctuationIsShearFlows) {
  Temp t;
  io::AnalysisInput in(write(t.dir / "a.h5"));
  in.open_fluctuation();
  EXPECT_FALSE(in.fluctuation_stored());
  EXPECT_EQ(in.velocity_unit(), "d/tau");
  EXPECT_EQ(in.length_unit(), "d");
  in.load_grains(4);
  const std::vector<double> want = fluctuation_velocity(frame(4), 0.25 + 0.01 * 4.0).velocity;
  EXPECT_EQ(std::vector<double>(in.fluctuation(), in.fluctuation() + 3 * kN), want);
  EXPECT_EQ(std::vector<double>(in.position(), in.position() + 3 * kN), frame(4).position);
}

TEST(AnalysisInput, MassesAndDiameters) {
  Temp t;
  io::AnalysisInput in(write(t.dir / "a.h5"));
  EXPECT_EQ(in.masses(), (std::vector<double>{1, 2, 3, 4, 5}));
  double sum = 0;
  for (size_t i = 0; i < kN; ++i) sum += 0.9 + 0.05 * static_cast<double>(i);
  EXPECT_EQ(in.mean_diameter(), sum / kN);
  EXPECT_EQ(io::mean_diameter({}), 1.0);
  EXPECT_EQ(io::mean_diameter_termwise({}), 0.0);
  io::AnalysisInput bad(write(t.dir / "b.h5", [](ShearHistory&, ParticleProperties& p) { p.mass[1] = 0; }));
  EXPECT_THROW(bad.masses(), DataError);
}

TEST(AnalysisInput, NonFiniteGrainIsRefusedWithItsFrame) {
  Temp t;
  const std::string path = write(t.dir / "a.h5");
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::Handle d = h5::open_dataset(f, "/particles/all/velocity/value");
    const double nan = std::nan("");
    h5::write_slab(d.get(), {2, 3, 1}, {1, 1, 1}, &nan);
  }
  io::AnalysisInput in(path);
  in.open_fluctuation();
  in.load_grains(1);
  try {
    in.load_grains(2);
    ADD_FAILURE();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity is not finite"), std::string::npos) << e.what();
    EXPECT_NE(e.where().find("frame 2"), std::string::npos) << e.where();
  }
}

TEST(AnalysisInput, StoredFluctuationMustMatchTheTrajectory) {
  Temp t;
  const std::string path = write(t.dir / "a.h5");
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::Handle g = h5::create_group(f, "/particles/all/fluctuation_velocity");
    h5::write_dataset(g, "value", std::vector<double>(3 * kN * 2, 0.0), {2, kN, 3}, "d/tau");
  }
  io::AnalysisInput in(path);
  EXPECT_THROW(in.open_fluctuation(), DataError);
}

// The measured mean field: a per-slab offset on top of random fluctuations is removed
// exactly (slab means of the result vanish), in a tilted cell with grains outside [zlo, zhi)
// that belong to their images' slabs; with one slab it is the global mean.
TEST(ShearFlow, SlabMeansRemoveAMeasuredProfile) {
  Frame f;
  f.box = Box::from_lammps(0, 6, 0, 6, -1, 7, 0, 3, 0);  // zlo -1, Lz 8, tilt xz 3
  const size_t n = 400, slabs = 4;
  std::vector<double> dv(3 * n), offset_free(3 * n);
  uint64_t state = 12345;
  auto uni = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  std::vector<size_t> slab_of(n);
  for (size_t i = 0; i < n; ++i) {
    const double s = uni();
    const int image = static_cast<int>(i % 3) - 1;  // some grains one cell up or down
    f.position.insert(f.position.end(), {6 * uni(), 6 * uni(), -1 + 8 * (s + image)});
    slab_of[i] = static_cast<size_t>(s * slabs);
    for (int d = 0; d < 3; ++d) {
      offset_free[3 * i + d] = uni() - 0.5;
      dv[3 * i + d] = offset_free[3 * i + d] + 0.3 * static_cast<double>(slab_of[i]) * (d + 1);
    }
  }
  std::vector<double> a = dv, b = offset_free;
  remove_slab_means(f, slabs, a);
  remove_slab_means(f, slabs, b);
  for (size_t i = 0; i < 3 * n; ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << "the offsets go, whatever they are";
  std::vector<double> mean(3 * slabs, 0.0), count(slabs, 0.0);
  for (size_t i = 0; i < n; ++i) {
    count[slab_of[i]] += 1;
    for (int d = 0; d < 3; ++d) mean[3 * slab_of[i] + d] += a[3 * i + d];
  }
  for (size_t k = 0; k < 3 * slabs; ++k) EXPECT_NEAR(mean[k] / count[k / 3], 0.0, 1e-14);
  std::vector<double> one = dv;
  remove_slab_means(f, 1, one);
  double m0 = 0;
  for (size_t i = 0; i < n; ++i) m0 += dv[3 * i] / n;
  EXPECT_NEAR(one[0], dv[0] - m0, 1e-12);
  EXPECT_THROW(remove_slab_means(f, 0, one), std::invalid_argument);
}
