#include "grantraj/lammps_import.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "grantraj/error.hpp"
#include "grantraj/strain_history.hpp"
#include "lammps_frames.hpp"

namespace grantraj {

namespace {

//! The dump's BOX BOUNDS flags ("pp pp ff"): a direction is periodic when both its
//! flags are p (LAMMPS gives p to both or to neither); no flags: all periodic.
std::array<bool, 3> periodic_of(const std::string& boundary) {
  std::array<bool, 3> p{true, true, true};
  size_t a = 0, i = 0;
  while (a < 3 && i < boundary.size()) {
    const size_t j = std::min(boundary.find(' ', i), boundary.size());
    p[a++] = boundary.substr(i, j - i) == "pp";
    i = j + 1;
  }
  return p;
}

std::string non_periodic_names(const std::string& boundary) {
  const std::array<bool, 3> p = periodic_of(boundary);
  std::string out;
  for (size_t a = 0; a < 3; ++a)
    if (!p[a]) out += (out.empty() ? "" : ", ") + std::string(1, "xyz"[a]);
  return out;
}

enum class PositionForm { wrapped, scaled, unwrapped, scaled_unwrapped };

struct ColumnMap {
  int id = -1, type = -1, diameter = -1, radius = -1, mass = -1;
  std::array<int, 3> pos{-1, -1, -1}, image{-1, -1, -1}, v{-1, -1, -1}, f{-1, -1, -1}, w{-1, -1, -1};
  PositionForm form = PositionForm::wrapped;
  bool has(const std::array<int, 3>& a) const { return a[0] >= 0 && a[1] >= 0 && a[2] >= 0; }
};

ColumnMap map_columns(const io::DumpHeader& h, const std::string& where) {
  ColumnMap m;
  auto find = [&](const std::string& name) {
    auto it = std::find(h.columns.begin(), h.columns.end(), name);
    return it == h.columns.end() ? -1 : static_cast<int>(it - h.columns.begin());
  };
  auto triple = [&](const char* a, const char* b, const char* c) {
    return std::array<int, 3>{find(a), find(b), find(c)};
  };
  m.id = find("id");
  m.type = find("type");
  m.diameter = find("diameter");
  m.radius = find("radius");
  m.mass = find("mass");
  m.image = triple("ix", "iy", "iz");
  m.v = triple("vx", "vy", "vz");
  m.f = triple("fx", "fy", "fz");
  m.w = triple("omegax", "omegay", "omegaz");
  // Preference: wrapped + flags (exact), scaled + flags, then the unwrapped forms.
  const std::array<std::pair<PositionForm, std::array<int, 3>>, 4> forms = {{
      {PositionForm::wrapped, triple("x", "y", "z")},
      {PositionForm::scaled, triple("xs", "ys", "zs")},
      {PositionForm::unwrapped, triple("xu", "yu", "zu")},
      {PositionForm::scaled_unwrapped, triple("xsu", "ysu", "zsu")},
  }};
  bool found = false;
  for (bool need_flags : {true, false}) {
    for (const auto& [form, cols] : forms) {
      const bool wrapped_form = form == PositionForm::wrapped || form == PositionForm::scaled;
      if (found || !m.has(cols) || (need_flags && wrapped_form && !m.has(m.image))) continue;
      if (need_flags && !wrapped_form) continue;
      m.pos = cols;
      m.form = form;
      found = true;
    }
    if (!found && need_flags) {
      for (const auto& [form, cols] : forms) {
        if (found || !m.has(cols) || form == PositionForm::wrapped || form == PositionForm::scaled) continue;
        m.pos = cols;
        m.form = form;
        found = true;
      }
    }
  }
  if (!found)
    throw DataError("the dump has no positions: ITEM: ATOMS needs x y z, xs ys zs, xu yu zu or xsu ysu zsu",
                    where);
  if (m.id < 0) throw DataError("the dump has no 'id' column, needed to sort atoms", where);
  return m;
}

const char* form_name(PositionForm f) {
  switch (f) {
    case PositionForm::wrapped: return "x y z";
    case PositionForm::scaled: return "xs ys zs";
    case PositionForm::unwrapped: return "xu yu zu";
    case PositionForm::scaled_unwrapped: return "xsu ysu zsu";
  }
  return "";
}

// Maps atom ids to rows sorted by id; dense table when ids are compact.
class IdIndex {
 public:
  IdIndex() = default;
  explicit IdIndex(std::vector<int64_t> sorted) : ids_(std::move(sorted)) {
    if (ids_.empty()) return;
    lo_ = ids_.front();
    // Unsigned: ids may span the whole int64 range.
    const uint64_t span = static_cast<uint64_t>(ids_.back()) - static_cast<uint64_t>(lo_) + 1;
    if (span <= 4 * ids_.size() + 16) {
      dense_.assign(static_cast<size_t>(span), -1);
      for (size_t i = 0; i < ids_.size(); ++i) dense_[static_cast<size_t>(ids_[i] - lo_)] = static_cast<int64_t>(i);
    }
  }
  int64_t row(int64_t id) const {
    if (!dense_.empty()) {
      const uint64_t k = static_cast<uint64_t>(id) - static_cast<uint64_t>(lo_);
      return k >= dense_.size() ? -1 : dense_[static_cast<size_t>(k)];
    }
    auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
    return (it == ids_.end() || *it != id) ? -1 : static_cast<int64_t>(it - ids_.begin());
  }

 private:
  std::vector<int64_t> ids_;
  int64_t lo_ = 0;
  std::vector<int64_t> dense_;
};

// Integer columns arrive as doubles (exact below 2^53); flags and types must fit int32.
// The message is built only on failure: this runs for every atom and component.
template <class Where>
int32_t to_int32(double v, const char* what, const Where& where) {
  if (!(std::abs(v) <= 2147483647.0)) [[unlikely]]
    throw DataError(std::string(what) + " " + std::to_string(v) + " does not fit a 32-bit integer", where());
  return static_cast<int32_t>(v);
}

double step_span(int64_t a, int64_t b) { return static_cast<double>(a) - static_cast<double>(b); }

// Where each column role sits in a parsed row, and the dump columns parsed, in order.
struct Slots {
  std::vector<int> select;
  std::vector<bool> integral;
  int id = -1, type = -1, diameter = -1, radius = -1, mass = -1;
  std::array<int, 3> pos{-1, -1, -1}, image{-1, -1, -1}, v{-1, -1, -1}, f{-1, -1, -1}, w{-1, -1, -1};
  size_t width() const { return select.size(); }
};

Slots parse_slots(const ColumnMap& cm, bool wrapped_form) {
  Slots s;
  auto slot = [&](int col, bool is_int) {
    if (col < 0) return -1;
    s.select.push_back(col);
    s.integral.push_back(is_int);
    return static_cast<int>(s.select.size() - 1);
  };
  auto slots3 = [&](const std::array<int, 3>& c, bool is_int, bool use) {
    std::array<int, 3> t{-1, -1, -1};
    if (use && cm.has(c))
      for (int k = 0; k < 3; ++k) t[k] = slot(c[k], is_int);
    return t;
  };
  s.id = slot(cm.id, true);
  s.type = slot(cm.type, true);
  s.diameter = slot(cm.diameter, false);
  s.radius = cm.diameter >= 0 ? -1 : slot(cm.radius, false);
  s.mass = slot(cm.mass, false);
  s.pos = slots3(cm.pos, false, true);
  s.image = slots3(cm.image, true, wrapped_form);  // unwrapped forms derive the flags
  s.v = slots3(cm.v, false, true);
  s.f = slots3(cm.f, false, true);
  s.w = slots3(cm.w, false, true);
  return s;
}

//! ImportSelection::types: only the rows of those atom types, moved to the front.
class TypeFilter {
 public:
  TypeFilter(const std::vector<int32_t>& types, int type_slot, size_t width)
      : types_(types), slot_(type_slot), width_(width) {}
  //! The rows kept of `count`.
  size_t keep(std::vector<double>& rows, size_t count) const {
    if (types_.empty()) return count;
    size_t kept = 0;
    for (size_t a = 0; a < count; ++a) {
      const double* r = &rows[a * width_];
      if (std::find(types_.begin(), types_.end(), static_cast<int32_t>(r[slot_])) == types_.end()) continue;
      if (kept != a) std::copy(r, r + width_, &rows[kept * width_]);
      ++kept;
    }
    return kept;
  }

 private:
  const std::vector<int32_t>& types_;
  int slot_;
  size_t width_;
};

// One import, in its phases: the first frame's columns, its atoms (sort order and
// properties), every frame (checks, tilts, atoms, flip defects), then times and the
// shear history. Holds one frame of atoms and O(frames) scalars.
class Importer {
 public:
  Importer(io::DumpReader& reader, hid_t file, const ImportOptions& opt);
  ImportReport run();

 private:
  void map_columns_of_first();
  void read_first_atoms();
  UnitSystem unit_system();
  void start_report();
  void check_frame(size_t atoms) const;
  void import_frame(size_t k);
  std::optional<double> track_tilts(size_t k);
  void place_atoms(size_t k);
  Eigen::Vector3d wrapped_position(const double* r, const Eigen::Matrix3d& inv_edges_t,
                                   std::array<int32_t, 3>& image) const;
  void repair_image_flags(size_t i, size_t k, std::array<int32_t, 3>& image);
  void find_flip_defects(size_t k, std::optional<double> rate);
  void report_progress(size_t k) const;
  void finish();
  double take_sheared_tilt();
  std::vector<double> frame_times(const std::vector<double>& steps, double sheared_move);
  void set_shear_rates(const std::vector<double>& times);
  std::string where_line(const io::DumpHeader& h) const { return name_ + ":" + std::to_string(h.line); }

  io::DumpReader& reader_;
  const ImportOptions& opt_;
  const std::string& name_;
  FrameFilter filter_;
  io::DumpHeader h_, first_;  // the frame at hand, frame 0
  ColumnMap cm_;
  bool flags_given_ = false, wrapped_form_ = false;
  Fields fields_;
  Slots slots_;
  std::vector<double> raw_;  // the frame's parsed rows
  size_t n_ = 0;
  IdIndex index_;
  ParticleProperties props_;
  std::optional<io::TrajectoryWriter> writer_;
  ImportReport rep_;
  std::string style_;  // the unit style, "" when neither the dump nor the options name one
  UnitSystem units_;

  Frame fr_;
  std::vector<int32_t> prev_raw_image_, prev_image_;
  // The previous frame's v_x and z (as dumped): its delta v_x = v_x - rate (z - zlo) is
  // taken with this frame's rate, which an inferred rate only has from frame 1 on.
  std::vector<double> prev_vx_, prev_z_;
  double prev_zlo_ = 0;
  std::vector<char> seen_;
  TiltTrack xy_, xz_, yz_;
  std::vector<int64_t> steps_;
  std::vector<double> dump_times_;
  std::vector<double> lz_, ly_;  // gradient lengths per frame
  bool times_from_dump_ = false;
};

Importer::Importer(io::DumpReader& reader, hid_t file, const ImportOptions& opt)
    : reader_(reader), opt_(opt), name_(reader.name()), filter_(opt.select) {
  {
    io::AtomLines skipped;
    if (!next_wanted(reader_, filter_, h_, skipped))
      throw ImportError(ImportError::Remedy::wider_selection, "no frame of the dump is in the selection", name_);
  }
  first_ = h_;
  map_columns_of_first();
  slots_ = parse_slots(cm_, wrapped_form_);
  read_first_atoms();
  units_ = unit_system();
  writer_.emplace(file, props_, fields_, units_, opt.chunking);
  writer_->set_boundary(periodic_of(first_.boundary));
  start_report();
}

// Phase 1: the columns of frame 0, the fields they give, those required.
void Importer::map_columns_of_first() {
  cm_ = map_columns(h_, name_ + ": ITEM: ATOMS of frame 0");
  flags_given_ = cm_.has(cm_.image);
  wrapped_form_ = cm_.form == PositionForm::wrapped || cm_.form == PositionForm::scaled;
  fields_.velocity = cm_.has(cm_.v);
  fields_.force = cm_.has(cm_.f);
  fields_.angular_velocity = cm_.has(cm_.w);
  for (const std::string& r : opt_.require) {
    bool ok = true;
    std::string cols;
    if (r == "velocity") { ok = fields_.velocity; cols = "vx vy vz"; }
    else if (r == "force") { ok = fields_.force; cols = "fx fy fz"; }
    else if (r == "angular_velocity") { ok = fields_.angular_velocity; cols = "omegax omegay omegaz"; }
    else if (r == "image") { ok = flags_given_ || !wrapped_form_; cols = "ix iy iz (or xu yu zu)"; }
    else if (r == "diameter") { ok = cm_.diameter >= 0 || cm_.radius >= 0; cols = "diameter or radius"; }
    else if (r == "mass") { ok = cm_.mass >= 0; cols = "mass"; }
    else if (r == "position") { ok = true; }
    else throw UsageError("unknown field '" + r + "' (known: position image velocity force angular_velocity diameter mass)");
    if (!ok) throw DataError("the dump lacks column(s) " + cols + " needed for " + r, where_line(first_));
  }
  if (wrapped_form_ && !flags_given_)
    warn("the dump has wrapped positions but no ix iy iz: image flags set to 0, so unwrapped "
         "trajectories are wrong for atoms that crossed the box (dump ix iy iz or xu yu zu)");
  if (first_.boundary.find_first_not_of("p ") != std::string::npos)
    warn("boundary '" + first_.boundary + "' is not fully periodic: " + non_periodic_names(first_.boundary) +
         " recorded as boundary \"none\" (walls): nothing is unwrapped or taken as a minimum image across it; "
         "q6, spectrum and integral-length refuse it");
}

// Phase 2: frame 0's atoms (of the selected types) give the sort order and properties.
void Importer::read_first_atoms() {
  const std::vector<int32_t>& types = opt_.select.types;
  if (!types.empty() && slots_.type < 0)
    throw DataError("the dump has no type column, so atoms cannot be selected by type", where_line(first_));
  const size_t width = slots_.width();
  reader_.read_atoms(h_, slots_.select, slots_.integral, raw_);
  n_ = TypeFilter(types, slots_.type, width).keep(raw_, h_.atoms);
  if (n_ == 0 && !types.empty())
    throw DataError(first_.where() + " has no atom of the selected type(s)", where_line(first_));

  std::vector<int64_t> ids(n_);
  for (size_t a = 0; a < n_; ++a) ids[a] = static_cast<int64_t>(raw_[a * width + slots_.id]);
  std::vector<int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end())
    throw DataError("duplicate atom id " + std::to_string(*dup) + " in " + first_.where(), name_);
  index_ = IdIndex(sorted);

  props_.id = sorted;
  props_.species.assign(n_, 1);
  props_.diameter.assign(n_, 1.0);
  props_.mass.assign(n_, 1.0);
  const Slots& s = slots_;
  for (size_t a = 0; a < n_; ++a) {
    const double* r = &raw_[a * width];
    const size_t i = static_cast<size_t>(index_.row(ids[a]));
    if (s.type >= 0) props_.species[i] = to_int32(r[s.type], "atom type", [&] { return name_ + ": " + first_.where(); });
    if (s.diameter >= 0) props_.diameter[i] = r[s.diameter];
    if (s.radius >= 0) props_.diameter[i] = 2 * r[s.radius];
    if (s.mass >= 0) props_.mass[i] = r[s.mass];
  }
  if (s.diameter < 0 && s.radius < 0) warn("the dump has no diameter or radius column: diameters set to 1");
  if (s.mass < 0) warn("the dump has no mass column: masses set to 1");
}

// The dump's ITEM: UNITS, else the requested style; a style with no names here keeps
// its own name in each unit ("lammps-electron-length").
UnitSystem Importer::unit_system() {
  if (opt_.units && !lammps_unit_system(*opt_.units))
    throw std::invalid_argument("unknown LAMMPS unit style '" + *opt_.units + "'");
  if (first_.units && opt_.units && *first_.units != *opt_.units)
    throw ImportError(ImportError::Remedy::unit_style,
                      "the dump's ITEM: UNITS is '" + *first_.units + "', the unit style asked for is '" +
                          *opt_.units + "'",
                      where_line(first_));
  style_ = first_.units ? *first_.units : opt_.units.value_or("");
  if (style_.empty()) return {};
  if (auto u = lammps_unit_system(style_)) return *u;
  const std::string u = "lammps-" + style_;
  return {u + "-length", u + "-time", u + "-mass", ""};
}

void Importer::start_report() {
  rep_.atoms = n_;
  rep_.position_columns = std::string(form_name(cm_.form)) + (flags_given_ && wrapped_form_ ? " + ix iy iz" : "");
  rep_.units = style_;
  rep_.unit_system = units_;
  rep_.fields = {"position", "image"};
  if (fields_.velocity) rep_.fields.push_back("velocity");
  if (fields_.force) rep_.fields.push_back("force");
  if (fields_.angular_velocity) rep_.fields.push_back("angular_velocity");

  fr_.position.resize(3 * n_);
  fr_.image.resize(3 * n_);
  if (fields_.velocity) fr_.velocity.resize(3 * n_);
  if (fields_.force) fr_.force.resize(3 * n_);
  if (fields_.angular_velocity) fr_.angular_velocity.resize(3 * n_);
  prev_raw_image_.resize(3 * n_);
  prev_image_.resize(3 * n_);
  prev_vx_.resize(n_);
  prev_z_.resize(n_);
  seen_.resize(n_);
  times_from_dump_ = first_.time.has_value();
}

ImportReport Importer::run() {
  FramePipeline frames(reader_, filter_, slots_.select, slots_.integral, opt_.parse_thread);
  const TypeFilter types(opt_.select.types, slots_.type, slots_.width());
  size_t atoms_here = n_;
  for (size_t k = 0;; ++k) {
    if (k > 0) check_frame(atoms_here);
    import_frame(k);
    report_progress(k);
    if (!frames.next(h_, raw_)) break;
    atoms_here = types.keep(raw_, h_.atoms);
  }
  finish();
  return std::move(rep_);
}

// Phase 3: every frame after the first must match it.
void Importer::check_frame(size_t atoms) const {
  if (atoms != n_)
    throw ImportError(ImportError::Remedy::constant_atoms,
                      h_.where() + " has " + std::to_string(atoms) + " atoms" +
                          (opt_.select.types.empty() ? "" : " of the selected types") + ", " + first_.where() +
                          " had " + std::to_string(n_) + ": the number of atoms changes (grains inserted or lost)",
                      where_line(h_));
  if (h_.columns != first_.columns)
    throw DataError(h_.where() + " has different ATOMS columns from frame 0", where_line(h_));
  if (h_.step <= steps_.back())
    throw DataError(h_.where() + ": timesteps must increase (previous " + std::to_string(steps_.back()) + ")",
                    where_line(h_));
}

void Importer::import_frame(size_t k) {
  const Box& box = h_.box;
  fr_.step = h_.step;
  fr_.box = box;
  steps_.push_back(h_.step);
  if (times_from_dump_ && !h_.time)
    throw DataError(h_.where() + " lacks the ITEM: TIME that frame 0 has", where_line(h_));
  dump_times_.push_back(h_.time.value_or(0.0));
  lz_.push_back(box.lz());
  ly_.push_back(box.ly());
  const std::optional<double> rate = track_tilts(k);
  const bool flipped = k > 0 && xz_.flips[k] != xz_.flips[k - 1];
  place_atoms(k);
  if (fields_.velocity) {
    const bool check = flags_given_ && wrapped_form_ && k > 0 && flipped && rate;
    find_flip_defects(k, check ? rate : std::nullopt);
  }
  prev_image_ = fr_.image;
  writer_->append(fr_);
}

// The tilts unwrapped across flips. With a known rate and time step the flips are
// counted from the predicted tilt, so frames may be many flips apart. Returns the shear
// rate for this frame's velocity checks, where it is known.
std::optional<double> Importer::track_tilts(size_t k) {
  const Box& box = h_.box;
  const bool restricted = box.is_restricted();
  // Time since the previous frame, when it is known while streaming.
  const double interval = k == 0            ? std::nan("")
                          : times_from_dump_ ? h_.time.value() - dump_times_[k - 1]
                          : opt_.dt          ? step_span(h_.step, steps_[k - 1]) * *opt_.dt
                                             : std::nan("");
  std::optional<double> predicted;
  if (opt_.shear_rate && std::isfinite(interval)) predicted = *opt_.shear_rate * box.lz() * interval;
  xy_.add(restricted ? box.xy() : 0.0, box.lx(), std::nullopt);
  xz_.add(restricted ? box.xz() : 0.0, box.lx(), predicted);
  yz_.add(restricted ? box.yz() : 0.0, box.ly(), std::nullopt);
  std::optional<double> rate = opt_.shear_rate;
  if (!rate && std::isfinite(interval) && interval > 0)
    rate = (xz_.cumulative[k] - xz_.cumulative[k - 1]) / (box.lz() * interval);
  return rate;
}

// Each atom into its row (sorted by id): wrapped position, image flags, vectors.
void Importer::place_atoms(size_t k) {
  const Box& box = h_.box;
  const Eigen::Matrix3d inv_edges_t = box.edges.transpose().inverse();
  const Slots& s = slots_;
  std::fill(seen_.begin(), seen_.end(), 0);
  for (size_t a = 0; a < n_; ++a) {
    const double* r = &raw_[a * s.width()];
    const int64_t id = static_cast<int64_t>(r[s.id]);
    const int64_t row = index_.row(id);
    if (row < 0) throw DataError("atom id " + std::to_string(id) + " in " + h_.where() + " is not in frame 0", name_);
    const size_t i = static_cast<size_t>(row);
    if (seen_[i]) throw DataError("duplicate atom id " + std::to_string(id) + " in " + h_.where(), name_);
    seen_[i] = 1;
    std::array<int32_t, 3> im{0, 0, 0};
    const Eigen::Vector3d x = wrapped_position(r, inv_edges_t, im);
    if (flags_given_ && wrapped_form_) repair_image_flags(i, k, im);
    for (int d = 0; d < 3; ++d) {
      fr_.position[3 * i + d] = x[d];
      fr_.image[3 * i + d] = im[d];
    }
    if (fields_.velocity)
      for (int d = 0; d < 3; ++d) fr_.velocity[3 * i + d] = r[s.v[d]];
    if (fields_.force)
      for (int d = 0; d < 3; ++d) fr_.force[3 * i + d] = r[s.f[d]];
    if (fields_.angular_velocity)
      for (int d = 0; d < 3; ++d) fr_.angular_velocity[3 * i + d] = r[s.w[d]];
  }
}

// The position in the cell and its image flags as dumped (or, for the unwrapped forms,
// derived from the position).
Eigen::Vector3d Importer::wrapped_position(const double* r, const Eigen::Matrix3d& inv_edges_t,
                                           std::array<int32_t, 3>& im) const {
  const Box& box = h_.box;
  const auto where_frame = [&] { return name_ + ": " + h_.where(); };
  Eigen::Vector3d x(r[slots_.pos[0]], r[slots_.pos[1]], r[slots_.pos[2]]);
  switch (cm_.form) {
    case PositionForm::scaled: x = box.from_fractional(x); [[fallthrough]];
    case PositionForm::wrapped:
      if (flags_given_)
        for (int d = 0; d < 3; ++d) im[d] = to_int32(r[slots_.image[d]], "image flag", where_frame);
      break;
    case PositionForm::scaled_unwrapped: x = box.from_fractional(x); [[fallthrough]];
    case PositionForm::unwrapped: {
      const Eigen::Vector3d s = inv_edges_t * (x - box.origin);
      for (int d = 0; d < 3; ++d)
        im[d] = to_int32(std::floor(s[d]), "image (from an unwrapped position)", where_frame);
      x -= box.edges.transpose() * Eigen::Vector3d(im[0], im[1], im[2]);
      break;
    }
  }
  return x;
}

// Dumped flags that LAMMPS wrapped at +-512 continue from the previous frame's.
void Importer::repair_image_flags(size_t i, size_t k, std::array<int32_t, 3>& im) {
  const auto where_frame = [&] { return name_ + ": " + h_.where(); };
  for (int d = 0; d < 3; ++d) {
    const int32_t raw_flag = im[d];
    if (k > 0) {
      const int64_t corrected = unwrap_image_flag(prev_image_[3 * i + d], prev_raw_image_[3 * i + d], raw_flag);
      if (std::abs(int64_t{raw_flag} - prev_raw_image_[3 * i + d]) >= 512) ++rep_.image_overflow_repairs;
      im[d] = to_int32(static_cast<double>(corrected), "repaired image flag", where_frame);
    }
    prev_raw_image_[3 * i + d] = raw_flag;
  }
}

// Remap-v defect: a z wrap at a flip whose delta v_x jumped by about rate*Lz*diz.
// `rate` is given only where this frame is checked; every frame updates the previous
// frame's values.
void Importer::find_flip_defects(size_t k, std::optional<double> rate) {
  const Box& box = h_.box;
  for (size_t i = 0; i < n_; ++i) {
    const double vx = fr_.velocity[3 * i], z = fr_.position[3 * i + 2];
    const int32_t diz = fr_.image[3 * i + 2] - prev_image_[3 * i + 2];
    if (rate && diz != 0) {
      const double dvx = vx - *rate * (z - box.origin.z());
      const double prev_dvx = prev_vx_[i] - *rate * (prev_z_[i] - prev_zlo_);
      const double expected = *rate * box.lz() * diz;
      const double jump = dvx - prev_dvx;
      if (std::abs(jump - expected) < 0.5 * std::abs(expected)) {
        rep_.flip_defects.push_back({props_.id[i], k, h_.step, jump, expected});
        if (opt_.repair_flip_velocities) fr_.velocity[3 * i] -= expected;
      }
    }
    prev_vx_[i] = vx;
    prev_z_[i] = z;
  }
  prev_zlo_ = box.origin.z();
}

void Importer::report_progress(size_t k) const {
  if (!opt_.progress) return;
  const auto& src = reader_.lines().source();
  opt_.progress(src.raw_size() ? static_cast<double>(src.raw_position()) / static_cast<double>(src.raw_size()) : -1.0,
                k + 1);
}

// Phase 4: the shear history, each frame's time, the rates.
void Importer::finish() {
  rep_.frames = steps_.size();
  const std::vector<double> step_d(steps_.begin(), steps_.end());
  const double sheared_move = take_sheared_tilt();
  const std::vector<double> times = frame_times(step_d, sheared_move);
  set_shear_rates(times);
  writer_->set_times(times);
  writer_->finish(rep_.shear);
}

// The sheared tilt is the one that moved most (xz when none moved, or when the rate
// is given); the strain is it over the gradient length. Returns how far it moved.
double Importer::take_sheared_tilt() {
  struct Candidate { TiltTrack* t; int flow, grad; };
  const std::array<Candidate, 3> cands = {{{&xz_, 0, 2}, {&xy_, 0, 1}, {&yz_, 1, 2}}};
  Candidate best = cands[0];
  double best_move = std::abs(xz_.cumulative.back() - xz_.cumulative.front());
  for (const auto& c : cands) {
    const double mv = std::abs(c.t->cumulative.back() - c.t->cumulative.front());
    if (mv > best_move * (1 + 1e-12) + 1e-300 && !opt_.shear_rate) { best = c; best_move = mv; }
  }
  ShearHistory& sh = rep_.shear;
  sh.flow_axis = best.flow;
  sh.gradient_axis = best.grad;
  sh.offset = best.t->cumulative;
  sh.flips = best.t->flips;
  sh.strain.resize(rep_.frames);
  for (size_t k = 0; k < rep_.frames; ++k) sh.strain[k] = sh.offset[k] / (best.grad == 2 ? lz_[k] : ly_[k]);
  return best_move;
}

// Times: from the dump, from the time step, or the time step inferred from the given
// shear rate and the strain history.
std::vector<double> Importer::frame_times(const std::vector<double>& step_d, double sheared_move) {
  const size_t nf = rep_.frames;
  std::vector<double> times(nf);
  if (times_from_dump_) {
    times = dump_times_;
    rep_.dt = nf > 1 ? (times.back() - times.front()) / (step_d.back() - step_d.front()) : std::nan("");
  } else if (opt_.dt) {
    rep_.dt = *opt_.dt;
    for (size_t k = 0; k < nf; ++k) times[k] = step_d[k] * *opt_.dt;
  } else if (opt_.shear_rate && nf > 1 && sheared_move > 0 && *opt_.shear_rate != 0) {
    const double per_step = least_squares_slope(step_d, rep_.shear.strain);
    rep_.dt = per_step / *opt_.shear_rate;
    if (!(rep_.dt > 0))
      throw ImportError(ImportError::Remedy::shear_rate_sign,
                        "cannot infer the time step from the shear rate: the tilt does not grow with that sign", name_);
    for (size_t k = 0; k < nf; ++k) times[k] = step_d[k] * rep_.dt;
  } else if (nf == 1) {
    warn("one frame and no time information: time set to 0");
  } else {
    throw ImportError(ImportError::Remedy::time_information,
                      "cannot tell the time of each frame: the dump has no ITEM: TIME, and neither a time step nor a "
                      "shear rate is given",
                      name_);
  }
  return times;
}

// The nominal rate (given, else fitted) and each frame's from the strain's differences.
void Importer::set_shear_rates(const std::vector<double>& times) {
  const size_t nf = rep_.frames;
  ShearHistory& sh = rep_.shear;
  const double fitted = least_squares_slope(times, sh.strain);
  if (opt_.shear_rate) {
    sh.nominal_rate = *opt_.shear_rate;
    if (std::isfinite(fitted) && std::abs(fitted - *opt_.shear_rate) > 1e-3 * std::abs(*opt_.shear_rate) + 1e-300)
      rep_.disagreeing_rate = fitted;
  } else {
    sh.nominal_rate = nf > 1 ? fitted : 0.0;
  }
  sh.rate = frame_rates(times, sh.strain);
  if (sh.rate.empty()) sh.rate.assign(nf, sh.nominal_rate);
}

}  // namespace

ImportReport import_lammps(io::DumpReader& reader, hid_t file, const ImportOptions& opt) {
  return Importer(reader, file, opt).run();
}

}  // namespace grantraj
