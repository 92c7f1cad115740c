// What an analysis reads from a trajectory document, decided once for every tool:
// which frames, where the fluctuation velocity dv comes from, each frame's shear rate,
// masses, mean diameter, units, and one frame's particle data at a time.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/trajectory.hpp"

namespace grantraj::io {

//! Where `unshear` stores dv [T][N][3].
inline constexpr const char* kFluctuationVelocity = "/particles/all/fluctuation_velocity/value";

//! "A:B" -> [A, B) clipped to [0, total) (0-based frame indices, B excluded, either
//! bound may be left out); a malformed spec is a UsageError.
std::pair<size_t, size_t> parse_frames(const std::string& spec, size_t total);

//! Which frames an analysis uses: every `every`-th of the range, and where
//! skip_strain > 0 only those with |strain - strain of frame 0| >= skip_strain.
struct FrameSelection {
  std::string range = ":";
  size_t every = 1;
  double skip_strain = 0;
};

//! The frames selected, ascending, and the clipped range they came from.
struct SelectedFrames {
  size_t first = 0, last = 0;
  std::vector<size_t> index;
  std::string range() const { return std::to_string(first) + ":" + std::to_string(last); }
};

//! Mean diameter, sum / n; 1 (the reduced unit) when there are no grains.
double mean_diameter(const std::vector<double>& diameter);
//! vpdf's rule, sum of d_i / n term by term (0 when there are none): its last bits
//! differ from mean_diameter's, kept so that vpdf's numbers stay the same.
double mean_diameter_termwise(const std::vector<double>& diameter);

//! Where `unshear --mean-flow profile` stores the measured bulk slope of U(z).
inline constexpr const char* kMeasuredShearRate = "/analysis/unshear/measured_shear_rate";
//! |measured_shear_rate| of the document, NaN if it has none.
double measured_shear_rate(hid_t file);
//! The axis `--region` acts along: unshear's /analysis/unshear@gradient_axis when the
//! document has one, else the one non-periodic direction of box@boundary (walls), else z.
int region_axis(hid_t file, const std::array<bool, 3>& periodic);
//! "region_x", "region_y" or "region_z": where a tool records the bulk it used.
inline std::string region_name(int axis) { return std::string("region_") + "xyz"[axis]; }

class AnalysisInput {
 public:
  //! Opens `path` ("-" = stdin) and its trajectory (DataError if it has none).
  explicit AnalysisInput(const std::string& path);
  AnalysisInput(const AnalysisInput&) = delete;
  AnalysisInput& operator=(const AnalysisInput&) = delete;

  const InputDocument& document() const { return doc_; }
  const TrajectoryReader& reader() const { return tr_; }
  const std::string& name() const { return doc_.name(); }
  size_t particles() const { return tr_.particles(); }
  bool has_strain_history() const { return tr_.shear().strain.size() == tr_.frames(); }
  //! DataError naming the file when a direction is not periodic (walls: box@boundary
  //! "none"); `why` says what needs the periodic cell.
  void require_periodic(const std::string& why) const;

  //! The frames of `sel`: UsageError for a malformed range, DataError naming the file
  //! when none is left or a strain threshold meets a trajectory without strains.
  SelectedFrames select(const FrameSelection& sel) const;
  //! Frame k's shear rate: its own if finite, else the nominal one if finite, else 0.
  double shear_rate(size_t k) const;

  //! Chooses dv's source, once, before load_fluctuation/load_grains: the stored element
  //! (checked to be [T][N][3]), else computed per frame from velocity and position
  //! (DataError without velocities; a warning without a shear history).
  void open_fluctuation();
  bool fluctuation_stored() const { return stored_; }
  //! dv's unit (after open_fluctuation): the stored element's, else velocity's, else d/tau.
  const std::string& velocity_unit() const { return velocity_unit_; }
  std::string length_unit() const;  //!< position's, else d
  std::string time_unit() const;    //!< position/time's, else tau
  UnitSystem units() const { return units_of(doc_.file()); }  //!< all three (io::units_of)

  //! Masses, 1 where not recorded; DataError if one is not positive and finite.
  std::vector<double> masses() const;
  double mean_diameter() const { return io::mean_diameter(tr_.properties().diameter); }

  //! Frame k into position() (memory of one frame; each load replaces the last).
  void load_positions(size_t k);
  //! Frame k's dv into fluctuation(); computing it reads position() too.
  void load_fluctuation(size_t k);
  //! Both, refusing a non-finite value (DataError naming file, frame and particle row).
  void load_grains(size_t k);
  const double* position() const { return frame_.position.data(); }
  const double* fluctuation() const { return dv_.data(); }

 private:
  InputDocument doc_;
  TrajectoryReader tr_;
  bool opened_ = false, stored_ = false;
  h5::Handle dv_set_;
  std::string velocity_unit_;
  Frame frame_;
  std::vector<double> dv_;
};

}  // namespace grantraj::io
