#include "tool.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdio>

#include "grantraj/error.hpp"
#include "grantraj/io/carry.hpp"
#include "grantraj/io/links.hpp"
#include "grantraj/io/temp_names.hpp"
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
  return {name(), kVersion, kGitRevision, command_line_, input, {}, {}};
}

io::OutputDocument Tool::derive_output(const io::InputDocument& in, const std::vector<std::string>& skip) const {
  return io::derive_document(in, common_.output, io::parse_carry(common_.carry), skip);
}

void Tool::finish_output(io::OutputDocument& out, const std::string& input) const {
  if (common_.provenance) {
    ProvenanceRecord rec = provenance(input);
    rec.references = io::referenced_files(out.file(), out.directory());
    rec.warnings = issued_warnings();
    append_provenance(out.file(), rec);
  }
  out.commit();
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
  set_quiet(common_.quiet);
  if (common_.threads > 0) omp_set_num_threads(common_.threads);
  int rc = 0;
  try {
    if (writes_document()) io::spool_inputs_beside(common_.output);
    io::temp_names::remove_on_signal();
    run();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", prog.c_str(), with_remedy(e).c_str());
    rc = 2;
  } catch (const DataError& thrown) {
    // A write the system refused (a full disk): one line with its reason, naming the output.
    const std::string output = common_.output == "-" ? "stdout" : common_.output;
    const DataError e = writes_document() ? h5::as_write_error(with_remedy(thrown), output) : with_remedy(thrown);
    if (e.where().empty()) std::fprintf(stderr, "%s: %s\n", prog.c_str(), e.what());
    else std::fprintf(stderr, "%s: %s: %s\n", prog.c_str(), e.what(), e.where().c_str());
    rc = 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", prog.c_str());
    rc = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s (please report)\n", prog.c_str(), e.what());
    rc = 1;
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "%s: cannot write to stdout\n", prog.c_str());
    rc = rc ? rc : 1;
  }
  return rc;
}

}  // namespace grantraj::cli
