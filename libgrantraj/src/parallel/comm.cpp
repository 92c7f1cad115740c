#include "grantraj/parallel/comm.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>

#ifdef GRANTRAJ_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no libmpi_cxx to link
#include <mpi.h>
#endif

namespace grantraj::parallel {
namespace {

Comm& the_world() {
  static Comm c;
  return c;
}

std::mutex& counts_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, uint64_t>& counts() {
  static std::map<std::string, uint64_t> c;
  return c;
}

void print_counts(const Comm& c) {
  const char* on = std::getenv("GRANTRAJ_RANK_STATS");
  if (!on || std::string(on) != "1") return;
  std::string line = "grantraj rank " + std::to_string(c.rank()) + "/" + std::to_string(c.size()) + ":";
  std::lock_guard lock(counts_mutex());
  for (const auto& [k, v] : counts()) line += " " + k + "=" + std::to_string(v);
  std::fprintf(stderr, "%s\n", line.c_str());
}

#ifdef GRANTRAJ_HAVE_MPI
// Gathers every rank's doubles to rank 0, concatenated in rank order.
std::vector<double> gather_to_root(const std::vector<double>& mine, int size, int rank) {
  const int n = static_cast<int>(mine.size());
  if (mine.size() > static_cast<size_t>(INT32_MAX)) throw std::length_error("parallel: a contribution over 2^31 doubles");
  std::vector<int> counts(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<double> all;
  if (rank == 0) {
    size_t total = 0;
    for (int r = 0; r < size; ++r) {
      displs[static_cast<size_t>(r)] = static_cast<int>(total);
      total += static_cast<size_t>(counts[static_cast<size_t>(r)]);
    }
    all.resize(total);
  }
  MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return all;
}

void broadcast_doubles(std::vector<double>& v) {
  uint64_t n = v.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  v.resize(n);
  if (n) MPI_Bcast(v.data(), static_cast<int>(n), MPI_DOUBLE, 0, MPI_COMM_WORLD);
}

// Folds the ranks' equal-length vectors in rank order on rank 0, then broadcasts.
template <class Op>
void fold(std::vector<double>& v, int size, int rank, Op op) {
  const std::vector<double> all = gather_to_root(v, size, rank);
  if (rank == 0)
    for (int r = 1; r < size; ++r)
      for (size_t j = 0; j < v.size(); ++j) v[j] = op(v[j], all[static_cast<size_t>(r) * v.size() + j]);
  broadcast_doubles(v);
}
#endif

}  // namespace

const Comm& world() { return the_world(); }

bool built_with_mpi() {
#ifdef GRANTRAJ_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Share Comm::share(size_t n) const {
  const auto k = static_cast<size_t>(size_), r = static_cast<size_t>(rank_);
  // Rounded up: rank 0 has the first item whenever there is one (some folds start there).
  return {(n * r + k - 1) / k, (n * (r + 1) + k - 1) / k};
}

void Comm::sum(std::vector<double>& v) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) fold(v, size_, rank_, [](double a, double b) { return a + b; });
#else
  (void)v;
#endif
}

void Comm::sum(std::vector<uint64_t>& v) const {
#ifdef GRANTRAJ_HAVE_MPI
  // Integers: the order does not matter, MPI's own reduction is exact.
  if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
#else
  (void)v;
#endif
}

void Comm::min(std::vector<double>& v) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) fold(v, size_, rank_, [](double a, double b) { return b < a ? b : a; });
#else
  (void)v;
#endif
}

void Comm::max(std::vector<double>& v) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) fold(v, size_, rank_, [](double a, double b) { return b > a ? b : a; });
#else
  (void)v;
#endif
}

std::vector<double> Comm::gather(const std::vector<double>& mine) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) return gather_to_root(mine, size_, rank_);
#endif
  return mine;
}

std::vector<double> Comm::all_gather(const std::vector<double>& mine) const {
  std::vector<double> all = gather(mine);
  broadcast(all);
  return all;
}

void Comm::assemble(std::vector<double>& v, size_t stride) const {
  if (size_ == 1) return;
  const Share mine = share(v.size() / stride);
  std::vector<double> all = all_gather({v.begin() + static_cast<std::ptrdiff_t>(mine.begin * stride),
                                        v.begin() + static_cast<std::ptrdiff_t>(mine.end * stride)});
  if (all.size() != v.size()) throw std::logic_error("parallel: assemble got rows of another length");
  v = std::move(all);
}

void Comm::broadcast(std::vector<double>& v) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) broadcast_doubles(v);
#else
  (void)v;
#endif
}

void Comm::abort(int code) const {
#ifdef GRANTRAJ_HAVE_MPI
  if (size_ > 1) {
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
  }
#else
  (void)code;
#endif
}

Session::Session(int& argc, char**& argv) {
#ifdef GRANTRAJ_HAVE_MPI
  // Only under a launcher: a plain `grantraj` run must not start (or need) MPI's runtime.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK")) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    started_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &the_world().rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &the_world().size_);
  }
#else
  (void)argc;
  (void)argv;
  // K copies that do not know of each other would each write the whole output.
  const char* k = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (k && std::atoi(k) > 1) {
    const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
    if (!r || std::atoi(r) == 0)
      std::fprintf(stderr, "grantraj: built without MPI (GRANTRAJ_MPI=OFF): run it without mpirun, or rebuild with libopenmpi-dev\n");
    std::exit(2);
  }
#endif
}

Session::~Session() {
  print_counts(the_world());
#ifdef GRANTRAJ_HAVE_MPI
  if (started_) MPI_Finalize();
#endif
}

void count(const char* name, uint64_t n) {
  std::lock_guard lock(counts_mutex());
  counts()[name] += n;
}

}  // namespace grantraj::parallel
