#include "grantraj/io/document.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/io/links.hpp"
#include "grantraj/io/temp_names.hpp"
#include "handoff.hpp"
#include "posix.hpp"

namespace grantraj::io {

namespace fs = std::filesystem;
using posix::copy_fd;
using posix::is_pipe;
using posix::os_error;
using posix::write_all;

namespace {

//! HDF5 locks a file it writes (flock): a reader's shared lock then fails at once.
bool locked_by_a_writer(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return locked;
}
constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};

// HDF5 looks for its signature at 0, 512, 1024, 2048, ...
bool has_hdf5_signature(const char* data, size_t n) {
  for (size_t off = 0; off + 8 <= n; off = off ? off * 2 : 512)
    if (std::memcmp(data + off, kSignature, 8) == 0) return true;
  return false;
}

bool fd_has_hdf5_signature(int fd) {
  std::vector<char> head(4096);
  const ssize_t n = ::pread(fd, head.data(), head.size(), 0);
  return n > 0 && has_hdf5_signature(head.data(), static_cast<size_t>(n));
}

bool file_has_hdf5_signature(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool yes = fd_has_hdf5_signature(fd);
  ::close(fd);
  return yes || H5Fis_hdf5(path.c_str()) > 0;
}

//! `strong`: closing the file closes every object still open in it, so commit() really
//! closes. Not for an input file: external links open their files with the weak degree,
//! and HDF5 refuses a second opening of one file with another degree.
h5::Handle file_access(bool strong) {
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // Default (earliest) format on purpose: the same bytes as every earlier output, and
  // a superblock without "open for writing" flags that a spool would carry along.
  if (strong) H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  // A derived document's links all lead to a few files: keep them open once opened.
  H5Pset_elink_file_cache_size(fapl, 16);
  return fapl;
}

//! The directory a path lies in ("." for a bare name).
fs::path directory_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

//! `.NAME.KIND-PID` beside `target`: a file of this process's that becomes the target.
std::string beside(const std::string& target, const std::string& kind) {
  return (directory_of(target) / ("." + fs::path(target).filename().string() + "." + kind + "-" +
                                  std::to_string(::getpid())))
      .string();
}

std::string& spool_target() {
  static std::string target;
  return target;
}

//! `.NAME.spool-PID` beside the output `target`, kept until it becomes the output.
int make_named_spool(const std::string& target, std::string& name) {
  name = beside(target, "spool");
  const int fd = ::open(name.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw os_error("cannot create a spool for the piped document", name);
  return fd;
}

//! A new file in $TMPDIR (default /tmp) that the caller unlinks once HDF5 has opened it.
int make_spool(std::string& name) {
  name = (fs::path(spool_directory()) / "grantraj-spool-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw os_error("cannot create a spool for the piped document (set TMPDIR to a writable directory)", name);
  return fd;
}

//! Bigger pipe buffers: fewer system calls for gigabytes through a pipe (best effort).
void widen_pipe(int fd) {
  if (is_pipe(fd)) ::fcntl(fd, F_SETPIPE_SZ, 1 << 20);
}

size_t spool_stdin(int fd, const std::string& spool) {
  widen_pipe(0);
  size_t total = 0;
  // From a pipe, splice moves the pages into the file without a copy through user space.
  for (;;) {
    const ssize_t n = ::splice(0, nullptr, fd, nullptr, 1 << 20, SPLICE_F_MOVE);
    if (n > 0) {
      total += static_cast<size_t>(n);
      continue;
    }
    if (n == 0) return total;
    if (errno == EINTR) continue;
    if (errno == EINVAL && total == 0) break;  // stdin is not a pipe
    throw os_error(errno == ENOSPC || errno == EFBIG || errno == EDQUOT ? "cannot write" : "cannot read", spool);
  }
  std::vector<char> block(1 << 20);
  for (;;) {
    const ssize_t n = ::read(0, block.data(), block.size());
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw os_error("cannot read", "stdin");
    }
    write_all(fd, block.data(), static_cast<size_t>(n), spool);
    total += static_cast<size_t>(n);
  }
  return total;
}

//! After a hand-off the spool's name holds the writer's file: this process's descriptor
//! is moved onto it, with the spool's own permissions.
int reopen_spool(int old_fd, const std::string& spool, size_t bytes) {
  struct stat before {}, after {};
  ::fstat(old_fd, &before);
  ::close(old_fd);
  const int fd = ::open(spool.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw os_error("cannot open the document handed over by the previous tool", spool);
  ::fchmod(fd, before.st_mode & 07777);
  if (::fstat(fd, &after) != 0 || static_cast<size_t>(after.st_size) != bytes)
    throw DataError("the document handed over by the previous tool has " + std::to_string(after.st_size) +
                        " bytes, not the " + std::to_string(bytes) + " announced",
                    spool);
  return fd;
}

//! Fills the spool from stdin: by hand-off from a grantraj writer that saw `announce`d
//! spool, else the bytes themselves. Returns the document's size.
size_t fill_spool(OpenFile& open, const std::string& spool, bool announce, const std::string& where) {
  if (!announce) return spool_stdin(open.spool_fd, where);
  handoff::Announcement marker(spool);
  std::string head;
  const std::optional<size_t> handed = handoff::read_record(head);
  marker.withdraw();
  if (handed) {
    open.spool_fd = reopen_spool(open.spool_fd, spool, *handed);
    return *handed;
  }
  write_all(open.spool_fd, head.data(), head.size(), where);
  return head.size() + spool_stdin(open.spool_fd, where);
}

//! A regular file redirected into stdin: its path, so it is opened (and referred to) as a file.
std::string stdin_file_path() {
  struct stat in {}, named {};
  if (::fstat(0, &in) != 0 || !S_ISREG(in.st_mode)) return {};
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/fd/0", ec);
  if (ec || ::stat(p.c_str(), &named) != 0 || named.st_dev != in.st_dev || named.st_ino != in.st_ino) return {};
  return p.string();
}
}  // namespace

OpenFile::~OpenFile() {
  file.reset();
  if (spool_fd >= 0) ::close(spool_fd);
  if (!spool_name.empty()) {
    ::unlink(spool_name.c_str());
    temp_names::remove(spool_name);
  }
}

std::string spool_directory() {
  const char* dir = std::getenv("TMPDIR");
  return dir && *dir ? dir : "/tmp";
}

void spool_inputs_beside(const std::string& output) { spool_target() = output == "-" ? "" : output; }

void write_all_stdout(const char* data, size_t n) { write_all(1, data, n, "stdout"); }

InputDocument InputDocument::open(const std::string& path) {
  h5::silence_library_errors();
  if (path == "-") {
    if (::isatty(0)) throw UsageError("no input: give a file, or pipe an HDF5 document into stdin");
    if (const std::string named = stdin_file_path(); !named.empty()) return open(named);
    InputDocument doc;
    doc.name_ = "stdin";
    std::string spool;
    const bool beside = !spool_target().empty();
    // A spool keeps its name when it becomes the output (beside it) or when a grantraj
    // writer may hand its document over onto it (then it can be handed on, too).
    const bool announce = is_pipe(0) && handoff::enabled();
    doc.open_->spool_fd = beside ? make_named_spool(spool_target(), spool) : make_spool(spool);
    if (beside || announce) {
      doc.open_->spool_name = spool;
      temp_names::add(spool);
    }
    struct Unlink {
      const std::string& p;
      bool keep;
      ~Unlink() {
        if (!keep) ::unlink(p.c_str());
      }
    } unlink_spool{spool, beside || announce};
    doc.bytes_ = fill_spool(*doc.open_, spool, announce, beside ? spool_target() : spool);
    if (doc.bytes_ == 0) throw DataError("empty input (expected an HDF5 document)", "stdin");
    if (!fd_has_hdf5_signature(doc.open_->spool_fd)) throw DataError("not an HDF5 document", "stdin");
    // Read-write: the spool is this process's own copy, and a derived output is written
    // into it (OutputDocument::append_to).
    h5::Handle fapl = file_access(true);
    const hid_t id = H5Fopen(spool.c_str(), H5F_ACC_RDWR, fapl);
    if (id < 0) throw DataError("cannot open the HDF5 document (corrupt or truncated?)", "stdin");
    doc.open_->file = h5::Handle(id);
    check_external_links(doc.file(), "", "stdin");
    return doc;
  }
  InputDocument doc;
  doc.name_ = doc.path_ = path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw os_error("cannot open", path);
  if (S_ISDIR(st.st_mode)) throw DataError("is a directory", path);
  doc.bytes_ = static_cast<size_t>(st.st_size);
  if (!file_has_hdf5_signature(path)) throw DataError("not an HDF5 file", path);
  h5::Handle fapl = file_access(false);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (id < 0 && locked_by_a_writer(path))
    throw DataError(
        "the HDF5 file is being written (a running generate's .part?): read a copy, or set "
        "HDF5_USE_FILE_LOCKING=FALSE to read the frames written so far",
        path);
  if (id < 0) throw DataError("cannot open the HDF5 file (corrupt or truncated?)", path);
  doc.open_->file = h5::Handle(id);
  check_external_links(doc.file(), doc.directory(), path);
  return doc;
}

std::string InputDocument::identity() const {
  return name_ + " (" + std::to_string(bytes_) + " bytes)";
}

std::string InputDocument::directory() const {
  return path_.empty() ? std::string() : directory_of(path_).string();
}

void OutputDocument::start_target(const std::string& path) {
  if (path == "-") {
    if (::isatty(1)) throw TerminalOutput();
    to_stdout_ = true;
    name_ = "stdout";
    return;
  }
  name_ = target_ = path;
  const fs::path dir = directory_of(path);
  if (!fs::is_directory(dir)) throw DataError("output directory does not exist", dir.string());
  temp_ = beside(path, "tmp");
  temp_names::add(temp_);
}

OutputDocument OutputDocument::create(const std::string& path) {
  h5::silence_library_errors();
  OutputDocument doc;
  doc.start_target(path);
  h5::Handle fapl = file_access(true);
  h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  if (doc.to_stdout_) {
    std::string spool;
    doc.open_->spool_fd = make_spool(spool);
    const hid_t id = H5Fcreate(spool.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
    // Named while a grantraj reader may take it over (handoff.hpp), else unlinked now.
    if (id >= 0 && is_pipe(1) && handoff::enabled()) {
      doc.open_->spool_name = spool;
      temp_names::add(spool);
    } else {
      ::unlink(spool.c_str());
    }
    if (id < 0) throw DataError("cannot create the spool for stdout", spool);
    doc.open_->file = h5::Handle(id);
    return doc;
  }
  const hid_t id = H5Fcreate(doc.temp_.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  if (id < 0) throw h5::write_error("cannot write the document", doc.target_);
  doc.open_->file = h5::Handle(id);
  return doc;
}

OutputDocument OutputDocument::append_to(const InputDocument& in, const std::string& path) {
  if (!in.spooled()) throw std::logic_error("append_to needs a spooled input");
  OutputDocument doc;
  doc.start_target(path);
  doc.open_ = in.open_;
  return doc;
}

OutputDocument::OutputDocument(OutputDocument&& o) noexcept
    : open_(std::move(o.open_)),
      name_(std::move(o.name_)),
      target_(std::move(o.target_)),
      temp_(std::move(o.temp_)),
      to_stdout_(o.to_stdout_),
      committed_(o.committed_) {
  o.committed_ = true;  // the moved-from object owns nothing
  o.temp_.clear();
}

OutputDocument::~OutputDocument() {
  if (committed_ || !open_) return;
  temp_names::remove(temp_);
  if (open_->spool_fd >= 0) return;  // a spool is removed with its OpenFile
  open_->file.reset();
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

std::string OutputDocument::directory() const {
  return to_stdout_ ? std::string() : directory_of(target_).string();
}

void OutputDocument::commit() {
  if (committed_) return;
  if (open_->spool_fd >= 0 && !to_stdout_) make_links_relative(file(), directory());
  if (H5Fflush(file(), H5F_SCOPE_GLOBAL) < 0) throw h5::write_error("cannot write the document", name_);
  if (H5Fclose(open_->file.release()) < 0) throw h5::write_error("cannot write the document", name_);
  const int spool = open_->spool_fd;
  if (spool >= 0 && !to_stdout_ && open_->spool_name == beside(target_, "spool")) {
    temp_names::remove(temp_);
    temp_ = open_->spool_name;  // already beside the target: renamed, not copied
    open_->spool_name.clear();
  } else if (spool >= 0 && to_stdout_) {
    if (const std::string reader = open_->spool_name.empty() ? "" : handoff::reader_spool(); !reader.empty()) {
      struct stat st {};
      if (::fstat(spool, &st) != 0) throw os_error("cannot read back the spool", open_->spool_name);
      handoff::move_document(open_->spool_name, reader);
      temp_names::remove(open_->spool_name);
      open_->spool_name.clear();
      handoff::send_record(static_cast<size_t>(st.st_size));
    } else {
      widen_pipe(1);
      copy_fd(spool, 1, "stdout");
    }
  } else if (spool >= 0) {
    const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) throw os_error("cannot create output file", temp_);
    try {
      copy_fd(spool, fd, target_);
    } catch (...) {
      ::close(fd);
      ::unlink(temp_.c_str());
      throw;
    }
    if (::close(fd) != 0) {
      ::unlink(temp_.c_str());
      throw os_error("cannot write", target_);
    }
  }
  if (!to_stdout_ && std::rename(temp_.c_str(), target_.c_str()) != 0) {
    ::unlink(temp_.c_str());
    throw os_error("cannot rename into place", target_);
  }
  temp_names::remove(temp_);
  temp_.clear();
  committed_ = true;
}

}  // namespace grantraj::io
