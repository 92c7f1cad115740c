// Flattens HDF5 datasets into named, unit-carrying columns for TSV/CSV export
// (gnuplot, spreadsheets, numpy.genfromtxt).
#pragma once
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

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

//! Builds the table; DataError if the path is missing or the shapes do not line up.
Table make_table(hid_t file, const std::string& file_name, const TableRequest& req);
//! Writes `# source` then a header row `name[unit]` and the rows; sep is '\t' or ','.
void write_table(const Table& t, std::ostream& os, char sep);
//! The paths make_table accepts in this file (for `export --list`).
std::vector<std::string> exportable_paths(hid_t file);

}  // namespace grantraj::io
