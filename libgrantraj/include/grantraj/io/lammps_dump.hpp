// Streaming reader of LAMMPS text dumps (`dump custom`/`atom`), one frame at a time:
// header items in any order (UNITS, TIME, TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS in the
// orthogonal, `xy xz yz` bounding-box and `abc origin` forms), then the atom lines,
// of which only the selected columns are parsed. Every error names file:line.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grantraj/box.hpp"
#include "grantraj/io/byte_source.hpp"

namespace grantraj::io {

enum class BoxForm { orthogonal, tilted, general };

struct DumpHeader {
  size_t index = 0;             //!< 0-based frame number in the file
  uint64_t line = 0;            //!< line of ITEM: TIMESTEP (or the first item)
  int64_t step = 0;
  std::optional<double> time;   //!< ITEM: TIME, if written
  std::optional<std::string> units;  //!< ITEM: UNITS, if written (first frame only)
  size_t atoms = 0;
  Box box;
  BoxForm box_form = BoxForm::orthogonal;
  std::string boundary;         //!< e.g. "pp pp pp"
  std::vector<std::string> columns;  //!< names after ITEM: ATOMS
  std::string where() const;    //!< "frame K (timestep S)"
};

//! One frame's atom lines, copied out of the reader so that they can be parsed later
//! or on another thread.
struct AtomLines {
  std::string text;            //!< the lines back to back, each ended by '\n', then 8 bytes of padding
  std::vector<size_t> starts;  //!< where each line starts in text (+ the end)
  std::string file;            //!< for messages
  uint64_t first_line = 0;     //!< line number of the first atom line
  size_t size() const { return starts.empty() ? 0 : starts.size() - 1; }
  std::string_view line(size_t i) const { return {text.data() + starts[i], starts[i + 1] - starts[i] - 1}; }
};

//! Parses the atom lines of a frame. For each column c in `select` (indices into
//! h.columns), out[atom * select.size() + j] = value of column select[j]. `integral[j]`
//! demands an integer value there. Non-finite values are errors, naming file:line of
//! the first bad line. Parallel (OpenMP).
void parse_atom_lines(const DumpHeader& h, const AtomLines& lines, const std::vector<int>& select,
                      const std::vector<bool>& integral, std::vector<double>& out);
//! The same for lines [lo, hi) only, into those rows of out (which holds lines.size()
//! rows), with at most `threads` threads (0: OpenMP's default).
void parse_atom_lines(const DumpHeader& h, const AtomLines& lines, const std::vector<int>& select,
                      const std::vector<bool>& integral, double* out, size_t lo, size_t hi, int threads);

class DumpReader {
 public:
  explicit DumpReader(LineReader lines);
  //! Reads the next header; false at a clean end of file.
  bool next_header(DumpHeader& h);
  //! Copies out the atom lines of the frame just read (h), checking their count.
  void read_atom_lines(const DumpHeader& h, AtomLines& lines);
  //! read_atom_lines, then parse_atom_lines.
  void read_atoms(const DumpHeader& h, const std::vector<int>& select,
                  const std::vector<bool>& integral, std::vector<double>& out);
  const LineReader& lines() const { return lines_; }
  const std::string& name() const { return lines_.name(); }

 private:
  [[noreturn]] void fail(const std::string& what) const;
  bool next_line(std::string_view& line);
  LineReader lines_;
  size_t frames_ = 0;
  std::optional<std::string> pending_units_;
  AtomLines atom_lines_;
};

}  // namespace grantraj::io
