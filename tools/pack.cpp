// grantraj pack: a self-contained copy of a document that refers to others.
#include "grantraj/io/carry.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/links.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class Pack final : public Tool {
 public:
  std::string name() const override { return "pack"; }
  std::string summary() const override { return "make a self-contained document: copy in what its links refer to"; }
  std::string description() const override {
    return R"(
A derived document (the output of unshear, vpdf, msd-tensor, ...) holds its own results
and HDF5 external links to what it carries from its input file, so it stays small and
follows its sources. It needs those files where the links say (relative links resolve
beside the document). `pack` copies everything the links lead to into one file, for
archiving or moving; every tool's --carry copy does the same as it writes.
The files a document refers to are listed by `grantraj show` and in its provenance.

Example:
  grantraj msd-tensor u.h5 -o msd.h5       # kilobytes, refers to u.h5 (and run.h5)
  grantraj pack msd.h5 -o msd-archive.h5   # the whole story in one file)";
  }
  bool carries_input() const override { return false; }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "document (- = stdin)")->capture_default_str();
  }
  void run() override {
    auto in = io::InputDocument::open(input_);
    auto out = io::derive_document(in, common_.output, io::Carry::copy);
    finish_output(out, in.identity());
  }

 private:
  std::string input_ = "-";
};

}  // namespace

std::unique_ptr<Tool> make_pack() { return std::make_unique<Pack>(); }

}  // namespace grantraj::cli
