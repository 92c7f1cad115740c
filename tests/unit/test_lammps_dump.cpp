// The text-dump reader on its own: header forms, column selection, and errors that
// name the line.
#include <gtest/gtest.h>
#include <zlib.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/io/lammps_dump.hpp"

using namespace grantraj;
using namespace grantraj::io;

namespace {
// The reader does not own its bytes: keep every text alive for the whole test run.
DumpReader reader(std::string text) {
  static std::vector<std::unique_ptr<std::string>> keep;
  keep.push_back(std::make_unique<std::string>(std::move(text)));
  return DumpReader(LineReader(memory_byte_source(*keep.back()), "t.dump"));
}

const char* kTriclinic =
    "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n2\n"
    "ITEM: BOX BOUNDS xy xz yz pp pp pp\n-1.5 12 -1\n0 8 2.5\n0 6 0.5\n"
    "ITEM: ATOMS id type x y z vx\n2 1 1.0 2.0 3.0 0.5\n1 1 4 5 6 -0.25\n";

std::string gzip(const std::string& s) {
  uLongf n = compressBound(static_cast<uLong>(s.size())) + 64;
  std::string out(n, '\0');
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(s.data()));
  zs.avail_in = static_cast<uInt>(s.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(n);
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string error_of(const std::string& text) {
  try {
    auto r = reader(text);
    DumpHeader h;
    std::vector<double> out;
    while (r.next_header(h)) {
      std::vector<int> sel(h.columns.size());
      for (size_t i = 0; i < sel.size(); ++i) sel[i] = static_cast<int>(i);
      r.read_atoms(h, sel, std::vector<bool>(sel.size(), false), out);
    }
  } catch (const DataError& e) {
    return std::string(e.what()) + " @ " + e.where();
  }
  return "no error";
}
}  // namespace

TEST(DumpReader, TriclinicHeaderInvertsBoundingBox) {
  auto r = reader(kTriclinic);
  DumpHeader h;
  ASSERT_TRUE(r.next_header(h));
  EXPECT_EQ(h.step, 100);
  EXPECT_EQ(h.atoms, 2u);
  EXPECT_EQ(h.box_form, BoxForm::tilted);
  // xlo = -1.5 - min(0,-1,2.5,1.5) = -0.5, xhi = 12 - 2.5 = 9.5
  EXPECT_DOUBLE_EQ(h.box.origin.x(), -0.5);
  EXPECT_DOUBLE_EQ(h.box.lx(), 10.0);
  EXPECT_DOUBLE_EQ(h.box.xy(), -1);
  EXPECT_DOUBLE_EQ(h.box.xz(), 2.5);
  EXPECT_DOUBLE_EQ(h.box.yz(), 0.5);
  EXPECT_DOUBLE_EQ(h.box.ly(), 7.5);
  std::vector<double> out;
  r.read_atoms(h, {5, 0}, {false, true}, out);  // vx and id, in that order
  EXPECT_EQ(out, (std::vector<double>{0.5, 2, -0.25, 1}));
  EXPECT_FALSE(r.next_header(h));
}

TEST(DumpReader, OrthogonalGeneralUnitsAndTime) {
  auto r = reader(
      "ITEM: UNITS\nlj\nITEM: TIME\n2.5\nITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n0\n"
      "ITEM: BOX BOUNDS pp pp pp\n0 10\n-1 1\n2 3\nITEM: ATOMS id x y z\n"
      "ITEM: TIMESTEP\n8\nITEM: NUMBER OF ATOMS\n1\n"
      "ITEM: BOX BOUNDS abc origin pp pp pp\n10 0 0 1\n1 9 0 2\n0.5 0.25 8 3\nITEM: ATOMS id x y z\n1 1 2 3\n");
  DumpHeader h;
  std::vector<double> out;
  ASSERT_TRUE(r.next_header(h));
  EXPECT_EQ(*h.units, "lj");
  EXPECT_DOUBLE_EQ(*h.time, 2.5);
  EXPECT_DOUBLE_EQ(h.box.ly(), 2.0);
  EXPECT_DOUBLE_EQ(h.box.origin.z(), 2.0);
  r.read_atoms(h, {0}, {true}, out);
  ASSERT_TRUE(r.next_header(h));
  EXPECT_EQ(h.box_form, BoxForm::general);
  EXPECT_DOUBLE_EQ(h.box.edges(2, 1), 0.25);
  EXPECT_DOUBLE_EQ(h.box.origin.y(), 2);
}

TEST(DumpReader, GzipAndConcatenatedMembers) {
  const std::string text = kTriclinic;
  auto r = reader(gzip(text) + gzip(text));
  DumpHeader h;
  std::vector<double> out;
  int frames = 0;
  while (r.next_header(h)) {
    r.read_atoms(h, {0}, {true}, out);
    ++frames;
  }
  EXPECT_EQ(frames, 2);
}

TEST(DumpReader, CrlfLineEndings) {
  std::string text = kTriclinic;
  std::string crlf;
  for (char c : text) crlf += (c == '\n') ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(error_of(crlf), "no error");
}

TEST(DumpReader, ErrorsNameTheLine) {
  EXPECT_EQ(error_of(""), "empty dump: no ITEM: TIMESTEP found @ t.dump:0");
  const std::string t = kTriclinic;
  // Truncated: the last atom line is missing.
  EXPECT_NE(error_of(t.substr(0, t.rfind("1 1 4"))).find("truncated frame 0 (timestep 100): file ends after 1 of 2 atoms"),
            std::string::npos);
  std::string bad = t;
  bad.replace(bad.find("0.5\n1 1"), 3, "abc");
  EXPECT_EQ(error_of(bad), "column 'vx' holds a non-numeric value 'abc' (frame 0 (timestep 100)) @ t.dump:10");
  bad = t;
  bad.replace(bad.find("-0.25"), 5, "nan");
  EXPECT_EQ(error_of(bad), "column 'vx' holds a non-finite value (frame 0 (timestep 100)) @ t.dump:11");
  bad = t;
  bad.replace(bad.find("-0.25"), 5, "");
  EXPECT_EQ(error_of(bad), "atom line has 5 fields, the ATOMS header names 6 (frame 0 (timestep 100)) @ t.dump:11");
  EXPECT_EQ(error_of("hello\n"), "expected ITEM: TIMESTEP (is this a LAMMPS text dump?) @ t.dump:1");
  // A header announcing more atoms than follow before the next frame.
  bad = t;
  bad.replace(bad.find("ATOMS\n2"), 7, "ATOMS\n3");
  EXPECT_NE(error_of(bad + t).find("has only 2 atom lines"), std::string::npos);
}

TEST(DumpReader, CorruptGzipIsAnError) {
  std::string gz = gzip(std::string(kTriclinic) + kTriclinic + kTriclinic);
  gz[gz.size() / 2] = static_cast<char>(gz[gz.size() / 2] ^ 0x5a);
  const std::string e = error_of(gz);
  EXPECT_TRUE(e.find("corrupt gzip") != std::string::npos || e.find("gzip") != std::string::npos) << e;
  std::string cut = gzip(kTriclinic);
  cut.resize(cut.size() - 12);
  EXPECT_NE(error_of(cut).find("truncated"), std::string::npos) << error_of(cut);
}

// The reader's fast decimal path must give exactly the double std::from_chars gives,
// for every precision LAMMPS users write (%g, %.11g, %.15g, %.17g, exponents, signs).
TEST(DumpReader, NumbersParseExactlyLikeFromChars) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mant(-1, 1);
  std::uniform_int_distribution<int> ex(-30, 30);
  std::string text = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n4000\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x\n";
  std::vector<std::string> written;
  auto format = [](int k, double v, char* buf, size_t n) {  // literal formats keep -Wformat-nonliteral quiet
    switch (k) {
      case 0: std::snprintf(buf, n, "%g", v); break;
      case 1: std::snprintf(buf, n, "%.11g", v); break;
      case 2: std::snprintf(buf, n, "%.15g", v); break;
      case 3: std::snprintf(buf, n, "%.17g", v); break;
      case 4: std::snprintf(buf, n, "%.3e", v); break;
      case 5: std::snprintf(buf, n, "%.16e", v); break;
      default: std::snprintf(buf, n, "%f", v); break;
    }
  };
  for (int i = 0; i < 4000; ++i) {
    char buf[64];
    format(i % 7, mant(rng) * std::pow(10.0, ex(rng)), buf, sizeof buf);
    written.emplace_back(buf);
    text += std::to_string(i + 1) + " " + buf + "\n";
  }
  written.emplace_back("0.000");
  auto r = reader(text);
  DumpHeader h;
  ASSERT_TRUE(r.next_header(h));
  std::vector<double> out;
  r.read_atoms(h, {1}, {false}, out);
  for (int i = 0; i < 4000; ++i) {
    double want = 0;
    std::from_chars(written[static_cast<size_t>(i)].data(), written[static_cast<size_t>(i)].data() + written[static_cast<size_t>(i)].size(), want);
    ASSERT_EQ(out[static_cast<size_t>(i)], want) << written[static_cast<size_t>(i)];
  }
}
