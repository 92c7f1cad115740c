// libFuzzer harness for the LAMMPS text-dump path: bytes (plain or gzip) ->
// io::memory_byte_source -> io::LineReader -> io::DumpReader, twice:
//   1. the reader alone, every header and (a selection of) the atom columns of every frame;
//   2. the whole importer, import_lammps(), into an in-memory HDF5 file (core driver,
//      no backing store) with dt = 0.02; the frame and atom counts must agree with
//      pass 1, and with FUZZ_READBACK=1 the file is read back and checked too.
// grantraj::DataError and grantraj::UsageError are the expected answers to bad input;
// any other exception escapes and aborts (libFuzzer reports it as a crash), as do
// sanitizer reports, timeouts and out-of-memory.
#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "grantraj/error.hpp"
#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/byte_source.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/lammps_dump.hpp"
#include "grantraj/lammps_import.hpp"

namespace {

using namespace grantraj;

[[noreturn]] void invariant_failed(const char* what) {
  std::fprintf(stderr, "fuzz_lammps_dump: invariant violated: %s\n", what);
  std::abort();
}

// FUZZ_VERBOSE=1 prints why an input was rejected (for checking seeds and reproducers).
bool g_verbose = false;
// FUZZ_READBACK=1 also reads the written file back with TrajectoryReader (about 30%
// slower; catches writer/reader mismatches rather than parser bugs).
bool g_readback = false;

void rejected(const char* pass, const std::exception& e) {
  if (!g_verbose) return;
  const auto* d = dynamic_cast<const DataError*>(&e);
  std::fprintf(stderr, "fuzz_lammps_dump: %s rejected the input: %s%s%s\n", pass, e.what(),
               d && !d->where().empty() ? ": " : "", d ? d->where().c_str() : "");
}

bool integral_column(const std::string& name) {
  return name == "id" || name == "type" || name == "mol" || name == "ix" || name == "iy" ||
         name == "iz";
}

struct ReaderResult {
  bool ok = false;  // every frame parsed
  size_t frames = 0, atoms = 0;
};

// Pass 1: the reader on its own. Every third column is left unselected so the
// skipping path of read_atoms runs too.
ReaderResult read_all_frames(std::string_view data) {
  ReaderResult res;
  try {
    io::DumpReader reader(io::LineReader(io::memory_byte_source(data), "fuzz"));
    io::DumpHeader h;
    std::vector<double> out;
    while (reader.next_header(h)) {
      std::vector<int> select;
      std::vector<bool> integral;
      for (size_t c = 0; c < h.columns.size(); ++c) {
        if (c % 3 == 2) continue;
        select.push_back(static_cast<int>(c));
        integral.push_back(integral_column(h.columns[c]));
      }
      reader.read_atoms(h, select, integral, out);
      if (out.size() != h.atoms * select.size()) invariant_failed("read_atoms output size");
      if (res.frames == 0) res.atoms = h.atoms;
      ++res.frames;
    }
    res.ok = true;
  } catch (const DataError& e) {
    rejected("DumpReader", e);
  } catch (const UsageError& e) {
    rejected("DumpReader", e);
  }
  return res;
}

// Pass 2: the importer into an in-memory HDF5 file, as `grantraj import-lammps -o -` does.
void import_all(std::string_view data, const ReaderResult& pass1) {
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  H5Pset_fapl_core(fapl, 1 << 16, 0);  // backing_store = 0: nothing touches the disk
  const hid_t id = H5Fcreate("fuzz-lammps-dump.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (id < 0) invariant_failed("cannot create the in-memory HDF5 file");
  h5::Handle file(id);

  ImportOptions opts;
  opts.dt = 0.02;
  ImportReport rep;
  try {
    io::DumpReader reader(io::LineReader(io::memory_byte_source(data), "fuzz"));
    rep = import_lammps(reader, file, opts);
  } catch (const DataError& e) {
    rejected("import_lammps", e);
    return;
  } catch (const UsageError& e) {
    rejected("import_lammps", e);
    return;
  }
  if (g_verbose)
    std::fprintf(stderr, "fuzz_lammps_dump: imported %zu frames of %zu atoms (%s), %zu flip defects\n",
                 rep.frames, rep.atoms, rep.position_columns.c_str(), rep.flip_defects.size());

  // The importer read every frame, so the plain reader (which parses more columns)
  // either failed on a column the importer skips or saw the same frames.
  if (pass1.ok && (pass1.frames != rep.frames || pass1.atoms != rep.atoms))
    invariant_failed("import_lammps and DumpReader disagree on frames/atoms");

  if (!g_readback) return;
  // What the importer wrote must read back. Any exception here is a bug, not bad input.
  io::TrajectoryReader tr(file, "fuzz-lammps-dump.h5");
  if (tr.frames() != rep.frames) invariant_failed("frames written != frames imported");
  if (tr.particles() != rep.atoms) invariant_failed("particles written != atoms imported");
  if (tr.shear().strain.size() != rep.frames) invariant_failed("strain history length");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  grantraj::set_quiet(true);
  grantraj::h5::silence_library_errors();
  const char* v = std::getenv("FUZZ_VERBOSE");
  g_verbose = v && *v && std::string_view(v) != "0";
  const char* r = std::getenv("FUZZ_READBACK");
  g_readback = r && *r && std::string_view(r) != "0";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string_view data(reinterpret_cast<const char*>(bytes), size);
  const ReaderResult pass1 = read_all_frames(data);
  import_all(data, pass1);
  return 0;
}
