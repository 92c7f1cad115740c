// Errors carry "what" and "where" separately so every tool prints
// `grantraj <tool>: <what>: <where>` and picks the exit code from the type.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

//! Warnings go through one sink so tools can silence or count them. Each is also kept
//! (even under -q), so that a tool can record in its output what it warned of.
void warn(const std::string& message);
//! A warning about how the tool was run, not about its output (a resume with nothing to
//! resume): printed like warn(), not kept, so that the output's bytes do not depend on it.
void warn_unrecorded(const std::string& message);
//! Every warning issued by this process so far, in order.
std::vector<std::string> issued_warnings();
void set_warning_prefix(std::string prefix);  //!< e.g. "grantraj import-lammps"
void set_quiet(bool quiet);                   //!< -q silences warnings and progress
bool quiet();
//! Where warnings go instead of stderr (the Python module: Python's `warnings`); an empty
//! function restores stderr. With a handler, warnings are handed to it (under -q too: the
//! handler's owner filters) and not kept for issued_warnings(). It may be called from any
//! thread that warns, under the sink's lock: it must not warn itself.
void set_warning_handler(std::function<void(const std::string&)> handler);

}  // namespace grantraj
