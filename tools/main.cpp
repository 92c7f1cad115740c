// `grantraj TOOL [options] [INPUT...] [-o OUTPUT]`: dispatches to the registered tools.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "grantraj/hdf5/h5.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/version.hpp"
#include "tool.hpp"

namespace {

void usage(FILE* out) {
  std::fprintf(out,
               "grantraj %s: self-diffusion and velocity statistics in sheared granular flows\n\n"
               "usage: grantraj TOOL [options] [INPUT] [-o OUTPUT]\n"
               "       grantraj help TOOL      (same as grantraj TOOL --help)\n"
               "       grantraj --version\n\n"
               "INPUT and OUTPUT are HDF5 documents (paths, or - for stdin/stdout), so tools chain:\n"
               "  grantraj import-lammps dump.gz | grantraj show\n\n"
               "tools:\n",
               grantraj::kVersion);
  for (const auto& t : grantraj::cli::all_tools())
    std::fprintf(out, "  %-16s %s\n", t->name().c_str(), t->summary().c_str());
  std::fprintf(out, "\nexit codes: 0 ok, 1 bad data or file, 2 bad command line\n");
}

}  // namespace

int main(int argc, char** argv) {
  const grantraj::parallel::Session mpi(argc, argv);  // one rank unless started by mpirun
  grantraj::h5::prepare_program();
  // Past RLIMIT_FSIZE a write then fails with EFBIG, reported like a full disk, instead of
  // the signal killing the process and leaving its temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h") {
    usage(stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("grantraj %s (%s)\n", grantraj::kVersion, grantraj::kGitRevision);
    return 0;
  }
  int first = 1;
  bool help = false;
  if (cmd == "help") {
    if (argc < 3) {
      usage(stdout);
      return 0;
    }
    cmd = argv[2];
    first = 2;
    help = true;
  }
  for (auto& tool : grantraj::cli::all_tools()) {
    if (tool->name() != cmd) continue;
    if (help) {
      const char* args[] = {argv[first], "--help"};
      return tool->main(2, args);
    }
    return tool->main(argc - first, argv + first);
  }
  std::fprintf(stderr, "grantraj: unknown tool '%s'\n\n", cmd.c_str());
  usage(stderr);
  return 2;
}
