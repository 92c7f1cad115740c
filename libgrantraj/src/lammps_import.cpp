#include "grantraj/lammps_import.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <numeric>
#include <unordered_map>

#include <omp.h>

#include "grantraj/error.hpp"

namespace grantraj {

namespace {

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

// Unwraps one tilt across flips (a tilt jumps by -+period when LAMMPS flips the box).
struct TiltTrack {
  std::vector<double> cumulative;
  std::vector<int64_t> flips;
  void add(double tilt, double period, std::optional<double> predicted_increment) {
    if (cumulative.empty()) {
      cumulative.push_back(tilt);
      flips.push_back(0);
      return;
    }
    const double prev = cumulative.back();
    int64_t n;
    if (predicted_increment) {
      n = std::llround((prev + *predicted_increment - tilt) / period);
    } else {
      const double prev_tilt = prev - static_cast<double>(flips.back()) * period;
      n = flips.back() + std::llround((prev_tilt - tilt) / period);
    }
    flips.push_back(n);
    cumulative.push_back(tilt + static_cast<double>(n) * period);
  }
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

// Reads frames on a second thread, two ahead, while the caller sorts, unwraps and
// writes. Parsing, most of an import, is shared: the reader parses the first part of
// each frame's lines and the caller the rest, and the split follows whichever side
// waited, so both cores stay busy whatever the input (gzip, short or long lines).
// The parsed values do not depend on the split. Errors surface in file order.
//! The frames ImportSelection keeps; asked once per frame, in the dump's order.
class FrameFilter {
 public:
  explicit FrameFilter(const ImportSelection& s) : s_(s) {}
  bool wants(const io::DumpHeader& h) {
    if (h.index < s_.first || past(h) || (s_.step_lo && h.step < *s_.step_lo)) return false;
    return candidates_++ % std::max<size_t>(s_.every, 1) == 0;
  }
  //! No later frame can be wanted (indices grow; timesteps must, or the import stops).
  bool past(const io::DumpHeader& h) const { return (s_.last && h.index >= *s_.last) || (s_.step_hi && h.step > *s_.step_hi); }

 private:
  const ImportSelection& s_;
  size_t candidates_ = 0;
};

//! The next frame `filter` wants: its header in h; false at the end of the dump or of
//! the selection. The frames in between are read past without parsing.
bool next_wanted(io::DumpReader& reader, FrameFilter& filter, io::DumpHeader& h, io::AtomLines& scratch) {
  while (reader.next_header(h)) {
    if (filter.past(h)) return false;
    if (filter.wants(h)) return true;
    reader.read_atom_lines(h, scratch);
  }
  return false;
}

class FramePipeline {
 public:
  FramePipeline(io::DumpReader& reader, FrameFilter& filter, std::vector<int> select, std::vector<bool> integral,
                bool threaded)
      : reader_(reader), filter_(filter), select_(std::move(select)), integral_(std::move(integral)), threaded_(threaded) {
    if (threaded_) worker_ = std::thread([this] { produce(); });
  }
  ~FramePipeline() {
    if (!threaded_) return;
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }
  //! The next frame's header and parsed columns; false at the end of the dump.
  bool next(io::DumpHeader& h, std::vector<double>& raw) {
    if (!threaded_) {
      if (!next_wanted(reader_, filter_, h, skipped_)) return false;
      reader_.read_atoms(h, select_, integral_, raw);
      return true;
    }
    std::unique_lock<std::mutex> lk(m_);
    const bool waited = ready_.empty() && !done_;
    cv_.wait(lk, [this] { return !ready_.empty() || done_; });
    if (ready_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    Slot s = std::move(ready_.front());
    ready_.pop_front();
    share_ = std::clamp(share_ + (waited ? -kShareStep : kShareStep), 0.0, 1.0);
    lk.unlock();
    if (s.error) std::rethrow_exception(s.error);
    h = std::move(s.header);
    const int threads = std::max(1, omp_get_max_threads() - 1);  // the reader is the other one
    io::parse_atom_lines(h, s.lines, select_, integral_, s.raw.data(), s.parsed, s.lines.size(), threads);
    std::swap(raw, s.raw);
    lk.lock();
    free_.push_back({std::move(s.lines), std::move(s.raw)});  // the reader reuses the buffers
    lk.unlock();
    cv_.notify_all();
    return true;
  }

 private:
  static constexpr double kShareStep = 1.0 / 64;
  struct Slot {
    io::DumpHeader header;
    io::AtomLines lines;
    std::vector<double> raw;
    size_t parsed = 0;         //!< lines [0, parsed) are parsed
    std::exception_ptr error;  //!< from parsing them
  };
  struct Buffers {
    io::AtomLines lines;
    std::vector<double> raw;
  };
  void produce() {
    try {
      for (;;) {
        Slot s;
        double share = 0;
        {
          std::unique_lock<std::mutex> lk(m_);
          cv_.wait(lk, [this] { return ready_.size() < 2 || stop_; });
          if (stop_) return;
          if (!free_.empty()) {
            s.lines = std::move(free_.back().lines);
            s.raw = std::move(free_.back().raw);
            free_.pop_back();
          }
          share = share_;
        }
        if (!next_wanted(reader_, filter_, s.header, skipped_)) break;
        reader_.read_atom_lines(s.header, s.lines);
        const size_t n = s.lines.size();
        s.raw.resize(n * select_.size());
        s.parsed = static_cast<size_t>(share * static_cast<double>(n));
        try {
          io::parse_atom_lines(s.header, s.lines, select_, integral_, s.raw.data(), 0, s.parsed, 1);
        } catch (...) {
          s.error = std::current_exception();
        }
        std::lock_guard<std::mutex> lk(m_);
        ready_.push_back(std::move(s));
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lk(m_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lk(m_);
    done_ = true;
    cv_.notify_all();
  }
  io::DumpReader& reader_;
  FrameFilter& filter_;
  io::AtomLines skipped_;  //!< the lines of frames not imported
  std::vector<int> select_;
  std::vector<bool> integral_;
  bool threaded_;
  std::thread worker_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Slot> ready_;
  std::vector<Buffers> free_;
  double share_ = 0.5;  //!< fraction of each frame's lines the reader parses
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
};

double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return std::nan("");
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  return sxx > 0 ? sxy / sxx : std::nan("");
}

}  // namespace

ImportReport import_lammps(io::DumpReader& reader, hid_t file, const ImportOptions& opt) {
  const std::string& name = reader.name();
  io::DumpHeader h;
  FrameFilter filter(opt.select);
  {
    io::AtomLines skipped;
    if (!next_wanted(reader, filter, h, skipped))
      throw ImportError(ImportError::Remedy::wider_selection, "no frame of the dump is in the selection", name);
  }
  const io::DumpHeader first = h;
  const ColumnMap cm = map_columns(h, name + ": ITEM: ATOMS of frame 0");
  const bool flags_given = cm.has(cm.image);
  const bool wrapped_form = cm.form == PositionForm::wrapped || cm.form == PositionForm::scaled;

  Fields fields;
  fields.velocity = cm.has(cm.v);
  fields.force = cm.has(cm.f);
  fields.angular_velocity = cm.has(cm.w);
  for (const std::string& r : opt.require) {
    bool ok = true;
    std::string cols;
    if (r == "velocity") { ok = fields.velocity; cols = "vx vy vz"; }
    else if (r == "force") { ok = fields.force; cols = "fx fy fz"; }
    else if (r == "angular_velocity") { ok = fields.angular_velocity; cols = "omegax omegay omegaz"; }
    else if (r == "image") { ok = flags_given || !wrapped_form; cols = "ix iy iz (or xu yu zu)"; }
    else if (r == "diameter") { ok = cm.diameter >= 0 || cm.radius >= 0; cols = "diameter or radius"; }
    else if (r == "mass") { ok = cm.mass >= 0; cols = "mass"; }
    else if (r == "position") { ok = true; }
    else throw UsageError("unknown field '" + r + "' (known: position image velocity force angular_velocity diameter mass)");
    if (!ok) throw DataError("the dump lacks column(s) " + cols + " needed for " + r, name + ":" + std::to_string(first.line));
  }
  if (wrapped_form && !flags_given)
    warn("the dump has wrapped positions but no ix iy iz: image flags set to 0, so unwrapped "
         "trajectories are wrong for atoms that crossed the box (dump ix iy iz or xu yu zu)");
  if (first.boundary.find_first_not_of("p ") != std::string::npos)
    warn("boundary '" + first.boundary + "' is not fully periodic: treated as periodic");

  // Columns to parse, in slot order.
  std::vector<int> select;
  std::vector<bool> integral;
  auto slot = [&](int col, bool is_int) {
    if (col < 0) return -1;
    select.push_back(col);
    integral.push_back(is_int);
    return static_cast<int>(select.size() - 1);
  };
  auto slots3 = [&](const std::array<int, 3>& c, bool is_int, bool use) {
    std::array<int, 3> s{-1, -1, -1};
    if (use && cm.has(c))
      for (int k = 0; k < 3; ++k) s[k] = slot(c[k], is_int);
    return s;
  };
  const int s_id = slot(cm.id, true);
  const int s_type = slot(cm.type, true);
  const int s_diam = slot(cm.diameter, false);
  const int s_rad = cm.diameter >= 0 ? -1 : slot(cm.radius, false);
  const int s_mass = slot(cm.mass, false);
  const auto s_pos = slots3(cm.pos, false, true);
  const auto s_img = slots3(cm.image, true, wrapped_form);
  const auto s_v = slots3(cm.v, false, true);
  const auto s_f = slots3(cm.f, false, true);
  const auto s_w = slots3(cm.w, false, true);
  const size_t nsel = select.size();

  // --type: only the rows of those atom types, moved to the front of the frame's rows.
  const std::vector<int32_t>& types = opt.select.types;
  if (!types.empty() && s_type < 0)
    throw DataError("the dump has no type column, so atoms cannot be selected by type", name + ":" + std::to_string(first.line));
  auto kept_rows = [&](std::vector<double>& rows, size_t count) {
    if (types.empty()) return count;
    size_t kept = 0;
    for (size_t a = 0; a < count; ++a) {
      const double* r = &rows[a * nsel];
      if (std::find(types.begin(), types.end(), static_cast<int32_t>(r[s_type])) == types.end()) continue;
      if (kept != a) std::copy(r, r + nsel, &rows[kept * nsel]);
      ++kept;
    }
    return kept;
  };
  std::vector<double> raw;
  reader.read_atoms(h, select, integral, raw);
  const size_t n = kept_rows(raw, h.atoms);
  if (n == 0 && !types.empty())
    throw DataError(first.where() + " has no atom of the selected type(s)", name + ":" + std::to_string(first.line));

  // Sort order from the first frame.
  std::vector<int64_t> ids(n);
  for (size_t a = 0; a < n; ++a) ids[a] = static_cast<int64_t>(raw[a * nsel + s_id]);
  std::vector<int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    throw DataError("duplicate atom id " + std::to_string(*std::adjacent_find(sorted.begin(), sorted.end())) +
                        " in " + first.where(),
                    name);
  const IdIndex index(sorted);

  ParticleProperties props;
  props.id = sorted;
  props.species.assign(n, 1);
  props.diameter.assign(n, 1.0);
  props.mass.assign(n, 1.0);
  for (size_t a = 0; a < n; ++a) {
    const double* r = &raw[a * nsel];
    const size_t i = static_cast<size_t>(index.row(ids[a]));
    if (s_type >= 0) props.species[i] = to_int32(r[s_type], "atom type", [&] { return name + ": " + first.where(); });
    if (s_diam >= 0) props.diameter[i] = r[s_diam];
    if (s_rad >= 0) props.diameter[i] = 2 * r[s_rad];
    if (s_mass >= 0) props.mass[i] = r[s_mass];
  }
  if (s_diam < 0 && s_rad < 0) warn("the dump has no diameter or radius column: diameters set to 1");
  if (s_mass < 0) warn("the dump has no mass column: masses set to 1");

  UnitSystem units;
  if (first.units && *first.units != "lj") units = {"lammps-" + *first.units + "-length", "lammps-" + *first.units + "-time", "lammps-" + *first.units + "-mass"};
  io::TrajectoryWriter writer(file, props, fields, units, opt.chunking);

  ImportReport rep;
  rep.atoms = n;
  rep.position_columns = std::string(form_name(cm.form)) + (flags_given && wrapped_form ? " + ix iy iz" : "");
  rep.units = first.units.value_or("");
  rep.fields = {"position", "image"};
  if (fields.velocity) rep.fields.push_back("velocity");
  if (fields.force) rep.fields.push_back("force");
  if (fields.angular_velocity) rep.fields.push_back("angular_velocity");

  Frame fr;
  fr.position.resize(3 * n);
  fr.image.resize(3 * n);
  if (fields.velocity) fr.velocity.resize(3 * n);
  if (fields.force) fr.force.resize(3 * n);
  if (fields.angular_velocity) fr.angular_velocity.resize(3 * n);
  std::vector<int32_t> prev_raw_image(3 * n), prev_image(3 * n);
  // The previous frame's v_x and z (as dumped): its delta v_x = v_x - rate (z - zlo) is
  // taken with this frame's rate, which an inferred rate only has from frame 1 on.
  std::vector<double> prev_vx(n), prev_z(n);
  double prev_zlo = 0;
  std::vector<char> seen(n);
  TiltTrack track_xy, track_xz, track_yz;
  std::vector<int64_t> steps;
  std::vector<double> dump_times;
  std::vector<double> lz, ly;  // gradient lengths per frame
  bool times_from_dump = first.time.has_value();

  FramePipeline frames(reader, filter, select, integral, opt.parse_thread);
  size_t atoms_here = n;
  for (size_t k = 0;; ++k) {
    if (k > 0) {
      if (atoms_here != n)
        throw ImportError(ImportError::Remedy::constant_atoms,
                          h.where() + " has " + std::to_string(atoms_here) + " atoms" +
                              (types.empty() ? "" : " of the selected types") + ", " + first.where() + " had " +
                              std::to_string(n) + ": the number of atoms changes (grains inserted or lost)",
                          name + ":" + std::to_string(h.line));
      if (h.columns != first.columns)
        throw DataError(h.where() + " has different ATOMS columns from frame 0", name + ":" + std::to_string(h.line));
      if (h.step <= steps.back())
        throw DataError(h.where() + ": timesteps must increase (previous " + std::to_string(steps.back()) + ")",
                        name + ":" + std::to_string(h.line));
    }
    const Box& box = h.box;
    fr.step = h.step;
    fr.box = box;
    steps.push_back(h.step);
    if (times_from_dump && !h.time)
      throw DataError(h.where() + " lacks the ITEM: TIME that frame 0 has", name + ":" + std::to_string(h.line));
    dump_times.push_back(h.time.value_or(0.0));
    lz.push_back(box.lz());
    ly.push_back(box.ly());

    // Tilt history. With a known rate and time step the flips are counted from the
    // predicted tilt, so frames may be many flips apart.
    const bool restricted = box.is_restricted();
    // Time since the previous frame, when it is known while streaming.
    const double interval = k == 0            ? std::nan("")
                            : times_from_dump ? h.time.value() - dump_times[k - 1]
                            : opt.dt          ? step_span(h.step, steps[k - 1]) * *opt.dt
                                              : std::nan("");
    std::optional<double> predicted;
    if (opt.shear_rate && std::isfinite(interval)) predicted = *opt.shear_rate * box.lz() * interval;
    track_xy.add(restricted ? box.xy() : 0.0, box.lx(), std::nullopt);
    track_xz.add(restricted ? box.xz() : 0.0, box.lx(), predicted);
    track_yz.add(restricted ? box.yz() : 0.0, box.ly(), std::nullopt);

    // Shear rate for velocity checks at this frame.
    std::optional<double> rate = opt.shear_rate;
    if (!rate && std::isfinite(interval) && interval > 0)
      rate = (track_xz.cumulative[k] - track_xz.cumulative[k - 1]) / (box.lz() * interval);
    const bool flipped = k > 0 && track_xz.flips[k] != track_xz.flips[k - 1];
    const bool check_defect = fields.velocity && flags_given && wrapped_form && k > 0 && flipped && rate;

    const Eigen::Matrix3d inv_edges_t = box.edges.transpose().inverse();
    const auto where_frame = [&] { return name + ": " + h.where(); };
    std::fill(seen.begin(), seen.end(), 0);
    for (size_t a = 0; a < n; ++a) {
      const double* r = &raw[a * nsel];
      const int64_t id = static_cast<int64_t>(r[s_id]);
      const int64_t row = index.row(id);
      if (row < 0)
        throw DataError("atom id " + std::to_string(id) + " in " + h.where() + " is not in frame 0", name);
      const size_t i = static_cast<size_t>(row);
      if (seen[i]) throw DataError("duplicate atom id " + std::to_string(id) + " in " + h.where(), name);
      seen[i] = 1;
      Eigen::Vector3d x(r[s_pos[0]], r[s_pos[1]], r[s_pos[2]]);
      std::array<int32_t, 3> im{0, 0, 0};
      switch (cm.form) {
        case PositionForm::scaled: x = box.from_fractional(x); [[fallthrough]];
        case PositionForm::wrapped:
          if (flags_given)
            for (int d = 0; d < 3; ++d) im[d] = to_int32(r[s_img[d]], "image flag", where_frame);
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
      if (flags_given && wrapped_form) {
        for (int d = 0; d < 3; ++d) {
          const int32_t raw_flag = im[d];
          if (k > 0) {
            const int64_t corrected = unwrap_image_flag(prev_image[3 * i + d], prev_raw_image[3 * i + d], raw_flag);
            if (std::abs(int64_t{raw_flag} - prev_raw_image[3 * i + d]) >= 512) ++rep.image_overflow_repairs;
            im[d] = to_int32(static_cast<double>(corrected), "repaired image flag", where_frame);
          }
          prev_raw_image[3 * i + d] = raw_flag;
        }
      }
      for (int d = 0; d < 3; ++d) {
        fr.position[3 * i + d] = x[d];
        fr.image[3 * i + d] = im[d];
      }
      if (fields.velocity)
        for (int d = 0; d < 3; ++d) fr.velocity[3 * i + d] = r[s_v[d]];
      if (fields.force)
        for (int d = 0; d < 3; ++d) fr.force[3 * i + d] = r[s_f[d]];
      if (fields.angular_velocity)
        for (int d = 0; d < 3; ++d) fr.angular_velocity[3 * i + d] = r[s_w[d]];
    }
    // Remap-v defect: a z wrap at a flip whose delta v_x jumped by about rate*Lz*diz.
    if (fields.velocity) {
      for (size_t i = 0; i < n; ++i) {
        const double vx = fr.velocity[3 * i], z = fr.position[3 * i + 2];
        const int32_t diz = fr.image[3 * i + 2] - prev_image[3 * i + 2];
        if (check_defect && diz != 0) {
          const double dvx = vx - *rate * (z - box.origin.z());
          const double prev_dvx = prev_vx[i] - *rate * (prev_z[i] - prev_zlo);
          const double expected = *rate * box.lz() * diz;
          const double jump = dvx - prev_dvx;
          if (std::abs(jump - expected) < 0.5 * std::abs(expected)) {
            rep.flip_defects.push_back({props.id[i], k, h.step, jump, expected});
            if (opt.repair_flip_velocities) fr.velocity[3 * i] -= expected;
          }
        }
        prev_vx[i] = vx;
        prev_z[i] = z;
      }
      prev_zlo = box.origin.z();
    }
    prev_image = fr.image;
    writer.append(fr);
    if (opt.progress) {
      const auto& src = reader.lines().source();
      opt.progress(src.raw_size() ? static_cast<double>(src.raw_position()) / static_cast<double>(src.raw_size()) : -1.0,
                   k + 1);
    }
    if (!frames.next(h, raw)) break;
    atoms_here = kept_rows(raw, h.atoms);
  }

  // Times: from the dump, from --dt, or dt inferred from --shear-rate and the tilts.
  const size_t nf = steps.size();
  rep.frames = nf;
  std::vector<double> times(nf);
  std::vector<double> step_d(steps.begin(), steps.end());
  // The sheared tilt: the one that moved most (xz when none moved).
  struct Candidate { TiltTrack* t; int flow, grad; };
  std::array<Candidate, 3> cands = {{{&track_xz, 0, 2}, {&track_xy, 0, 1}, {&track_yz, 1, 2}}};
  Candidate best = cands[0];
  double best_move = std::abs(track_xz.cumulative.back() - track_xz.cumulative.front());
  for (const auto& c : cands) {
    const double mv = std::abs(c.t->cumulative.back() - c.t->cumulative.front());
    if (mv > best_move * (1 + 1e-12) + 1e-300 && !opt.shear_rate) { best = c; best_move = mv; }
  }
  ShearHistory& sh = rep.shear;
  sh.flow_axis = best.flow;
  sh.gradient_axis = best.grad;
  sh.offset = best.t->cumulative;
  sh.flips = best.t->flips;
  sh.strain.resize(nf);
  for (size_t k = 0; k < nf; ++k) sh.strain[k] = sh.offset[k] / (best.grad == 2 ? lz[k] : ly[k]);
  if (times_from_dump) {
    times = dump_times;
    rep.dt = nf > 1 ? (times.back() - times.front()) / (step_d.back() - step_d.front()) : std::nan("");
  } else if (opt.dt) {
    rep.dt = *opt.dt;
    for (size_t k = 0; k < nf; ++k) times[k] = step_d[k] * *opt.dt;
  } else if (opt.shear_rate && nf > 1 && best_move > 0 && *opt.shear_rate != 0) {
    const double per_step = slope(step_d, sh.strain);
    rep.dt = per_step / *opt.shear_rate;
    if (!(rep.dt > 0))
      throw ImportError(ImportError::Remedy::shear_rate_sign,
                        "cannot infer the time step from the shear rate: the tilt does not grow with that sign", name);
    for (size_t k = 0; k < nf; ++k) times[k] = step_d[k] * rep.dt;
  } else if (nf == 1) {
    warn("one frame and no time information: time set to 0");
  } else {
    throw ImportError(ImportError::Remedy::time_information,
                      "cannot tell the time of each frame: the dump has no ITEM: TIME, and neither a time step nor a "
                      "shear rate is given",
                      name);
  }
  const double fitted = slope(times, sh.strain);
  if (opt.shear_rate) {
    sh.nominal_rate = *opt.shear_rate;
    if (std::isfinite(fitted) && std::abs(fitted - *opt.shear_rate) > 1e-3 * std::abs(*opt.shear_rate) + 1e-300)
      rep.disagreeing_rate = fitted;
  } else {
    sh.nominal_rate = nf > 1 ? fitted : 0.0;
  }
  sh.rate.assign(nf, sh.nominal_rate);
  for (size_t k = 0; k < nf && nf > 1; ++k) {
    const size_t a = k == 0 ? 0 : k - 1, b = k == 0 ? 1 : k;
    sh.rate[k] = (sh.strain[b] - sh.strain[a]) / (times[b] - times[a]);
  }
  writer.set_times(times);
  writer.finish(sh);
  return rep;
}

}  // namespace grantraj
