// bench_read_positions: the floor under `grantraj msd-tensor`, which is reading its
// input, and where msd-tensor's time goes.
//
// Default mode: reads a whole [T][N][3] element (by default
// /particles/all/nonaffine_displacement) through io::TrajectoryReader::read_particles, in
// msd::compute's particle blocks (msd::block_particles: two fit --memory, in whole
// chunks where one fits) into one block buffer.
// --alloc picks the buffer:
//   vector  std::vector<double>(P*T*3), zeroed before the clock starts (default);
//   uninit  new double[] without zeroing: the page faults move into the read;
//   huge    2 MiB-aligned and madvise(MADV_HUGEPAGE), not zeroed (msd::compute's kind):
//           2 MiB faults.
// --passes K reads everything K times into the same buffer and reports the last pass
// (K = 2: the cost once the buffer's pages exist). The sum of the squared values is
// printed, so the read cannot be optimised away and can be checked against h5py.
//
// --msd: instead runs msd::compute itself (FFT, or --direct; msd-tensor's defaults: 8
// blocks, --memory, --threads, blocks of whole chunks) with a read callback that times
// itself. msd::compute reads the next particle block while it analyses one, so "read"
// (all reads) overlaps "compute" (the wall time after the first read).
//
// --carry OUT: then also times what msd-tensor does after computing:
// io::OutputDocument::create + io::copy_contents (the carry-forward copy of every
// top-level group of the input, tools/tool.cpp derive_output), then commit()
// (H5Fclose and rename) separately.
//
// Prints one JSON line with the times in seconds (wall, this process).
#include <omp.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "grantraj/byte_size.hpp"
#include "grantraj/io/carry.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/msd.hpp"

namespace {

namespace io = grantraj::io;
namespace msd = grantraj::msd;

double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double cpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

size_t parse_bytes(const std::string& s) {
  try {
    return grantraj::parse_byte_size(s);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--memory", e.what());
  }
}

// The block buffer, allocated as --alloc says.
class Buffer {
 public:
  Buffer(const std::string& how, size_t n) {
    if (how == "vector") {
      vec_.resize(n);
      p_ = vec_.data();
    } else if (how == "uninit") {
      raw_.reset(new double[n]);  // default-initialised: no zeroing
      p_ = raw_.get();
    } else if (how == "huge") {
      constexpr size_t kHuge = size_t{2} << 20;
      bytes_ = (n * sizeof(double) + kHuge - 1) / kHuge * kHuge;
      huge_ = std::aligned_alloc(kHuge, bytes_);
      if (!huge_) throw std::bad_alloc();
      madvise(huge_, bytes_, MADV_HUGEPAGE);
      p_ = static_cast<double*>(huge_);
    } else {
      throw CLI::ValidationError("--alloc", "vector, uninit or huge, not '" + how + "'");
    }
  }
  ~Buffer() { std::free(huge_); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  double* data() const { return p_; }

 private:
  std::vector<double> vec_;
  std::unique_ptr<double[]> raw_;
  void* huge_ = nullptr;
  size_t bytes_ = 0;
  double* p_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"read a [T][N][3] element in particle blocks as msd-tensor does; or time msd-tensor's phases"};
  std::string path, field = "nonaffine_displacement", memory = "512M", carry, alloc = "vector";
  bool run_msd = false, direct = false;
  int threads = 0, passes = 1;
  app.add_option("FILE", path, "H5MD document (the output of grantraj unshear)")->required();
  app.add_option("--field", field, "element under /particles/all")->capture_default_str();
  app.add_option("--memory", memory, "budget for the particle blocks, as msd-tensor --memory")->capture_default_str();
  app.add_option("--alloc", alloc, "block buffer: vector (zeroed first), uninit, huge")->capture_default_str();
  app.add_option("--passes", passes, "read everything this many times into the same buffer; the last is reported")
      ->check(CLI::PositiveNumber);
  app.add_flag("--msd", run_msd, "time msd::compute's phases instead (alloc, read, compute)");
  app.add_flag("--direct", direct, "with --msd: the O(T^2) sums");
  app.add_option("--threads", threads, "with --msd: worker threads (0 = OpenMP default)");
  app.add_option("--carry", carry, "also time the carry-forward copy of the document into this path");
  CLI11_PARSE(app, argc, argv);

  try {
    const double w0 = wall();
    auto in = io::InputDocument::open(path);
    io::TrajectoryReader tr(in.file(), in.name());
    const size_t t = tr.frames(), n = tr.particles();
    const double w1 = wall();
    msd::Options opt;
    opt.direct = direct;
    opt.memory_bytes = parse_bytes(memory);
    opt.threads = threads;
    opt.particle_grain = tr.particle_chunk(field);
    const size_t block = msd::block_particles(opt, t, std::max<size_t>(n, 1));
    double sum = 0, t_alloc = 0, t_read = 0, t_read_cpu = 0, t_compute = 0;
    size_t blocks = 0;
    std::string extra;
    if (run_msd) {
      double first = -1, first_end = -1;
      const double c0 = wall();
      const msd::Result r = msd::compute(
          t, n,
          [&](size_t p0, size_t p1, double* o) {
            const double a = wall();
            if (first < 0) first = a;
            tr.read_particles(field, p0, p1, o);
            t_read += wall() - a;
            if (first_end < 0) first_end = wall();
            ++blocks;
          },
          opt);
      const double c1 = wall();
      t_alloc = first - c0;
      t_compute = c1 - first_end;
      for (size_t m = 0; m < t; ++m) sum += r.full[m * 6] + r.full[m * 6 + 1] + r.full[m * 6 + 2];
      extra = ", \"threads\": " + std::to_string(threads > 0 ? threads : omp_get_max_threads());
    } else {
      const double a0 = wall();
      Buffer buf(alloc, block * t * 3);
      t_alloc = wall() - a0;
      for (int pass = 0; pass < passes; ++pass) {
        const double r0 = wall(), rc0 = cpu();
        sum = 0;
        blocks = 0;
        for (size_t p0 = 0; p0 < n; p0 += block) {
          const size_t p1 = std::min(n, p0 + block);
          tr.read_particles(field, p0, p1, buf.data());
          const size_t count = (p1 - p0) * t * 3;
          const double* b = buf.data();
          for (size_t j = 0; j < count; ++j) sum += b[j] * b[j];
          ++blocks;
        }
        t_read = wall() - r0;
        t_read_cpu = cpu() - rc0;
      }
      extra = ", \"alloc_kind\": \"" + alloc + "\", \"passes\": " + std::to_string(passes);
    }
    std::string carry_s = "null", commit_s = "null";
    if (!carry.empty()) {
      const double k0 = wall();
      auto out = io::OutputDocument::create(carry);
      io::copy_contents(in.file(), out.file(), {"analysis/msd", "analysis/diffusion"});
      const double k1 = wall();
      out.commit();
      carry_s = std::to_string(k1 - k0);
      commit_s = std::to_string(wall() - k1);
    }
    std::printf(
        "{\"mode\": \"%s\", \"open\": %.6f, \"alloc\": %.6f, \"read\": %.6f, \"read_cpu\": %.6f, \"compute\": %.6f, "
        "\"carry\": %s, \"commit\": %s, \"bytes\": %zu, \"frames\": %zu, \"particles\": %zu, \"block\": %zu, "
        "\"blocks\": %zu, \"sum\": %.17g%s}\n",
        run_msd ? (direct ? "msd-direct" : "msd-fft") : "read", w1 - w0, t_alloc, t_read, t_read_cpu, t_compute,
        carry_s.c_str(), commit_s.c_str(), t * n * 3 * sizeof(double), t, n, block, blocks, sum, extra.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_read_positions: %s\n", e.what());
    return 1;
  }
  return 0;
}
