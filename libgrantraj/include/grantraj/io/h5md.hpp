// H5MD 1.1 trajectories with grantraj's documented extensions (docs/file-format.md):
// /particles/all/{position,image,velocity,force,angular_velocity} as time-dependent
// elements [T][N][3], box/edges [T][3][3] (rows = edge vectors), box/origin [T][3],
// lees_edwards/{offset,strain,shear_rate,flips}, and fixed id/species/diameter/mass.
#pragma once
#include <array>
#include <map>
#include <optional>
#include <string>

#include "grantraj/hdf5/h5.hpp"
#include "grantraj/trajectory.hpp"

namespace grantraj::io {

//! Chunk shape of the [T][N][3] datasets: `frames` x `particles` x 3.
struct Chunking {
  hsize_t frames = 0;     //!< 0: choose by the rule in default_chunking
  hsize_t particles = 0;  //!< 0: choose by the rule in default_chunking
};
//! The measured default (bench/h5md_layout): see docs/file-format.md.
Chunking default_chunking(size_t n_particles);

//! Appends frames of one per-particle element /particles/all/<name>/value [T][N][3],
//! chunked by `chunking`, with a chunk cache that holds one row of chunks.
class ElementWriter {
 public:
  ElementWriter(hid_t file, std::string name, hid_t type, size_t n, const std::string& unit, Chunking chunking);
  void append(const void* data);  //!< n*3 values of the element's type
  //! Hard-links /particles/all/position/{step,time} into this element.
  void link_time(hid_t file) const;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  hid_t type_;
  size_t n_;
  hsize_t frames_ = 0;
  h5::Handle value_;
};

//! Appends rows to an extendible dataset loc/name of shape [T] + row, chunked 512 rows at a
//! time (per-frame scalars and small arrays written as they come).
class SeriesWriter {
 public:
  SeriesWriter(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t> row,
               const std::string& unit);
  void append(const void* row);  //!< one row of the dataset's type
  hsize_t rows() const { return rows_; }
  hid_t id() const { return d_.get(); }

 private:
  h5::Handle d_;
  hid_t type_;
  std::vector<hsize_t> row_;
  hsize_t rows_ = 0;
};

//! One frame's entry of the shear history (for incremental writing).
struct ShearSample {
  double offset = 0;  //!< cumulative tilt, unwrapped across flips (length)
  double strain = 0;  //!< offset / L_gradient
  double rate = 0;    //!< shear rate at this frame (1/time)
  int64_t flips = 0;  //!< box flips so far
};

class TrajectoryWriter {
 public:
  TrajectoryWriter(hid_t file, const ParticleProperties& props, Fields fields,
                   UnitSystem units = {}, Chunking chunking = {});
  //! Writes the frame's per-particle arrays now; per-frame scalars are held until finish().
  void append(const Frame& frame);
  //! Replaces the times of the appended frames (when they are known only at the end).
  void set_times(std::vector<double> times);
  //! Writes step, time, box and the shear history (one entry per appended frame).
  void finish(const ShearHistory& shear);
  //! Which directions are periodic (box@boundary "periodic" or "none"); default all.
  void set_boundary(const std::array<bool, 3>& periodic) { periodic_ = periodic; }
  size_t frames() const { return incremental_ ? frames_ : steps_.size(); }

  //! Crash-safe mode (the generator's in-progress file): creates step, time, box and the
  //! shear history (axes and nominal rate from `shear`) as extendible datasets now, and
  //! every append(frame, sample) then writes the frame's entries too, so that after
  //! flush() the file is a complete trajectory of the frames so far, even if the process
  //! is killed before finish(). Call before the first append; finish() then only flushes.
  void write_incrementally(const ShearHistory& shear);
  void append(const Frame& frame, const ShearSample& sample);  //!< incremental mode only
  //! H5Fflush: everything appended so far (and anything else written to the file) is on
  //! disk; in incremental mode the attribute /particles/all@grantraj_complete_frames then
  //! counts these frames (a second flush), so that a reader after a kill takes only whole frames.
  void flush();

 private:
  void write_elements(const Frame& frame);
  //! The box and lees_edwards groups, their attributes and time links, shared by both
  //! modes; write_value(group, k) writes element k's `value` (order in h5md.cpp).
  template <class WriteValue>
  void write_time_elements(const ShearHistory& shear, WriteValue write_value);
  std::string time_element_unit(size_t k) const;
  hid_t file_;
  size_t n_;
  Fields fields_;
  UnitSystem units_;
  Chunking chunk_;
  std::vector<ElementWriter> elements_;  // position, image, then the optional ones
  std::vector<int64_t> steps_;
  std::vector<double> times_;
  std::vector<double> edges_;
  std::vector<double> origins_;
  std::array<bool, 3> periodic_{true, true, true};
  bool incremental_ = false;
  size_t frames_ = 0;                 // incremental mode
  std::vector<SeriesWriter> series_;  // step, time, edges, origin, offset, strain, rate, flips
};

class TrajectoryReader {
 public:
  //! Opens /particles/all of `file`; `where` names the document in messages.
  //! A crash-safe file (the generator's .part) is read up to the frames its attribute
  //! grantraj_complete_frames counts; anything after them was cut off by a crash.
  TrajectoryReader(hid_t file, std::string where);
  size_t frames() const { return frames_; }
  size_t particles() const { return n_; }
  bool has(const std::string& field) const;  //!< "velocity", "force", ...
  const std::vector<int64_t>& step() const { return step_; }
  const std::vector<double>& time() const { return time_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const ParticleProperties& properties() const { return props_; }
  const ShearHistory& shear() const { return shear_; }
  //! box@boundary: which directions are periodic ("none": walls); all when absent.
  const std::array<bool, 3>& periodic() const { return periodic_; }
  std::string unit(const std::string& field) const;
  //! Frame k of a [T][N][3] field into out[N*3].
  void read_frame(const std::string& field, size_t k, double* out) const;
  void read_frame(const std::string& field, size_t k, int32_t* out) const;
  //! Particles [p0, p1) over all frames into out[T][p1-p0][3].
  void read_particles(const std::string& field, size_t p0, size_t p1, double* out) const;
  void read_particles(const std::string& field, size_t p0, size_t p1, int32_t* out) const;
  //! Particles [p0, p1) of `count` frames first, first + every, ... into out[count][p1-p0][3].
  void read_particles(const std::string& field, size_t first, size_t count, size_t every, size_t p0, size_t p1,
                      double* out) const;
  //! Particles per chunk of a field (N if it is not chunked): blocks of whole chunks read fastest.
  size_t particle_chunk(const std::string& field) const;
  //! Reads frame k whole (position, image and whatever else exists).
  Frame frame(size_t k) const;

 private:
  hid_t open_value(const std::string& field) const;
  //! A per-frame dataset's length fits: equal to the frames, or (a crash-safe file, whose
  //! count says how many are whole) at least as long.
  bool rows_match(size_t rows) const { return counted_ ? rows >= frames_ : rows == frames_; }
  mutable std::map<std::string, h5::Handle> open_;  //!< datasets kept open between reads
  hid_t file_;
  std::string where_;
  size_t frames_ = 0, n_ = 0;
  bool counted_ = false;  //!< /particles/all has grantraj_complete_frames
  std::vector<int64_t> step_;
  std::vector<double> time_;
  std::vector<Box> boxes_;
  ParticleProperties props_;
  ShearHistory shear_;
  std::array<bool, 3> periodic_{true, true, true};
};

//! The unit names a trajectory document carries: position's (length), position/time's
//! (time), mass's (mass), each the reduced granular one where it is absent.
UnitSystem units_of(hid_t file);

//! Writes the /h5md header group (version 1.1, author, creator).
void write_h5md_header(hid_t file);
//! True if the file looks like an H5MD trajectory with /particles/all/position.
bool is_trajectory(hid_t file);

}  // namespace grantraj::io
