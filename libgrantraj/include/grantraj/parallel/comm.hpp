// The analyses under `mpirun -np K` (docs/scaling.md): the world of ranks, each rank's
// share of the work, and the reductions. Without MPI (GRANTRAJ_MPI off, or a process not
// started by mpirun) there is one rank and every call is a copy or nothing.
// Reductions are deterministic: contributions are gathered to rank 0 and combined there
// in rank order, then broadcast, so the bits do not depend on MPI's reduction tree.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace grantraj::parallel {

//! [begin, end) of a range of items.
struct Share {
  size_t begin = 0, end = 0;
  size_t size() const { return end - begin; }
};

class Comm {
 public:
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  //! This rank's contiguous share of n items: [ceil(n r / K), ceil(n (r+1) / K)).
  Share share(size_t n) const;
  //! Element-wise sums over the ranks, in rank order, on every rank.
  void sum(std::vector<double>& v) const;
  void sum(std::vector<uint64_t>& v) const;
  void min(std::vector<double>& v) const;
  void max(std::vector<double>& v) const;
  //! Every rank's `mine`, concatenated in rank order, on every rank.
  std::vector<double> all_gather(const std::vector<double>& mine) const;
  //! The same on rank 0 only (empty elsewhere): for folds done once.
  std::vector<double> gather(const std::vector<double>& mine) const;
  //! v holds n = v.size() / stride rows, of which this rank filled its share(n): on
  //! return every rank's rows, on every rank (a per-frame series computed in shares).
  void assemble(std::vector<double>& v, size_t stride = 1) const;
  //! Rank 0's v (resized) on every rank.
  void broadcast(std::vector<double>& v) const;
  //! Ends every rank of the job with `code` (an error on one rank must not leave the
  //! others waiting in a collective). Returns only with one rank.
  void abort(int code) const;

 private:
  friend class Session;
  friend const Comm& world();
  int rank_ = 0, size_ = 1;
};

//! The ranks of this job (one rank until a Session has started MPI).
const Comm& world();

//! Starts MPI for the life of the object when the process was started by mpirun (and the
//! build has MPI); else one rank. One per program, in main.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

 private:
  bool started_ = false;
};

//! Whether this build can run under MPI (GRANTRAJ_MPI).
bool built_with_mpi();

//! How this rank fares counted: per-rank work counters for the tests and docs/scaling.md,
//! printed to stderr at exit as `grantraj rank R/K: NAME=N ...` when GRANTRAJ_RANK_STATS=1.
void count(const char* name, uint64_t n);

}  // namespace grantraj::parallel
