#include "grantraj/io/byte_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "grantraj/error.hpp"

namespace grantraj::io {

namespace {

// A file descriptor (or memory) with a few bytes of look-ahead for format sniffing.
class RawSource : public ByteSource {
 public:
  RawSource(int fd, bool owns, std::string name) : fd_(fd), owns_(owns), name_(std::move(name)) {
    struct stat st {};
    if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode)) size_ = static_cast<uint64_t>(st.st_size);
  }
  explicit RawSource(std::string_view mem) : mem_(mem), size_(mem.size()) {}
  ~RawSource() override {
    if (owns_ && fd_ >= 0) ::close(fd_);
  }
  size_t read(char* buf, size_t n) override {
    if (fd_ < 0) {
      const size_t k = std::min(n, mem_.size() - pos_);
      std::memcpy(buf, mem_.data() + pos_, k);
      pos_ += k;
      return k;
    }
    for (;;) {
      const ssize_t r = ::read(fd_, buf, n);
      if (r >= 0) {
        pos_ += static_cast<uint64_t>(r);
        return static_cast<size_t>(r);
      }
      if (errno != EINTR) throw DataError(std::string("read error: ") + std::strerror(errno), name_);
    }
  }
  uint64_t raw_position() const override { return pos_; }
  uint64_t raw_size() const override { return size_; }
  const std::string& name() const { return name_; }

 private:
  int fd_ = -1;
  bool owns_ = false;
  std::string name_;
  std::string_view mem_;
  uint64_t pos_ = 0;
  uint64_t size_ = 0;
};

// Replays bytes already read for sniffing, then continues from the inner source.
class PrefixedSource : public ByteSource {
 public:
  PrefixedSource(std::unique_ptr<ByteSource> inner, std::string prefix)
      : inner_(std::move(inner)), prefix_(std::move(prefix)) {}
  size_t read(char* buf, size_t n) override {
    if (off_ < prefix_.size()) {
      const size_t k = std::min(n, prefix_.size() - off_);
      std::memcpy(buf, prefix_.data() + off_, k);
      off_ += k;
      return k;
    }
    return inner_->read(buf, n);
  }
  uint64_t raw_position() const override { return inner_->raw_position(); }
  uint64_t raw_size() const override { return inner_->raw_size(); }

 private:
  std::unique_ptr<ByteSource> inner_;
  std::string prefix_;
  size_t off_ = 0;
};

class GzipSource : public ByteSource {
 public:
  GzipSource(std::unique_ptr<ByteSource> raw, std::string name)
      : raw_(std::move(raw)), name_(std::move(name)), in_(1 << 18) {
    std::memset(&zs_, 0, sizeof zs_);
    if (inflateInit2(&zs_, 15 + 16) != Z_OK) throw DataError("cannot initialise zlib", name_);
  }
  ~GzipSource() override { inflateEnd(&zs_); }
  size_t read(char* buf, size_t n) override {
    if (done_) return 0;
    zs_.next_out = reinterpret_cast<Bytef*>(buf);
    zs_.avail_out = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    while (zs_.avail_out > 0) {
      if (zs_.avail_in == 0 && !raw_eof_) {
        const size_t k = raw_->read(reinterpret_cast<char*>(in_.data()), in_.size());
        if (k == 0) raw_eof_ = true;
        consumed_ += k;
        zs_.next_in = in_.data();
        zs_.avail_in = static_cast<uInt>(k);
      }
      if (zs_.avail_in == 0 && raw_eof_) {
        if (in_member_)
          throw DataError("gzip stream ends early (truncated file?) after " +
                              std::to_string(consumed_) + " compressed bytes",
                          name_);
        done_ = true;
        break;
      }
      in_member_ = true;
      const int rc = inflate(&zs_, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) {
        in_member_ = false;  // another member may follow (pigz, cat a.gz b.gz)
        inflateReset(&zs_);
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        throw DataError(std::string("corrupt gzip stream (") + (zs_.msg ? zs_.msg : "zlib error") +
                            ") near compressed byte " +
                            std::to_string(consumed_ - zs_.avail_in),
                        name_);
      }
    }
    return n - zs_.avail_out;
  }
  uint64_t raw_position() const override { return raw_->raw_position(); }
  uint64_t raw_size() const override { return raw_->raw_size(); }

 private:
  std::unique_ptr<ByteSource> raw_;
  std::string name_;
  std::vector<unsigned char> in_;
  z_stream zs_;
  uint64_t consumed_ = 0;
  bool raw_eof_ = false, in_member_ = false, done_ = false;
};

// Reads the inner source ahead on its own thread, in blocks, a few blocks deep.
// Blocks are recycled (and never zero-filled): allocation was measurable at 1 MiB each.
class ReadAheadSource : public ByteSource {
 public:
  explicit ReadAheadSource(std::unique_ptr<ByteSource> inner) : inner_(std::move(inner)) {
    worker_ = std::thread([this] { produce(); });
  }
  ~ReadAheadSource() override {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }
  size_t read(char* buf, size_t n) override {
    size_t got = 0;
    while (got < n) {
      if (cur_off_ == cur_.size) {
        std::unique_lock<std::mutex> lk(m_);
        if (cur_.data) free_.push_back(std::move(cur_));
        cur_ = Block{};
        cur_off_ = 0;
        cv_.notify_all();
        cv_.wait(lk, [this] { return !queue_.empty() || finished_; });
        if (queue_.empty()) {
          if (error_) std::rethrow_exception(error_);
          break;
        }
        cur_ = std::move(queue_.front());
        queue_.pop_front();
        lk.unlock();
        cv_.notify_all();
      }
      const size_t k = std::min(n - got, cur_.size - cur_off_);
      std::memcpy(buf + got, cur_.data.get() + cur_off_, k);
      got += k;
      cur_off_ += k;
    }
    return got;
  }
  uint64_t raw_position() const override { return raw_pos_.load(); }
  uint64_t raw_size() const override { return inner_->raw_size(); }

 private:
  struct Block {
    std::unique_ptr<char[]> data;
    size_t size = 0;
  };
  static constexpr size_t kBlock = 1 << 20;
  static constexpr size_t kDepth = 4;
  void produce() {
    try {
      for (;;) {
        Block block;
        {
          std::lock_guard<std::mutex> lk(m_);
          if (!free_.empty()) {
            block = std::move(free_.back());
            free_.pop_back();
          }
        }
        if (!block.data) block.data.reset(new char[kBlock]);
        size_t filled = 0;
        while (filled < kBlock) {
          const size_t k = inner_->read(block.data.get() + filled, kBlock - filled);
          if (k == 0) break;
          filled += k;
        }
        block.size = filled;
        raw_pos_.store(inner_->raw_position());
        std::unique_lock<std::mutex> lk(m_);
        cv_.wait(lk, [this] { return queue_.size() < kDepth || stop_; });
        if (stop_) return;
        if (filled == 0) break;
        queue_.push_back(std::move(block));
        lk.unlock();
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lk(m_);
      error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lk(m_);
      finished_ = true;
    }
    cv_.notify_all();
  }
  std::unique_ptr<ByteSource> inner_;
  std::thread worker_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Block> queue_;
  std::vector<Block> free_;
  Block cur_;
  size_t cur_off_ = 0;
  bool stop_ = false, finished_ = false;
  std::exception_ptr error_;
  std::atomic<uint64_t> raw_pos_{0};
};

std::unique_ptr<ByteSource> sniff(std::unique_ptr<ByteSource> raw, const std::string& name, bool* gzipped = nullptr) {
  std::string head(2, '\0');
  size_t got = 0;
  while (got < 2) {
    const size_t k = raw->read(head.data() + got, 2 - got);
    if (k == 0) break;
    got += k;
  }
  head.resize(got);
  const bool gz = got == 2 && static_cast<unsigned char>(head[0]) == 0x1f &&
                  static_cast<unsigned char>(head[1]) == 0x8b;
  std::unique_ptr<ByteSource> src = std::make_unique<PrefixedSource>(std::move(raw), head);
  if (gz) src = std::make_unique<GzipSource>(std::move(src), name);
  if (gzipped) *gzipped = gz;
  return src;
}

}  // namespace

std::unique_ptr<ByteSource> open_byte_source(const std::string& path, bool read_ahead) {
  std::unique_ptr<ByteSource> raw;
  if (path == "-") {
    raw = std::make_unique<RawSource>(0, false, "stdin");
  } else {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw DataError(std::string("cannot open: ") + std::strerror(errno), path);
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
      ::close(fd);
      throw DataError("is a directory", path);
    }
    raw = std::make_unique<RawSource>(fd, true, path);
  }
  const bool regular = raw->raw_size() > 0;
  bool gz = false;
  auto src = sniff(std::move(raw), path == "-" ? "stdin" : path, &gz);
  // A second thread pays off for decompression and pipes, not for plain files.
  if (read_ahead && (gz || !regular)) src = std::make_unique<ReadAheadSource>(std::move(src));
  return src;
}

std::unique_ptr<ByteSource> memory_byte_source(std::string_view data) {
  return sniff(std::make_unique<RawSource>(data), "memory");
}

LineReader::LineReader(std::unique_ptr<ByteSource> source, std::string name)
    : src_(std::move(source)), name_(std::move(name)), buf_(new char[1 << 20]), cap_(1 << 20) {}

bool LineReader::refill() {
  if (eof_) return false;
  if (begin_ > 0) {  // keep the partial line, move it to the front
    std::memmove(buf_.get(), buf_.get() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == cap_) {  // a line longer than the buffer: grow
    std::unique_ptr<char[]> bigger(new char[cap_ * 2]);
    std::memcpy(bigger.get(), buf_.get(), end_);
    buf_ = std::move(bigger);
    cap_ *= 2;
  }
  const size_t k = src_->read(buf_.get() + end_, cap_ - end_);
  if (k == 0) {
    eof_ = true;
    return false;
  }
  end_ += k;
  return true;
}

bool LineReader::next(std::string_view& line) {
  size_t scan = begin_;
  for (;;) {
    const void* nl = std::memchr(buf_.get() + scan, '\n', end_ - scan);
    if (nl) {
      const size_t pos = static_cast<size_t>(static_cast<const char*>(nl) - buf_.get());
      size_t len = pos - begin_;
      if (len > 0 && buf_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buf_.get() + begin_, len);
      begin_ = pos + 1;
      ++line_;
      return true;
    }
    const size_t partial = end_ - begin_;
    if (!refill()) {
      if (partial == 0) return false;
      size_t len = end_ - begin_;  // last line without a newline
      if (len > 0 && buf_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buf_.get() + begin_, len);
      begin_ = end_;
      ++line_;
      return true;
    }
    scan = begin_ + partial;
  }
}

}  // namespace grantraj::io
