#include "text_output.hpp"

#include <unistd.h>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/temp_names.hpp"

namespace grantraj::cli {

TextOutput::TextOutput(const std::string& path) : path_(path) {
  if (path_ == "-") return;
  temp_ = path_ + ".tmp-" + std::to_string(::getpid());
  f_ = std::fopen(temp_.c_str(), "wb");
  if (!f_) throw DataError("cannot create", temp_);
  io::temp_names::add(temp_);
}

TextOutput::~TextOutput() {
  if (f_) std::fclose(f_);
  if (!temp_.empty()) {
    std::remove(temp_.c_str());
    io::temp_names::remove(temp_);
  }
}

void TextOutput::write(const std::string& s) {
  if (!f_) return io::write_all_stdout(s.data(), s.size());
  if (std::fwrite(s.data(), 1, s.size(), f_) != s.size()) throw h5::write_error("cannot write", path_);
}

void TextOutput::commit() {
  if (!f_) return;
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok) throw h5::write_error("cannot write", path_);
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) throw DataError("cannot rename into place", path_);
  io::temp_names::remove(temp_);
  temp_.clear();
}

}  // namespace grantraj::cli
