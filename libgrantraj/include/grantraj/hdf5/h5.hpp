// Thin RAII layer over the HDF5 C API: handles that close themselves, typed dataset
// and attribute I/O, and errors that name the object. Object times are never tracked,
// so the same content gives the same bytes.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grantraj/error.hpp"

namespace grantraj::h5 {

//! Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id);
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: handles are used where hid_t is
  bool valid() const { return id_ >= 0; }
  //! Gives up ownership without closing (the caller closes and checks the result).
  hid_t release() {
    const hid_t id = id_;
    id_ = H5I_INVALID_HID;
    return id;
  }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

template <class T> hid_t native_type();
template <> inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <> inline hid_t native_type<int32_t>() { return H5T_NATIVE_INT32; }
template <> inline hid_t native_type<int64_t>() { return H5T_NATIVE_INT64; }
template <> inline hid_t native_type<uint64_t>() { return H5T_NATIVE_UINT64; }
template <> inline hid_t native_type<uint8_t>() { return H5T_NATIVE_UINT8; }

//! We report errors ourselves: turns off this thread's automatic error printing and
//! records instead the system reason of each failed write (forgetting earlier ones).
void silence_library_errors();

//! For a program's main, before any other HDF5 call. HDF5 1.10 frees a file whose
//! H5Fclose failed (a write error at close) but keeps its id, and its exit-time cleanup
//! closes that id again and crashes: skip that cleanup (our files are closed explicitly).
void prepare_program();

//! The system's reason for the failed HDF5 write (the sec2 driver's "error message", e.g.
//! "No space left on device"): from this thread's error stack, else the last one recorded
//! since silence_library_errors() (the next HDF5 call clears the stack); "" if none.
std::string system_error_message();
//! DataError(what + ": " + system_error_message(), where), "HDF5 write failed" standing in
//! for an unknown reason. Call it right after the failing call.
DataError write_error(const std::string& what, const std::string& where);
//! `e` as a failure to write the document `output` when a write failed for a system
//! reason: "cannot write OBJECT: REASON" at `output`, OBJECT the HDF5 path in e's where
//! (an error that already names `output` only gains the reason); otherwise e itself.
DataError as_write_error(const DataError& e, const std::string& output);

//! Access lists under which external links open their files read-only. By default HDF5
//! opens a link's file with the flags of the file holding the link, which for an output
//! or a spool is read-write: it would lock a source that other stages are reading.
hid_t link_access();
hid_t group_access();
hid_t dataset_access();

//! Full HDF5 path of an object, for messages.
std::string path_of(hid_t loc);
bool exists(hid_t loc, const std::string& path);  //!< every component checked
Handle open_group(hid_t loc, const std::string& path);
Handle create_group(hid_t loc, const std::string& path);  //!< intermediate groups too
Handle require_group(hid_t loc, const std::string& path);  //!< open or create
Handle open_dataset(hid_t loc, const std::string& path);
std::vector<hsize_t> shape(hid_t dataset);
void hard_link(hid_t loc, const std::string& target, const std::string& link);
//! An object's unit: its `unit` attribute, else `grantraj_unit` (where H5MD readers
//! would refuse a reduced unit: docs/file-format.md, "Units"), else "".
std::string read_unit(hid_t obj);

// Attributes (scalar or 1-D).
void write_attr(hid_t loc, const std::string& name, const std::string& value);
void write_attr(hid_t loc, const std::string& name, const std::vector<std::string>& values);
void write_attr(hid_t loc, const std::string& name, double value);
void write_attr(hid_t loc, const std::string& name, int64_t value);
void write_attr(hid_t loc, const std::string& name, const std::vector<int32_t>& values);
bool has_attr(hid_t loc, const std::string& name);
std::string read_attr_string(hid_t loc, const std::string& name);
//! A 1-D string array attribute (variable or fixed length).
std::vector<std::string> read_attr_strings(hid_t loc, const std::string& name);
int64_t read_attr_int64(hid_t loc, const std::string& name);
//! Rewrites an existing scalar integer attribute in place (no delete and re-create: a
//! crash-safe file's commit count must never be missing on disk).
void overwrite_attr(hid_t loc, const std::string& name, int64_t value);

//! Creation property list that does not record object times.
Handle dataset_creation(const std::vector<hsize_t>& chunk = {});
Handle group_creation();

//! Writes a whole fixed-size dataset; `unit` (if not empty) becomes its `unit` attribute.
template <class T>
void write_dataset(hid_t loc, const std::string& name, const std::vector<T>& data,
                   const std::vector<hsize_t>& dims, const std::string& unit = {});
template <class T>
void write_scalar(hid_t loc, const std::string& name, T value, const std::string& unit = {});
void write_string(hid_t loc, const std::string& name, const std::string& value);

//! Reads a whole dataset converted to T, checking it has `rank` dimensions (if >= 0).
template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& name, std::vector<hsize_t>* dims = nullptr,
                            int rank = -1);

//! Reads the hyperslab [start, start+count) of a dataset into `out` (row-major); with
//! `stride`, every stride[i]-th element along dimension i from start (count of them).
template <class T>
void read_slab(hid_t dataset, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
               T* out, const std::vector<hsize_t>& stride = {});
//! Writes the hyperslab [start, start+count) from `in`.
template <class T>
void write_slab(hid_t dataset, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, const T* in);

}  // namespace grantraj::h5
