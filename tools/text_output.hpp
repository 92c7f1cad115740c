// Text a tool writes (a table, a dump): to stdout, or to a temporary file beside the
// target that is renamed into place only when whole, so a failure leaves no
// half-written output (and a signal removes the temporary: io/temp_names).
#pragma once
#include <cstdio>
#include <string>

namespace grantraj::cli {

class TextOutput {
 public:
  explicit TextOutput(const std::string& path);  //!< "-" = stdout
  ~TextOutput();
  TextOutput(const TextOutput&) = delete;
  TextOutput& operator=(const TextOutput&) = delete;
  void write(const std::string& s);
  void commit();  //!< renames the temporary into place

 private:
  std::string path_, temp_;
  std::FILE* f_ = nullptr;
};

}  // namespace grantraj::cli
