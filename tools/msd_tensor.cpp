// grantraj msd-tensor: the non-affine MSD tensor over all time origins and the
// self-diffusion tensor with block-averaged error bars.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <tuple>

#include "grantraj/byte_size.hpp"
#include "grantraj/diffusion.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/document.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/io/h5md.hpp"
#include "grantraj/io/run_length.hpp"
#include "grantraj/msd.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/progress.hpp"
#include "accuracy_option.hpp"
#include "frame_options.hpp"
#include "pair_option.hpp"
#include "region_option.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

size_t parse_bytes(const std::string& s) {
  try {
    return parse_byte_size(s);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--memory: ") + e.what());
  }
}

class MsdTensor final : public Tool {
 public:
  std::string name() const override { return "msd-tensor"; }
  const char* ranks_note() const override {
    return "particle blocks (--memory) dealt out to the ranks in turn; per-thread partials folded on rank 0 in "
           "block order: bitwise equal to one process with the same --threads and --memory";
  }
  std::string summary() const override { return "MSD tensor over all time origins (FFT) and D_ij with block error bars"; }
  std::string description() const override {
    return R"(
From the non-affine displacements u (written by `unshear`):
  M_ij(lag) = < (u_i(t+lag) - u_i(t)) (u_j(t+lag) - u_j(t)) >  over all origins t and grains,
all six components, by FFT in double precision (exact against --direct, the O(T^2) sum).
Particles are read in blocks under --memory, so trajectories larger than RAM work.
  alpha_ii(lag) = d ln M_ii / d ln lag   (local exponent; ~1.8 ballistic-like, 1 diffusive)
  D_ij = slope of M_ij against lag time / 2, fitted over the diffusive window: by default
         lag strain 1 (the crossover reported by the paper) to 2, the campaign's window
         (docs/tradeoffs.md), whatever --blocks; or --fit-strain LO,HI. A warning where
         the mean exponent across the window is far from 1 (not yet diffusive).
Error bars: the run is cut into --blocks B independent time blocks; D (and its
eigenvalues and anisotropy) are fitted in each, error = std/sqrt(B). Not a bootstrap
over grains: grains in a dense flow move collectively and are not independent.
How long to run: the error of a mean over independent blocks falls as 1/sqrt(length),
so each D_ij +- s from this run (length S) reaches a relative error e at S (s/(e|D|))^2
(strain, or time unsheared; --for 2% ..., default 1 2 5 10 %): written to
/analysis/diffusion/run_length and printed by `show`, with the fall's exponent measured
across the blocks (1/2 if they are independent; a warning below 0 from 16 or more blocks).
Anisotropy = sqrt(((D1-D2)^2+(D2-D3)^2+(D3-D1)^2) / (2 (D1^2+D2^2+D3^2))), D_k eigenvalues.
--diameter-bins K adds /analysis/diffusion_by_diameter/{bin_edges, count, D, D_error}
for K equal-width bins of grain diameter (same window, same blocks).
Units: M in length^2, D in length^2/time (d^2/tau in reduced units). Frames must be
evenly spaced in time. --frames A:B and --every K analyse part of the run (the first
strain S, a longer frame interval) from the same displacements; /analysis/msd then
has attributes frames and every.

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj msd-tensor -o msd.h5
  grantraj export msd.h5 msd --csv > msd.csv)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "document with /particles/all/nonaffine_displacement (- = stdin)")
        ->capture_default_str();
    app.add_option("--field", field_, "per-particle element to analyse")->capture_default_str();
    app.add_option("--blocks", blocks_, "independent time blocks for the error bars")
        ->check(CLI::Range(2, 1000))
        ->capture_default_str();
    app.add_option("--fit-strain", fit_strain_text_, "diffusive window in lag strain: LO,HI")->type_name("LO,HI");
    app.add_option("--fit-time", fit_time_text_, "diffusive window in lag time: LO,HI (for unsheared runs)")->type_name("LO,HI");
    add_accuracy_option(app, for_, "/analysis/diffusion");
    app.add_option("--log-lags", log_lags_, "write about K log-spaced lags instead of all")->check(CLI::Range(2, 1000000));
    app.add_flag("--direct", direct_, "O(T^2) direct sum instead of FFT (for checking)");
    app.add_option("--diameter-bins", diameter_bins_, "also D per bin of K equal-width diameter bins")
        ->check(CLI::Range(1, 100));
    frames_.add_frames(app);
    frames_.add_every(app, "use every K-th frame of those (a longer frame interval)");
    region_.add(app, "at the first frame used (a bulk away from walls)");
    app.add_option("--memory", memory_, "memory for the particle blocks (two: one read while one is analysed), e.g. 512M, 2G")
        ->capture_default_str();
  }
  void run() override {
    fit_strain_ = parse_lo_hi("--fit-strain", fit_strain_text_);
    fit_time_ = parse_lo_hi("--fit-time", fit_time_text_);
    accuracies_ = io::parse_accuracies(for_);
    const size_t budget = parse_bytes(memory_);
    auto in = io::InputDocument::open(input_);
    io::TrajectoryReader tr(in.file(), in.name());
    if (!tr.has(field_))
      throw DataError("no /particles/all/" + field_ + ": run `grantraj unshear` first", in.name());
    size_t first = 0, last = 0;
    try {
      std::tie(first, last) = io::parse_frames(frames_.sel.range, tr.frames());
    } catch (const UsageError& e) {
      throw UsageError("--frames: " + std::string(e.what()));
    }
    const size_t every = frames_.sel.every;
    const size_t t = last > first ? (last - first + every - 1) / every : 0;
    if (t < 4)
      throw DataError("need at least 4 frames, found " + std::to_string(t) +
                          (t == tr.frames() ? "" : " selected by --frames/--every"),
                      in.name());
    std::vector<double> time(t);
    std::vector<int64_t> step(t);
    for (size_t k = 0; k < t; ++k) {
      time[k] = tr.time()[first + k * every];
      step[k] = tr.step()[first + k * every];
    }
    double dt = 0;
    try {
      dt = diffusion::frame_interval(time);
    } catch (const DataError& e) {
      throw DataError(e.what(), in.name());
    }
    const ShearHistory& sh = tr.shear();
    // Lag strain is |rate| lag time: a box sheared the other way (erate < 0) is as sheared.
    double rate = std::isfinite(sh.nominal_rate) ? std::abs(sh.nominal_rate) : 0.0;
    // A flow the box does not impose: the slope `unshear --mean-flow profile` measured.
    if (!(rate > 0) && std::isfinite(io::measured_shear_rate(in.file()))) {
      rate = io::measured_shear_rate(in.file());
      if (!quiet()) std::fprintf(stderr, "msd-tensor: lag strain from the measured shear rate %.6g (%s)\n", rate, io::kMeasuredShearRate);
    }

    msd::Options opt;
    opt.blocks = blocks_;
    opt.direct = direct_;
    opt.memory_bytes = budget;
    opt.particle_grain = tr.particle_chunk(field_);
    opt.threads = common_.threads;
    opt.comm = &parallel::world();  // under mpirun: the particle blocks dealt out to the ranks
    Progress progress("msd-tensor");
    const auto read = [&](size_t p0, size_t p1, double* o) { tr.read_particles(field_, first, t, every, p0, p1, o); };
    const auto on_progress = [&](double f) { progress.update(f, "particles"); };
    const std::optional<Region> region = region_.get(io::region_axis(in.file(), tr.periodic()));
    if (region && diameter_bins_ > 0) throw UsageError("--diameter-bins and --region: give one of them");
    std::vector<int> group;
    if (region) group = region_groups(*region, tr.frame(first).position);
    const msd::Result r = region ? msd::compute_groups(t, tr.particles(), read, opt, group, 1, on_progress)[0]
                                 : msd::compute(t, tr.particles(), read, opt, on_progress);
    if (region && r.particles == 0) throw DataError("no grain in --region at the first frame", in.name());
    progress.finish();

    // Diffusive window.
    if (fit_time_.empty() && !(rate > 0))
      throw UsageError(fit_strain_.empty() ? "the trajectory is not sheared: give the diffusive window with --fit-time LO,HI"
                                           : "--fit-strain needs a sheared trajectory; use --fit-time");
    auto pair = [](const std::vector<double>& v) {
      return v.size() == 2 ? std::optional(std::array<double, 2>{v[0], v[1]}) : std::nullopt;
    };
    const auto window = diffusion::window_time(pair(fit_time_), pair(fit_strain_), rate);
    std::array<size_t, 2> fit_lags{};
    try {
      fit_lags = diffusion::window_lags(window, dt, r.block_frames, t);
    } catch (const DataError& e) {
      throw DataError(std::string(e.what()) + ": use a longer run, fewer --blocks, or --fit-strain/--fit-time", in.name());
    }
    const size_t lo = fit_lags[0], hi = fit_lags[1];
    const diffusion::Fit fit = diffusion::fit(r, dt, lo, hi);
    diffusion::check_window(diffusion::window_exponent(r.full, lo, hi), tr.periodic());

    auto out = derive_output(in, {"analysis/msd", "analysis/diffusion", "analysis/diffusion_by_diameter"});
    const std::string len = tr.unit(field_);
    const std::string tu = io::units_of(in.file()).time;
    const std::string len2 = len + "^2";
    const auto lags = diffusion::lags(t, log_lags_);
    const size_t nl = lags.size();
    std::vector<int64_t> lag_step(nl);
    const double step_per_frame = static_cast<double>(step.back() - step.front()) / static_cast<double>(t - 1);
    for (size_t i = 0; i < nl; ++i)
      lag_step[i] = static_cast<int64_t>(std::llround(static_cast<double>(lags[i]) * step_per_frame));
    const diffusion::LagAxis axis = diffusion::lag_axis(lags, t, dt, rate);
    const std::vector<double> value = diffusion::tensors_at(r.full, lags);
    const auto alpha = diffusion::alpha(r.full, t, lags);
    h5::Handle g = h5::create_group(out.file(), "/analysis/msd");
    h5::write_attr(g, "method", std::string(direct_ ? "direct" : "fft"));
    h5::write_attr(g, "field", field_);
    if (region) {
      h5::write_dataset(g, io::region_name(region->axis), region_.bounds, {2}, tr.unit("position"));
      h5::write_scalar<int64_t>(g, "region_particles", static_cast<int64_t>(r.particles));
    }
    h5::write_dataset(g, "lag_step", lag_step, {nl});
    h5::write_dataset(g, "lag_time", axis.time, {nl}, tu);
    h5::write_dataset(g, "lag_strain", axis.strain, {nl}, "1");
    h5::write_dataset(g, "value", value, {nl, 3, 3}, len2);
    h5::write_dataset(g, "alpha", alpha, {nl, 3}, "1");
    h5::write_dataset(g, "n_origins", axis.origins, {nl});
    if (t != tr.frames()) {
      h5::write_attr(g, "frames", std::to_string(first) + ":" + std::to_string(last));
      h5::write_attr(g, "every", static_cast<int64_t>(every));
    }

    h5::Handle d = h5::create_group(out.file(), "/analysis/diffusion");
    const std::string dunit = len2 + "/" + tu;
    h5::write_dataset(d, "D", diffusion::row_major(fit.D), {3, 3}, dunit);
    h5::write_dataset(d, "D_error", diffusion::row_major(fit.D_error), {3, 3}, dunit);
    const diffusion::LagAxis ends = diffusion::lag_axis({lo, hi}, t, dt, rate);
    h5::write_dataset(d, "fit_strain", ends.strain, {2}, "1");
    h5::write_dataset(d, "fit_time", ends.time, {2}, tu);
    h5::write_dataset(d, "eigenvalues", std::vector<double>(fit.eigenvalues.data(), fit.eigenvalues.data() + 3), {3}, dunit);
    h5::write_dataset(d, "eigenvalues_error", std::vector<double>(fit.eigenvalues_error.data(), fit.eigenvalues_error.data() + 3), {3}, dunit);
    h5::write_dataset(d, "eigenvectors", diffusion::row_major(fit.eigenvectors), {3, 3}, "1");
    h5::write_scalar<double>(d, "anisotropy", fit.anisotropy, "1");
    h5::write_scalar<double>(d, "anisotropy_error", fit.anisotropy_error, "1");
    h5::write_scalar<int64_t>(d, "blocks", static_cast<int64_t>(fit.blocks));
    h5::write_attr(d, "error_method", std::string("block averaging over independent time blocks: std/sqrt(B)"));
    window_ = rate > 0 ? ends.strain : ends.time;
    if (fit.blocks > 1) io::write_run_length(d, run_lengths(fit, static_cast<double>(t - 1) * dt, rate, tu));
    if (diameter_bins_ > 0)
      write_by_diameter(out.file(), tr, read, opt, t, dt, {lo, hi}, dunit);
    finish_output(out, in.identity());

    if (!quiet()) report(fit, dunit, {ends.strain[0], ends.strain[1]});
  }

 private:
  //! /analysis/diffusion_by_diameter: D in equal-width diameter bins over [d_min, d_max]
  //! (the top edge in the last bin), the same window and blocks.
  void write_by_diameter(hid_t file, const io::TrajectoryReader& tr,
                         const std::function<void(size_t, size_t, double*)>& read, const msd::Options& opt,
                         size_t frames, double dt, std::array<size_t, 2> window, const std::string& dunit) const {
    const auto& dia = tr.properties().diameter;
    const auto [mn, mx] = std::minmax_element(dia.begin(), dia.end());
    const size_t nbins = diameter_bins_;
    std::vector<double> edges(nbins + 1);
    for (size_t b = 0; b <= nbins; ++b) edges[b] = *mn + (*mx - *mn) * static_cast<double>(b) / static_cast<double>(nbins);
    std::vector<int> group(dia.size());
    for (size_t i = 0; i < dia.size(); ++i) {
      const double w = *mx > *mn ? (dia[i] - *mn) / (*mx - *mn) : 0.0;
      group[i] = static_cast<int>(std::min(nbins - 1, static_cast<size_t>(w * static_cast<double>(nbins))));
    }
    const auto per_bin = msd::compute_groups(frames, tr.particles(), read, opt, group, nbins);
    std::vector<double> Db, Eb;
    std::vector<int64_t> count;
    for (const auto& res : per_bin) {
      count.push_back(static_cast<int64_t>(res.particles));
      diffusion::Fit fb;
      if (res.particles > 0) fb = diffusion::fit(res, dt, window[0], window[1]);
      for (double v : diffusion::row_major(fb.D)) Db.push_back(res.particles > 0 ? v : std::nan(""));
      for (double v : diffusion::row_major(fb.D_error)) Eb.push_back(v);
    }
    h5::Handle gb = h5::create_group(file, "/analysis/diffusion_by_diameter");
    h5::write_dataset(gb, "bin_edges", edges, {nbins + 1}, tr.unit("position"));
    h5::write_dataset(gb, "count", count, {nbins});
    h5::write_dataset(gb, "D", Db, {nbins, 3, 3}, dunit);
    h5::write_dataset(gb, "D_error", Eb, {nbins, 3, 3}, dunit);
  }
  //! Each component's predicted run length (in strain, or time unsheared) for --for.
  io::RunLengthTable run_lengths(const diffusion::Fit& fit, double span, double rate, const std::string& tu) const {
    io::RunLengthTable t;
    t.length = rate > 0 ? span * rate : span;
    t.unit = rate > 0 ? "1" : tu;
    t.blocks = fit.blocks;
    t.accuracy = accuracies_;
    char w[64];
    std::snprintf(w, sizeof w, "%.6g,%.6g", window_[0], window_[1]);
    t.condition = std::string("for the longer run analysed with the same window, --fit-") +
                  (rate > 0 ? "strain " : "time ") + w;
    static const char* ax = "xyz";
    for (const auto& [a, b] : msd::kPairs) {
        std::vector<double> blocks;
      for (const auto& m : fit.block_D) blocks.push_back(m(a, b));
      io::add_result(t, std::string("D_") + ax[a] + ax[b], fit.D(a, b), fit.D_error(a, b), blocks);
    }
    return t;
  }
  static void report(const diffusion::Fit& fit, const std::string& dunit, std::array<double, 2> strain) {
    std::fprintf(stderr, "msd-tensor: D [%s] from lag strain %.3g..%.3g, %zu blocks\n", dunit.c_str(), strain[0],
                 strain[1], fit.blocks);
    const char* ax = "xyz";
    for (size_t c = 0; c < 6; ++c) {
      const auto [a, b] = msd::kPairs[c];
      std::fprintf(stderr, "  D_%c%c = %.5g +- %.2g\n", ax[a], ax[b], fit.D(a, b), fit.D_error(a, b));
    }
  }

  std::string input_ = "-", field_ = "nonaffine_displacement", memory_ = "512M";
  size_t blocks_ = 8, log_lags_ = 0, diameter_bins_ = 0;
  std::string fit_strain_text_, fit_time_text_;
  std::vector<double> fit_strain_, fit_time_;
  std::vector<std::string> for_;
  std::vector<double> accuracies_;
  std::vector<double> window_;  // the fit window used, in lag strain (time unsheared)
  bool direct_ = false;
  FrameOptions frames_;
  RegionOption region_;
};

}  // namespace

std::unique_ptr<Tool> make_msd_tensor() { return std::make_unique<MsdTensor>(); }

}  // namespace grantraj::cli
