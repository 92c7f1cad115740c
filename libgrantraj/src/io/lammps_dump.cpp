#include "grantraj/io/lammps_dump.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "grantraj/error.hpp"

namespace grantraj::io {

namespace {
bool is_space(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

template <class T>
bool parse_whole(std::string_view tok, T& v) {
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, v);
  return ec == std::errc() && ptr == end;
}
}  // namespace

std::string DumpHeader::where() const {
  return "frame " + std::to_string(index) + " (timestep " + std::to_string(step) + ")";
}

DumpReader::DumpReader(LineReader lines) : lines_(std::move(lines)) {}

void DumpReader::fail(const std::string& what) const { throw DataError(what, lines_.where()); }

bool DumpReader::next_line(std::string_view& line) { return lines_.next(line); }

bool DumpReader::next_header(DumpHeader& h) {
  h = DumpHeader{};
  h.index = frames_;
  std::string_view line;
  bool have_step = false, have_atoms = false, have_box = false, any = false;
  for (;;) {
    if (!next_line(line)) {
      if (!any) {
        if (frames_ == 0) fail("empty dump: no ITEM: TIMESTEP found");
        return false;
      }
      fail("truncated frame " + std::to_string(frames_) + ": file ends inside the header");
    }
    const std::string_view item = trim(line);
    if (item.empty() && !any) continue;  // tolerate blank lines between frames
    if (!starts_with(item, "ITEM:")) {
      fail(any ? "expected an ITEM: line in the header" : "expected ITEM: TIMESTEP (is this a LAMMPS text dump?)");
    }
    if (!any) h.line = lines_.line_number();
    any = true;
    const std::string_view what = trim(item.substr(5));
    std::string_view value;
    auto value_line = [&](const char* name) {
      if (!next_line(value)) fail(std::string("file ends after ITEM: ") + name);
      value = trim(value);
    };
    if (what == "TIMESTEP") {
      value_line("TIMESTEP");
      if (!parse_whole(value, h.step)) fail("TIMESTEP is not an integer: '" + std::string(value) + "'");
      have_step = true;
    } else if (what == "TIME") {
      value_line("TIME");
      double t = 0;
      if (!parse_whole(value, t) || !std::isfinite(t)) fail("TIME is not a finite number");
      h.time = t;
    } else if (what == "UNITS") {
      value_line("UNITS");
      pending_units_ = std::string(value);
    } else if (what == "NUMBER OF ATOMS") {
      value_line("NUMBER OF ATOMS");
      int64_t n = 0;
      if (!parse_whole(value, n) || n < 0) fail("NUMBER OF ATOMS is not a non-negative integer");
      h.atoms = static_cast<size_t>(n);
      have_atoms = true;
    } else if (starts_with(what, "BOX BOUNDS")) {
      const auto words = split(what.substr(10));
      std::vector<std::string_view> flags;
      bool tilted = false, general = false;
      for (auto w : words) {
        if (w == "xy" || w == "xz" || w == "yz") tilted = true;
        else if (w == "abc" || w == "origin") general = true;
        else flags.push_back(w);
      }
      for (auto f : flags) h.boundary += (h.boundary.empty() ? "" : " ") + std::string(f);
      double v[3][4] = {};
      const int ncol = general ? 4 : (tilted ? 3 : 2);
      for (int r = 0; r < 3; ++r) {
        if (!next_line(value)) fail("file ends inside BOX BOUNDS");
        const auto toks = split(value);
        if (static_cast<int>(toks.size()) < ncol)
          fail("BOX BOUNDS line has " + std::to_string(toks.size()) + " numbers, expected " + std::to_string(ncol));
        for (int c = 0; c < ncol; ++c)
          if (!parse_whole(toks[c], v[r][c]) || !std::isfinite(v[r][c]))
            fail("BOX BOUNDS value is not a finite number: '" + std::string(toks[c]) + "'");
      }
      if (general) {
        h.box_form = BoxForm::general;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) h.box.edges(r, c) = v[r][c];
          h.box.origin[r] = v[r][3];
        }
        const double det = h.box.edges.determinant();
        if (!std::isfinite(det) || !(std::abs(det) > 0)) fail("BOX BOUNDS abc vectors are degenerate");
      } else if (tilted) {
        // Line 1 carries xy, line 2 xz, line 3 yz; x needs all of them (physics.md b).
        h.box_form = BoxForm::tilted;
        h.box = Box::from_bounding_box(v[0][0], v[0][1], v[1][0], v[1][1], v[2][0], v[2][1], v[0][2],
                                       v[1][2], v[2][2]);
      } else {
        h.box = Box::from_lammps(v[0][0], v[0][1], v[1][0], v[1][1], v[2][0], v[2][1]);
      }
      if (!general)
        for (double len : {h.box.lx(), h.box.ly(), h.box.lz()})
          if (!(len > 0) || !std::isfinite(len)) fail("BOX BOUNDS give a non-positive or infinite box length");
      have_box = true;
    } else if (starts_with(what, "ATOMS")) {
      for (auto w : split(what.substr(5))) h.columns.emplace_back(w);
      if (!have_step) fail("ITEM: ATOMS before ITEM: TIMESTEP");
      if (!have_atoms) fail("ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
      if (!have_box) fail("ITEM: ATOMS before ITEM: BOX BOUNDS");
      if (h.columns.empty()) fail("ITEM: ATOMS names no columns");
      h.units = pending_units_;
      ++frames_;
      return true;
    } else {
      fail("unknown header item 'ITEM: " + std::string(what) + "'");
    }
  }
}

namespace {

// Clinger's fast path: a decimal with at most 15 significant digits and a power of ten
// within 1e+-22 is m * 10^e with m and 10^e exact doubles, so one multiply or divide
// is correctly rounded, the same double std::from_chars gives. Anything else (more
// digits, nan, inf, hex) goes to std::from_chars.
const char* parse_double(const char* p, const char* end, double& v) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* q = p;
  bool neg = false;
  if (q < end && (*q == '-' || *q == '+')) neg = *q++ == '-';
  uint64_t m = 0;
  int digits = 0, exp10 = 0;
  bool any = false;
  while (q < end && *q >= '0' && *q <= '9') {
    if (m != 0 || *q != '0') ++digits;
    m = m * 10 + static_cast<uint64_t>(*q++ - '0');
    any = true;
    if (digits > 15) goto slow;
  }
  if (q < end && *q == '.') {
    ++q;
    while (q < end && *q >= '0' && *q <= '9') {
      if (m != 0 || *q != '0') ++digits;
      m = m * 10 + static_cast<uint64_t>(*q++ - '0');
      --exp10;
      any = true;
      if (digits > 15) goto slow;
    }
  }
  if (!any) goto slow;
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
  if (exp10 < -22 || exp10 > 22) goto slow;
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

struct LineError {
  std::string what;  // empty: the line is fine
};

// Parses one atom line into row[slot] for the selected columns.
LineError parse_atom_line(std::string_view line, const DumpHeader& h, const std::vector<int>& col_to_slot,
                          const std::vector<bool>& integral, double* row) {
  const size_t ncol = h.columns.size();
  const char* p = line.data();
  const char* const end = p + line.size();
  size_t c = 0;
  for (;; ++c) {
    while (p < end && is_space(*p)) ++p;
    if (p == end) break;
    if (c >= ncol) return {"atom line has more than " + std::to_string(ncol) + " fields (" + h.where() + ")"};
    const int slot = col_to_slot[c];
    if (slot < 0) {
      while (p < end && !is_space(*p)) ++p;
      continue;
    }
    double v = 0;
    const char* ptr = parse_double(p, end, v);
    if (!ptr || (ptr < end && !is_space(*ptr))) {
      const char* q = p;
      while (q < end && !is_space(*q)) ++q;
      return {"column '" + h.columns[c] + "' holds a non-numeric value '" + std::string(p, q) + "' (" + h.where() + ")"};
    }
    if (!std::isfinite(v)) return {"column '" + h.columns[c] + "' holds a non-finite value (" + h.where() + ")"};
    if (integral[static_cast<size_t>(slot)] && (v != std::floor(v) || std::abs(v) > 9007199254740992.0))
      return {"column '" + h.columns[c] + "' must hold integers below 2^53, found '" + std::string(p, ptr) + "' (" +
              h.where() + ")"};
    row[slot] = v;
    p = ptr;
  }
  if (c != ncol)
    return {"atom line has " + std::to_string(c) + " fields, the ATOMS header names " + std::to_string(ncol) + " (" +
            h.where() + ")"};
  return {};
}
}  // namespace

// Lines are first copied out of the reader (which refills its buffer) into one block,
// then parsed in parallel: number parsing is most of an import.
void DumpReader::read_atoms(const DumpHeader& h, const std::vector<int>& select,
                            const std::vector<bool>& integral, std::vector<double>& out) {
  const size_t ncol = h.columns.size(), nsel = select.size();
  col_to_slot_.assign(ncol, -1);
  for (size_t j = 0; j < nsel; ++j) col_to_slot_[static_cast<size_t>(select[j])] = static_cast<int>(j);
  if (nsel > 0 && h.atoms > out.max_size() / nsel) fail("NUMBER OF ATOMS is too large");
  text_.clear();
  starts_.clear();
  std::string_view line;
  for (size_t a = 0; a < h.atoms; ++a) {
    if (!next_line(line))
      throw DataError("truncated " + h.where() + ": file ends after " + std::to_string(a) + " of " +
                          std::to_string(h.atoms) + " atoms",
                      lines_.where());
    if (line.size() >= 5 && line.substr(0, 5) == "ITEM:")
      fail(h.where() + " has only " + std::to_string(a) + " atom lines, NUMBER OF ATOMS says " +
           std::to_string(h.atoms));
    starts_.push_back(text_.size());
    text_.append(line);
  }
  starts_.push_back(text_.size());
  const uint64_t first_line = lines_.line_number() + 1 - h.atoms;
  // Sized only now, when the lines exist: a corrupt NUMBER OF ATOMS cannot allocate.
  out.resize(h.atoms * nsel);
  const auto n = static_cast<std::ptrdiff_t>(h.atoms);
  size_t bad = h.atoms;
  std::string bad_what;
#pragma omp parallel for schedule(static) if (n > 2048)
  for (std::ptrdiff_t a = 0; a < n; ++a) {
    const size_t i = static_cast<size_t>(a);
    const std::string_view l(text_.data() + starts_[i], starts_[i + 1] - starts_[i]);
    LineError e = parse_atom_line(l, h, col_to_slot_, integral, out.data() + i * nsel);
    if (!e.what.empty()) {
#pragma omp critical(grantraj_dump_error)
      if (i < bad) {  // report the first bad line, as a serial reader would
        bad = i;
        bad_what = std::move(e.what);
      }
    }
  }
  if (bad < h.atoms) throw DataError(bad_what, lines_.name() + ":" + std::to_string(first_line + bad));
}

}  // namespace grantraj::io
