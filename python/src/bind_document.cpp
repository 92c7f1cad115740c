// Documents: any grantraj HDF5 document read as numpy arrays (datasets, attributes,
// results and observables, through external links as the tools follow them).
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/layout.hpp"
#include "grantraj/io/links.hpp"

namespace grantraj::python {

namespace {

//! numpy's dtype for an HDF5 integer or float type; DataError for others.
py::dtype dtype_of(hid_t type, const std::string& where) {
  const H5T_class_t cls = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  if (cls == H5T_FLOAT && (size == 4 || size == 8)) return py::dtype(size == 8 ? "float64" : "float32");
  if (cls == H5T_INTEGER && (size == 1 || size == 2 || size == 4 || size == 8)) {
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    return py::dtype((is_signed ? "int" : "uint") + std::to_string(8 * size));
  }
  throw DataError("a type numpy reading is not offered for (neither number nor string)", where);
}

hid_t native_of(const py::dtype& dt) {
  const char kind = dt.kind();
  const auto size = static_cast<size_t>(dt.itemsize());
  if (kind == 'f') return size == 8 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
  if (kind == 'i') return size == 1 ? H5T_NATIVE_INT8 : size == 2 ? H5T_NATIVE_INT16 : size == 4 ? H5T_NATIVE_INT32 : H5T_NATIVE_INT64;
  return size == 1 ? H5T_NATIVE_UINT8 : size == 2 ? H5T_NATIVE_UINT16 : size == 4 ? H5T_NATIVE_UINT32 : H5T_NATIVE_UINT64;
}

//! A dataset's or attribute's value: an array, or a str for a scalar string. `read(mem_type,
//! buffer)` reads the whole object.
template <class Read>
py::object value_of(hid_t type, hid_t space, const std::string& where, Read read) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  if (H5Tget_class(type) == H5T_STRING) {
    if (rank != 0) throw DataError("string arrays are not read here (use h5py)", where);
    if (H5Tis_variable_str(type) > 0) {
      char* s = nullptr;
      h5::Handle mem(H5Tcopy(H5T_C_S1));
      H5Tset_size(mem, H5T_VARIABLE);
      H5Tset_cset(mem, H5Tget_cset(type));  // no conversion between ASCII and UTF-8
      if (read(mem.get(), &s) < 0) throw DataError("cannot read the string", where);
      std::string out = s ? s : "";
      H5free_memory(s);
      return py::str(out);
    }
    std::string out(H5Tget_size(type), '\0');
    h5::Handle mem(H5Tcopy(type));
    if (read(mem.get(), out.data()) < 0) throw DataError("cannot read the string", where);
    return py::str(out.c_str());
  }
  const py::dtype dt = dtype_of(type, where);
  std::vector<py::ssize_t> shape(dims.begin(), dims.end());
  py::array a(dt, shape);
  if (read(native_of(dt), a.mutable_data()) < 0) throw DataError("cannot read", where);
  if (shape.empty()) return a[py::tuple()];  // a numpy scalar, as h5py's ds[()] gives
  return a;
}

class Document {
 public:
  explicit Document(const std::string& path) : doc_(io::InputDocument::open(path)) {}
  const std::string& name() const { return doc_.name(); }
  hid_t file() const { return doc_.file(); }

  py::object read(const std::string& path) const {
    const std::string where = name() + ":" + path;
    h5::Handle d = h5::open_dataset(file(), path);
    h5::Handle type(H5Dget_type(d)), space(H5Dget_space(d));
    return value_of(type, space, where,
                    [&](hid_t mem, void* buf) { return H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); });
  }

  py::dict attrs(const std::string& path) const {
    const std::string where = name() + ":" + path;
    if (!h5::exists(file(), path) && path != "/") throw DataError("no such object", where);
    h5::Handle obj(H5Oopen(file(), path.c_str(), H5P_DEFAULT));
    if (!obj.valid()) throw DataError("cannot open", where);
    py::dict out;
    H5O_info_t info;
    H5Oget_info2(obj, &info, H5O_INFO_NUM_ATTRS);
    for (hsize_t i = 0; i < info.num_attrs; ++i) {
      h5::Handle a(H5Aopen_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT));
      std::string key(static_cast<size_t>(H5Aget_name(a, 0, nullptr)), '\0');
      H5Aget_name(a, key.size() + 1, key.data());
      h5::Handle type(H5Aget_type(a)), space(H5Aget_space(a));
      out[py::str(key)] = value_of(type, space, where + "@" + key,
                                   [&](hid_t mem, void* buf) { return H5Aread(a, mem, buf); });
    }
    return out;
  }

  //! Every dataset under `group` (through links), keyed by its path relative to it.
  py::dict group(const std::string& group) const {
    py::dict out;
    const std::string prefix = group + "/";
    for (const std::string& p : io::dataset_paths(file()))
      if (p.rfind(prefix, 0) == 0) out[py::str(p.substr(prefix.size()))] = read(p);
    if (out.empty()) throw DataError("no datasets under " + group, name());
    return out;
  }

  py::dict analysis(const std::string& result) const { return group(io::result_group(file(), result)); }

  py::object observable(const std::string& obs) const {
    const std::string p = io::generator_observable(file(), obs);
    if (p.empty()) throw DataError("no observable " + obs + " (/observables/" + obs + "/value)", name());
    return read(p);
  }

  std::vector<std::string> datasets() const { return io::dataset_paths(file()); }
  bool contains(const std::string& path) const { return h5::exists(file(), path); }
  std::string unit(const std::string& path) const {
    h5::Handle d = h5::open_dataset(file(), path);
    return h5::read_unit(d);
  }

 private:
  io::InputDocument doc_;
};

}  // namespace

void bind_document(py::module_& m) {
  py::class_<Document>(m, "Document", R"(Any grantraj HDF5 document (trajectory or analysis).

Document(path) opens it read-only, checking that the files it refers to (external
links, as a derived document carries its input) exist. Values come as numpy arrays,
scalar strings as str.)")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("name", &Document::name, "the file's name (str)")
      .def("read", &Document::read, py::arg("path"), "the dataset at PATH (through links)")
      .def("attrs", &Document::attrs, py::arg("path") = "/", "the attributes of the object at PATH, as a dict")
      .def("unit", &Document::unit, py::arg("path"), "the dataset's `unit` attribute")
      .def("datasets", &Document::datasets, "every dataset path reachable through links, in name order")
      .def("group", &Document::group, py::arg("group"), "every dataset under GROUP, keyed by relative path")
      .def("analysis", &Document::analysis, py::arg("name"),
           "the datasets of the result NAME (/analysis/NAME), e.g. 'diffusion', 'velocity', 'spectrum'")
      .def("observable", &Document::observable, py::arg("name"),
           "the generator's per-frame observable NAME (/observables/NAME/value), e.g. 'coordination'")
      .def("__contains__", &Document::contains, py::arg("path"));
}

}  // namespace grantraj::python
