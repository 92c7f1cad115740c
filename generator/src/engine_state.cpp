// Engine checkpoints: a flat, versioned byte image of the state (native endianness; a
// checkpoint is for resuming on the same kind of machine, not for archiving).
#include <algorithm>
#include <cstring>

#include "grantraj/error.hpp"
#include "grantraj/generator/engine.hpp"

namespace grantraj::gen {
namespace {

constexpr char kMagic[8] = {'G', 'T', 'J', 'C', 'K', 'P', 'T', '2'};

class Writer {
 public:
  explicit Writer(std::vector<char>& b) : b_(b) {}
  template <class T>
  void pod(const T& v) {
    bytes(&v, sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }

 private:
  // resize + memcpy: gcc 12 warns (falsely) on vector::insert of a byte range here.
  void bytes(const void* p, size_t n) {
    const size_t at = b_.size();
    b_.resize(at + n);
    if (n) std::memcpy(b_.data() + at, p, n);
  }
  std::vector<char>& b_;
};

class Reader {
 public:
  Reader(const std::vector<char>& b, const std::string& where) : b_(b), where_(where) {}
  template <class T>
  void pod(T& v) {
    need(sizeof(T));
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
  }
  template <class T>
  void vec(std::vector<T>& v) {
    uint64_t n = 0;
    pod(n);
    if (n > (b_.size() - at_) / sizeof(T)) fail();
    v.resize(n);
    std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }
  bool done() const { return at_ == b_.size(); }
  [[noreturn]] void fail() const { throw DataError("truncated or corrupt checkpoint", where_); }

 private:
  void need(size_t n) const {
    if (b_.size() - at_ < n) fail();
  }
  const std::vector<char>& b_;
  const std::string& where_;
  size_t at_ = 0;
};

}  // namespace

std::vector<char> Engine::save_state() const {
  std::vector<char> b(kMagic, kMagic + 8);
  Writer w(b);
  w.pod<uint64_t>(s_.n);
  for (const auto* v : {&s_.x, &s_.v, &s_.omega, &s_.f, &s_.torque, &s_.radius, &s_.mass}) w.vec(*v);
  w.vec(s_.image);
  w.pod(s_.cell);
  w.pod(s_.step);
  w.pod(s_.time);
  w.pod(s_.offset);
  w.pod(s_.flips);
  w.vec(pairs_.offset);
  w.vec(pairs_.j);
  w.vec(pairs_.shift);
  w.vec(pairs_.history);
  w.vec(pairs_.touching);
  w.vec(xhold_);
  w.pod(xz_hold_);
  w.vec(outer_.offset);
  w.vec(outer_.j);
  w.vec(outer_.shift);
  w.vec(xhold_inner_);
  w.pod(xz_hold_inner_);
  w.pod(inner_skin_);
  w.pod(refilters_);
  w.pod(seg_begin_);
  w.pod(seg_end_);
  w.pod(tilt_start_);
  w.pod(tilt_stop_);
  w.pod(flip_pending_);
  w.pod(tilt_flip_);
  w.pod(flip_sign_);
  w.pod(rebuilds_);
  w.pod(nonaffine_);
  w.vec(u_);
  w.vec(xu_prev_);
  w.pod(strain_prev_);
  return b;
}

void Engine::load_state(const std::vector<char>& b, const std::string& where) {
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 8) != 0)
    throw DataError("not a grantraj checkpoint (or another version)", where);
  const std::vector<char> body(b.begin() + 8, b.end());
  Reader r(body, where);
  uint64_t n = 0;
  r.pod(n);
  if (n != s_.n) throw DataError("the checkpoint holds " + std::to_string(n) + " grains, the scene " + std::to_string(s_.n), where);
  for (auto* v : {&s_.x, &s_.v, &s_.omega, &s_.f, &s_.torque, &s_.radius, &s_.mass}) {
    r.vec(*v);
    if (v->size() != (v == &s_.radius || v == &s_.mass ? n : 3 * n)) r.fail();
  }
  r.vec(s_.image);
  r.pod(s_.cell);
  r.pod(s_.step);
  r.pod(s_.time);
  r.pod(s_.offset);
  r.pod(s_.flips);
  r.vec(pairs_.offset);
  r.vec(pairs_.j);
  r.vec(pairs_.shift);
  r.vec(pairs_.history);
  r.vec(pairs_.touching);
  r.vec(xhold_);
  r.pod(xz_hold_);
  r.vec(outer_.offset);
  r.vec(outer_.j);
  r.vec(outer_.shift);
  r.vec(xhold_inner_);
  r.pod(xz_hold_inner_);
  r.pod(inner_skin_);
  r.pod(refilters_);
  r.pod(seg_begin_);
  r.pod(seg_end_);
  r.pod(tilt_start_);
  r.pod(tilt_stop_);
  r.pod(flip_pending_);
  r.pod(tilt_flip_);
  r.pod(flip_sign_);
  r.pod(rebuilds_);
  r.pod(nonaffine_);
  r.vec(u_);
  r.vec(xu_prev_);
  r.pod(strain_prev_);
  if (!r.done() || s_.image.size() != 3 * n || pairs_.offset.size() != n + 1 || xhold_.size() != 3 * n) r.fail();
  if (pairs_.offset.back() != pairs_.j.size()) r.fail();
  for (const uint32_t j : pairs_.j)
    if (j >= n) r.fail();
  if (pairs_.shift.size() != 3 * pairs_.j.size() || pairs_.touching.size() != pairs_.j.size()) r.fail();
  derive_pair_data(s_, pairs_);
  if (!outer_.offset.empty()) {
    if (outer_.offset.size() != n + 1 || outer_.offset.back() != outer_.j.size() ||
        outer_.shift.size() != 3 * outer_.j.size())
      r.fail();
    for (const uint32_t j : outer_.j)
      if (j >= n) r.fail();
    derive_pair_data(s_, outer_);
  }
  r_max_ = 0;
  dtfm_.clear();  // masses may differ: the integration factors are recomputed
  for (double rad : s_.radius) r_max_ = std::max(r_max_, rad);
}

}  // namespace grantraj::gen
