// The in-progress file OUT.part (run.hpp): a crash-safe H5MD trajectory plus the
// observables, flushed after every frame; and reading its frames back (a resume, the
// finished document).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/generator/plan.hpp"
#include "grantraj/generator/scene.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/trajectory.hpp"
#include "observables.hpp"
#include "parameters.hpp"

namespace grantraj::gen::run {

inline constexpr const char* kObservablesGroup = "/observables/generator";
inline constexpr const char* kNonaffine = "nonaffine_displacement_exact";
inline constexpr const char* kEndState = "end_state";  //!< in /parameters/generator of a finished run
inline const UnitSystem kUnits{};

ParticleProperties properties(const System& s);
Fields fields_of(const Scene& sc);

//! A write the system refused outside HDF5, with its reason.
struct SystemWriteError : DataError {
  SystemWriteError(const std::string& what, const std::string& why, const std::string& where)
      : DataError(what + ": " + why, where), reason(why) {}
  std::string reason;
};

class PartFile {
 public:
  PartFile(const std::string& path, const Scene& sc, const RunFacts& facts, const Plan& plan,
           const ParticleProperties& props, const Observables& obs);
  //! A frame, its shear sample, the exact non-affine displacement (if recorded), its observables.
  void append(const Frame& f, const io::ShearSample& sh, const std::vector<double>* nonaffine,
              const Row& row);
  //! Marks the observables group as incomplete with `status` (a blow-up).
  void mark(const std::string& status);
  void close();
  const std::string& path() const { return path_; }

 private:
  void start(const Scene& sc, const RunFacts& facts, const Plan& plan, const ParticleProperties& props,
             const Observables& obs);
  void flush();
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

//! The in-progress file of a resumed (or extended) run: `part` rebuilt from the frames of
//! `source` (the old `part`, or the finished run extended) that the state counts (frames
//! written after a checkpoint are dropped) and renamed into place while it stays open for
//! appending. Throws if `source` does not belong to the state.
std::unique_ptr<PartFile> resume_part_file(const std::string& source, const std::string& part, size_t frames,
                                           const Scene& sc, const RunFacts& facts, const Plan& plan,
                                           const ParticleProperties& props, const Observables& obs);

//! The in-progress file of a run to stdout, in the temporary directory.
std::string temp_part_path();
void remove_file(const std::string& p);

}  // namespace grantraj::gen::run
