#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/provenance.hpp"

using namespace grantraj;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("grantraj-test-h5md-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

ParticleProperties props(size_t n) {
  ParticleProperties p;
  for (size_t i = 0; i < n; ++i) {
    p.id.push_back(static_cast<int64_t>(10 + i));
    p.species.push_back(1 + static_cast<int32_t>(i % 2));
    p.diameter.push_back(0.9 + 0.01 * static_cast<double>(i));
    p.mass.push_back(std::pow(p.diameter.back(), 3));
  }
  return p;
}

Frame frame(size_t n, size_t k) {
  Frame f;
  f.step = static_cast<int64_t>(100 * k);
  f.time = 2.0 * static_cast<double>(k);
  f.box = Box::from_lammps(0, 10, 0, 10, 0, 10, 0, 0.5 * static_cast<double>(k), 0);
  for (size_t i = 0; i < 3 * n; ++i) {
    f.position.push_back(static_cast<double>(k) + 0.001 * static_cast<double>(i));
    f.image.push_back(static_cast<int32_t>(k) - static_cast<int32_t>(i % 3));
    f.velocity.push_back(-static_cast<double>(i) * 0.5 + static_cast<double>(k));
  }
  return f;
}

void write_traj(hid_t file, size_t n, size_t t, io::Chunking c = {}) {
  Fields fields;
  fields.velocity = true;
  io::TrajectoryWriter w(file, props(n), fields, {}, c);
  ShearHistory sh;
  for (size_t k = 0; k < t; ++k) {
    w.append(frame(n, k));
    sh.offset.push_back(0.5 * static_cast<double>(k));
    sh.strain.push_back(0.05 * static_cast<double>(k));
    sh.rate.push_back(0.025);
    sh.flips.push_back(0);
  }
  sh.nominal_rate = 0.025;
  w.finish(sh);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace

class H5md : public ::testing::TestWithParam<io::Chunking> {};

// Whatever the chunk shape, frames and particle blocks read back exactly as written.
TEST_P(H5md, RoundTripFramesAndParticleBlocks) {
  const fs::path dir = temp_dir();
  const size_t n = 7, t = 5;
  {
    auto out = io::OutputDocument::create((dir / "t.h5").string());
    write_traj(out.file(), n, t, GetParam());
    out.commit();
  }
  auto in = io::InputDocument::open((dir / "t.h5").string());
  io::TrajectoryReader r(in.file(), in.name());
  ASSERT_EQ(r.frames(), t);
  ASSERT_EQ(r.particles(), n);
  EXPECT_TRUE(r.has("velocity"));
  EXPECT_FALSE(r.has("force"));
  EXPECT_EQ(r.properties().id[3], 13);
  EXPECT_DOUBLE_EQ(r.properties().diameter[2], 0.92);
  EXPECT_EQ(r.step()[4], 400);
  EXPECT_DOUBLE_EQ(r.time()[3], 6.0);
  EXPECT_DOUBLE_EQ(r.boxes()[2].xz(), 1.0);
  EXPECT_DOUBLE_EQ(r.shear().strain[4], 0.2);
  EXPECT_EQ(r.unit("position"), "d");
  EXPECT_EQ(r.unit("velocity"), "d/tau");
  for (size_t k = 0; k < t; ++k) {
    const Frame want = frame(n, k);
    const Frame got = r.frame(k);
    EXPECT_EQ(got.position, want.position);
    EXPECT_EQ(got.image, want.image);
    EXPECT_EQ(got.velocity, want.velocity);
  }
  std::vector<double> block(t * 3 * 3);
  r.read_particles("position", 2, 5, block.data());
  for (size_t k = 0; k < t; ++k)
    for (size_t i = 0; i < 3; ++i)
      for (int d = 0; d < 3; ++d)
        EXPECT_DOUBLE_EQ(block[(k * 3 + i) * 3 + d], frame(n, k).position[(2 + i) * 3 + d]);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Chunks, H5md,
                         ::testing::Values(io::Chunking{}, io::Chunking{1, 7}, io::Chunking{2, 3},
                                           io::Chunking{64, 1}));

TEST(H5mdLayout, StepAndTimeAreSharedByHardLinks) {
  const fs::path dir = temp_dir();
  auto out = io::OutputDocument::create((dir / "l.h5").string());
  write_traj(out.file(), 3, 2);
  H5O_info_t a{}, b{}, c{};
  ASSERT_GE(H5Oget_info_by_name2(out.file(), "/particles/all/position/step", &a, H5O_INFO_BASIC, H5P_DEFAULT), 0);
  ASSERT_GE(H5Oget_info_by_name2(out.file(), "/particles/all/velocity/step", &b, H5O_INFO_BASIC, H5P_DEFAULT), 0);
  ASSERT_GE(H5Oget_info_by_name2(out.file(), "/particles/all/box/edges/time", &c, H5O_INFO_BASIC, H5P_DEFAULT), 0);
  EXPECT_EQ(a.addr, b.addr);
  // position, image, velocity, box/edges, box/origin and four lees_edwards elements.
  EXPECT_EQ(a.rc, 9u);
  EXPECT_EQ(h5::read_attr_string(h5::open_group(out.file(), "/h5md/creator"), "name"), "grantraj");
  fs::remove_all(dir);
}

TEST(H5mdLayout, SameContentGivesSameBytes) {
  const fs::path dir = temp_dir();
  for (const char* name : {"a.h5", "b.h5"}) {
    auto out = io::OutputDocument::create((dir / name).string());
    write_traj(out.file(), 4, 3);
    append_provenance(out.file(), {"test", "0", "rev", "grantraj test", "none", {}});
    out.commit();
  }
  EXPECT_EQ(slurp(dir / "a.h5"), slurp(dir / "b.h5"));
  fs::remove_all(dir);
}

// Incremental mode: after each flush the file on disk is a complete trajectory of the
// frames so far (a copy taken while the writer is still open stands for a kill -9).
TEST(H5mdIncremental, FileIsCompleteAfterEveryFlush) {
  const fs::path dir = temp_dir();
  const size_t n = 5, t = 4;
  const fs::path part = dir / "run.h5.part";
  {
    h5::Handle file(H5Fcreate(part.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(file.valid());
    Fields fields;
    fields.velocity = true;
    io::TrajectoryWriter w(file, props(n), fields);
    ShearHistory sh;
    sh.nominal_rate = 0.025;
    w.write_incrementally(sh);
    EXPECT_THROW(w.append(frame(n, 0)), std::logic_error);
    for (size_t k = 0; k < t; ++k) {
      const double kk = static_cast<double>(k);
      w.append(frame(n, k), io::ShearSample{0.5 * kk, 0.05 * kk, 0.025, static_cast<int64_t>(k / 2)});
      w.flush();
      const fs::path copy = dir / ("killed-" + std::to_string(k) + ".h5");
      fs::copy_file(part, copy);
      auto in = io::InputDocument::open(copy.string());
      io::TrajectoryReader r(in.file(), in.name());
      ASSERT_EQ(r.frames(), k + 1);
      EXPECT_EQ(r.step().back(), static_cast<int64_t>(100 * k));
      EXPECT_DOUBLE_EQ(r.boxes().back().xz(), 0.5 * kk);
      EXPECT_DOUBLE_EQ(r.shear().strain.back(), 0.05 * kk);
      EXPECT_EQ(r.shear().flips.back(), static_cast<int64_t>(k / 2));
      EXPECT_EQ(r.frame(k).velocity, frame(n, k).velocity);
      H5O_info_t a{}, b{};
      ASSERT_GE(
          H5Oget_info_by_name2(in.file(), "/particles/all/position/step", &a, H5O_INFO_BASIC, H5P_DEFAULT),
          0);
      ASSERT_GE(H5Oget_info_by_name2(in.file(), "/particles/all/lees_edwards/flips/step", &b, H5O_INFO_BASIC,
                                     H5P_DEFAULT),
                0);
      EXPECT_EQ(a.addr, b.addr);
    }
    w.finish({});
  }
  fs::remove_all(dir);
}

// A kill between flushes: HDF5 may already have written some datasets' new extent (the
// next frame's) but not others'. The frame count written after each flush hides them.
TEST(H5mdIncremental, TornFrameAfterTheLastFlushIsNotRead) {
  const fs::path dir = temp_dir();
  const size_t n = 5, t = 3;
  const fs::path part = dir / "run.h5.part";
  {
    h5::Handle file(H5Fcreate(part.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    io::TrajectoryWriter w(file, props(n), Fields{});
    w.write_incrementally(ShearHistory{});
    for (size_t k = 0; k < t; ++k) {
      w.append(frame(n, k), io::ShearSample{});
      w.flush();
    }
  }
  // Frame t torn: position, its step and the lees_edwards offset extended, the rest not.
  auto extend = [&](const fs::path& path, const char* dataset, hsize_t rows) {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    h5::Handle d = h5::open_dataset(f, dataset);
    std::vector<hsize_t> dims = h5::shape(d);
    dims[0] = rows;
    ASSERT_GE(H5Dset_extent(d, dims.data()), 0);
  };
  for (const char* d : {"/particles/all/position/value", "/particles/all/position/step",
                        "/particles/all/lees_edwards/offset/value"})
    extend(part, d, t + 1);
  {
    auto in = io::InputDocument::open(part.string());
    io::TrajectoryReader r(in.file(), in.name());
    ASSERT_EQ(r.frames(), t);
    EXPECT_EQ(r.step().size(), t);
    EXPECT_EQ(r.shear().offset.size(), t);
    EXPECT_EQ(r.frame(t - 1).position, frame(n, t - 1).position);
    EXPECT_THROW(r.frame(t), DataError);
  }
  // Without the count (a finished file) the same lengths are an error.
  {
    h5::Handle f(H5Fopen(part.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    ASSERT_GE(H5Adelete_by_name(f, "/particles/all", "grantraj_complete_frames", H5P_DEFAULT), 0);
  }
  {
    auto in = io::InputDocument::open(part.string());
    EXPECT_THROW(io::TrajectoryReader(in.file(), in.name()), DataError);
  }
  fs::remove_all(dir);
}

TEST(OutputDocument, DiscardedUnlessCommitted) {
  const fs::path dir = temp_dir();
  {
    auto out = io::OutputDocument::create((dir / "never.h5").string());
    write_traj(out.file(), 2, 1);
  }
  EXPECT_FALSE(fs::exists(dir / "never.h5"));
  EXPECT_TRUE(fs::is_empty(dir)) << "temporary file left behind";
  fs::remove_all(dir);
}

TEST(Provenance, AppendsInOrderAndQuotes) {
  const fs::path dir = temp_dir();
  auto out = io::OutputDocument::create((dir / "p.h5").string());
  const char* argv[] = {"import-lammps", "my dump.gz", "-o", "x.h5"};
  const std::string cmd = quote_command_line(4, argv);
  EXPECT_EQ(cmd, "import-lammps 'my dump.gz' -o x.h5");
  append_provenance(out.file(), {"a", "1", "r1", cmd, "in1", {}});
  append_provenance(out.file(), {"b", "1", "r1", "b", "in2", {}});
  const auto recs = read_provenance(out.file());
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].command_line, cmd);
  EXPECT_EQ(recs[1].tool, "b");
  fs::remove_all(dir);
}

TEST(InputDocument, RejectsNonHdf5) {
  const fs::path dir = temp_dir();
  std::ofstream(dir / "text.h5") << "ITEM: TIMESTEP\n0\n";
  try {
    io::InputDocument::open((dir / "text.h5").string());
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "not an HDF5 file");
    EXPECT_EQ(e.where(), (dir / "text.h5").string());
  }
  fs::remove_all(dir);
}
