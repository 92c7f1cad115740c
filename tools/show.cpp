// grantraj show: a human summary of any grantraj document.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "grantraj/io/document.hpp"
#include "grantraj/io/layout.hpp"
#include "grantraj/io/regime.hpp"
#include "grantraj/io/run_length.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/links.hpp"
#include "grantraj/io/steady_state.hpp"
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

// Small readers for the observables summary; absent datasets read as NaN.
double scalar(hid_t f, const std::string& p) {
  return h5::exists(f, p) ? h5::read_dataset<double>(f, p).at(0) : std::nan("");
}
std::vector<double> values(hid_t f, const std::string& p, size_t n) {
  if (!h5::exists(f, p)) return std::vector<double>(n, std::nan(""));
  auto v = h5::read_dataset<double>(f, p);
  v.resize(n, std::nan(""));
  return v;
}
std::string unit_at(hid_t f, const std::string& p) {
  if (!h5::exists(f, p)) return "";
  h5::Handle d = h5::open_dataset(f, p);
  return h5::read_unit(d);
}

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Where each of the generator's series becomes steady (docs/physics.md m); a series that
// cannot be analysed (too short, not finite) says why and the others still print.
void print_steady_state(hid_t f) {
  const auto series = io::generator_series(f);
  if (series.empty()) return;
  const auto strain = io::generator_strain(f);
  std::printf("steady from frame t0, maximising N_eff = (T - t0)/g (docs/physics.md m), T = %zu frames:\n",
              series.front().values.size());
  for (const auto& s : series) {
    try {
      const io::SteadyState st = io::steady_state(s, strain);
      const std::string at = std::isnan(st.strain) ? "-" : format_g(st.strain);
      std::printf("  %-18s t0 %5zu  strain %-8s g %-8.4g N_eff %.4g\n", s.name.c_str(), st.eq.t0, at.c_str(), st.eq.g,
                  st.eq.n_eff);
    } catch (const DataError& e) {
      std::printf("  %-18s not analysed: %s: %s\n", s.name.c_str(), e.what(), e.where().c_str());
    }
  }
}

// The generator's per-frame stress and contacts, and the run's regime (docs/physics.md).
void print_generator(hid_t f) {
  if (io::generator_observable(f, "coordination").empty()) return;
  std::printf("generator, mean over frames: coordination %.4g, pressure (virial) xx %.4g yy %.4g zz %.4g xz %.4g [%s]\n",
              io::frame_mean(f, "coordination"), io::frame_mean(f, "pressure_virial", 9, 0),
              io::frame_mean(f, "pressure_virial", 9, 4), io::frame_mean(f, "pressure_virial", 9, 8),
              io::frame_mean(f, "pressure_virial", 9, 2),
              unit_at(f, io::generator_observable(f, "pressure_virial")).c_str());
  if (io::generator_observable(f, "inertial_number").empty()) return;
  const regime::Regime r = io::read_regime(f);
  std::printf("regime, mean over frames: inertial number I %.4g, stiffness p d/kn %.4g, p/(rho d^2 gdot^2) %.5g,\n"
              "  overlap/d mean %.3g, largest %.3g\n",
              r.inertial_number, r.stiffness_number, r.scaled_pressure, r.mean_overlap, r.max_overlap);
}

// The results of the analysis tools, as a table a person reads.
void print_observables(hid_t f) {
  static const char* ax = "xyz";
  // Each result's group: /analysis/NAME/, or /observables/NAME/ in an earlier document.
  const auto res = [f](const char* name) { return io::result_group(f, name) + "/"; };
  if (h5::exists(f, res("diffusion") + "D")) {
    const std::string g = res("diffusion");
    const auto D = values(f, g + "D", 9), E = values(f, g + "D_error", 9), w = values(f, g + "fit_strain", 2);
    // An unsheared run has no strain: its window is in lag time.
    const auto wt = values(f, g + "fit_time", 2);
    const bool strained = w[1] > 0;
    std::printf("self-diffusion tensor [%s], fitted over lag %s %.3g..%.3g%s, %g blocks:\n",
                unit_at(f, g + "D").c_str(), strained ? "strain" : "time", strained ? w[0] : wt[0],
                strained ? w[1] : wt[1], strained ? "" : (" [" + unit_at(f, g + "fit_time") + "]").c_str(),
                scalar(f, g + "blocks"));
    for (auto [a, b] : {std::pair{0, 0}, {2, 2}, {1, 1}, {0, 2}, {0, 1}, {1, 2}})
      std::printf("  D_%c%c  %12.5g +- %.2g\n", ax[a], ax[b], D[3 * a + b], E[3 * a + b]);
    const auto ev = values(f, g + "eigenvalues", 3), ee = values(f, g + "eigenvalues_error", 3);
    std::printf("  eigenvalues %.5g +- %.2g, %.5g +- %.2g, %.5g +- %.2g; anisotropy %.4g +- %.2g\n", ev[0], ee[0],
                ev[1], ee[1], ev[2], ee[2], scalar(f, g + "anisotropy"), scalar(f, g + "anisotropy_error"));
    std::fputs(io::describe_run_length(f, g.substr(0, g.size() - 1)).c_str(), stdout);
  }
  if (h5::exists(f, res("msd") + "alpha")) {
    const auto s = h5::read_dataset<double>(f, res("msd") + "lag_strain");
    const auto a = h5::read_dataset<double>(f, res("msd") + "alpha");
    std::printf("local exponent alpha = d ln MSD / d ln lag (xx yy zz), mean over lag-strain ranges:\n");
    const double edges[] = {0, 0.2, 1, 3, 1e300};
    for (int r = 0; r < 4; ++r) {
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (size_t i = 0; i < s.size(); ++i)
        if (s[i] > edges[r] && s[i] <= edges[r + 1] && std::isfinite(a[3 * i]) && std::isfinite(a[3 * i + 1])) {
          for (int d = 0; d < 3; ++d) sum[d] += a[3 * i + d];
          ++n;
        }
      if (n == 0) continue;
      std::printf("  strain %-9s %6.3f %6.3f %6.3f\n",
                  (r == 3 ? std::string("> 3") : std::to_string(edges[r]).substr(0, 3) + "-" + std::to_string(edges[r + 1]).substr(0, 3)).c_str(),
                  sum[0] / n, sum[1] / n, sum[2] / n);
    }
  }
  if (h5::exists(f, res("velocity") + "T")) {
    const std::string g = res("velocity");
    const auto v = values(f, g + "variance", 3), ve = values(f, g + "variance_error", 3);
    const auto vs = values(f, g + "variance_over_shear_scale", 3);
    const auto k = values(f, g + "excess_kurtosis", 3), ke = values(f, g + "excess_kurtosis_error", 3);
    const auto ts = values(f, g + "tail_slope", 3), te = values(f, g + "tail_slope_error", 3);
    std::printf("velocity fluctuations [%s]:\n", unit_at(f, g + "variance").c_str());
    for (int d = 0; d < 3; ++d)
      std::printf("  %c  variance %10.4g +- %.2g (%.4g (gdot d)^2)  excess kurtosis %6.3f +- %.2g  tail slope %.3f +- %.2g\n",
                  ax[d], v[d], ve[d], vs[d], k[d], ke[d], ts[d], te[d]);
    std::printf("  granular temperature T = %.5g +- %.2g\n", scalar(f, g + "T"), scalar(f, g + "T_error"));
    std::fputs(io::describe_run_length(f, g.substr(0, g.size() - 1)).c_str(), stdout);
  }
  if (h5::exists(f, res("kinetic_theory") + "xi")) {
    const std::string g = res("kinetic_theory");
    std::printf("kinetic theory: phi %.4g, e_n %.3g, g0 %.4g, D_KT %.5g +- %.2g, xi = D_yy/D_KT = %.4g +- %.2g,\n"
                "  (tr D/3)/(0.05 gdot d^2) = %.4g +- %.2g\n",
                scalar(f, g + "phi"), scalar(f, g + "restitution"), scalar(f, g + "g0"), scalar(f, g + "D_KT"),
                scalar(f, g + "D_KT_error"), scalar(f, g + "xi"), scalar(f, g + "xi_error"),
                scalar(f, g + "empirical_ratio"), scalar(f, g + "empirical_ratio_error"));
    std::fputs(io::describe_run_length(f, g.substr(0, g.size() - 1)).c_str(), stdout);
  }
  print_generator(f);
  print_steady_state(f);
  if (h5::exists(f, res("spectrum") + "E_normalised")) {
    const std::string g = res("spectrum");
    const auto k = h5::read_dataset<double>(f, g + "k"), e = h5::read_dataset<double>(f, g + "E_normalised");
    const auto tr = h5::read_dataset<double>(f, g + "trusted");
    std::printf("energy spectrum E(k)/E(2 pi/L), k <= %.3g [%s] trusted:", scalar(f, g + "k_trusted"),
                unit_at(f, g + "k").c_str());
    for (size_t i = 0; i < k.size(); ++i)
      if (tr[i] != 0) std::printf("  %.3g: %.3g", k[i], e[i]);
    std::printf("\n");
    std::fputs(io::describe_run_length(f, g.substr(0, g.size() - 1)).c_str(), stdout);
  }
  if (h5::exists(f, res("integral_length") + "longitudinal")) {
    const std::string g = res("integral_length");
    const auto l = values(f, g + "longitudinal", 3), le = values(f, g + "longitudinal_error", 3);
    std::printf("integral length [%s]: L_xx %.3g +- %.2g, L_yy %.3g +- %.2g, L_zz %.3g +- %.2g; isotropic %.3g +- %.2g\n",
                unit_at(f, g + "longitudinal").c_str(), l[0], le[0], l[1], le[1], l[2], le[2], scalar(f, g + "isotropic"),
                scalar(f, g + "isotropic_error"));
  }
  if (h5::exists(f, res("q6") + "Q6")) {
    const auto q = h5::read_dataset<double>(f, res("q6") + "Q6");
    double sum = 0, hi = 0;
    for (double v : q) {
      sum += v;
      hi = std::max(hi, v);
    }
    std::printf("Steinhardt Q6 over %zu frames: mean %.3g, largest %.3g (fcc 0.5745; no order ~ %.2g)\n", q.size(),
                q.empty() ? std::nan("") : sum / static_cast<double>(q.size()), hi,
                scalar(f, res("q6") + "Q6_random_scale"));
  }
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
    app.add_flag("!--brief", all_, "skip the list of datasets");
  }
  void run() override {
    auto doc = io::InputDocument::open(input_);
    std::printf("%s\n", doc.identity().c_str());
    for (const auto& f : io::referenced_files(doc.file(), doc.directory()))
      std::printf("  refers to %s (carried by reference: grantraj pack makes a self-contained copy)\n", f.c_str());
    if (io::is_trajectory(doc.file())) {
      io::TrajectoryReader tr(doc.file(), doc.name());
      std::printf("trajectory: %zu particles, %zu frames\n", tr.particles(), tr.frames());
      if (tr.frames() > 0) {
        const auto& s = tr.step();
        const auto& t = tr.time();
        std::printf("  steps     %lld .. %lld\n", static_cast<long long>(s.front()), static_cast<long long>(s.back()));
        h5::Handle td = h5::open_dataset(doc.file(), "/particles/all/position/time");
        std::string tu = h5::read_unit(td);
        if (tu.empty()) tu = "?";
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
      if (io::generator_observable(doc.file(), "pressure").empty())
        std::printf("  regime    inertial number, stiffness number and overlaps unknown: the document has no\n"
                    "            pressure series (grantraj generate records them per frame)\n");
    }
    print_observables(doc.file());
    if (all_) std::printf("datasets:\n");
    for (const auto& p : io::exportable_paths(doc.file())) {
      if (!all_) break;
      h5::Handle d = h5::open_dataset(doc.file(), p);
      std::string unit = h5::read_unit(d);
      if (!unit.empty()) unit = " [" + unit + "]";
      std::printf("  %-52s %s%s\n", p.c_str(), shape_string(h5::shape(d)).c_str(), unit.c_str());
    }
    const auto prov = read_provenance(doc.file());
    std::printf("provenance:\n");
    if (prov.empty()) std::printf("  (none)\n");
    for (size_t i = 0; i < prov.size(); ++i)
    {
      std::printf("  %zu: grantraj %s (%s): %s\n", i, prov[i].version.c_str(), prov[i].git_revision.c_str(),
                  prov[i].command_line.c_str());
      for (const std::string& w : prov[i].warnings) std::printf("     warned: %s\n", w.c_str());
    }
  }

 private:
  std::string input_ = "-";
  bool all_ = true;
};

}  // namespace

std::unique_ptr<Tool> make_show() { return std::make_unique<Show>(); }

}  // namespace grantraj::cli
