// One HDF5 document per tool input and output. "-" means stdin/stdout: HDF5 needs
// random access, so a piped document is held in memory as a file image. Outputs are
// written to a temporary file beside the target and renamed only on commit(), so a
// failure never leaves a half-written file.
#pragma once
#include <string>
#include <vector>

#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

class InputDocument {
 public:
  //! Opens `path` ("-" = stdin) read-only; throws DataError if it is not HDF5.
  static InputDocument open(const std::string& path);
  hid_t file() const { return file_; }
  const std::string& name() const { return name_; }  //!< path, or "stdin"
  std::string identity() const;                      //!< for provenance: name and size

 private:
  h5::Handle file_;
  std::string name_;
  size_t bytes_ = 0;
};

class OutputDocument {
 public:
  //! Starts a new document for `path` ("-" = stdout; refused when stdout is a terminal).
  static OutputDocument create(const std::string& path);
  OutputDocument(OutputDocument&&) noexcept;
  OutputDocument& operator=(OutputDocument&&) = delete;
  ~OutputDocument();  //!< discards the document unless committed
  hid_t file() const { return file_; }
  const std::string& name() const { return name_; }
  //! Closes the file and moves it into place (rename, or write the image to stdout).
  void commit();

 private:
  OutputDocument() = default;
  h5::Handle file_;
  std::string name_;
  std::string target_;
  std::string temp_;
  bool to_stdout_ = false;
  bool committed_ = false;
};

//! Reads all of stdin (for "-" inputs); throws DataError on a read error.
std::vector<char> read_all_stdin();
//! Writes all bytes to fd 1, checking every write.
void write_all_stdout(const char* data, size_t n);

}  // namespace grantraj::io
