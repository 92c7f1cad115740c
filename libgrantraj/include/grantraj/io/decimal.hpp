#pragma once
// Decimal text to double, for the dump parser's hot loop.

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>

namespace grantraj::io {

static_assert(std::endian::native == std::endian::little, "the SWAR digit scan assumes little-endian loads");

namespace detail {
inline uint64_t load8(const char* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// Number of leading ASCII digits among the 8 bytes (the first byte is the lowest).
// A carry can only start at a non-digit byte and runs towards later bytes, so it never
// hides the first non-digit.
inline int leading_digits(uint64_t v) {
  const uint64_t x = v ^ 0x3030303030303030ULL;
  const uint64_t non = (x | (x + 0x7676767676767676ULL)) & 0x8080808080808080ULL;
  return non ? std::countr_zero(non) >> 3 : 8;
}

// Value of the first k (1..8) digits of v: the others are shifted out, zeros shifted in
// act as leading zeros; then three multiplies (pairs, quads, the eight).
inline uint64_t digits_value(uint64_t v, int k) {
  uint64_t x = (v ^ 0x3030303030303030ULL) << (8 * (8 - k));
  x = (x * 10) + (x >> 8);
  x = (((x & 0x000000FF000000FFULL) * 0x000F424000000064ULL) +
       (((x >> 16) & 0x000000FF000000FFULL) * 0x0000271000000001ULL)) >>
      32;
  return static_cast<uint32_t>(x);
}

inline constexpr uint64_t kPow10u[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};

// Appends a run of digits at q to m; false when more than 19 digits in all (m could overflow).
inline bool digit_run(const char*& q, uint64_t& m, int& ndigits) {
  for (;;) {
    const uint64_t w = load8(q);
    const int k = leading_digits(w);
    if (k == 0) return true;
    ndigits += k;
    if (ndigits > 19) return false;
    m = m * kPow10u[k] + digits_value(w, k);
    q += k;
    if (k < 8) return true;
  }
}
}  // namespace detail

//! Parses a decimal at p, returning the end of the number or nullptr when there is none.
//! Precondition: the byte at `end` is not a digit and 8 bytes from any position up to
//! `end` are readable (the caller pads its buffer), so digit runs are scanned 8 at a time.
//! Clinger's fast path: at most 19 digits with mantissa m <= 2^53 and a power of ten
//! within 1e+-22 make m*10^e one correctly rounded operation, the double
//! std::from_chars gives. Anything else (17-digit %.17g output, nan, inf) goes to
//! std::from_chars. A leading '+' is accepted only on the fast path.
inline const char* parse_decimal(const char* p, const char* end, double& v) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* q = p;
  bool neg = false;
  if (q < end && (*q == '-' || *q == '+')) neg = *q++ == '-';
  uint64_t m = 0;
  int ndigits = 0, exp10 = 0;
  if (!detail::digit_run(q, m, ndigits)) goto slow;
  if (q < end && *q == '.') {
    ++q;
    const int before = ndigits;
    if (!detail::digit_run(q, m, ndigits)) goto slow;
    exp10 = before - ndigits;
  }
  if (ndigits == 0) goto slow;
  if (q < end && (*q == 'e' || *q == 'E')) {
    const char* r = q + 1;
    bool eneg = false;
    if (r < end && (*r == '-' || *r == '+')) eneg = *r++ == '-';
    int e = 0;
    const char* digits_start = r;
    while (r < end && *r >= '0' && *r <= '9' && e < 10000) e = e * 10 + (*r++ - '0');
    if (r == digits_start) goto slow;
    exp10 += eneg ? -e : e;
    q = r;
  }
  if (exp10 < -22 || exp10 > 22 || m > (uint64_t{1} << 53)) goto slow;
  {
    const double mv = static_cast<double>(m);
    v = exp10 < 0 ? mv / kPow10[-exp10] : mv * kPow10[exp10];
    if (neg) v = -v;
    return q;
  }
slow:
  auto [ptr, ec] = std::from_chars(p, end, v);
  return ec == std::errc() ? ptr : nullptr;
}

}  // namespace grantraj::io
