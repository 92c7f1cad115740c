#include "handoff.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/temp_names.hpp"
#include "posix.hpp"

namespace grantraj::io::handoff {

namespace fs = std::filesystem;
using posix::copy_fd;
using posix::os_error;
using posix::pipe_inode;
using posix::write_all;

namespace {
constexpr char kMagic[] = "\x89GRANTRAJ-HANDOFF ";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;

std::string marker_path(unsigned long long inode) {
  return (fs::path(spool_directory()) / ("grantraj-pipe-" + std::to_string(inode))).string();
}

//! Copies `from` onto `to` (the reader's spool, which exists).
void copy_file(const std::string& from, const std::string& to) {
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) throw os_error("cannot read back the spool", from);
  const int out = ::open(to.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (out < 0) {
    ::close(in);
    throw os_error("cannot write the piped document", to);
  }
  try {
    copy_fd(in, out, to);
  } catch (...) {
    ::close(in);
    ::close(out);
    throw;
  }
  ::close(in);
  if (::close(out) != 0) throw os_error("cannot write the piped document", to);
}
}  // namespace

bool enabled() {
  const char* v = std::getenv("GRANTRAJ_HANDOFF");
  return !(v && std::strcmp(v, "0") == 0);
}

Announcement::Announcement(const std::string& spool) {
  const unsigned long long inode = pipe_inode(0);
  if (inode == 0) return;
  const std::string marker = marker_path(inode);
  // Written whole under a private name, then renamed: a writer never reads half of it.
  const std::string temp = marker + "." + std::to_string(::getpid());
  {
    std::ofstream f(temp, std::ios::trunc);
    f << ::getpid() << '\n' << fs::absolute(spool).string() << '\n';
    if (!f.flush()) {
      ::unlink(temp.c_str());
      return;
    }
  }
  if (std::rename(temp.c_str(), marker.c_str()) != 0) {
    ::unlink(temp.c_str());
    return;
  }
  marker_ = marker;
  temp_names::add(marker_);
}

void Announcement::withdraw() {
  if (marker_.empty()) return;
  ::unlink(marker_.c_str());
  temp_names::remove(marker_);
  marker_.clear();
}

std::optional<size_t> read_record(std::string& head) {
  head.clear();
  char c = 0;
  // One byte at a time until the record is recognised or ruled out: at most ~40 bytes.
  while (head.size() < 64) {
    const ssize_t n = ::read(0, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw os_error("cannot read", "stdin");
    if (n == 0) return std::nullopt;
    head.push_back(c);
    const size_t k = std::min(head.size(), kMagicSize);
    if (head.compare(0, k, kMagic, k) != 0) return std::nullopt;
    if (head.size() > kMagicSize && c == '\n') {
      char* end = nullptr;
      const unsigned long long bytes = std::strtoull(head.c_str() + kMagicSize, &end, 10);
      if (end != head.c_str() + head.size() - 1) break;
      return static_cast<size_t>(bytes);
    }
  }
  throw DataError("a malformed grantraj hand-off record", "stdin");
}

std::string reader_spool() {
  const unsigned long long inode = pipe_inode(1);
  if (inode == 0 || !enabled()) return {};
  std::ifstream f(marker_path(inode));
  long long pid = 0;
  std::string spool;
  if (!(f >> pid) || !std::getline(f >> std::ws, spool) || pid <= 0 || pid == ::getpid()) return {};
  // The marker is trusted only if its process still reads this very pipe.
  std::error_code ec;
  const fs::path in = fs::read_symlink("/proc/" + std::to_string(pid) + "/fd/0", ec);
  if (ec || in.string() != "pipe:[" + std::to_string(inode) + "]") return {};
  struct stat st {};
  if (::stat(spool.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return {};
  return spool;
}

void move_document(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) == 0) return;
  if (errno != EXDEV) throw os_error("cannot hand the document over to the next tool", to);
  copy_file(from, to);
  ::unlink(from.c_str());
}

void send_record(size_t bytes) {
  const std::string rec = kMagic + std::to_string(bytes) + "\n";
  write_all(1, rec.data(), rec.size(), "stdout");
}

}  // namespace grantraj::io::handoff
