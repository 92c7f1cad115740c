// The base of every subcommand (PDAL's Kernel): standard options, one place that turns
// exceptions into `grantraj <tool>: <what>: <where>` and exit codes 0/1/2.
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "grantraj/io/document.hpp"
#include "grantraj/provenance.hpp"

namespace grantraj::cli {

struct CommonOptions {
  std::string output = "-";  //!< -o: path or "-" (stdout)
  bool quiet = false;        //!< -q: no progress, no warnings
  int threads = 0;           //!< --threads: 0 = all cores
  bool provenance = true;    //!< --no-provenance clears it
  std::string carry = "reference";  //!< --carry: how a derived output carries its input
};

class Tool {
 public:
  virtual ~Tool() = default;
  virtual std::string name() const = 0;
  virtual std::string summary() const = 0;      //!< one line for `grantraj help`
  virtual std::string description() const = 0;  //!< what, formula, units, an example
  virtual bool writes_document() const { return true; }  //!< adds -o and provenance options
  //! Derives its output from an input document (adds --carry); false for the writers
  //! of new trajectories.
  virtual bool carries_input() const { return writes_document(); }
  //! Under `mpirun -np K` (K > 1): how the tool shares its work and how its results
  //! compare with one process's, for the provenance record; nullptr: one process only.
  virtual const char* ranks_note() const { return nullptr; }
  virtual void configure(CLI::App& app) = 0;
  virtual void run() = 0;

  //! Parses argv (argv[0] = the tool name), runs, returns the exit code. A tool written
  //! in Python (script_tool.cpp) replaces it with an exec of its script.
  virtual int main(int argc, const char* const* argv);

 protected:
  //! The record this run appends to its output.
  ProvenanceRecord provenance(const std::string& input) const;
  //! The output of a tool that derives a document from `in`: carries it (by reference or
  //! copy, --carry), minus the top-level or /observables/... names in `skip`, so the
  //! chain's story stays.
  io::OutputDocument derive_output(const io::InputDocument& in, const std::vector<std::string>& skip = {}) const;
  //! Appends this run's provenance record (unless --no-provenance) and commits.
  void finish_output(io::OutputDocument& out, const std::string& input) const;
  CommonOptions common_;

 private:
  //! Under mpirun: refuses a tool that runs as one process, and stdin (exit 2).
  void check_ranks(const CLI::App& app) const;
  std::string command_line_;
};


std::vector<std::unique_ptr<Tool>> all_tools();  //!< the registry, in help order

std::unique_ptr<Tool> make_import_lammps();
std::unique_ptr<Tool> make_unshear();
std::unique_ptr<Tool> make_msd_tensor();
std::unique_ptr<Tool> make_show();
std::unique_ptr<Tool> make_export();
std::unique_ptr<Tool> make_export_lammps();
std::unique_ptr<Tool> make_pack();
std::unique_ptr<Tool> make_vpdf();
std::unique_ptr<Tool> make_ktcompare();
std::unique_ptr<Tool> make_spectrum();
std::unique_ptr<Tool> make_integral_length();
std::unique_ptr<Tool> make_q6();
std::unique_ptr<Tool> make_generate();
std::unique_ptr<Tool> make_converge();
std::unique_ptr<Tool> make_lammps_deck();
std::unique_ptr<Tool> make_plot();    //!< tools/plot/plot.py, run by Debian's python3
std::unique_ptr<Tool> make_report();  //!< tools/plot/report.py

}  // namespace grantraj::cli
