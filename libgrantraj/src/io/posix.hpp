// Small POSIX helpers shared by the document and hand-off code (private to the library).
#pragma once
#include <cstddef>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj::io::posix {

//! DataError(what + ": " + strerror(errno), where).
DataError os_error(const std::string& what, const std::string& where);
//! Writes all n bytes to fd, retrying on EINTR.
void write_all(int fd, const char* data, size_t n, const std::string& where);
//! Copies all of `from` (from its start) to `to`: sendfile where the kernel can.
void copy_fd(int from, int to, const std::string& where);
//! The inode number of the pipe on `fd`, or 0 if `fd` is not a pipe.
unsigned long long pipe_inode(int fd);
inline bool is_pipe(int fd) { return pipe_inode(fd) != 0; }

}  // namespace grantraj::io::posix
