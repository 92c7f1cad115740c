// Flattens HDF5 datasets into named, unit-carrying columns for TSV/CSV export
// (gnuplot, spreadsheets, numpy.genfromtxt).
#pragma once
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

struct Column {
  std::string name;
  std::string unit;  //!< empty when dimensionless or unknown
  std::vector<double> values;
};

struct Table {
  std::string source;  //!< "file:/path" for the comment line
  std::vector<Column> columns;
};

struct TableRequest {
  std::string path;                 //!< dataset, element group or group; short names are
                                    //!< looked up under /analysis, /observables and /particles/all
  std::optional<size_t> frame;      //!< for [T][N][...] data: rows are particles of this frame
  std::optional<int64_t> particle;  //!< for [T][N][...] data: rows are frames of this particle id
};

//! A request for per-particle data [T][N][...] that chooses neither a frame nor a particle.
class RowsNotChosen : public UsageError {
 public:
  explicit RowsNotChosen(std::string path)
      : UsageError(path + " holds one row per particle and frame: choose a frame or a particle"),
        path_(std::move(path)) {}
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

//! Builds the table; DataError if the path is missing or the shapes do not line up,
//! RowsNotChosen for per-particle data without TableRequest::frame or particle.
Table make_table(hid_t file, const std::string& file_name, const TableRequest& req);
//! Writes `# source` then a header row `name[unit]` and the rows; sep is '\t' or ','.
void write_table(const Table& t, std::ostream& os, char sep);
//! The paths make_table accepts in this file (for `export --list`).
std::vector<std::string> exportable_paths(hid_t file);

}  // namespace grantraj::io
