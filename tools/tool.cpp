#include "tool.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdio>

#include "grantraj/error.hpp"
#include "grantraj/io/carry.hpp"
#include "grantraj/io/links.hpp"
#include "grantraj/io/temp_names.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/version.hpp"

namespace grantraj::cli {
namespace {

// The library names no option: the errors whose remedy is one get it here.
std::string with_remedy(const UsageError& e) {
  const std::string what = e.what();
  return dynamic_cast<const io::TerminalOutput*>(&e) ? what + ": use -o FILE or a pipe" : what;
}

DataError with_remedy(const DataError& e) {
  if (!dynamic_cast<const io::BrokenLink*>(&e)) return e;
  return DataError(std::string(e.what()) + "; put it back, or make self-contained documents with --carry copy (grantraj pack)",
                   e.where());
}

}  // namespace

ProvenanceRecord Tool::provenance(const std::string& input) const {
  ProvenanceRecord rec{name(), kVersion, kGitRevision, command_line_, input, {}, {}, 1, {}};
  rec.ranks = parallel::world().size();
  if (rec.ranks > 1 && ranks_note()) rec.parallel = ranks_note();
  return rec;
}

io::OutputDocument Tool::derive_output(const io::InputDocument& in, const std::vector<std::string>& skip) const {
  // Only rank 0 writes: the others make theirs (links only) in the spool directory and
  // never commit it, so every rank runs the same code to the end.
  if (!parallel::world().root())
    return io::derive_document(in, io::spool_directory() + "/grantraj-rank" + std::to_string(parallel::world().rank()) + ".h5",
                               io::Carry::reference, skip);
  return io::derive_document(in, common_.output, io::parse_carry(common_.carry), skip);
}

void Tool::finish_output(io::OutputDocument& out, const std::string& input) const {
  if (!parallel::world().root()) return;  // discarded by out's destructor
  if (common_.provenance) {
    ProvenanceRecord rec = provenance(input);
    rec.references = io::referenced_files(out.file(), out.directory());
    rec.warnings = issued_warnings();
    append_provenance(out.file(), rec);
  }
  out.commit();
}

void Tool::check_ranks(const CLI::App& app) const {
  const parallel::Comm& comm = parallel::world();
  if (comm.size() == 1) return;
  if (!ranks_note())
    throw UsageError("runs as one process: start it without mpirun (msd-tensor, vpdf, spectrum, integral-length "
                     "and q6 share their work over MPI ranks)");
  const CLI::Option* input = app.get_option_no_throw("INPUT");
  if (input && (input->count() == 0 || input->as<std::string>() == "-"))  // "-" is every tool's default
    throw UsageError("reads a pipe (INPUT -), but under mpirun stdin reaches rank 0 only (OpenMPI forwards it to "
                     "rank 0; the others read /dev/null): write the document to a file and give its path");
  if (writes_document() && common_.output == "-")
    throw UsageError("writes to stdout (-o -), but under mpirun a rank's stdout is mpirun's forwarding (a "
                     "pseudo-terminal, not the pipe): use -o FILE");
}

int Tool::main(int argc, const char* const* argv) {
  const std::string prog = "grantraj " + name();
  command_line_ = "grantraj " + quote_command_line(argc, argv);
  set_warning_prefix(prog);
  CLI::App app{summary(), prog};
  app.footer(description());
  app.set_version_flag("--version", std::string("grantraj ") + kVersion + " (" + kGitRevision + ")");
  app.get_formatter()->column_width(34);
  if (writes_document()) {
    app.add_option("-o,--output", common_.output, "output document: a path, or - for stdout")
        ->capture_default_str();
    app.add_flag("!--no-provenance", common_.provenance, "do not append a /parameters/provenance record");
  }
  if (carries_input()) {
    app.add_option("--carry", common_.carry,
                   "how the output carries its input: reference (external links to an input file; "
                   "kilobytes) or copy (self-contained)")
        ->check(CLI::IsMember({"reference", "copy"}))
        ->capture_default_str();
  }
  app.add_flag("-q,--quiet", common_.quiet, "no progress or warnings on stderr");
  app.add_option("--threads", common_.threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  try {
    configure(app);
    app.parse(argc, argv);  // CLI11 skips argv[0], the tool name
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "%s: %s\nRun 'grantraj help %s' for the options.\n", prog.c_str(), e.what(),
                 name().c_str());
    return 2;
  }
  const parallel::Comm& comm = parallel::world();
  // Ranks other than 0 are quiet: their progress and warnings would repeat rank 0's.
  set_quiet(common_.quiet || !comm.root());
  const std::string who = comm.root() ? prog : prog + " (rank " + std::to_string(comm.rank()) + ")";
  if (common_.threads > 0) omp_set_num_threads(common_.threads);
  int rc = 0;
  try {
    check_ranks(app);
    if (writes_document()) io::spool_inputs_beside(common_.output);
    io::temp_names::remove_on_signal();
    run();
  } catch (const UsageError& e) {
    // From the command line and the input's metadata, so every rank refuses alike.
    if (comm.root()) std::fprintf(stderr, "%s: %s\n", prog.c_str(), with_remedy(e).c_str());
    rc = 2;
  } catch (const DataError& thrown) {
    // A write the system refused (a full disk): one line with its reason, naming the output.
    const std::string output = common_.output == "-" ? "stdout" : common_.output;
    const DataError e = writes_document() ? h5::as_write_error(with_remedy(thrown), output) : with_remedy(thrown);
    if (e.where().empty()) std::fprintf(stderr, "%s: %s\n", who.c_str(), e.what());
    else std::fprintf(stderr, "%s: %s: %s\n", who.c_str(), e.what(), e.where().c_str());
    rc = 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", who.c_str());
    rc = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s (please report)\n", who.c_str(), e.what());
    rc = 1;
  }
  // A data error may be one rank's alone, while the others wait in a collective.
  if (rc == 1) comm.abort(rc);
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "%s: cannot write to stdout\n", prog.c_str());
    rc = rc ? rc : 1;
  }
  return rc;
}

}  // namespace grantraj::cli
