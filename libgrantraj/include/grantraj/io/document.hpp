// One HDF5 document per tool input and output. "-" means stdin/stdout: HDF5 needs
// random access, so a piped document goes through a spool, a temporary file under
// $TMPDIR (memory stays bounded whatever its size); between two grantraj tools the
// spool itself is handed over (src/io/handoff.hpp). Outputs are written to a
// temporary file beside the target and renamed only on commit(), so a failure never
// leaves a half-written file.
#pragma once
#include <memory>
#include <string>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"

namespace grantraj::io {

//! An open HDF5 file and, for a spool, the descriptor its bytes are read back from.
struct OpenFile {
  h5::Handle file;
  int spool_fd = -1;  //!< a spool's own descriptor
  std::string spool_name;  //!< a named spool (removed unless it became the output or was handed on)
  OpenFile() = default;
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  ~OpenFile();
};

class InputDocument {
 public:
  //! Opens `path` ("-" = stdin) read-only; throws DataError if it is not HDF5, or if it
  //! refers (external links) to a file that is missing.
  static InputDocument open(const std::string& path);
  hid_t file() const { return open_->file.get(); }
  const std::string& name() const { return name_; }  //!< path, or "stdin"
  std::string identity() const;                      //!< for provenance: name and size
  //! The path others can refer to; empty for a spooled (piped) document.
  const std::string& path() const { return path_; }
  //! The document's directory, against which its relative links resolve ("" if piped).
  std::string directory() const;
  bool spooled() const { return open_->spool_fd >= 0; }

 private:
  friend class OutputDocument;
  std::shared_ptr<OpenFile> open_ = std::make_shared<OpenFile>();
  std::string name_, path_;
  size_t bytes_ = 0;
};

//! An HDF5 document asked for on stdout while stdout is a terminal.
class TerminalOutput : public UsageError {
 public:
  TerminalOutput() : UsageError("refusing to write an HDF5 document to a terminal") {}
};

class OutputDocument {
 public:
  //! Starts a new document for `path` ("-" = stdout; TerminalOutput when stdout is a
  //! terminal).
  static OutputDocument create(const std::string& path);
  //! The output is the spooled input itself plus what the tool adds: a piped document is
  //! private to this process, so carrying it costs nothing.
  static OutputDocument append_to(const InputDocument& in, const std::string& path);
  OutputDocument(OutputDocument&&) noexcept;
  OutputDocument& operator=(OutputDocument&&) = delete;
  ~OutputDocument();  //!< discards the document unless committed
  hid_t file() const { return open_->file.get(); }
  const std::string& name() const { return name_; }
  //! The directory its relative links resolve against; "" for stdout (links absolute).
  std::string directory() const;
  bool to_stdout() const { return to_stdout_; }
  //! Closes the file and moves it into place (rename, or stream the spool to stdout).
  void commit();

 private:
  OutputDocument() = default;
  void start_target(const std::string& path);
  std::shared_ptr<OpenFile> open_ = std::make_shared<OpenFile>();
  std::string name_;
  std::string target_;
  std::string temp_;  //!< the file beside the target (empty while writing into a spool)
  bool to_stdout_ = false;
  bool committed_ = false;
};

//! Where piped documents are spooled: $TMPDIR, else /tmp.
std::string spool_directory();

//! A tool about to write `output` (a path) has stdin spooled beside it, so that an
//! output appended to the spool is renamed into place instead of copied there;
//! "" or "-": spools go to $TMPDIR.
void spool_inputs_beside(const std::string& output);

//! Writes all bytes to fd 1, checking every write.
void write_all_stdout(const char* data, size_t n);

}  // namespace grantraj::io
