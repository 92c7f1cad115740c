// One writer per output: a second `generate -o FILE` while one runs would truncate the
// first's FILE.part (HDF5 truncates before it locks), so a run holds an exclusive flock on
// FILE.lock from before it touches FILE.part or FILE.ckpt until it ends.
#pragma once
#include <string>

namespace grantraj::gen::run {

class OutputLock {
 public:
  //! Locks `output`'s FILE.lock, or throws a DataError naming the output if another
  //! process holds it.
  explicit OutputLock(const std::string& output);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace grantraj::gen::run
