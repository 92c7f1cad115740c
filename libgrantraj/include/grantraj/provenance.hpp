// Provenance in the spirit of samtools' @PG lines: every tool appends one record to
// /parameters/provenance/<n> and carries forward the records of its input. No
// timestamps, so the same command on the same input gives the same bytes.
#pragma once
#include <string>
#include <vector>

#include "grantraj/hdf5/h5.hpp"

namespace grantraj {

struct ProvenanceRecord {
  std::string tool;          //!< e.g. "import-lammps"
  std::string version;       //!< grantraj version
  std::string git_revision;  //!< of the grantraj build
  std::string command_line;  //!< as typed, shell-quoted
  std::string input;         //!< identity of the input(s)
  std::vector<std::string> references;  //!< files the output refers to (external links)
  std::vector<std::string> warnings;    //!< what the tool warned of while making the output
  //! Under mpirun: the ranks and how their results compare with one process's
  //! (attributes ranks and parallel; absent for one process, whose bytes stay).
  int ranks = 1;
  std::string parallel;
};

//! The command line joined with shell quoting where needed.
std::string quote_command_line(int argc, const char* const* argv);
//! Appends `rec` as the next /parameters/provenance/<n> group.
void append_provenance(hid_t file, const ProvenanceRecord& rec);
//! All records in order (empty if the file has none).
std::vector<ProvenanceRecord> read_provenance(hid_t file);

}  // namespace grantraj
