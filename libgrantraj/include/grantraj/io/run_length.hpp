// A result's predicted run length for stated accuracies (grantraj/run_length.hpp) as the
// group run_length of the result's group, written by the analysis tools and printed by
// `show` (docs/file-format.md).
#pragma once
#include <hdf5.h>

#include <cstddef>
#include <string>
#include <vector>

namespace grantraj::io {
class TrajectoryReader;

struct RunLengthTable {
  double length = 0;          //!< the analysed run's length, in `unit`
  std::string unit;           //!< "1" for strain, else a time unit
  size_t blocks = 0;          //!< the blocks the errors come from
  std::vector<double> accuracy;  //!< relative accuracies asked for
  std::vector<std::string> names;                  //!< each result, e.g. "D_yy"
  std::vector<double> value, error, exponent;      //!< per result; exponent from the blocks
  std::string condition;  //!< what the longer run's analysis must keep for the law ("" none)
};

//! The span of frames [first, last] of `r` for the law: in strain where the trajectory
//! has a strain history that moves (unit "1"), else in time (`time_unit`).
void set_span(RunLengthTable& t, const TrajectoryReader& r, size_t first, size_t last,
              const std::string& time_unit);

//! Appends a result: its value, error and the values of its blocks (none: no exponent).
void add_result(RunLengthTable& t, const std::string& name, double value, double error,
                const std::vector<double>& blocks);

//! Writes `t` as `run_length` in `loc`: accuracy [A], needed [R][A] (in t.unit), value,
//! error, relative_error, exponent [R], length, blocks; attributes results and law. Warns
//! where a result's error falls markedly slower than 1/sqrt(length) across its blocks.
void write_run_length(hid_t loc, const RunLengthTable& t);

//! Reads back what write_run_length wrote under `group` (e.g. /analysis/diffusion);
//! DataError naming `where` if there is none.
RunLengthTable read_run_length(hid_t file, const std::string& group, const std::string& where);

//! Parses --for values: "2%" or "0.02" (relative, > 0 and < 1); UsageError otherwise.
std::vector<double> parse_accuracies(const std::vector<std::string>& args);

//! `show`'s lines for the run_length group under `group` ("" if there is none).
std::string describe_run_length(hid_t file, const std::string& group);

}  // namespace grantraj::io
