#include "part_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "grantraj/io/document.hpp"

namespace grantraj::gen::run {
namespace fs = std::filesystem;

ParticleProperties properties(const System& s) {
  ParticleProperties p;
  for (size_t i = 0; i < s.n; ++i) {
    p.id.push_back(static_cast<int64_t>(i + 1));
    p.species.push_back(1);
    p.diameter.push_back(2 * s.radius[i]);
    p.mass.push_back(s.mass[i]);
  }
  return p;
}

Fields fields_of(const Scene& sc) {
  Fields f;
  f.velocity = sc.record_velocity;
  f.force = sc.record_force;
  f.angular_velocity = sc.record_angular_velocity;
  return f;
}

PartFile::PartFile(const std::string& path, const Scene& sc, const RunFacts& facts, const Plan& plan,
                   const ParticleProperties& props, const Observables& obs)
    : path_(path) {
  h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  if (id < 0) throw h5::write_error("cannot create the in-progress trajectory", path);
  file_ = h5::Handle(id);
  guarded([&] { start(sc, facts, plan, props, obs); });
}

void PartFile::append(const Frame& f, const io::ShearSample& sh, const std::vector<double>* nonaffine,
                      const Row& row) {
  guarded([&] {
    traj_->append(f, sh);
    if (nonaffine_) nonaffine_->append(nonaffine->data());
    step_->append(&row.step);
    size_t at = 0;
    for (size_t k = 0; k < cols_.size(); ++k) {
      cols_[k].append(row.values.data() + at);
      at += widths_[k];
    }
    flush();
  });
}

void PartFile::mark(const std::string& status) {
  guarded([&] {
    h5::Handle g = h5::open_group(file_, kObservablesGroup);
    h5::write_attr(g, "incomplete", status);
    flush();
  });
}

void PartFile::close() {
  cols_.clear();
  step_.reset();
  nonaffine_.reset();
  if (traj_) guarded([&] { flush(); });
  traj_.reset();
  file_.reset();
}

void PartFile::start(const Scene& sc, const RunFacts& facts, const Plan& plan,
                     const ParticleProperties& props, const Observables& obs) {
  traj_ = std::make_unique<io::TrajectoryWriter>(file_, props, fields_of(sc), kUnits);
  ShearHistory meta;
  meta.nominal_rate = sc.shear_rate;
  traj_->write_incrementally(meta);
  if (sc.record_nonaffine) {
    nonaffine_ = std::make_unique<io::ElementWriter>(file_, kNonaffine, H5T_NATIVE_DOUBLE, props.size(),
                                                     kUnits.length, io::Chunking{});
    nonaffine_->link_time(file_);
  }
  write_parameters(file_, sc, facts, plan);
  h5::Handle g = h5::require_group(file_, kObservablesGroup);
  h5::write_attr(g, "incomplete", std::string("a run in progress (or interrupted): see docs/scenes.md"));
  step_ = std::make_unique<io::SeriesWriter>(g, "step", H5T_NATIVE_INT64, std::vector<hsize_t>{}, "");
  for (const ObservableColumn* c : obs.columns()) {
    cols_.emplace_back(g, c->name, H5T_NATIVE_DOUBLE, row_dims(*c), c->unit);
    widths_.push_back(c->width);
  }
  flush();
}

//! The file grows to its allocated end first: HDF5's flush writes the superblock (with
//! that end) before it extends the file, so an extension refused there (EFBIG) would
//! leave a file that no reader opens ("truncated file"); refused here, the file keeps
//! the last flush's frames.
void PartFile::flush() {
  haddr_t end = 0;
  void* fd = nullptr;
  struct stat st {};
  if (H5Fget_eoa(file_, &end) >= 0 && H5Fget_vfd_handle(file_, H5P_DEFAULT, &fd) >= 0 &&
      ::fstat(*static_cast<int*>(fd), &st) == 0 && static_cast<haddr_t>(st.st_size) < end &&
      ::ftruncate(*static_cast<int*>(fd), static_cast<off_t>(end)) != 0)
    throw SystemWriteError("cannot extend the in-progress trajectory", std::strerror(errno), path_);
  traj_->flush();
}

std::unique_ptr<PartFile> resume_part_file(const std::string& source, const std::string& part, size_t frames,
                                           const Scene& sc, const RunFacts& facts, const Plan& plan,
                                           const ParticleProperties& props, const Observables& obs) {
  const std::string fresh = part + ".resume";
  struct Discard {  // the rebuilt file, until it is renamed into place
    std::string path;
    ~Discard() { remove_file(path); }
  } discard{fresh};
  auto old = io::InputDocument::open(source);
  io::TrajectoryReader r(old.file(), source);
  if (r.frames() < frames)
    throw DataError("holds " + std::to_string(r.frames()) + " frames, fewer than the state's " +
                        std::to_string(frames) + ": it does not belong to the state",
                    source);
  for (size_t k = 0; k < frames; ++k)
    if (r.step()[k] != obs.steps()[k])
      throw DataError("frame " + std::to_string(k) + " is of step " + std::to_string(r.step()[k]) +
                          ", the state's of step " + std::to_string(obs.steps()[k]) +
                          ": it does not belong to the state",
                      source);
  auto pf = std::make_unique<PartFile>(fresh, sc, facts, plan, props, obs);
  size_t k = 0;
  copy_frames(r, frames, sc.record_nonaffine,
              [&](const Frame& f, const io::ShearSample& sh, const std::vector<double>* u) {
                pf->append(f, sh, u, obs.row(k++));
              });
  if (std::rename(fresh.c_str(), part.c_str()) != 0)
    throw DataError(std::string("cannot rename into place: ") + std::strerror(errno), part);
  discard.path.clear();
  return pf;
}

std::string temp_part_path() {
  return (fs::temp_directory_path() / ("grantraj-generate-" + std::to_string(::getpid()) + ".h5.part"))
      .string();
}

void remove_file(const std::string& p) {
  if (!p.empty()) ::unlink(p.c_str());
}

}  // namespace grantraj::gen::run
