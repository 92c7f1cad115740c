// grantraj ktcompare: measured self-diffusion against granular kinetic theory and the
// empirical shear-rate scaling (docs/physics.md g, the paper's eqs. "dkt" and "torq").
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "grantraj/error.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/regime.hpp"
#include "grantraj/io/run_length.hpp"
#include "grantraj/io/layout.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/kinetic_theory.hpp"
#include "grantraj/region.hpp"
#include "region_option.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

constexpr const char* kScene = "/parameters/scene";

//! Accepts lo < x <= hi (or < hi): CLI11's Range is closed on both ends.
CLI::Validator interval(double lo, double hi, bool hi_closed) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "in (%g, %g%c", lo, hi, hi_closed ? ']' : ')');
  const std::string desc = buf;
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(s, v) || !(v > lo && (hi_closed ? v <= hi : v < hi)))
          return "value " + s + " is not " + desc;
        return {};
      },
      desc);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

//! A scalar input and where it came from (for the messages and the output).
struct Sourced {
  double value = 0;
  std::string source;
  std::string unit;
};

std::string where(const io::InputDocument& in, const std::string& path) { return in.name() + ":" + path; }

std::string unit_of(const io::InputDocument& in, const std::string& path, const std::string& fallback) {
  h5::Handle d = h5::open_dataset(in.file(), path);
  const std::string u = h5::read_unit(d);
  return u.empty() ? fallback : u;
}

//! Values must be finite; errors may be NaN (unknown, propagated) but not negative.
void check_value(const io::InputDocument& in, const std::string& path, double v, bool is_error) {
  if (is_error ? v < 0 : !std::isfinite(v))
    throw DataError(is_error ? "holds a negative standard error" : "holds a non-finite value",
                    where(in, path));
}

double read_number(const io::InputDocument& in, const std::string& path, bool is_error = false) {
  const auto v = h5::read_dataset<double>(in.file(), path);
  if (v.size() != 1)
    throw DataError("expected a scalar, found " + std::to_string(v.size()) + " values", where(in, path));
  check_value(in, path, v[0], is_error);
  return v[0];
}

std::array<double, 9> read_tensor(const io::InputDocument& in, const std::string& path, bool is_error) {
  std::vector<hsize_t> dims;
  const auto v = h5::read_dataset<double>(in.file(), path, &dims);
  if (dims != std::vector<hsize_t>{3, 3}) throw DataError("expected a [3][3] tensor", where(in, path));
  std::array<double, 9> out{};
  for (size_t k = 0; k < 9; ++k) {
    check_value(in, path, v[k], is_error);
    out[k] = v[k];
  }
  return out;
}

void require(const io::InputDocument& in, const std::string& path, const std::string& producer) {
  if (!h5::exists(in.file(), path))
    throw DataError("missing " + path + " (written by " + producer + "; run it earlier in the pipeline)",
                    in.name());
}

class KtCompare final : public Tool {
 public:
  std::string name() const override { return "ktcompare"; }
  std::string summary() const override {
    return "compare D with kinetic theory (D_KT, xi = D_yy/D_KT) and D ~ 0.05 gdot d^2";
  }
  std::string description() const override {
    return R"(
Reads the diffusion tensor D [3][3] +- D_error (/analysis/diffusion, from
msd-tensor) and the granular temperature T +- T_error (/analysis/velocity, from
vpdf: T = <|dv|^2>/3), and adds /analysis/kinetic_theory:
  g0                                radial distribution at contact g0(phi)  [1]
  D_KT, D_KT_error                  sqrt(pi)/(8 (1+e)) * d/(phi g0) * sqrt(T)
                                    [the unit of D]
  xi, xi_error                      D_yy / D_KT                             [1]
  D_over_shear_scale[_error]        D / (gdot d^2), [3][3]                  [1]
  D_over_temperature_scale[_error]  D / (d sqrt(T)), [3][3]                 [1]
  empirical_ratio[_error]           (tr D / 3) / (0.05 gdot d^2): 1 where the
                                    empirical D ~ 0.05 gdot d^2 holds for the
                                    mean diagonal                           [1]
  phi, restitution, phi_c, diameter, shear_rate, g0_model, phi_source: the inputs
  run_length/                       the run length xi needs for msd-tensor's --for
                                    accuracies, over its span (where the input has
                                    /analysis/diffusion/run_length; docs/physics.md e)
g0 models (--g0): torquato (default; Carnahan-Starling (1-phi/2)/(1-phi)^3 below
0.49, 5.6916 (phi_c-0.49)/(phi_c-phi) above), carnahan-starling, chialvo-sundaresan
(CS + 0.58 phi^2/(phi_c-phi)^1.5). phi_c defaults to random close packing, 0.64, as
in the paper; 0.587 (the collisional limit for friction 0.5) is a choice, not the
default. phi >= phi_c is an error: no flowing state there.

Errors are first order with D and T independent and phi, e, d, gdot exact:
  (sigma_xi/xi)^2 = (sigma_Dyy/D_yy)^2 + (sigma_T/(2T))^2,
  sigma of D/(d sqrt T) likewise per element; D/(gdot d^2) scales sigma_D.
gdot is used as |gdot|.

Inputs are taken from /parameters/scene/{phi, restitution, diameter, shear_rate};
--phi, --restitution, --diameter, --shear-rate override them. Without phi anywhere, it
is computed from the trajectory when /particles/all/diameter exists: the sum of
pi d_i^3/6 over the first frame's cell volume. In a bulk instead, with --region LO,HI
or where the box has walls along the gradient (box@boundary none; the bulk is then the region
msd-tensor, else vpdf, measured over, else unshear's measured_shear_rate_region): phi
is each grain's volume between LO and HI along the gradient (unshear's gradient_axis, else
the walls' normal, else z) (spherical caps: an edge cutting a grain
counts its part) over the slab's volume, the mean over all frames. The shear rate of a
walled box, or of one that imposes none, is the bulk slope `unshear --mean-flow
profile` measured (/analysis/unshear/measured_shear_rate). A summary table goes to
stderr (not with -q); stdout carries only the document.

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj msd-tensor | \
    grantraj vpdf | grantraj ktcompare --restitution 0.7 --diameter 1 -o kt.h5
  grantraj export kt.h5 kinetic_theory)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_,
                   "document with /analysis/diffusion and /analysis/velocity (- = stdin)")
        ->capture_default_str();
    app.add_option("--phi", phi_, "solid fraction (default: /parameters/scene/phi, else from the trajectory)")
        ->check(interval(0, 1, false));
    app.add_option("--restitution", restitution_,
                   "normal restitution e_n (default: /parameters/scene/restitution)")
        ->check(interval(0, 1, true));
    app.add_option("--diameter", diameter_, "grain diameter d (default: /parameters/scene/diameter)")
        ->check(CLI::PositiveNumber);
    app.add_option("--shear-rate", shear_rate_,
                   "shear rate magnitude (default: /parameters/scene/shear_rate)")
        ->check(CLI::PositiveNumber);
    app.add_option("--phi-c", phi_c_, "where g0 diverges and the domain ends (random close packing)")
        ->check(interval(kt::kFreezingFraction, 1, true))
        ->capture_default_str();
    region_.add(app, "the bulk for phi (default: the region D was measured over, where the box has walls)");
    app.add_option("--g0", model_name_, "radial distribution at contact g0(phi)")
        ->check(CLI::IsMember({"torquato", "carnahan-starling", "chialvo-sundaresan"}))
        ->capture_default_str();
  }

  void run() override {
    auto in = io::InputDocument::open(input_);
    const std::string diff = io::result_group(in.file(), "diffusion"), vel = io::result_group(in.file(), "velocity");
    for (const char* ds : {"/D", "/D_error"}) require(in, diff + ds, "grantraj msd-tensor");
    for (const char* ds : {"/T", "/T_error"}) require(in, vel + ds, "grantraj vpdf");
    kt::TensorEstimate dt;
    dt.value = read_tensor(in, diff + "/D", false);
    dt.error = read_tensor(in, diff + "/D_error", true);
    const UnitSystem units = io::units_of(in.file());  // the trajectory's, else reduced granular
    const std::string d_unit = unit_of(in, diff + "/D", units.length + "^2/" + units.time);
    const kt::Estimate temp{read_number(in, vel + "/T"), read_number(in, vel + "/T_error", true)};
    if (!(temp.value > 0))
      throw DataError("the granular temperature must be positive", where(in, vel + "/T"));

    Bulk bulk = bulk_of(in);
    const Sourced phi = bulk.region && !phi_ ? bulk_fraction(in, bulk) : solid_fraction(in);
    const Sourced e =
        parameter(in, restitution_, "restitution", "--restitution E (the e_n of the contact law)", "1");
    const Sourced d = diameter_ || h5::exists(in.file(), std::string(kScene) + "/diameter") ||
                              !h5::exists(in.file(), "/particles/all/diameter")
                          ? parameter(in, diameter_, "diameter", "--diameter D (1 in reduced units)", units.length)
                          : mean_diameter(in, units.length);
    // A flow the box does not impose: the bulk slope `unshear --mean-flow profile` measured.
    const double measured = io::measured_shear_rate(in.file());
    const Sourced rate =
        !shear_rate_ && std::isfinite(measured) && (bulk.walled || !imposes_rate(in))
            ? Sourced{measured, io::kMeasuredShearRate, unit_of(in, io::kMeasuredShearRate, units.rate())}
            : parameter(in, shear_rate_, "shear_rate", "--shear-rate RATE (the imposed rate)", units.rate());
    // Where a value came from, for messages: the document's dataset, or the option.
    auto at = [&](const Sourced& v) { return v.source[0] == '/' ? where(in, v.source) : v.source; };
    if (!(phi.value > 0 && phi.value < phi_c_))
      throw DataError("solid fraction " + fmt(phi.value) + " is not in (0, phi_c = " + fmt(phi_c_) +
                          "): g0 diverges at phi_c and no flowing state exists beyond (--phi-c sets phi_c)",
                      at(phi));
    if (!(e.value > 0 && e.value <= 1)) throw DataError("restitution must be in (0, 1]", at(e));
    if (!(d.value > 0)) throw DataError("diameter must be positive", at(d));
    if (!(rate.value != 0)) throw DataError("shear rate is zero: no shear scale", at(rate));

    model_ = model_name_ == "carnahan-starling"    ? kt::G0Model::carnahan_starling
             : model_name_ == "chialvo-sundaresan" ? kt::G0Model::chialvo_sundaresan
                                                   : kt::G0Model::torquato;
    const kt::StatePoint s{phi.value, e.value, d.value, kt::G0{model_, phi_c_}};
    kt::Comparison c;
    try {
      c = kt::compare(s, dt, temp, rate.value);
    } catch (const DataError& ex) {  // the values are the document's
      throw DataError(ex.what(), in.name());
    }

    kt::check_empirical_ratio(c.empirical.value);
    // The scalings compared here assume hard grains in collisional flow: say when the
    // run that made the document was not (docs/physics.md l).
    regime::check(io::read_regime(in.file()), "D/(rate d^2), D/(d sqrt T) and xi");
    auto out = derive_output(in, {"analysis/kinetic_theory"});
    h5::Handle k = h5::create_group(out.file(), "/analysis/kinetic_theory");
    h5::write_scalar<double>(k, "g0", c.g0, "1");
    h5::write_scalar<double>(k, "D_KT", c.d_kt.value, d_unit);
    h5::write_scalar<double>(k, "D_KT_error", c.d_kt.error, d_unit);
    h5::write_scalar<double>(k, "xi", c.xi.value, "1");
    h5::write_scalar<double>(k, "xi_error", c.xi.error, "1");
    write_xi_run_length(in, k, c.xi);
    auto tensor = [&](const std::string& nm, const std::array<double, 9>& v) {
      h5::write_dataset(k, nm, std::vector<double>(v.begin(), v.end()), {3, 3}, "1");
    };
    tensor("D_over_shear_scale", c.over_shear.value);
    tensor("D_over_shear_scale_error", c.over_shear.error);
    tensor("D_over_temperature_scale", c.over_temperature.value);
    tensor("D_over_temperature_scale_error", c.over_temperature.error);
    h5::write_scalar<double>(k, "empirical_ratio", c.empirical.value, "1");
    h5::write_scalar<double>(k, "empirical_ratio_error", c.empirical.error, "1");
    h5::write_scalar<double>(k, "phi", phi.value, "1");
    h5::write_scalar<double>(k, "restitution", e.value, "1");
    h5::write_scalar<double>(k, "phi_c", phi_c_, "1");
    h5::write_scalar<double>(k, "diameter", d.value, d.unit);
    h5::write_scalar<double>(k, "shear_rate", std::abs(rate.value), rate.unit);
    h5::write_string(k, "g0_model", kt::model_name(model_));
    h5::write_string(k, "phi_source", phi.source);
    if (bulk.region && !phi_) {
      h5::write_dataset(k, io::region_name(bulk.axis), std::vector<double>{bulk.region->lo, bulk.region->hi}, {2}, units.length);
      h5::write_scalar<double>(k, "region_grains", bulk.grains, "1");
    }
    finish_output(out, in.identity());

    if (!common_.quiet) {
      if (bulk.region && !phi_)
        std::fprintf(stderr, "grantraj ktcompare: phi %.4g from the bulk %c in [%.6g, %.6g] %s (%.0f grains)\n",
                     phi.value, "xyz"[bulk.axis], bulk.region->lo, bulk.region->hi, units.length.c_str(), bulk.grains);
      if (rate.source == io::kMeasuredShearRate)
        std::fprintf(stderr, "grantraj ktcompare: shear rate %.4g %s measured (%s)\n", std::abs(rate.value),
                     rate.unit.c_str(), rate.source.c_str());
      print_table(phi, e, d, rate, dt, c, d_unit);
    }
  }

 private:
  //! The slab phi is taken over, and whether the box has walls along its axis (the gradient).
  struct Bulk {
    std::optional<Region> region;
    std::string source;
    int axis = 2;
    bool walled = false;
    double grains = 0;  //!< mean number of centres inside, once measured
  };
  Bulk bulk_of(const io::InputDocument& in) {
    Bulk b;
    if (io::is_trajectory(in.file())) {
      const std::array<bool, 3> periodic = io::TrajectoryReader(in.file(), in.name()).periodic();
      b.axis = io::region_axis(in.file(), periodic);
      b.walled = !periodic[static_cast<size_t>(b.axis)];
    }
    if ((b.region = region_.get(b.axis))) {
      b.source = "--region";
      return b;
    }
    if (!b.walled) return b;
    const std::string name = io::region_name(b.axis);
    for (const std::string& path : {io::result_group(in.file(), "msd") + "/" + name,
                                   io::result_group(in.file(), "velocity") + "/" + name,
                                   std::string(io::kMeasuredShearRate) + "_region"}) {
      if (!h5::exists(in.file(), path)) continue;
      const auto v = h5::read_dataset<double>(in.file(), path);
      if (v.size() != 2 || !(v[1] > v[0])) throw DataError("expected LO < HI", where(in, path));
      b.region = Region{b.axis, v[0], v[1]};
      b.source = path;
      return b;
    }
    throw DataError(std::string("the box has walls along ") + "xyz"[b.axis] +
                        " and no bulk region is recorded: pass --region LO,HI or --phi",
                    in.name());
  }
  //! The slab's solid fraction (region.hpp), the mean over all frames.
  static Sourced bulk_fraction(const io::InputDocument& in, Bulk& bulk) {
    if (!h5::exists(in.file(), "/particles/all/diameter") || !io::is_trajectory(in.file()))
      throw DataError("no trajectory with /particles/all/diameter to measure the bulk's phi in: pass --phi",
                      in.name());
    io::TrajectoryReader tr(in.file(), in.name());
    if (tr.frames() == 0) throw DataError("the trajectory has no frames to compute phi from: pass --phi", in.name());
    std::vector<double> pos(3 * tr.particles());
    double phi = 0, grains = 0;
    for (size_t k = 0; k < tr.frames(); ++k) {
      tr.read_frame("position", k, pos.data());
      const Box& box = tr.boxes()[k];
      size_t inside = 0;
      const double height = box.edges(bulk.axis, bulk.axis);  // the slab's area: the cell's volume over it
      phi += slab_solid_fraction(*bulk.region, pos.data(), tr.properties().diameter, box.volume() / height, &inside);
      grains += static_cast<double>(inside);
    }
    const double t = static_cast<double>(tr.frames());
    bulk.grains = grains / t;
    char src[160];
    std::snprintf(src, sizeof src, "bulk %c in [%.10g, %.10g] (%s), grains' volume in the slab, mean of %zu frames",
                  "xyz"[bulk.axis], bulk.region->lo, bulk.region->hi, bulk.source.c_str(), tr.frames());
    return {phi / t, src, "1"};
  }
  //! /parameters/scene/shear_rate holds a finite, nonzero rate (a box that tilts).
  static bool imposes_rate(const io::InputDocument& in) {
    const std::string path = std::string(kScene) + "/shear_rate";
    if (!h5::exists(in.file(), path)) return false;
    const auto v = h5::read_dataset<double>(in.file(), path);
    return v.size() == 1 && std::isfinite(v[0]) && v[0] != 0;
  }
  //! The option if given, else /parameters/scene/<name>, else a DataError naming both.
  static Sourced parameter(const io::InputDocument& in, const std::optional<double>& option,
                           const std::string& name, const std::string& flag, const std::string& unit) {
    const std::string path = std::string(kScene) + "/" + name;
    if (option) return {*option, flag.substr(0, flag.find(' ')), unit};
    if (!h5::exists(in.file(), path)) throw DataError("missing " + path + ": pass " + flag, in.name());
    return {read_number(in, path), path, unit_of(in, path, unit)};
  }

  // The mean grain diameter of the trajectory (the paper's d for a polydisperse packing).
  static Sourced mean_diameter(const io::InputDocument& in, const std::string& length_unit) {
    const auto dia = h5::read_dataset<double>(in.file(), "/particles/all/diameter");
    if (dia.empty()) throw DataError("no grains to take the diameter from: pass --diameter", in.name());
    return {io::mean_diameter(dia), "mean of /particles/all/diameter",
            unit_of(in, "/particles/all/diameter", length_unit)};
  }

  Sourced solid_fraction(const io::InputDocument& in) const {
    const hid_t f = in.file();
    if (phi_) return {*phi_, "--phi", "1"};
    const std::string path = std::string(kScene) + "/phi";
    if (h5::exists(f, path)) return {read_number(in, path), path, "1"};
    if (!h5::exists(f, "/particles/all/diameter") || !io::is_trajectory(f))
      throw DataError("missing " + path +
                          " and no trajectory with /particles/all/diameter to compute it from: pass --phi",
                      in.name());
    io::TrajectoryReader tr(f, in.name());
    if (tr.frames() == 0)
      throw DataError("the trajectory has no frames to compute phi from: pass --phi", in.name());
    try {
      return {kt::solid_fraction(tr.properties().diameter, tr.boxes()[0].volume()), "trajectory frame 0",
              "1"};
    } catch (const DataError& ex) {
      throw DataError(ex.what(), where(in, "/particles/all/box/edges frame 0"));
    }
  }

  //! xi's run length (docs/physics.md e): its error is D_yy's and T's in quadrature, each
  //! falling as 1/sqrt(length), so the law holds for it over msd-tensor's span and blocks.
  static void write_xi_run_length(const io::InputDocument& in, hid_t k, const kt::Estimate& xi) {
    if (!h5::exists(in.file(), "/analysis/diffusion/run_length")) return;
    const io::RunLengthTable d = io::read_run_length(in.file(), "/analysis/diffusion", in.name());
    io::RunLengthTable t;
    t.length = d.length, t.unit = d.unit, t.blocks = d.blocks, t.accuracy = d.accuracy, t.condition = d.condition;
    io::add_result(t, "xi", xi.value, xi.error, {});
    io::write_run_length(k, t);
  }

  void print_table(const Sourced& phi, const Sourced& e, const Sourced& d, const Sourced& rate,
                   const kt::TensorEstimate& dt, const kt::Comparison& c, const std::string& d_unit) const {
    FILE* o = stderr;
    std::fprintf(
        o, "grantraj ktcompare: phi %.6g (%s), e_n %.6g, d %.6g [%s], |shear rate| %.6g [%s]%s, g0 %s (phi_c %.6g)\n",
        phi.value, phi.source.c_str(), e.value, d.value, d.unit.c_str(), std::abs(rate.value), rate.unit.c_str(),
        rate.source == io::kMeasuredShearRate ? " (measured bulk slope)" : "", kt::model_name(model_).c_str(), phi_c_);
    std::fprintf(o, "  g0(phi)                        %.6g\n", c.g0);
    std::fprintf(o, "  D_KT                           %.6g +- %.2g [%s]\n", c.d_kt.value, c.d_kt.error,
                 d_unit.c_str());
    std::fprintf(o, "  xi = D_yy / D_KT               %.6g +- %.2g\n", c.xi.value, c.xi.error);
    std::fprintf(o, "  (tr D/3) / (0.05 gdot d^2)     %.6g +- %.2g\n", c.empirical.value, c.empirical.error);
    std::fprintf(o, "  %-4s %11s    %-9s %12s    %-9s %12s\n", "ij", "D", "", "D/(gdot d^2)", "",
                 "D/(d sqrt T)");
    constexpr const char* names[] = {"xx", "yy", "zz", "xz", "xy", "yz"};
    constexpr size_t idx[] = {0, 4, 8, 2, 1, 5};
    for (int r = 0; r < 6; ++r) {
      const size_t k = idx[r];
      std::fprintf(o, "  %-4s %11.4g +- %-9.2g %12.4g +- %-9.2g %12.4g +- %.2g\n", names[r], dt.value[k],
                   dt.error[k], c.over_shear.value[k], c.over_shear.error[k], c.over_temperature.value[k],
                   c.over_temperature.error[k]);
    }
  }

  std::string input_ = "-";
  std::optional<double> phi_, restitution_, diameter_, shear_rate_;
  double phi_c_ = kt::kRandomClosePacking;
  std::string model_name_ = "torquato";
  RegionOption region_;
  kt::G0Model model_ = kt::G0Model::torquato;
};

}  // namespace

std::unique_ptr<Tool> make_ktcompare() { return std::make_unique<KtCompare>(); }

}  // namespace grantraj::cli
