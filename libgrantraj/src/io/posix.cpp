#include "posix.hpp"

#include <sys/sendfile.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace grantraj::io::posix {

DataError os_error(const std::string& what, const std::string& where) {
  return DataError(what + ": " + std::strerror(errno), where);
}

void write_all(int fd, const char* data, size_t n, const std::string& where) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw os_error("cannot write", where);
    }
    data += w;
    n -= static_cast<size_t>(w);
  }
}

void copy_fd(int from, int to, const std::string& where) {
  off_t off = 0;
  for (;;) {
    const ssize_t n = ::sendfile(to, from, &off, 1 << 30);
    if (n == 0) return;
    if (n > 0) continue;
    if (errno == EINTR) continue;
    if (errno == EINVAL || errno == ENOSYS) break;
    throw os_error("cannot write", where);
  }
  std::vector<char> block(1 << 20);
  for (;;) {
    const ssize_t n = ::pread(from, block.data(), block.size(), off);
    if (n == 0) return;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw os_error("cannot read back the spool", where);
    }
    write_all(to, block.data(), static_cast<size_t>(n), where);
    off += n;
  }
}

unsigned long long pipe_inode(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISFIFO(st.st_mode)) return 0;
  return static_cast<unsigned long long>(st.st_ino);
}

}  // namespace grantraj::io::posix
