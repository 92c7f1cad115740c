// Engine checkpoints: a flat, versioned byte image of the state (native endianness; a
// checkpoint is for resuming on the same kind of machine, not for archiving).
#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "grantraj/error.hpp"
#include "grantraj/generator/engine.hpp"

namespace grantraj::gen {
namespace {

constexpr char kMagic[8] = {'G', 'T', 'J', 'C', 'K', 'P', 'T', '3'};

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

// A restored pair list must index only the n grains and be consistent in itself.
void check_pairs(const PairList& pl, size_t n, const Reader& r) {
  if (pl.offset.size() != n + 1 || pl.offset.back() != pl.j.size() || pl.shift.size() != 3 * pl.j.size()) r.fail();
  for (const uint32_t j : pl.j)
    if (j >= n) r.fail();
}

}  // namespace

// The one list of what a checkpoint holds, in order, for both directions (Self is
// const Engine when saving); the pair lists' derived data is recomputed on load.
template <class Self, class Archive>
void Engine::fields(Self& e, Archive& a) {
  auto& s = e.s_;
  for (auto* v : {&s.x, &s.v, &s.omega, &s.f, &s.torque, &s.radius, &s.mass}) a.vec(*v);
  a.vec(s.image);
  a.pod(s.cell);
  a.pod(s.step);
  a.pod(s.time);
  a.pod(s.offset);
  a.pod(s.flips);
  a.vec(e.pairs_.offset);
  a.vec(e.pairs_.j);
  a.vec(e.pairs_.shift);
  a.vec(e.pairs_.history);
  a.vec(e.pairs_.touching);
  a.vec(e.xhold_);
  a.pod(e.xz_hold_);
  a.vec(e.outer_.offset);
  a.vec(e.outer_.j);
  a.vec(e.outer_.shift);
  a.vec(e.xhold_inner_);
  a.pod(e.xz_hold_inner_);
  a.pod(e.inner_skin_);
  a.pod(e.refilters_);
  a.pod(e.seg_begin_);
  a.pod(e.seg_end_);
  a.pod(e.tilt_start_);
  a.pod(e.tilt_stop_);
  a.pod(e.flip_pending_);
  a.pod(e.tilt_flip_);
  a.pod(e.flip_sign_);
  a.pod(e.rebuilds_);
  a.pod(e.nonaffine_);
  a.vec(e.u_);
  a.vec(e.xu_prev_);
  a.pod(e.strain_prev_);
  a.pod(e.le_base_);
}

std::vector<char> Engine::save_state() const {
  if (kick_pending_) throw std::logic_error("Engine::save_state with a half kick pending: settle() first");
  std::vector<char> b(kMagic, kMagic + 8);
  Writer w(b);
  w.pod<uint64_t>(s_.n);
  fields(*this, w);
  if (scratch_.energy) w.pod(energy_);  // only then: the image of other runs is unchanged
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
  fields(*this, r);
  if (scratch_.energy) r.pod(energy_);
  if (!r.done()) r.fail();
  for (const auto* v : {&s_.x, &s_.v, &s_.omega, &s_.f, &s_.torque})
    if (v->size() != 3 * n) r.fail();
  if (s_.radius.size() != n || s_.mass.size() != n || s_.image.size() != 3 * n || xhold_.size() != 3 * n) r.fail();
  check_pairs(pairs_, n, r);
  if (pairs_.touching.size() != pairs_.j.size()) r.fail();
  derive_pair_data(s_, pairs_);
  if (!outer_.offset.empty()) {
    check_pairs(outer_, n, r);
    derive_pair_data(s_, outer_);
    if (!link_to_outer(outer_, pairs_)) r.fail();
  }
  r_max_ = 0;
  dtfm_.clear();  // masses may differ: the integration factors are recomputed
  for (double rad : s_.radius) r_max_ = std::max(r_max_, rad);
}

}  // namespace grantraj::gen
