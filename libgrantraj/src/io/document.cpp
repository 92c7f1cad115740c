#include "grantraj/io/document.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "grantraj/error.hpp"

namespace grantraj::io {

namespace {
constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};

// HDF5 looks for its signature at 0, 512, 1024, 2048, ...
bool has_hdf5_signature(const char* data, size_t n) {
  for (size_t off = 0; off + 8 <= n; off = off ? off * 2 : 512)
    if (std::memcmp(data + off, kSignature, 8) == 0) return true;
  return false;
}

bool file_has_hdf5_signature(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  std::vector<char> head(4096);
  const ssize_t n = ::read(fd, head.data(), head.size());
  ::close(fd);
  if (n > 0 && has_hdf5_signature(head.data(), static_cast<size_t>(n))) return true;
  return H5Fis_hdf5(path.c_str()) > 0;
}

h5::Handle file_access() {
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // Default (earliest) format on purpose: with newer superblocks the core driver's
  // file image keeps the "open for writing" flag and cannot be reopened from a pipe.
  // Closing the file closes every object still open in it, so commit() really closes.
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  return fapl;
}
}  // namespace

std::vector<char> read_all_stdin() {
  std::vector<char> buf;
  std::vector<char> block(1 << 20);
  for (;;) {
    const ssize_t n = ::read(0, block.data(), block.size());
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw DataError(std::string("cannot read: ") + std::strerror(errno), "stdin");
    }
    buf.insert(buf.end(), block.data(), block.data() + n);
  }
  return buf;
}

void write_all_stdout(const char* data, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(1, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw DataError(std::string("cannot write: ") + std::strerror(errno), "stdout");
    }
    data += w;
    n -= static_cast<size_t>(w);
  }
}

InputDocument InputDocument::open(const std::string& path) {
  h5::silence_library_errors();
  InputDocument doc;
  if (path == "-") {
    doc.name_ = "stdin";
    if (::isatty(0)) throw UsageError("no input: give a file, or pipe an HDF5 document into stdin");
    std::vector<char> image = read_all_stdin();
    doc.bytes_ = image.size();
    if (image.empty()) throw DataError("empty input (expected an HDF5 document)", "stdin");
    if (!has_hdf5_signature(image.data(), image.size()))
      throw DataError("not an HDF5 document", "stdin");
    // Core driver + H5Pset_file_image (which copies the bytes): H5LTopen_file_image's
    // callbacks leak their bookkeeping in HDF5 1.10 (LeakSanitizer sees it).
    h5::Handle fapl = file_access();
    H5Pset_fapl_core(fapl, 1 << 20, 0);
    if (H5Pset_file_image(fapl, image.data(), image.size()) < 0)  // copies the bytes
      throw DataError("cannot hold the HDF5 document in memory", "stdin");
    const hid_t id = H5Fopen("grantraj-stdin.h5", H5F_ACC_RDONLY, fapl);
    if (id < 0) throw DataError("cannot open the HDF5 document (corrupt?)", "stdin");
    doc.file_ = h5::Handle(id);
    return doc;
  }
  doc.name_ = path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw DataError(std::string("cannot open: ") + std::strerror(errno), path);
  if (S_ISDIR(st.st_mode)) throw DataError("is a directory", path);
  doc.bytes_ = static_cast<size_t>(st.st_size);
  if (!file_has_hdf5_signature(path)) throw DataError("not an HDF5 file", path);
  h5::Handle fapl = file_access();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (id < 0) throw DataError("cannot open the HDF5 file (corrupt or truncated?)", path);
  doc.file_ = h5::Handle(id);
  return doc;
}

std::string InputDocument::identity() const {
  return name_ + " (" + std::to_string(bytes_) + " bytes)";
}

OutputDocument OutputDocument::create(const std::string& path) {
  h5::silence_library_errors();
  OutputDocument doc;
  h5::Handle fapl = file_access();
  h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  if (path == "-") {
    if (::isatty(1))
      throw UsageError("refusing to write an HDF5 document to a terminal: use -o FILE or a pipe");
    doc.to_stdout_ = true;
    doc.name_ = "stdout";
    H5Pset_fapl_core(fapl, 4 << 20, 0);
    // The core driver still wants a name; it is never created on disk.
    const hid_t id = H5Fcreate("grantraj-stdout.h5", H5F_ACC_TRUNC, fcpl, fapl);
    if (id < 0) throw DataError("cannot create an in-memory HDF5 document", "stdout");
    doc.file_ = h5::Handle(id);
    return doc;
  }
  namespace fs = std::filesystem;
  doc.name_ = path;
  doc.target_ = path;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw DataError("output directory does not exist", dir.string());
  doc.temp_ = (dir / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()))).string();
  const hid_t id = H5Fcreate(doc.temp_.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  if (id < 0) throw DataError("cannot create output file", doc.temp_);
  doc.file_ = h5::Handle(id);
  return doc;
}

OutputDocument::OutputDocument(OutputDocument&& o) noexcept
    : file_(std::move(o.file_)),
      name_(std::move(o.name_)),
      target_(std::move(o.target_)),
      temp_(std::move(o.temp_)),
      to_stdout_(o.to_stdout_),
      committed_(o.committed_) {
  o.committed_ = true;  // the moved-from object owns nothing
  o.temp_.clear();
}

OutputDocument::~OutputDocument() {
  if (committed_) return;
  file_.reset();
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void OutputDocument::commit() {
  if (committed_) return;
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) throw DataError("cannot flush output", name_);
  if (to_stdout_) {
    const ssize_t size = H5Fget_file_image(file_, nullptr, 0);
    if (size < 0) throw DataError("cannot build the HDF5 image", name_);
    std::vector<char> image(static_cast<size_t>(size));
    if (H5Fget_file_image(file_, image.data(), image.size()) < 0)
      throw DataError("cannot build the HDF5 image", name_);
    file_.reset();
    write_all_stdout(image.data(), image.size());
  } else {
    file_.reset();
    if (std::rename(temp_.c_str(), target_.c_str()) != 0)
      throw DataError(std::string("cannot rename into place: ") + std::strerror(errno), target_);
    temp_.clear();
  }
  committed_ = true;
}

}  // namespace grantraj::io
