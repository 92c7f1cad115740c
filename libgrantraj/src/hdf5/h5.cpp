#include "grantraj/hdf5/h5.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <string_view>

#include "grantraj/error.hpp"

namespace grantraj::h5 {

Handle::Handle(hid_t id) : id_(id) {}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: H5Idec_ref(id_); break;
  }
  id_ = H5I_INVALID_HID;
}

namespace {
constexpr const char* kUnknownReason = "HDF5 write failed";
thread_local std::string t_write_reason;  // of this thread's last failed write

// The system's reason in a sec2 driver message: "..., errno = 28, error message = 'No
// space left on device', ...".
std::string reason_in(const char* desc) {
  static constexpr std::string_view key = "error message = '";
  const std::string_view d(desc ? desc : "");
  const size_t a = d.find(key);
  const size_t b = a == d.npos ? d.npos : d.find('\'', a + key.size());
  return b == d.npos ? std::string() : std::string(d.substr(a + key.size(), b - a - key.size()));
}

struct ReasonSearch {
  bool writes_only;
  std::string reason;
};
herr_t find_reason(unsigned, const H5E_error2_t* e, void* data) {
  auto* s = static_cast<ReasonSearch*>(data);
  // A write, or the truncate that extends the file at a flush.
  const bool write = e->maj_num == H5E_IO && (e->min_num == H5E_WRITEERROR || e->min_num == H5E_SEEKERROR);
  if (s->writes_only && !write) return 0;
  s->reason = reason_in(e->desc);
  return s->reason.empty() ? 0 : 1;  // 1 ends the walk
}
std::string reason_on(hid_t stack, bool writes_only) {
  ReasonSearch s{writes_only, {}};
  H5Ewalk2(stack, H5E_WALK_UPWARD, find_reason, &s);
  return s.reason;
}

// The automatic error handler: prints nothing, keeps a failed write's reason before the
// next API call (a Handle closed while unwinding) clears the stack.
herr_t record_write_reason(hid_t stack, void*) {
  if (std::string r = reason_on(stack, true); !r.empty()) t_write_reason = std::move(r);
  return 0;
}

std::string file_name(hid_t loc) {
  std::string file(256, '\0');
  const ssize_t n = H5Fget_name(loc, file.data(), file.size());
  file.resize(n > 0 ? static_cast<size_t>(std::min<ssize_t>(n, 255)) : 0);
  return file;
}
std::string object_name(hid_t loc) {
  std::string obj(512, '\0');
  const ssize_t n = H5Iget_name(loc, obj.data(), obj.size());
  obj.resize(n > 0 ? static_cast<size_t>(std::min<ssize_t>(n, 511)) : 0);
  return obj == "/" ? std::string() : obj;
}
//! "file:/object/name"; `name` relative to loc, or absolute.
std::string where_of(hid_t loc, const std::string& name) {
  const std::string obj = name.empty()     ? object_name(loc)
                          : name[0] == '/' ? name
                                           : object_name(loc) + "/" + name;
  return file_name(loc) + ":" + obj;
}

// Any failure gets the system's reason when one is known (HDF5 writes metadata whenever
// its cache evicts, so even an open can hit a full disk); a write always names one.
DataError failure(const std::string& what, hid_t loc, const std::string& name, bool write) {
  const std::string reason = system_error_message();  // first: where_of's calls clear the stack
  const std::string where = where_of(loc, name);
  if (reason.empty() && !write) return DataError(what, where);
  return DataError(what + ": " + (reason.empty() ? kUnknownReason : reason), where);
}
Handle checked(hid_t id, const std::string& what, hid_t loc, const std::string& name) {
  if (id < 0) throw failure(what, loc, name, false);
  return Handle(id);
}
void check(herr_t rc, const std::string& what, hid_t loc, const std::string& name = {}) {
  if (rc < 0) throw failure(what, loc, name, false);
}
void check_write(herr_t rc, const std::string& what, hid_t loc, const std::string& name = {}) {
  if (rc < 0) throw failure(what, loc, name, true);
}
}  // namespace

void silence_library_errors() {
  H5Eset_auto2(H5E_DEFAULT, record_write_reason, nullptr);
  t_write_reason.clear();
}

void prepare_program() {
  H5dont_atexit();  // before the first call that initialises the library
  silence_library_errors();
}

std::string system_error_message() {
  std::string r = reason_on(H5E_DEFAULT, false);
  return r.empty() ? t_write_reason : r;
}

DataError write_error(const std::string& what, const std::string& where) {
  const std::string r = system_error_message();
  return DataError(what + ": " + (r.empty() ? kUnknownReason : r), where);
}

DataError as_write_error(const DataError& e, const std::string& output) {
  const std::string r = system_error_message();
  if (r.empty()) return e;
  if (e.where() == output) {
    const std::string_view what = e.what();
    return what.ends_with(r) ? e : DataError(std::string(what) + ": " + r, output);
  }
  // where is "file:/object" (h5.cpp) or "/object" (the H5MD writers)
  const std::string& w = e.where();
  const size_t at = w.rfind(":/");
  std::string object = at != w.npos ? w.substr(at + 1) : !w.empty() && w[0] == '/' ? w : "";
  if (object.empty()) object = "the document";
  return DataError("cannot write " + object + ": " + r, output);
}

namespace {
hid_t read_only_links(hid_t cls) {
  const hid_t p = H5Pcreate(cls);
  H5Pset_elink_acc_flags(p, H5F_ACC_RDONLY);
  return p;  // kept for the process's life
}
}  // namespace

hid_t link_access() {
  static const hid_t p = read_only_links(H5P_LINK_ACCESS);
  return p;
}
hid_t group_access() {
  static const hid_t p = read_only_links(H5P_GROUP_ACCESS);
  return p;
}
hid_t dataset_access() {
  static const hid_t p = read_only_links(H5P_DATASET_ACCESS);
  return p;
}

std::string path_of(hid_t loc) { return where_of(loc, {}); }

bool exists(hid_t loc, const std::string& path) {
  std::string partial;
  size_t pos = 0;
  if (!path.empty() && path[0] == '/') {
    partial = "/";
    pos = 1;
  }
  while (pos <= path.size()) {
    size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    if (next > pos) {
      if (!partial.empty() && partial.back() != '/') partial += '/';
      partial += path.substr(pos, next - pos);
      if (H5Lexists(loc, partial.c_str(), link_access()) <= 0) return false;
      if (H5Oexists_by_name(loc, partial.c_str(), link_access()) <= 0) return false;
    }
    pos = next + 1;
  }
  return true;
}

Handle group_creation() {
  Handle p(H5Pcreate(H5P_GROUP_CREATE));
  H5Pset_obj_track_times(p, false);
  return p;
}

Handle dataset_creation(const std::vector<hsize_t>& chunk) {
  Handle p(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_obj_track_times(p, false);
  if (!chunk.empty()) H5Pset_chunk(p, static_cast<int>(chunk.size()), chunk.data());
  return p;
}

Handle open_group(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) throw DataError("missing group " + path, path_of(loc));
  return checked(H5Gopen2(loc, path.c_str(), group_access()), "cannot open group", loc, path);
}

Handle create_group(hid_t loc, const std::string& path) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  Handle gcpl = group_creation();
  return checked(H5Gcreate2(loc, path.c_str(), lcpl, gcpl, H5P_DEFAULT), "cannot create group",
                 loc, path);
}

Handle require_group(hid_t loc, const std::string& path) {
  return exists(loc, path) ? open_group(loc, path) : create_group(loc, path);
}

Handle open_dataset(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) throw DataError("missing dataset " + path, path_of(loc));
  return checked(H5Dopen2(loc, path.c_str(), dataset_access()), "cannot open dataset", loc, path);
}

std::vector<hsize_t> shape(hid_t dataset) {
  Handle space(H5Dget_space(dataset));
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::string read_unit(hid_t obj) {
  for (const char* name : {"unit", "grantraj_unit"})
    if (has_attr(obj, name)) return read_attr_string(obj, name);
  return {};
}

void hard_link(hid_t loc, const std::string& target, const std::string& link) {
  check(H5Lcreate_hard(loc, target.c_str(), loc, link.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        "cannot link " + target, loc, link);
}

namespace {
void write_attr_raw(hid_t loc, const std::string& name, hid_t type, hid_t space, const void* buf) {
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  Handle a = checked(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                     "cannot create attribute " + name, loc, "");
  check_write(H5Awrite(a, type, buf), "cannot write attribute " + name, loc);
}
// Variable-length UTF-8: h5py returns str (not bytes), h5dump prints it plainly.
Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}
}  // namespace

void write_attr(hid_t loc, const std::string& name, const std::string& value) {
  Handle t = string_type();
  Handle s(H5Screate(H5S_SCALAR));
  const char* p = value.c_str();
  write_attr_raw(loc, name, t, s, &p);
}

void write_attr(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  Handle t = string_type();
  const hsize_t n = values.size();
  Handle s(H5Screate_simple(1, &n, nullptr));
  write_attr_raw(loc, name, t, s, ptrs.data());
}

void write_attr(hid_t loc, const std::string& name, double value) {
  Handle s(H5Screate(H5S_SCALAR));
  write_attr_raw(loc, name, H5T_NATIVE_DOUBLE, s, &value);
}

void write_attr(hid_t loc, const std::string& name, int64_t value) {
  Handle s(H5Screate(H5S_SCALAR));
  write_attr_raw(loc, name, H5T_NATIVE_INT64, s, &value);
}

void write_attr(hid_t loc, const std::string& name, const std::vector<int32_t>& values) {
  const hsize_t n = values.size();
  Handle s(H5Screate_simple(1, &n, nullptr));
  write_attr_raw(loc, name, H5T_NATIVE_INT32, s, values.data());
}

bool has_attr(hid_t loc, const std::string& name) { return H5Aexists(loc, name.c_str()) > 0; }

std::string read_attr_string(hid_t loc, const std::string& name) {
  if (!has_attr(loc, name)) throw DataError("missing attribute " + name, path_of(loc));
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  Handle t(H5Aget_type(a));
  if (H5Tget_class(t) != H5T_STRING) throw DataError("attribute " + name + " is not a string", path_of(loc));
  Handle space(H5Aget_space(a));
  if (H5Sget_simple_extent_npoints(space) != 1)
    throw DataError("attribute " + name + " is not a scalar string", path_of(loc));
  if (H5Tis_variable_str(t) > 0) {
    char* p = nullptr;  // read with the file's own type: HDF5 cannot convert ASCII <-> UTF-8
    check(H5Aread(a, t, &p), "cannot read attribute " + name, loc);
    std::string out = p ? p : "";
    H5free_memory(p);
    return out;
  }
  std::string out(H5Tget_size(t), '\0');
  check(H5Aread(a, t, out.data()), "cannot read attribute " + name, loc);
  out.resize(std::strlen(out.c_str()));
  return out;
}

std::vector<std::string> read_attr_strings(hid_t loc, const std::string& name) {
  if (!has_attr(loc, name)) throw DataError("missing attribute " + name, path_of(loc));
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  Handle t(H5Aget_type(a));
  if (H5Tget_class(t) != H5T_STRING) throw DataError("attribute " + name + " is not a string", path_of(loc));
  Handle space(H5Aget_space(a));
  const size_t n = static_cast<size_t>(H5Sget_simple_extent_npoints(space));
  std::vector<std::string> out;
  if (H5Tis_variable_str(t) > 0) {
    std::vector<char*> p(n, nullptr);
    check(H5Aread(a, t, p.data()), "cannot read attribute " + name, loc);
    for (char* s : p) {
      out.emplace_back(s ? s : "");
      H5free_memory(s);
    }
    return out;
  }
  const size_t w = H5Tget_size(t);
  std::string buf(n * w, '\0');
  check(H5Aread(a, t, buf.data()), "cannot read attribute " + name, loc);
  for (size_t i = 0; i < n; ++i) out.emplace_back(std::string(buf.data() + i * w, w).c_str());
  return out;
}

int64_t read_attr_int64(hid_t loc, const std::string& name) {
  if (!has_attr(loc, name)) throw DataError("missing attribute " + name, path_of(loc));
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  Handle t(H5Aget_type(a));
  Handle space(H5Aget_space(a));
  if (H5Tget_class(t) != H5T_INTEGER || H5Sget_simple_extent_npoints(space) != 1)
    throw DataError("attribute " + name + " is not a scalar integer", path_of(loc));
  int64_t v = 0;
  check(H5Aread(a, H5T_NATIVE_INT64, &v), "cannot read attribute " + name, loc);
  return v;
}

void overwrite_attr(hid_t loc, const std::string& name, int64_t value) {
  if (!has_attr(loc, name)) throw std::logic_error("overwrite_attr: no attribute " + name);
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  check_write(H5Awrite(a, H5T_NATIVE_INT64, &value), "cannot write attribute " + name, loc);
}

template <class T>
void write_dataset(hid_t loc, const std::string& name, const std::vector<T>& data,
                   const std::vector<hsize_t>& dims, const std::string& unit) {
  const hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  if (n != data.size()) throw std::logic_error("write_dataset: size mismatch for " + name);
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                            : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dcpl = dataset_creation();
  Handle d = checked(H5Dcreate2(loc, name.c_str(), native_type<T>(), space, H5P_DEFAULT, dcpl,
                                H5P_DEFAULT),
                     "cannot create dataset", loc, name);
  if (n > 0)
    check_write(H5Dwrite(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
                "cannot write dataset", loc, name);
  if (!unit.empty()) write_attr(d, "unit", unit);
}

template <class T>
void write_scalar(hid_t loc, const std::string& name, T value, const std::string& unit) {
  write_dataset<T>(loc, name, std::vector<T>{value}, {}, unit);
}

void write_string(hid_t loc, const std::string& name, const std::string& value) {
  Handle t = string_type();
  Handle s(H5Screate(H5S_SCALAR));
  Handle dcpl = dataset_creation();
  Handle d = checked(H5Dcreate2(loc, name.c_str(), t, s, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                     "cannot create dataset", loc, name);
  const char* p = value.c_str();
  // A small conversion buffer: the default 1 MiB is calloc'ed on every string write.
  Handle dxpl(H5Pcreate(H5P_DATASET_XFER));
  H5Pset_buffer(dxpl, 4096, nullptr, nullptr);
  check_write(H5Dwrite(d, t, H5S_ALL, H5S_ALL, dxpl, &p), "cannot write", loc, name);
}

template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& name, std::vector<hsize_t>* dims_out,
                            int rank) {
  Handle d = open_dataset(loc, name);
  std::vector<hsize_t> dims = shape(d);
  if (rank >= 0 && static_cast<int>(dims.size()) != rank)
    throw DataError("dataset has rank " + std::to_string(dims.size()) + ", expected " +
                        std::to_string(rank),
                    path_of(d));
  Handle t(H5Dget_type(d));
  const H5T_class_t cls = H5Tget_class(t);
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw DataError("dataset is not numeric", path_of(d));
  const hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  std::vector<T> out(n);
  if (n > 0)
    check(H5Dread(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
          "cannot read dataset", d);
  if (dims_out) *dims_out = dims;
  return out;
}

template <class T>
void read_slab(hid_t dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
               T* out, const std::vector<hsize_t>& stride) {
  Handle fspace(H5Dget_space(dataset));
  check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), stride.empty() ? nullptr : stride.data(),
                            count.data(), nullptr),
        "bad hyperslab", dataset);
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  check(H5Dread(dataset, native_type<T>(), mspace, fspace, H5P_DEFAULT, out), "cannot read",
        dataset);
}

template <class T>
void write_slab(hid_t dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
                const T* in) {
  Handle fspace(H5Dget_space(dataset));
  check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "bad hyperslab", dataset);
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
  check_write(H5Dwrite(dataset, native_type<T>(), mspace, fspace, H5P_DEFAULT, in), "cannot write",
              dataset);
}

#define GRANTRAJ_H5_INSTANTIATE(T)                                                               \
  template void write_dataset<T>(hid_t, const std::string&, const std::vector<T>&,              \
                                 const std::vector<hsize_t>&, const std::string&);              \
  template void write_scalar<T>(hid_t, const std::string&, T, const std::string&);              \
  template std::vector<T> read_dataset<T>(hid_t, const std::string&, std::vector<hsize_t>*, int); \
  template void read_slab<T>(hid_t, const std::vector<hsize_t>&, const std::vector<hsize_t>&, T*, \
                             const std::vector<hsize_t>&);                                     \
  template void write_slab<T>(hid_t, const std::vector<hsize_t>&, const std::vector<hsize_t>&,   \
                              const T*);
GRANTRAJ_H5_INSTANTIATE(double)
GRANTRAJ_H5_INSTANTIATE(float)
GRANTRAJ_H5_INSTANTIATE(int32_t)
GRANTRAJ_H5_INSTANTIATE(int64_t)
GRANTRAJ_H5_INSTANTIATE(uint8_t)  // byte images (generator checkpoints)
#undef GRANTRAJ_H5_INSTANTIATE

}  // namespace grantraj::h5
