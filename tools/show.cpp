// grantraj show: a human summary of any grantraj document.
#include <cstdio>

#include "grantraj/io/document.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/table.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

std::string shape_string(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s;
  for (auto d : dims) s += "[" + std::to_string(d) + "]";
  return s;
}

class Show final : public Tool {
 public:
  std::string name() const override { return "show"; }
  std::string summary() const override { return "human summary of a document: particles, frames, box, strain, datasets, provenance"; }
  std::string description() const override {
    return R"(
Prints what a grantraj/H5MD document holds: for a trajectory the number of particles
and frames, step and time range, the first and last box (edge vectors as rows, in
the length unit), the strain range, flips and shear rate; then every dataset with its
shape and unit, and the provenance chain (one line per tool that wrote it).

Example:
  grantraj import-lammps dump.gz | grantraj show)";
  }
  bool writes_document() const override { return false; }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "document to describe (- = stdin)")->capture_default_str();
  }
  void run() override {
    auto doc = io::InputDocument::open(input_);
    std::printf("%s\n", doc.identity().c_str());
    if (io::is_trajectory(doc.file())) {
      io::TrajectoryReader tr(doc.file(), doc.name());
      std::printf("trajectory: %zu particles, %zu frames\n", tr.particles(), tr.frames());
      if (tr.frames() > 0) {
        const auto& s = tr.step();
        const auto& t = tr.time();
        std::printf("  steps     %lld .. %lld\n", static_cast<long long>(s.front()), static_cast<long long>(s.back()));
        h5::Handle td = h5::open_dataset(doc.file(), "/particles/all/position/time");
        const std::string tu = h5::has_attr(td, "unit") ? h5::read_attr_string(td, "unit") : "?";
        std::printf("  time      %.10g .. %.10g [%s]\n", t.front(), t.back(), tu.c_str());
        for (size_t k : {size_t{0}, tr.frames() - 1}) {
          const Box& b = tr.boxes()[k];
          std::printf("  box@%-5zu a=(%.6g %.6g %.6g) b=(%.6g %.6g %.6g) c=(%.6g %.6g %.6g) origin=(%.6g %.6g %.6g)\n", k,
                      b.edges(0, 0), b.edges(0, 1), b.edges(0, 2), b.edges(1, 0), b.edges(1, 1), b.edges(1, 2),
                      b.edges(2, 0), b.edges(2, 1), b.edges(2, 2), b.origin.x(), b.origin.y(), b.origin.z());
        }
        const auto& sh = tr.shear();
        if (!sh.strain.empty()) {
          static const char* axis = "xyz";
          std::printf("  shear     flow %c, gradient %c, rate %.6g, strain %.6g .. %.6g, %lld flips\n",
                      axis[sh.flow_axis], axis[sh.gradient_axis], sh.nominal_rate, sh.strain.front(), sh.strain.back(),
                      static_cast<long long>(sh.flips.back() - sh.flips.front()));
        }
        std::printf("  fields   ");
        for (const char* f : {"position", "image", "velocity", "force", "angular_velocity"})
          if (tr.has(f)) std::printf(" %s", f);
        std::printf("\n");
      }
    }
    std::printf("datasets:\n");
    for (const auto& p : io::exportable_paths(doc.file())) {
      h5::Handle d = h5::open_dataset(doc.file(), p);
      const std::string unit = h5::has_attr(d, "unit") ? " [" + h5::read_attr_string(d, "unit") + "]" : "";
      std::printf("  %-52s %s%s\n", p.c_str(), shape_string(h5::shape(d)).c_str(), unit.c_str());
    }
    const auto prov = read_provenance(doc.file());
    std::printf("provenance:\n");
    if (prov.empty()) std::printf("  (none)\n");
    for (size_t i = 0; i < prov.size(); ++i)
      std::printf("  %zu: grantraj %s (%s): %s\n", i, prov[i].version.c_str(), prov[i].git_revision.c_str(),
                  prov[i].command_line.c_str());
  }

 private:
  std::string input_ = "-";
};

}  // namespace

std::unique_ptr<Tool> make_show() { return std::make_unique<Show>(); }

}  // namespace grantraj::cli
