#include "grantraj/io/lammps_dump.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include <omp.h>

#include "grantraj/error.hpp"
#include "grantraj/io/decimal.hpp"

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
        // Line 1 carries xy, line 2 xz, line 3 yz; x needs all of them (docs/physics.md b).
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

struct LineError {
  std::string what;  // empty: the line is fine
};

// Parses one atom line into row[slot] for the selected columns. The value checks wait
// on each number's division, so the fast pass leaves them to first_invalid_row() and only a
// failing line is parsed again with them, for its message.
template <bool CheckValues>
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
    const char* ptr = parse_decimal(p, end, v);
    if (!ptr || (ptr < end && !is_space(*ptr))) {
      const char* q = p;
      while (q < end && !is_space(*q)) ++q;
      return {"column '" + h.columns[c] + "' holds a non-numeric value '" + std::string(p, q) + "' (" + h.where() + ")"};
    }
    if (CheckValues && !std::isfinite(v)) return {"column '" + h.columns[c] + "' holds a non-finite value (" + h.where() + ")"};
    if (CheckValues && integral[static_cast<size_t>(slot)] && (v != std::floor(v) || std::abs(v) > 9007199254740992.0))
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

// The first of rows [0, n) holding a non-finite value, or a non-integer (or one beyond
// 2^53) in one of int_slots; n when all are valid. Branch-free per row.
size_t first_invalid_row(const double* rows, size_t n, size_t nsel, const std::vector<size_t>& int_slots) {
  for (size_t i = 0; i < n; ++i) {
    const double* r = rows + i * nsel;
    bool ok = true;
    for (size_t j = 0; j < nsel; ++j) ok &= std::isfinite(r[j]);
    for (size_t j : int_slots)
      ok &= std::abs(r[j]) <= 9007199254740992.0 && r[j] == static_cast<double>(static_cast<int64_t>(r[j]));
    if (!ok) return i;
  }
  return n;
}
}  // namespace

void DumpReader::read_atom_lines(const DumpHeader& h, AtomLines& lines) {
  lines.text.clear();
  lines.starts.clear();
  lines.file = lines_.name();
  std::string_view line;
  for (size_t a = 0; a < h.atoms; ++a) {
    if (!next_line(line))
      throw DataError("truncated " + h.where() + ": file ends after " + std::to_string(a) + " of " +
                          std::to_string(h.atoms) + " atoms",
                      lines_.where());
    if (line.size() >= 5 && line.substr(0, 5) == "ITEM:")
      fail(h.where() + " has only " + std::to_string(a) + " atom lines, NUMBER OF ATOMS says " +
           std::to_string(h.atoms));
    lines.starts.push_back(lines.text.size());
    lines.text.append(line);
    lines.text.push_back('\n');  // parse_decimal's digit scan stops here
  }
  lines.starts.push_back(lines.text.size());
  lines.text.append(8, '\0');  // and may load 8 bytes from the last position
  lines.first_line = lines_.line_number() + 1 - h.atoms;
}

void DumpReader::read_atoms(const DumpHeader& h, const std::vector<int>& select, const std::vector<bool>& integral,
                            std::vector<double>& out) {
  read_atom_lines(h, atom_lines_);
  parse_atom_lines(h, atom_lines_, select, integral, out);
}

void parse_atom_lines(const DumpHeader& h, const AtomLines& lines, const std::vector<int>& select,
                      const std::vector<bool>& integral, std::vector<double>& out) {
  if (lines.size() != h.atoms) throw DataError(h.where() + ": the atom lines do not belong to this header", lines.file);
  // Sized only now, when the lines exist: a corrupt NUMBER OF ATOMS cannot allocate.
  out.resize(lines.size() * select.size());
  parse_atom_lines(h, lines, select, integral, out.data(), 0, lines.size(), 0);
}

// Number parsing is most of an import, so the lines are parsed in parallel, in chunks
// that are parsed and then checked (see parse_atom_line).
void parse_atom_lines(const DumpHeader& h, const AtomLines& lines, const std::vector<int>& select,
                      const std::vector<bool>& integral, double* out, size_t lo, size_t hi, int threads) {
  const size_t ncol = h.columns.size(), nsel = select.size();
  std::vector<int> col_to_slot(ncol, -1);
  for (size_t j = 0; j < nsel; ++j) {
    // The selection comes from an earlier frame; this one may have fewer columns.
    if (select[j] < 0 || static_cast<size_t>(select[j]) >= ncol)
      throw DataError(h.where() + " has only " + std::to_string(ncol) + " ATOMS columns, fewer than the columns asked for",
                      lines.file + ":" + std::to_string(h.line));
    col_to_slot[static_cast<size_t>(select[j])] = static_cast<int>(j);
  }
  std::vector<size_t> int_slots;
  for (size_t j = 0; j < nsel; ++j)
    if (integral[j]) int_slots.push_back(j);
  constexpr size_t kChunk = 64;
  const size_t count = hi - lo;
  const auto chunks = static_cast<std::ptrdiff_t>((count + kChunk - 1) / kChunk);
  if (threads <= 0) threads = omp_get_max_threads();
  size_t bad = hi;
  std::string bad_what;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1 && count > 4 * kChunk)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) {
    const size_t clo = lo + static_cast<size_t>(c) * kChunk, chi = std::min(hi, clo + kChunk);
    size_t first = chi;
    LineError e;
    for (size_t i = clo; i < chi && first == chi; ++i) {
      e = parse_atom_line<false>(lines.line(i), h, col_to_slot, integral, out + i * nsel);
      if (!e.what.empty()) first = i;
    }
    const size_t invalid = clo + first_invalid_row(out + clo * nsel, first - clo, nsel, int_slots);
    if (invalid < first) {
      first = invalid;
      e = parse_atom_line<true>(lines.line(first), h, col_to_slot, integral, out + first * nsel);
    }
    if (first < chi) {
#pragma omp critical(grantraj_dump_error)
      if (first < bad) {  // report the first bad line, as a serial reader would
        bad = first;
        bad_what = std::move(e.what);
      }
    }
  }
  if (bad < hi) throw DataError(bad_what, lines.file + ":" + std::to_string(lines.first_line + bad));
}

}  // namespace grantraj::io
