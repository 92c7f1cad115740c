#include "grantraj/io/h5md.hpp"

#include <algorithm>

#include "grantraj/error.hpp"
#include "grantraj/io/links.hpp"
#include "grantraj/version.hpp"

namespace grantraj::io {

namespace {
constexpr const char* kRoot = "/particles/all";
// Crash-safe files: the frames whose every dataset was on disk at the last flush. HDF5
// may write metadata (a dataset's new extent) at any time, so after a kill the per-frame
// datasets can differ in length; readers take this many frames.
constexpr const char* kCompleteFrames = "grantraj_complete_frames";

std::string element_path(const std::string& name) { return std::string(kRoot) + "/" + name; }
}  // namespace

Chunking default_chunking(size_t n) {
  // Chunks of ~1 MiB: whole frames for small N, equal slices of at most 4096 particles
  // for large N (a last, partial slice would be stored whole: 8623 grains in slices of
  // 4096 took 42 % more disk), and enough frames per chunk that a particle-block read
  // touches few chunks.
  Chunking c;
  const hsize_t slices = (std::max<hsize_t>(n, 1) + 4095) / 4096;
  c.particles = std::max<hsize_t>(1, (n + slices - 1) / slices);
  const hsize_t bytes_per_frame = c.particles * 3 * 8;
  c.frames = std::clamp<hsize_t>((1u << 20) / bytes_per_frame, 1, 256);
  return c;
}

void write_h5md_header(hid_t file) {
  h5::Handle h5md = h5::require_group(file, "/h5md");
  h5::write_attr(h5md, "version", std::vector<int32_t>{1, 1});
  h5::Handle author = h5::require_group(file, "/h5md/author");
  h5::write_attr(author, "name", std::string("grantraj"));
  h5::Handle creator = h5::require_group(file, "/h5md/creator");
  h5::write_attr(creator, "name", std::string("grantraj"));
  h5::write_attr(creator, "version", std::string(kVersion));
}

bool is_trajectory(hid_t file) { return h5::exists(file, element_path("position/value")); }

TrajectoryWriter::TrajectoryWriter(hid_t file, const ParticleProperties& props, Fields fields,
                                   UnitSystem units, Chunking chunking)
    : file_(file), n_(props.size()), fields_(fields), units_(std::move(units)), chunk_(chunking) {
  write_h5md_header(file_);
  h5::Handle root = h5::require_group(file_, kRoot);
  const hsize_t n = n_;
  h5::write_dataset(root, "id", props.id, {n});
  h5::write_dataset(root, "species", props.species, {n});
  h5::write_dataset(root, "diameter", props.diameter, {n}, units_.length);
  h5::write_dataset(root, "mass", props.mass, {n}, units_.mass);
  elements_.emplace_back(file_, "position", H5T_NATIVE_DOUBLE, n_, units_.length, chunk_);
  elements_.emplace_back(file_, "image", H5T_NATIVE_INT32, n_, "", chunk_);
  if (fields_.velocity) elements_.emplace_back(file_, "velocity", H5T_NATIVE_DOUBLE, n_, units_.velocity(), chunk_);
  if (fields_.force) elements_.emplace_back(file_, "force", H5T_NATIVE_DOUBLE, n_, units_.force(), chunk_);
  if (fields_.angular_velocity)
    elements_.emplace_back(file_, "angular_velocity", H5T_NATIVE_DOUBLE, n_, units_.angular_velocity(), chunk_);
}

namespace {
// H5MD readers (MDAnalysis) convert the units of position, velocity, force and the
// particles' time, and refuse any they do not know, as they do grantraj's reduced d and
// tau: on those the unit is grantraj_unit; everywhere else it is H5MD's unit.
constexpr const char* kReaderUnit = "grantraj_unit";
const char* unit_attribute(const std::string& element) {
  return element == "position" || element == "velocity" || element == "force" ? kReaderUnit : "unit";
}
void write_time_unit(hid_t group, const std::string& unit) {
  if (unit.empty()) return;
  h5::Handle t = h5::open_dataset(group, "time");
  h5::write_attr(t, kReaderUnit, unit);
}
}  // namespace

ElementWriter::ElementWriter(hid_t file, std::string name, hid_t type, size_t n, const std::string& unit,
                             Chunking chunk)
    : name_(std::move(name)), type_(type), n_(n) {
  const Chunking def = default_chunking(n);
  if (chunk.frames == 0) chunk.frames = def.frames;
  if (chunk.particles == 0) chunk.particles = def.particles;
  chunk.particles = std::clamp<hsize_t>(chunk.particles, 1, std::max<size_t>(n, 1));
  h5::Handle g = h5::create_group(file, element_path(name_));
  const hsize_t dims[3] = {0, n_, 3};
  const hsize_t maxdims[3] = {H5S_UNLIMITED, n_, 3};
  h5::Handle space(H5Screate_simple(3, dims, maxdims));
  h5::Handle dcpl = h5::dataset_creation({chunk.frames, chunk.particles, 3});
  // Every element is written before it is read, so no fill values; and no chunk cache:
  // HDF5 then writes each frame's slab straight through instead of staging (and
  // zeroing) whole chunks (bench/README.md: 2-8x faster appends, no memory per row).
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER);
  h5::Handle dapl(H5Pcreate(H5P_DATASET_ACCESS));
  H5Pset_chunk_cache(dapl, 0, 0, 1.0);
  const hid_t d = H5Dcreate2(g, "value", type, space, H5P_DEFAULT, dcpl, dapl);
  if (d < 0) throw DataError("cannot create dataset", element_path(name_) + "/value");
  value_ = h5::Handle(d);
  if (!unit.empty()) h5::write_attr(value_, unit_attribute(name_), unit);
}

void ElementWriter::append(const void* data) {
  const hsize_t dims[3] = {frames_ + 1, n_, 3};
  if (H5Dset_extent(value_, dims) < 0) throw DataError("cannot extend", element_path(name_));
  h5::Handle fspace(H5Dget_space(value_));
  const hsize_t start[3] = {frames_, 0, 0}, count[3] = {1, n_, 3};
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
  h5::Handle mspace(H5Screate_simple(3, count, nullptr));
  if (n_ > 0 && H5Dwrite(value_, type_, mspace, fspace, H5P_DEFAULT, data) < 0)
    throw DataError("cannot write frame " + std::to_string(frames_), element_path(name_));
  ++frames_;
}

void ElementWriter::link_time(hid_t file) const {
  const std::string primary = element_path("position");
  share_link(file, primary + "/step", element_path(name_) + "/step");
  share_link(file, primary + "/time", element_path(name_) + "/time");
}

SeriesWriter::SeriesWriter(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t> row,
                           const std::string& unit)
    : type_(type), row_(std::move(row)) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{512};
  for (hsize_t r : row_) {
    dims.push_back(r);
    maxdims.push_back(r);
    chunk.push_back(r);
  }
  h5::Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()));
  h5::Handle dcpl = h5::dataset_creation(chunk);
  const hid_t d = H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (d < 0) throw DataError("cannot create dataset", h5::path_of(loc) + "/" + name);
  d_ = h5::Handle(d);
  if (!unit.empty()) h5::write_attr(d_, "unit", unit);
}

void SeriesWriter::append(const void* row) {
  std::vector<hsize_t> dims{rows_ + 1}, start{rows_}, count{1};
  for (hsize_t r : row_) {
    dims.push_back(r);
    start.push_back(0);
    count.push_back(r);
  }
  if (H5Dset_extent(d_, dims.data()) < 0) throw DataError("cannot extend", h5::path_of(d_));
  h5::Handle fspace(H5Dget_space(d_));
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  h5::Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  if (H5Dwrite(d_, type_, mspace, fspace, H5P_DEFAULT, row) < 0)
    throw DataError("cannot write row " + std::to_string(rows_), h5::path_of(d_));
  ++rows_;
}

namespace {

// The per-frame box and shear elements, in the order of TrajectoryWriter::series_ after
// step and time: path below /particles/all, row shape, and whether the values are integers.
struct TimeElement {
  const char* path;
  std::vector<hsize_t> row;
  bool integral;
};
const std::vector<TimeElement>& time_elements() {
  static const std::vector<TimeElement> e = {{"box/edges", {3, 3}, false},         {"box/origin", {3}, false},
                                             {"lees_edwards/offset", {}, false},   {"lees_edwards/strain", {}, false},
                                             {"lees_edwards/shear_rate", {}, false}, {"lees_edwards/flips", {}, true}};
  return e;
}

}  // namespace

std::string TrajectoryWriter::time_element_unit(size_t k) const {
  const std::string units[] = {units_.length, units_.length, units_.length, "1", units_.rate(), "1"};
  return units[k];
}

template <class WriteValue>
void TrajectoryWriter::write_time_elements(const ShearHistory& shear, WriteValue write_value) {
  // position/{step,time} exist; every other element links them (H5MD's shared time).
  const std::string primary = element_path("position");
  auto link_time = [&](const std::string& group) {
    h5::hard_link(file_, primary + "/step", group + "/step");
    h5::hard_link(file_, primary + "/time", group + "/time");
  };
  for (size_t i = 1; i < elements_.size(); ++i) elements_[i].link_time(file_);
  h5::Handle box = h5::create_group(file_, element_path("box"));
  h5::write_attr(box, "dimension", int64_t{3});
  std::vector<std::string> boundary;
  for (bool p : periodic_) boundary.emplace_back(p ? "periodic" : "none");
  h5::write_attr(box, "boundary", boundary);
  const auto& elements = time_elements();
  for (size_t k = 0; k < elements.size(); ++k) {
    if (k == 2) {
      h5::Handle le = h5::create_group(file_, element_path("lees_edwards"));
      h5::write_attr(le, "grantraj_extension",
                     std::string("simple shear: flow along `direction`, gradient along `normal`"));
      h5::write_scalar<int32_t>(le, "direction", shear.flow_axis);
      h5::write_scalar<int32_t>(le, "normal", shear.gradient_axis);
      h5::write_scalar<double>(le, "nominal_shear_rate", shear.nominal_rate, units_.rate());
    }
    const std::string path = element_path(elements[k].path);
    h5::Handle g = h5::create_group(file_, path);
    write_value(g, k);
    link_time(path);
    if (k == 1) h5::write_attr(g, "grantraj_extension", std::string("box origin (xlo, ylo, zlo); H5MD has none"));
  }
}

void TrajectoryWriter::write_incrementally(const ShearHistory& shear) {
  if (incremental_ || !steps_.empty())
    throw std::logic_error("write_incrementally: call it once, before appending");
  incremental_ = true;
  h5::write_attr(h5::open_group(file_, kRoot), kCompleteFrames, int64_t{0});
  h5::Handle pos = h5::open_group(file_, element_path("position"));
  series_.emplace_back(pos, "step", H5T_NATIVE_INT64, std::vector<hsize_t>{}, "");
  series_.emplace_back(pos, "time", H5T_NATIVE_DOUBLE, std::vector<hsize_t>{}, "");
  write_time_unit(pos, units_.time);
  write_time_elements(shear, [&](hid_t g, size_t k) {
    const TimeElement& e = time_elements()[k];
    series_.emplace_back(g, "value", e.integral ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, e.row, time_element_unit(k));
  });
}

void TrajectoryWriter::append(const Frame& f, const ShearSample& sh) {
  if (!incremental_)
    throw std::logic_error("TrajectoryWriter::append(frame, sample): not in incremental mode");
  write_elements(f);
  double edges[9], origin[3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) edges[3 * r + c] = f.box.edges(r, c);
  for (int c = 0; c < 3; ++c) origin[c] = f.box.origin[c];
  series_[0].append(&f.step);
  series_[1].append(&f.time);
  series_[2].append(edges);
  series_[3].append(origin);
  series_[4].append(&sh.offset);
  series_[5].append(&sh.strain);
  series_[6].append(&sh.rate);
  series_[7].append(&sh.flips);
  ++frames_;
}

void TrajectoryWriter::flush() {
  const auto flush_file = [&] {
    if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) throw DataError("cannot flush", h5::path_of(file_));
  };
  flush_file();
  if (!incremental_) return;
  // Counted only once the frames are on disk, and made durable by a second flush: the
  // count on disk never exceeds the frames written whole.
  h5::overwrite_attr(h5::open_group(file_, kRoot), kCompleteFrames, static_cast<int64_t>(frames_));
  flush_file();
}

void TrajectoryWriter::append(const Frame& f) {
  if (incremental_)
    throw std::logic_error("TrajectoryWriter::append: incremental mode needs the shear sample");
  write_elements(f);
  steps_.push_back(f.step);
  times_.push_back(f.time);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) edges_.push_back(f.box.edges(r, c));
  for (int c = 0; c < 3; ++c) origins_.push_back(f.box.origin[c]);
}

void TrajectoryWriter::write_elements(const Frame& f) {
  auto need = [&](const auto& v, const std::string& what) {
    if (v.size() != 3 * n_) throw std::logic_error("TrajectoryWriter::append: wrong size of " + what);
    return static_cast<const void*>(v.data());
  };
  for (ElementWriter& e : elements_) {
    const std::string& nm = e.name();
    if (nm == "position") e.append(need(f.position, nm));
    else if (nm == "image") e.append(need(f.image, nm));
    else if (nm == "velocity") e.append(need(f.velocity, nm));
    else if (nm == "force") e.append(need(f.force, nm));
    else e.append(need(f.angular_velocity, nm));
  }
}

void TrajectoryWriter::set_times(std::vector<double> times) {
  if (incremental_) throw std::logic_error("set_times: not in incremental mode");
  if (times.size() != steps_.size()) throw std::logic_error("set_times: wrong number of frames");
  times_ = std::move(times);
}

void TrajectoryWriter::finish(const ShearHistory& shear) {
  if (incremental_) {
    flush();
    return;
  }
  const hsize_t t = steps_.size();
  h5::Handle pos = h5::open_group(file_, element_path("position"));
  h5::write_dataset(pos, "step", steps_, {t});
  h5::write_dataset(pos, "time", times_, {t});
  write_time_unit(pos, units_.time);
  auto sized = [&](auto v, auto fill) {
    if (v.size() != t) v.assign(t, fill);
    return v;
  };
  write_time_elements(shear, [&](hid_t g, size_t k) {
    std::vector<hsize_t> dims{t};
    for (hsize_t r : time_elements()[k].row) dims.push_back(r);
    const std::string unit = time_element_unit(k);
    switch (k) {
      case 0: h5::write_dataset(g, "value", edges_, dims, unit); break;
      case 1: h5::write_dataset(g, "value", origins_, dims, unit); break;
      case 2: h5::write_dataset(g, "value", sized(shear.offset, 0.0), dims, unit); break;
      case 3: h5::write_dataset(g, "value", sized(shear.strain, 0.0), dims, unit); break;
      case 4: h5::write_dataset(g, "value", sized(shear.rate, 0.0), dims, unit); break;
      default: h5::write_dataset(g, "value", sized(shear.flips, int64_t{0}), dims, unit); break;
    }
  });
}

// ---------------------------------------------------------------------------------

TrajectoryReader::TrajectoryReader(hid_t file, std::string where) : file_(file), where_(std::move(where)) {
  if (!is_trajectory(file_))
    throw DataError("not a grantraj/H5MD trajectory (no /particles/all/position/value)", where_);
  h5::Handle pos = h5::open_dataset(file_, element_path("position/value"));
  const auto dims = h5::shape(pos);
  if (dims.size() != 3 || dims[2] != 3)
    throw DataError("position/value must have shape [T][N][3]", where_ + ":" + element_path("position/value"));
  frames_ = dims[0];
  n_ = dims[1];
  {
    h5::Handle root = h5::open_group(file_, kRoot);
    if (h5::has_attr(root, kCompleteFrames)) {
      const int64_t complete = h5::read_attr_int64(root, kCompleteFrames);
      if (complete < 0 || static_cast<hsize_t>(complete) > frames_)
        throw DataError(std::string(kCompleteFrames) + " = " + std::to_string(complete) + ", but position holds " +
                            std::to_string(frames_) + " frames",
                        where_ + ":" + kRoot);
      counted_ = true;
      frames_ = static_cast<size_t>(complete);
    }
  }
  auto need = [&](const std::string& p) {
    if (!h5::exists(file_, p)) throw DataError("missing dataset " + p, where_);
  };
  for (const char* p : {"position/step", "position/time", "box/edges/value", "id"}) need(element_path(p));
  step_ = h5::read_dataset<int64_t>(file_, element_path("position/step"));
  time_ = h5::read_dataset<double>(file_, element_path("position/time"));
  std::vector<hsize_t> ed;
  const auto edges = h5::read_dataset<double>(file_, element_path("box/edges/value"), &ed);
  if (!rows_match(step_.size()) || !rows_match(time_.size()) || ed.size() != 3 || !rows_match(ed[0]))
    throw DataError("step/time/box lengths differ from the number of frames", where_);
  step_.resize(frames_);
  time_.resize(frames_);
  std::vector<double> origins(frames_ * 3, 0.0);
  if (h5::exists(file_, element_path("box/origin/value"))) {
    std::vector<hsize_t> od;
    origins = h5::read_dataset<double>(file_, element_path("box/origin/value"), &od);
    if (od.size() != 2 || od[1] != 3 || !rows_match(od[0]))
      throw DataError("box/origin length differs from the number of frames", where_);
  }
  if (h5::exists(file_, element_path("box"))) {
    h5::Handle box(H5Gopen2(file_, element_path("box").c_str(), H5P_DEFAULT));
    if (h5::has_attr(box, "boundary")) {
      const auto b = h5::read_attr_strings(box, "boundary");
      if (b.size() != 3) throw DataError("box@boundary has " + std::to_string(b.size()) + " entries, not 3", where_);
      for (size_t a = 0; a < 3; ++a) periodic_[a] = b[a] != "none";
    }
  }
  boxes_.resize(frames_);
  for (size_t k = 0; k < frames_; ++k) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) boxes_[k].edges(r, c) = edges[9 * k + 3 * r + c];
    for (int c = 0; c < 3; ++c) boxes_[k].origin[c] = origins[3 * k + c];
  }
  props_.id = h5::read_dataset<int64_t>(file_, element_path("id"));
  auto opt = [&](const char* name, auto fill) {
    using T = decltype(fill);
    return h5::exists(file_, element_path(name)) ? h5::read_dataset<T>(file_, element_path(name))
                                                 : std::vector<T>(n_, fill);
  };
  props_.species = opt("species", int32_t{1});
  props_.diameter = opt("diameter", 1.0);
  props_.mass = opt("mass", 1.0);
  if (props_.id.size() != n_ || props_.diameter.size() != n_ || props_.mass.size() != n_)
    throw DataError("id/diameter/mass lengths differ from the number of particles", where_);
  const std::string le = element_path("lees_edwards");
  if (h5::exists(file_, le)) {
    shear_.flow_axis = h5::read_dataset<int32_t>(file_, le + "/direction").at(0);
    shear_.gradient_axis = h5::read_dataset<int32_t>(file_, le + "/normal").at(0);
    shear_.nominal_rate = h5::read_dataset<double>(file_, le + "/nominal_shear_rate").at(0);
    shear_.offset = h5::read_dataset<double>(file_, le + "/offset/value");
    shear_.strain = h5::read_dataset<double>(file_, le + "/strain/value");
    shear_.rate = h5::read_dataset<double>(file_, le + "/shear_rate/value");
    shear_.flips = h5::read_dataset<int64_t>(file_, le + "/flips/value");
    for (size_t len : {shear_.offset.size(), shear_.strain.size(), shear_.rate.size(), shear_.flips.size()})
      if (!rows_match(len)) throw DataError("lees_edwards lengths differ from the number of frames", where_ + ":" + le);
    shear_.offset.resize(frames_);
    shear_.strain.resize(frames_);
    shear_.rate.resize(frames_);
    shear_.flips.resize(frames_);
  }
}

bool TrajectoryReader::has(const std::string& field) const {
  return h5::exists(file_, element_path(field + "/value"));
}

UnitSystem units_of(hid_t file) {
  UnitSystem u;
  auto named = [&](const std::string& path, std::string& name) {
    if (!h5::exists(file, path)) return;
    h5::Handle d = h5::open_dataset(file, path);
    if (std::string v = h5::read_unit(d); !v.empty()) name = std::move(v);
  };
  named(element_path("position/value"), u.length);
  named(element_path("position/time"), u.time);
  named(element_path("mass"), u.mass);
  return u;
}

std::string TrajectoryReader::unit(const std::string& field) const {
  h5::Handle d = h5::open_dataset(file_, element_path(field + "/value"));
  return h5::read_unit(d);
}

hid_t TrajectoryReader::open_value(const std::string& field) const {
  auto it = open_.find(field);
  if (it != open_.end()) return it->second.get();
  if (!has(field)) throw DataError("the trajectory has no " + field, where_ + ":" + element_path(field));
  // Kept open with no chunk cache: reopening per read would start an empty cache and
  // load whole chunks for every slab (bench/README.md: 5-12x on frame reads).
  h5::Handle dapl(H5Pcopy(h5::dataset_access()));
  H5Pset_chunk_cache(dapl, 0, 0, 1.0);
  const hid_t id = H5Dopen2(file_, element_path(field + "/value").c_str(), dapl);
  if (id < 0) throw DataError("cannot open dataset", where_ + ":" + element_path(field + "/value"));
  h5::Handle d(id);
  const auto dims = h5::shape(d);
  if (dims.size() != 3 || !rows_match(dims[0]) || dims[1] != n_ || dims[2] != 3)
    throw DataError(field + " is not a [T][N][3] element of this trajectory", where_ + ":" + element_path(field));
  return open_.emplace(field, std::move(d)).first->second.get();
}

void TrajectoryReader::read_frame(const std::string& field, size_t k, double* out) const {
  if (n_ == 0) return;
  h5::read_slab(open_value(field), {k, 0, 0}, {1, n_, 3}, out);
}
void TrajectoryReader::read_frame(const std::string& field, size_t k, int32_t* out) const {
  if (n_ == 0) return;
  h5::read_slab(open_value(field), {k, 0, 0}, {1, n_, 3}, out);
}
void TrajectoryReader::read_particles(const std::string& field, size_t p0, size_t p1, double* out) const {
  read_particles(field, 0, frames_, 1, p0, p1, out);
}
void TrajectoryReader::read_particles(const std::string& field, size_t p0, size_t p1, int32_t* out) const {
  if (p1 <= p0 || frames_ == 0) return;
  h5::read_slab(open_value(field), {0, p0, 0}, {frames_, p1 - p0, 3}, out);
}

void TrajectoryReader::read_particles(const std::string& field, size_t first, size_t count, size_t every,
                                      size_t p0, size_t p1, double* out) const {
  if (p1 <= p0 || count == 0) return;
  if (every == 0 || first + (count - 1) * every >= frames_)
    throw DataError("frames " + std::to_string(first) + " + k " + std::to_string(every) + ", k < " +
                        std::to_string(count) + ", are not all in the trajectory's " + std::to_string(frames_),
                    where_);
  h5::read_slab(open_value(field), {first, p0, 0}, {count, p1 - p0, 3}, out, {every, 1, 1});
}

size_t TrajectoryReader::particle_chunk(const std::string& field) const {
  h5::Handle dcpl(H5Dget_create_plist(open_value(field)));
  hsize_t chunk[3] = {0, 0, 0};
  if (H5Pget_layout(dcpl) != H5D_CHUNKED || H5Pget_chunk(dcpl, 3, chunk) != 3 || chunk[1] == 0) return n_;
  return static_cast<size_t>(chunk[1]);
}

Frame TrajectoryReader::frame(size_t k) const {
  if (k >= frames_) throw DataError("frame " + std::to_string(k) + " out of range", where_);
  Frame f;
  f.step = step_[k];
  f.time = time_[k];
  f.box = boxes_[k];
  f.position.resize(3 * n_);
  f.image.resize(3 * n_);
  read_frame("position", k, f.position.data());
  read_frame("image", k, f.image.data());
  for (auto [name, vec] : {std::pair{"velocity", &f.velocity}, std::pair{"force", &f.force},
                           std::pair{"angular_velocity", &f.angular_velocity}}) {
    if (!has(name)) continue;
    vec->resize(3 * n_);
    read_frame(name, k, vec->data());
  }
  return f;
}

}  // namespace grantraj::io
