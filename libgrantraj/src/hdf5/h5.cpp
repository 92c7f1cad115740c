#include "grantraj/hdf5/h5.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>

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
Handle checked(hid_t id, const std::string& what, hid_t loc, const std::string& name) {
  if (id < 0) throw DataError(what, path_of(loc) + (name.empty() ? "" : "/" + name));
  return Handle(id);
}
void check(herr_t rc, const std::string& what, hid_t loc, const std::string& name = {}) {
  if (rc < 0) throw DataError(what, path_of(loc) + (name.empty() ? "" : "/" + name));
}
}  // namespace

void silence_library_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string path_of(hid_t loc) {
  std::string file(256, '\0');
  ssize_t n = H5Fget_name(loc, file.data(), file.size());
  file.resize(n > 0 ? static_cast<size_t>(std::min<ssize_t>(n, 255)) : 0);
  std::string obj(512, '\0');
  n = H5Iget_name(loc, obj.data(), obj.size());
  obj.resize(n > 0 ? static_cast<size_t>(std::min<ssize_t>(n, 511)) : 0);
  if (obj == "/") obj.clear();
  return file + ":" + obj;
}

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
      if (H5Lexists(loc, partial.c_str(), H5P_DEFAULT) <= 0) return false;
      if (H5Oexists_by_name(loc, partial.c_str(), H5P_DEFAULT) <= 0) return false;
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
  return checked(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), "cannot open group", loc, path);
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
  return checked(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "cannot open dataset", loc, path);
}

std::vector<hsize_t> shape(hid_t dataset) {
  Handle space(H5Dget_space(dataset));
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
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
  check(H5Awrite(a, type, buf), "cannot write attribute " + name, loc);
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

double read_attr_double(hid_t loc, const std::string& name) {
  if (!has_attr(loc, name)) throw DataError("missing attribute " + name, path_of(loc));
  Handle a(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  double v = 0;
  check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), "cannot read attribute " + name, loc);
  return v;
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
  check(H5Awrite(a, H5T_NATIVE_INT64, &value), "cannot write attribute " + name, loc);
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
    check(H5Dwrite(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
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
  check(H5Dwrite(d, t, H5S_ALL, H5S_ALL, dxpl, &p), "cannot write", loc, name);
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
               T* out) {
  Handle fspace(H5Dget_space(dataset));
  check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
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
  check(H5Dwrite(dataset, native_type<T>(), mspace, fspace, H5P_DEFAULT, in), "cannot write",
        dataset);
}

#define GRANTRAJ_H5_INSTANTIATE(T)                                                               \
  template void write_dataset<T>(hid_t, const std::string&, const std::vector<T>&,              \
                                 const std::vector<hsize_t>&, const std::string&);              \
  template void write_scalar<T>(hid_t, const std::string&, T, const std::string&);              \
  template std::vector<T> read_dataset<T>(hid_t, const std::string&, std::vector<hsize_t>*, int); \
  template void read_slab<T>(hid_t, const std::vector<hsize_t>&, const std::vector<hsize_t>&, T*); \
  template void write_slab<T>(hid_t, const std::vector<hsize_t>&, const std::vector<hsize_t>&,   \
                              const T*);
GRANTRAJ_H5_INSTANTIATE(double)
GRANTRAJ_H5_INSTANTIATE(float)
GRANTRAJ_H5_INSTANTIATE(int32_t)
GRANTRAJ_H5_INSTANTIATE(int64_t)
#undef GRANTRAJ_H5_INSTANTIATE

}  // namespace grantraj::h5
