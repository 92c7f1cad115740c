// parse_decimal against std::from_chars: the same double, bit for bit, and the same end,
// across the lengths where the 8-byte digit scan changes path (7, 8, 9, 16, 19, 20 digits).
#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

#include "grantraj/byte_size.hpp"
#include "grantraj/io/decimal.hpp"

using grantraj::io::parse_decimal;

namespace {
// The token followed by a separator and the padding parse_decimal may read.
struct Padded {
  explicit Padded(const std::string& tok, char sep = ' ') : buf(tok + sep + std::string(8, '\0')), n(tok.size()) {}
  std::string buf;
  size_t n;
};

// Expects parse_decimal to agree with from_chars (for inputs from_chars accepts).
void expect_like_from_chars(const std::string& tok, char sep = ' ') {
  Padded p(tok, sep);
  const char* b = p.buf.data();
  double got = -12345, want = -12345;
  const char* end = parse_decimal(b, b + p.n, got);
  const auto [ptr, ec] = std::from_chars(b, b + p.n, want);
  if (ec != std::errc()) {
    EXPECT_EQ(end, nullptr) << tok;
    return;
  }
  ASSERT_NE(end, nullptr) << tok;
  EXPECT_EQ(end - b, ptr - b) << tok;
  uint64_t gb, wb;
  std::memcpy(&gb, &got, 8);
  std::memcpy(&wb, &want, 8);
  EXPECT_EQ(gb, wb) << tok << " gave " << got << ", from_chars " << want;
}
}  // namespace

TEST(Decimal, DigitRunLengthsAroundTheEightByteBlocks) {
  for (int len = 1; len <= 24; ++len) {
    std::string digits;
    for (int i = 0; i < len; ++i) digits += static_cast<char>('1' + (i * 7) % 9);
    for (const std::string& form : {digits, "-" + digits, "0." + digits, digits + ".5", digits + "e-7",
                                    "3." + digits + "e+12", "000" + digits, "0.000" + digits})
      expect_like_from_chars(form);
  }
}

TEST(Decimal, EdgeCases) {
  for (const char* t : {"0", "-0", "0.0", "-0.000", "1", "9", "10", "1.", ".5", "-.5", "1e0", "1E5", "1e-22", "1e22",
                        "1e23", "1e-23", "9007199254740992", "9007199254740993", "18446744073709551615",
                        "99999999999999999999", "123456789012345678", "4.9406564584124654e-324", "1.7976931348623157e308",
                        "1e400", "inf", "-inf", "nan", "e5", "-", ".", "1e", "1e+", "0x10", "12abc", "1.5.3"})
    expect_like_from_chars(t);
  // The byte after the number must not be taken for a digit, whatever it is.
  for (char sep : {'\n', '\t', '\0', '/', ':', '.', 'e', '\x80', '\xff'}) {
    expect_like_from_chars("12345678", sep);
    expect_like_from_chars("3.25", sep);
  }
}

TEST(Decimal, PlusSignIsAcceptedOnTheFastPath) {
  Padded p("+2.5");
  double v = 0;
  const char* b = p.buf.data();
  EXPECT_EQ(parse_decimal(b, b + p.n, v), b + p.n);
  EXPECT_EQ(v, 2.5);
}

TEST(Decimal, RandomDigitStringsAgreeWithFromChars) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> len(0, 21), digit(0, 9), coin(0, 3), ex(-40, 40);
  for (int n = 0; n < 200000; ++n) {
    std::string t;
    if (coin(rng) == 0) t += '-';
    const int a = len(rng), b = len(rng);
    for (int i = 0; i < a; ++i) t += static_cast<char>('0' + digit(rng));
    if (coin(rng) != 0) {
      t += '.';
      for (int i = 0; i < b; ++i) t += static_cast<char>('0' + digit(rng));
    }
    if (coin(rng) == 0) t += "e" + std::to_string(ex(rng));
    expect_like_from_chars(t);
    if (HasFailure()) return;
  }
}

// Memory budgets as typed (msd-tensor --memory, the benchmarks).
TEST(ByteSize, UnitsAndRefusals) {
  EXPECT_EQ(grantraj::parse_byte_size("512M"), size_t{512} << 20);
  EXPECT_EQ(grantraj::parse_byte_size("2G"), size_t{2} << 30);
  EXPECT_EQ(grantraj::parse_byte_size("1.5GiB"), size_t{3} << 29);
  EXPECT_EQ(grantraj::parse_byte_size("64K"), size_t{64} << 10);
  EXPECT_EQ(grantraj::parse_byte_size("1000"), size_t{1000});
  EXPECT_EQ(grantraj::parse_byte_size("7B"), size_t{7});
  for (const char* bad : {"", "M", "abc", "512X", "0", "-1G", "nanM", "1e30G", "512 M"})
    EXPECT_THROW(grantraj::parse_byte_size(bad), std::invalid_argument) << "'" << bad << "'";
}
