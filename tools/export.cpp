// grantraj export: any dataset, element or observable group as TSV/CSV.
#include <iostream>
#include <sstream>

#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/table.hpp"
#include "text_output.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

class Export final : public Tool {
 public:
  std::string name() const override { return "export"; }
  std::string summary() const override { return "a dataset or observable as a TSV/CSV table (gnuplot, spreadsheets)"; }
  std::string description() const override {
    return R"(
Writes one table: a comment line naming the source, a header row of column names
with units in brackets (e.g. time[tau], value_x[d]), then one row per entry at full
precision (%.17g). DATASET may be a dataset, a time-dependent element (step and time
columns are added), or a group (its datasets side by side). Short names are looked up
under /observables, /particles/all and /parameters. Per-particle trajectories need
--frame K (rows = particles) or --particle ID (rows = frames). Vector components are
suffixed _x _y _z, tensors _xx .. _zz.

Examples:
  grantraj export run.h5 lees_edwards/strain > strain.tsv
  grantraj export run.h5 position --particle 17 --csv -o p17.csv
  gnuplot -e "plot 'strain.tsv' using 2:3 with lines")";
  }
  bool writes_document() const override { return false; }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "document (- = stdin)")->capture_default_str();
    app.add_option("DATASET", dataset_, "dataset, element or group to export");
    app.add_option("-o,--output", output_, "text output: a path, or - for stdout")->capture_default_str();
    app.add_flag("--csv", csv_, "comma-separated instead of tab-separated");
    app.add_option("--frame", frame_, "for per-particle data: the frame (0-based)");
    particle_opt_ = app.add_option("--particle", particle_, "for per-particle data: the particle id");
    app.add_flag("--list", list_, "list the datasets that can be exported");
  }
  void run() override {
    auto doc = io::InputDocument::open(input_);
    std::ostringstream text;
    if (list_) {
      for (const auto& p : io::exportable_paths(doc.file())) text << p << '\n';
    } else {
      if (dataset_.empty()) throw UsageError("name the DATASET to export (see --list)");
      io::TableRequest req{dataset_, {}, {}};
      if (frame_ >= 0) req.frame = static_cast<size_t>(frame_);
      if (particle_opt_->count() > 0) req.particle = particle_;
      io::write_table(table(doc, req), text, csv_ ? ',' : '\t');
    }
    TextOutput out(output_);
    out.write(text.str());
    out.commit();
  }

 private:
  static io::Table table(const io::InputDocument& doc, const io::TableRequest& req) {
    try {
      return io::make_table(doc.file(), doc.name(), req);
    } catch (const io::RowsNotChosen& e) {
      throw UsageError(e.path() + " holds one row per particle and frame: choose --frame K or --particle ID");
    }
  }
  std::string input_ = "-", dataset_, output_ = "-";
  bool csv_ = false, list_ = false;
  long long frame_ = -1;
  int64_t particle_ = 0;
  CLI::Option* particle_opt_ = nullptr;
};

}  // namespace

std::unique_ptr<Tool> make_export() { return std::make_unique<Export>(); }

}  // namespace grantraj::cli
