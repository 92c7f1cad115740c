// bench_h5md_layout: how the chunk shape of /particles/all/*/value ([T][N][3]) serves
// the three access patterns of grantraj: frame-wise appends (import, generate), whole
// frames read one by one (show, export, q6, spectrum) and particle blocks read over all
// frames (msd-tensor, per-particle statistics).
//
// For every case TxN and chunk shape FxP it writes a synthetic trajectory (position,
// image, velocity: 60 bytes per particle per frame) with io::TrajectoryWriter through
// io::OutputDocument (so H5Fclose and the rename are timed, as in the tools), then
// reads `position` back: every frame one by one, and particle blocks of 256 and 4096
// over all frames. Each read pattern runs through
//   lib:    io::TrajectoryReader::read_frame / read_particles, as the tools do (they
//           reopen the dataset on every call, so HDF5's default 1 MiB chunk cache
//           starts empty each time), and
//   direct: one open dataset with a zero-byte chunk cache, so HDF5 reads exactly the
//           selected bytes from each chunk (the proposed TrajectoryReader fix),
// and, for frames, `row`: one open dataset whose cache holds a row of chunks.
// Rounds are interleaved over the shapes; the best of --repeat is kept.
//
// The files stay in the OS page cache (23 GiB of RAM here), so "read" is HDF5 + copy
// work, not disk. --evict asks the kernel to drop each file's pages before every read
// pass (fdatasync + posix_fadvise DONTNEED): the closest thing to a cold cache without
// root, though the virtual disk's host may still cache.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"

namespace {

using grantraj::Frame;
using grantraj::ParticleProperties;
using grantraj::ShearHistory;
namespace io = grantraj::io;
namespace h5 = grantraj::h5;

struct Clock {
  double wall0, cpu0;
  static double wall() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  static double cpu() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  Clock() : wall0(wall()), cpu0(cpu()) {}
  std::pair<double, double> lap() const { return {wall() - wall0, cpu() - cpu0}; }
};

// Bytes this process has read with read/pread so far (/proc/self/io), to measure how
// much HDF5 reads per byte delivered (read amplification by whole-chunk loads).
uint64_t rchar() {
  std::FILE* f = std::fopen("/proc/self/io", "r");
  if (!f) return 0;
  char key[64];
  unsigned long long v = 0, r = 0;
  while (std::fscanf(f, "%63s %llu", key, &v) == 2)
    if (std::string(key) == "rchar:") r = v;
  std::fclose(f);
  return r;
}

struct Shape {
  std::string label;   // as given: "16xN", "default", ...
  hsize_t frames = 0;  // resolved for a case
  hsize_t particles = 0;
};

// "FxP" with P = a number or N (all particles); "default" (io::default_chunking(N));
// "rPMAX:KIB", a candidate rule: N split into ceil(N/PMAX) equal slices of P particles
// (no mostly-empty edge chunk), and F = clamp(KIB KiB / (P*24 B), 1, 256); or
// "fF:PMAX", another: F frames and N split into ceil(N/PMAX) equal slices.
Shape resolve(const std::string& spec, size_t n) {
  Shape s;
  s.label = spec;
  if (spec.size() > 1 && spec[0] == 'r' && spec.find(':') != std::string::npos) {
    const size_t pmax = std::stoull(spec.substr(1, spec.find(':') - 1));
    const size_t kib = std::stoull(spec.substr(spec.find(':') + 1));
    const size_t slices = (n + pmax - 1) / pmax;
    s.particles = std::max<size_t>(1, (n + slices - 1) / slices);
    s.frames = std::clamp<size_t>(kib * 1024 / (s.particles * 24), 1, 256);
    return s;
  }
  if (spec.size() > 1 && spec[0] == 'f' && spec.find(':') != std::string::npos) {
    // "fF:PMAX": F frames, N split into ceil(N/PMAX) equal slices.
    const size_t pmax = std::stoull(spec.substr(spec.find(':') + 1));
    const size_t slices = (n + pmax - 1) / pmax;
    s.frames = std::max<size_t>(1, std::stoull(spec.substr(1, spec.find(':') - 1)));
    s.particles = std::max<size_t>(1, (n + slices - 1) / slices);
    return s;
  }
  if (spec == "default") {
    const io::Chunking c = io::default_chunking(n);
    s.frames = c.frames;
    s.particles = c.particles;
    return s;
  }
  const auto x = spec.find('x');
  if (x == std::string::npos) throw std::invalid_argument("chunk shape must be FxP or default: " + spec);
  s.frames = std::stoull(spec.substr(0, x));
  const std::string p = spec.substr(x + 1);
  s.particles = (p == "N" || p == "n") ? n : std::stoull(p);
  if (s.frames == 0 || s.particles == 0) throw std::invalid_argument("zero in chunk shape: " + spec);
  s.particles = std::min<hsize_t>(s.particles, n);  // as TrajectoryWriter clamps
  return s;
}

// Deterministic content: position[k][i][d] = i + 0.25 d + 1e-3 k, so reads can be checked.
double pos_value(size_t k, size_t i, int d) {
  return static_cast<double>(i) + 0.25 * d + 1e-3 * static_cast<double>(k);
}

void fill_frame(Frame& f, size_t k, size_t n) {
  f.step = static_cast<int64_t>(k) * 100;
  f.time = 2.0 * static_cast<double>(k);
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      f.position[3 * i + d] = pos_value(k, i, d);
      f.image[3 * i + d] = static_cast<int32_t>((i + k) % 7) - 3;
      f.velocity[3 * i + d] = 1e-3 * static_cast<double>(d + 1);
    }
}

void evict(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fdatasync(fd);
  ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  ::close(fd);
}

struct Times {
  double wall = INFINITY, cpu = INFINITY;
  uint64_t bytes_read = 0;  // of the best run
  void keep(std::pair<double, double> t, uint64_t bytes = 0) {
    if (t.first < wall) {
      wall = t.first;
      cpu = t.second;
      bytes_read = bytes;
    }
  }
};

enum Pass { kFramesLib, kFramesDirect, kFramesRow, kB256Lib, kB256Direct, kB4096Lib, kB4096Direct, kPasses };
const char* const kPassName[kPasses] = {"frames lib", "frames direct", "frames row", "blk256 lib",
                                        "blk256 direct", "blk4096 lib", "blk4096 direct"};

struct Result {
  Shape shape;
  Times write;
  Times pass[kPasses];
  uintmax_t file_bytes = 0;
};

// The file as the tools create it (io::OutputDocument: 1.8 object formats, so the
// unlimited dimension gets a v1 B-tree chunk index), or with --libver-latest a plain
// H5Fcreate whose objects use the 1.10 formats (extensible-array chunk index).
void write_trajectory(const std::string& path, size_t t_frames, size_t n, const Shape& s, bool latest,
                      Times& t) {
  ParticleProperties props;
  props.id.resize(n);
  for (size_t i = 0; i < n; ++i) props.id[i] = static_cast<int64_t>(i + 1);
  props.species.assign(n, 1);
  props.diameter.assign(n, 1.0);
  props.mass.assign(n, 1.0);
  grantraj::Fields fields;
  fields.velocity = true;
  Frame f;
  f.position.resize(3 * n);
  f.image.resize(3 * n);
  f.velocity.resize(3 * n);
  // Filling the frames is not part of the write: timed separately and subtracted.
  double fill_wall = 0, fill_cpu = 0;
  const Clock clock;
  auto fill_and_write = [&](hid_t file) {
    io::TrajectoryWriter w(file, props, fields, {}, io::Chunking{s.frames, s.particles});
    for (size_t k = 0; k < t_frames; ++k) {
      const Clock fc;
      fill_frame(f, k, n);
      const auto ft = fc.lap();
      fill_wall += ft.first;
      fill_cpu += ft.second;
      w.append(f);
    }
    ShearHistory sh;
    sh.nominal_rate = 0.01;
    w.finish(sh);
  };
  if (!latest) {
    io::OutputDocument out = io::OutputDocument::create(path);
    fill_and_write(out.file());
    out.commit();  // H5Fclose + rename
  } else {
    h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
    H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (file < 0) throw std::runtime_error("cannot create " + path);
    fill_and_write(file);
    H5Fclose(file);
  }
  auto lap = clock.lap();
  lap.first -= fill_wall;
  lap.second -= fill_cpu;
  t.keep(lap);
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("read-back mismatch: " + what);
}

// One read pass over `position`; the opening of the file is timed too (it is small).
void read_pass(const std::string& path, size_t t_frames, size_t n, const Shape& s, Pass pass, Times& t,
               std::vector<double>& buf) {
  const bool frames = pass == kFramesLib || pass == kFramesDirect || pass == kFramesRow;
  const bool lib = pass == kFramesLib || pass == kB256Lib || pass == kB4096Lib;
  const size_t block = (pass == kB256Lib || pass == kB256Direct) ? 256 : 4096;
  const uint64_t r0 = rchar();
  const Clock clock;
  io::InputDocument in = io::InputDocument::open(path);
  io::TrajectoryReader reader(in.file(), path);
  h5::Handle d;
  if (!lib) {
    h5::Handle dapl(H5Pcreate(H5P_DATASET_ACCESS));
    if (pass == kFramesRow) {
      const size_t per_row = (n + s.particles - 1) / s.particles;
      const size_t row_bytes = per_row * s.frames * s.particles * 3 * sizeof(double);
      H5Pset_chunk_cache(dapl, std::max<size_t>(521, 20 * per_row + 1), row_bytes + (1u << 20), 0.75);
    } else {
      H5Pset_chunk_cache(dapl, 1, 0, 1.0);  // no cache: every chunk is read in place
    }
    d = h5::Handle(H5Dopen2(in.file(), "/particles/all/position/value", dapl));
    if (!d.valid()) throw std::runtime_error("cannot open position in " + path);
  }
  double sum = 0, want = 0;
  if (frames) {
    buf.resize(3 * n);
    for (size_t k = 0; k < t_frames; ++k) {
      if (lib) reader.read_frame("position", k, buf.data());
      else h5::read_slab(d.get(), {k, 0, 0}, {1, n, 3}, buf.data());
      sum += buf[3 * (n - 1) + 2];
      want += pos_value(k, n - 1, 2);
    }
  } else {
    buf.resize(t_frames * std::min(block, n) * 3);
    for (size_t p0 = 0; p0 < n; p0 += block) {
      const size_t p1 = std::min(n, p0 + block), b = p1 - p0;
      if (lib) reader.read_particles("position", p0, p1, buf.data());
      else h5::read_slab(d.get(), {0, p0, 0}, {t_frames, b, 3}, buf.data());
      sum += buf[((t_frames - 1) * b + (b - 1)) * 3 + 1];  // last frame, last particle, y
      want += pos_value(t_frames - 1, p1 - 1, 1);
    }
  }
  t.keep(clock.lap(), rchar() - r0);
  check(std::abs(sum - want) <= 1e-9 * std::abs(want), kPassName[pass]);
}

std::string hsize_str(hsize_t v) { return std::to_string(static_cast<unsigned long long>(v)); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_h5md_layout: write/read throughput of H5MD chunk shapes (see bench/README.md)"};
  std::vector<std::string> cases = {"2000x1078", "500x20000"};
  std::vector<std::string> shapes = {"1xN", "16xN", "64x1024", "default", "256x256"};
  std::string dir = "/tmp/grantraj-bench";
  int repeat = 3;
  bool do_evict = false, keep = false, latest = false, write_only = false;
  app.add_option("--case", cases, "trajectories TxN (frames x particles)")->delimiter(',')->capture_default_str();
  app.add_option("--shapes", shapes, "chunk shapes FxP (P may be N), 'default', or a rule rPMAX:KIB / fF:PMAX")->delimiter(',')->capture_default_str();
  app.add_option("--dir", dir, "where the files go (/tmp is disk-backed here, /dev/shm is tmpfs)")->capture_default_str();
  app.add_option("--repeat", repeat, "rounds; the best is reported")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--evict", do_evict, "drop each file from the page cache before every read pass");
  app.add_flag("--keep", keep, "keep the files");
  app.add_flag("--write-only", write_only, "only the write pass (for profiling)");
  app.add_flag("--libver-latest", latest,
               "create the files with the 1.10 object formats (plain H5Fcreate) instead of io::OutputDocument's 1.8");
  CLI11_PARSE(app, argc, argv);

  namespace fs = std::filesystem;
  fs::create_directories(dir);
  double l0[3] = {0, 0, 0};
  if (getloadavg(l0, 3) < 0) l0[0] = l0[1] = l0[2] = NAN;

  std::printf("bench_h5md_layout: dir %s, best of %d (rounds interleaved over shapes), %s page cache, %s formats\n",
              dir.c_str(), repeat, do_evict ? "EVICTED (fadvise DONTNEED) before each read pass" : "hot",
              latest ? "1.10 (--libver-latest)" : "1.8 (io::OutputDocument)");
  std::printf("written: position, image, velocity (60 B/particle/frame); read: position (24 B/particle/frame).\n");
  std::printf("MB = 1e6 bytes of payload; write includes H5Fclose + rename (no fsync).\n");
  std::printf("load average at start: %.2f %.2f %.2f\n", l0[0], l0[1], l0[2]);

  for (const std::string& cs : cases) {
    const auto x = cs.find('x');
    if (x == std::string::npos) {
      std::fprintf(stderr, "bad --case %s (want TxN)\n", cs.c_str());
      return 2;
    }
    const size_t t_frames = std::stoull(cs.substr(0, x)), n = std::stoull(cs.substr(x + 1));
    std::vector<Result> results(shapes.size());
    for (size_t j = 0; j < shapes.size(); ++j) results[j].shape = resolve(shapes[j], n);
    std::vector<double> buf;
    for (int round = 0; round < repeat; ++round) {
      for (Result& res : results) {
        const std::string path = dir + "/layout-" + cs + "-" + hsize_str(res.shape.frames) + "x" +
                                 hsize_str(res.shape.particles) + ".h5";
        write_trajectory(path, t_frames, n, res.shape, latest, res.write);
        res.file_bytes = fs::file_size(path);
        for (int p = 0; p < kPasses && !write_only; ++p) {
          if (do_evict) evict(path);
          read_pass(path, t_frames, n, res.shape, static_cast<Pass>(p), res.pass[p], buf);
        }
        if (!keep && round == repeat - 1) fs::remove(path);
      }
      std::fprintf(stderr, "bench_h5md_layout: case %s round %d/%d done\n", cs.c_str(), round + 1, repeat);
    }

    const double write_mb = 60.0 * static_cast<double>(t_frames) * static_cast<double>(n) / 1e6;
    const double pos_mb = 24.0 * static_cast<double>(t_frames) * static_cast<double>(n) / 1e6;
    std::printf("\ncase T=%zu frames x N=%zu particles: write %.1f MB (3 fields), each read pass %.1f MB (position)\n",
                t_frames, n, write_mb, pos_mb);
    if (write_only) {
      for (const Result& r : results)
        std::printf("%-12s %-10s %6.0f KiB  file %7.1f MB  write %7.0f MB/s  (%.3f s wall, %.3f s cpu)\n",
                    r.shape.label.c_str(), (hsize_str(r.shape.frames) + "x" + hsize_str(r.shape.particles)).c_str(),
                    static_cast<double>(r.shape.frames * r.shape.particles * 3 * 8) / 1024.0,
                    static_cast<double>(r.file_bytes) / 1e6, write_mb / r.write.wall, r.write.wall, r.write.cpu);
      continue;
    }
    std::printf("MB/s (amp = bytes read from the file / bytes delivered)\n");
    std::printf("%-12s %-10s %5s %6s | %6s | %-17s %-17s %7s | %-17s %-17s | %-17s %-17s | %7s %7s\n", "shape",
                "chunk FxP", "KiB", "fileMB", "write", "frames lib", "frames direct", "row", "blk256 lib",
                "blk256 direct", "blk4096 lib", "blk4096 direct", "geo lib", "geo dir");
    std::printf("%s\n", std::string(174, '-').c_str());
    for (const Result& r : results) {
      const double chunk_kib = static_cast<double>(r.shape.frames * r.shape.particles * 3 * 8) / 1024.0;
      auto mbs = [&](Pass p) { return pos_mb / r.pass[p].wall; };
      auto amp = [&](Pass p) { return static_cast<double>(r.pass[p].bytes_read) / (pos_mb * 1e6); };
      auto cell = [&](Pass p) {
        char c[32];
        std::snprintf(c, sizeof c, "%7.0f (%5.1fx)", mbs(p), amp(p));
        return std::string(c);
      };
      const double w = write_mb / r.write.wall;
      // One number per reader for the three patterns: frames, and the two block sizes.
      const double geo_lib = std::cbrt(w * mbs(kFramesLib) * std::sqrt(mbs(kB256Lib) * mbs(kB4096Lib)));
      const double geo_dir = std::cbrt(w * mbs(kFramesDirect) * std::sqrt(mbs(kB256Direct) * mbs(kB4096Direct)));
      std::printf("%-12s %-10s %5.0f %6.1f | %6.0f | %-17s %-17s %7.0f | %-17s %-17s | %-17s %-17s | %7.0f %7.0f\n",
                  r.shape.label.c_str(), (hsize_str(r.shape.frames) + "x" + hsize_str(r.shape.particles)).c_str(),
                  chunk_kib, static_cast<double>(r.file_bytes) / 1e6, w, cell(kFramesLib).c_str(),
                  cell(kFramesDirect).c_str(), mbs(kFramesRow), cell(kB256Lib).c_str(), cell(kB256Direct).c_str(),
                  cell(kB4096Lib).c_str(), cell(kB4096Direct).c_str(), geo_lib, geo_dir);
    }
    std::printf("best wall s / cpu s:  write");
    for (const char* name : kPassName) std::printf("  %13s", name);
    std::printf("\n");
    for (const Result& r : results) {
      std::printf("  %-12s %5.3f/%5.3f", r.shape.label.c_str(), r.write.wall, r.write.cpu);
      for (const Times& t : r.pass) std::printf("  %6.3f/%6.3f", t.wall, t.cpu);
      std::printf("\n");
    }
  }
  double l1[3] = {0, 0, 0};
  if (getloadavg(l1, 3) < 0) l1[0] = l1[1] = l1[2] = NAN;
  std::printf(
      "\nwrite = 3 fields through TrajectoryWriter::append, finish and H5Fclose. frames = every frame of\n"
      "position one by one; blkB = position in blocks of B particles over all frames (read_particles).\n"
      "lib = io::TrajectoryReader as is; direct = one open dataset, no chunk cache (HDF5 reads the selection\n"
      "in place); row = one open dataset whose cache holds one row of chunks.\n"
      "geo = (write * frames * sqrt(blk256 * blk4096))^(1/3), one number for the three patterns.\n");
  std::printf("load average at end: %.2f %.2f %.2f\n", l1[0], l1[1], l1[2]);
  return 0;
}
