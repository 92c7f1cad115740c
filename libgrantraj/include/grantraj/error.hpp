// Errors carry "what" and "where" separately so every tool prints
// `grantraj <tool>: <what>: <where>` and picks the exit code from the type.
#pragma once
#include <stdexcept>
#include <string>

namespace grantraj {

//! The data or a file is wrong (exit code 1).
class DataError : public std::runtime_error {
 public:
  DataError(const std::string& what, std::string where = {})
      : std::runtime_error(what), where_(std::move(where)) {}
  const std::string& where() const noexcept { return where_; }  //!< file, frame, line, dataset

 private:
  std::string where_;
};

//! The command line is wrong (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! Warnings go through one sink so tools can silence or count them.
void warn(const std::string& message);
void set_warning_prefix(std::string prefix);  //!< e.g. "grantraj import-lammps"
void set_quiet(bool quiet);                   //!< -q silences warnings and progress
bool quiet();

}  // namespace grantraj
