#include "output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "grantraj/error.hpp"

namespace grantraj::gen::run {

OutputLock::OutputLock(const std::string& output) : path_(output + ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw DataError("cannot create the lock " + path_ + ": " + std::strerror(errno), output);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw DataError("another grantraj generate is writing this output now (it holds " + path_ +
                          "): wait for it to end, or choose another -o",
                      output);
    throw DataError("cannot lock " + path_ + ": " + std::strerror(err), output);
  }
}

// The file goes while still locked, so a run that starts now makes and locks a new one;
// a lock file left by a killed run is harmless (the kernel released its lock).
OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace grantraj::gen::run
