#include "grantraj/io/table.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "grantraj/error.hpp"
#include "grantraj/io/links.hpp"

namespace grantraj::io {

namespace {

std::string unit_of(hid_t d) { return h5::read_unit(d); }

std::string suffix(const std::vector<hsize_t>& inner, size_t flat) {
  static const char* xyz = "xyz";
  if (inner.empty()) return "";
  if (inner.size() == 1 && inner[0] == 3) return std::string("_") + xyz[flat];
  if (inner.size() == 2 && inner[0] == 3 && inner[1] == 3)
    return std::string("_") + xyz[flat / 3] + xyz[flat % 3];
  std::string s;
  for (size_t k = inner.size(); k-- > 0;) {
    s = "_" + std::to_string(flat % inner[k]) + s;
    flat /= inner[k];
  }
  return s;
}

bool is_group(hid_t file, const std::string& p) {
  H5O_info_t info;
  return H5Oget_info_by_name2(file, p.c_str(), &info, H5O_INFO_BASIC, h5::link_access()) >= 0 && info.type == H5O_TYPE_GROUP;
}

// Appends the columns of dataset `path`, whose first dimension is the row index.
void add_columns(hid_t file, const std::string& path, const std::string& base, Table& t, hsize_t& rows) {
  h5::Handle d = h5::open_dataset(file, path);
  h5::Handle type(H5Dget_type(d));
  if (H5Tget_class(type) != H5T_INTEGER && H5Tget_class(type) != H5T_FLOAT) return;  // strings: skip
  std::vector<hsize_t> dims;
  const auto data = h5::read_dataset<double>(file, path, &dims);
  if (dims.empty()) dims = {1};
  if (rows == 0) rows = dims[0];
  if (dims[0] != rows)
    throw DataError("cannot put " + path + " (" + std::to_string(dims[0]) + " rows) beside columns of " +
                        std::to_string(rows) + " rows",
                    h5::path_of(file));
  const std::vector<hsize_t> inner(dims.begin() + 1, dims.end());
  const size_t width = std::accumulate(inner.begin(), inner.end(), size_t{1}, std::multiplies<>());
  const std::string unit = unit_of(d);
  for (size_t c = 0; c < width; ++c) {
    Column col{base + suffix(inner, c), unit, std::vector<double>(rows)};
    for (size_t r = 0; r < rows; ++r) col.values[r] = data[r * width + c];
    t.columns.push_back(std::move(col));
  }
}

std::string resolve(hid_t file, const std::string& p) {
  if (!p.empty() && p[0] == '/') {
    if (!h5::exists(file, p)) throw DataError("no dataset or group " + p, h5::path_of(file));
    return p;
  }
  for (const std::string prefix : {"/analysis/", "/observables/", "/particles/all/", "/parameters/", "/"})
    if (h5::exists(file, prefix + p)) return prefix + p;
  throw DataError("no dataset or group '" + p + "' (looked under /analysis, /observables, /particles/all, /parameters)",
                  h5::path_of(file));
}

//! The datasets directly in group `path`, in name order.
std::vector<std::string> dataset_names(hid_t file, const std::string& path) {
  h5::Handle g = h5::open_group(file, path);
  H5G_info_t info;
  H5Gget_info(g, &info);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char buf[512];
    if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT) < 0) continue;
    const std::string child = path + "/" + buf;
    if (!is_group(file, child)) names.push_back(buf);
  }
  return names;
}

std::string leaf(const std::string& p) { return p.substr(p.find_last_of('/') + 1); }

}  // namespace

Table make_table(hid_t file, const std::string& file_name, const TableRequest& req) {
  const std::string path = resolve(file, req.path);
  Table t;
  t.source = file_name + ":" + path;
  hsize_t rows = 0;
  const bool element = is_group(file, path) && h5::exists(file, path + "/value");
  if (element) {
    h5::Handle v = h5::open_dataset(file, path + "/value");
    const auto dims = h5::shape(v);
    if (dims.size() >= 2 && h5::exists(file, "/particles/all/id") &&
        dims[1] == h5::shape(h5::open_dataset(file, "/particles/all/id"))[0] && leaf(path) != "edges") {
      // Per-particle data [T][N][...]: one frame or one particle.
      const auto ids = h5::read_dataset<int64_t>(file, "/particles/all/id");
      const size_t width = std::accumulate(dims.begin() + 2, dims.end(), size_t{1}, std::multiplies<>());
      const std::vector<hsize_t> inner(dims.begin() + 2, dims.end());
      const std::string unit = unit_of(v);
      if (req.frame) {
        if (*req.frame >= dims[0])
          throw DataError("frame " + std::to_string(*req.frame) + " out of range (" + std::to_string(dims[0]) + " frames)", t.source);
        std::vector<double> buf(dims[1] * width);
        std::vector<hsize_t> start(dims.size(), 0), count = dims;
        start[0] = *req.frame;
        count[0] = 1;
        h5::read_slab(v.get(), start, count, buf.data());
        t.columns.push_back({"id", "", std::vector<double>(ids.begin(), ids.end())});
        for (size_t c = 0; c < width; ++c) {
          Column col{leaf(path) + suffix(inner, c), unit, std::vector<double>(dims[1])};
          for (size_t r = 0; r < dims[1]; ++r) col.values[r] = buf[r * width + c];
          t.columns.push_back(std::move(col));
        }
        return t;
      }
      if (req.particle) {
        auto it = std::find(ids.begin(), ids.end(), *req.particle);
        if (it == ids.end()) throw DataError("no particle with id " + std::to_string(*req.particle), t.source);
        std::vector<double> buf(dims[0] * width);
        std::vector<hsize_t> start(dims.size(), 0), count = dims;
        start[1] = static_cast<hsize_t>(it - ids.begin());
        count[1] = 1;
        h5::read_slab(v.get(), start, count, buf.data());
        add_columns(file, path + "/step", "step", t, rows);
        add_columns(file, path + "/time", "time", t, rows);
        for (size_t c = 0; c < width; ++c) {
          Column col{leaf(path) + suffix(inner, c), unit, std::vector<double>(dims[0])};
          for (size_t r = 0; r < dims[0]; ++r) col.values[r] = buf[r * width + c];
          t.columns.push_back(std::move(col));
        }
        return t;
      }
      throw RowsNotChosen(path);
    }
    if (h5::exists(file, path + "/step")) add_columns(file, path + "/step", "step", t, rows);
    if (h5::exists(file, path + "/time")) add_columns(file, path + "/time", "time", t, rows);
    if (h5::exists(file, path + "/step")) {
      add_columns(file, path + "/value", leaf(path), t, rows);
      return t;
    }
    // A result indexed by something other than time (msd by lag): its lag_* axes first,
    // then value, then the other datasets of as many rows (alpha, n_origins).
    std::vector<std::string> names = dataset_names(file, path);
    std::vector<std::string> lags;
    for (const char* nm : {"lag_step", "lag_time", "lag_strain"})
      if (std::find(names.begin(), names.end(), nm) != names.end()) lags.emplace_back(nm);
    for (const auto& nm : names)
      if (nm.rfind("lag_", 0) == 0 && std::find(lags.begin(), lags.end(), nm) == lags.end()) lags.push_back(nm);
    for (const auto& nm : lags) add_columns(file, path + "/" + nm, nm, t, rows);
    add_columns(file, path + "/value", leaf(path), t, rows);
    for (const auto& nm : names)
      if (nm.rfind("lag_", 0) != 0 && nm != "value" && h5::shape(h5::open_dataset(file, path + "/" + nm)).size() >= 1 &&
          h5::shape(h5::open_dataset(file, path + "/" + nm))[0] == rows)
        add_columns(file, path + "/" + nm, nm, t, rows);
    return t;
  }
  if (!is_group(file, path)) {
    add_columns(file, path, leaf(path), t, rows);
    return t;
  }
  // A group: its datasets side by side (those with the most common row count).
  const std::vector<std::string> names = dataset_names(file, path);
  if (names.empty()) throw DataError("group holds no datasets to export", t.source);
  for (const auto& nm : names) {
    Table one;
    hsize_t r = 0;
    add_columns(file, path + "/" + nm, nm, one, r);
    if (one.columns.empty()) continue;
    if (rows == 0) rows = r;
    if (r != rows) {
      warn("export: skipping " + path + "/" + nm + " (" + std::to_string(r) + " rows, not " + std::to_string(rows) + ")");
      continue;
    }
    for (auto& c : one.columns) t.columns.push_back(std::move(c));
  }
  return t;
}

void write_table(const Table& t, std::ostream& os, char sep) {
  os << "# grantraj export of " << t.source << "\n";
  for (size_t c = 0; c < t.columns.size(); ++c) {
    if (c) os << sep;
    os << t.columns[c].name;
    if (!t.columns[c].unit.empty()) os << '[' << t.columns[c].unit << ']';
  }
  os << '\n';
  const size_t rows = t.columns.empty() ? 0 : t.columns[0].values.size();
  char buf[32];
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < t.columns.size(); ++c) {
      if (c) os << sep;
      std::snprintf(buf, sizeof buf, "%.17g", t.columns[c].values[r]);
      os << buf;
    }
    os << '\n';
  }
}

std::vector<std::string> exportable_paths(hid_t file) { return dataset_paths(file); }

}  // namespace grantraj::io
