// Sequential byte streams for text input: a file or stdin, gunzipped when the data
// starts with the gzip magic (any number of concatenated members), optionally read
// ahead on a background thread so decompression overlaps parsing.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace grantraj::io {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  //! Up to n bytes into buf; 0 only at the end. Throws DataError naming the input.
  virtual size_t read(char* buf, size_t n) = 0;
  //! Bytes consumed from the underlying file (compressed bytes for gzip), for progress.
  virtual uint64_t raw_position() const = 0;
  //! Size of the underlying file, or 0 when unknown (a pipe).
  virtual uint64_t raw_size() const = 0;
};

//! Opens `path` ("-" = stdin); gzip is detected from the first bytes, not the name.
std::unique_ptr<ByteSource> open_byte_source(const std::string& path, bool read_ahead);
//! A source over bytes in memory (gunzipped if they are gzip); `data` must outlive it.
std::unique_ptr<ByteSource> memory_byte_source(std::string_view data);

//! Splits a ByteSource into lines (without '\n' or a trailing '\r'), counting them.
class LineReader {
 public:
  LineReader(std::unique_ptr<ByteSource> source, std::string name);
  //! The next line, or false at the end of input.
  bool next(std::string_view& line);
  uint64_t line_number() const { return line_; }  //!< of the line last returned (1-based)
  const std::string& name() const { return name_; }
  std::string where() const { return name_ + ":" + std::to_string(line_); }
  const ByteSource& source() const { return *src_; }

 private:
  bool refill();
  std::unique_ptr<ByteSource> src_;
  std::string name_;
  std::unique_ptr<char[]> buf_;
  size_t cap_ = 0, begin_ = 0, end_ = 0;
  bool eof_ = false;
  uint64_t line_ = 0;
};

}  // namespace grantraj::io
