// grantraj vpdf: per-component PDFs and moments of the fluctuation velocity.
#include <cmath>

#include "accuracy_option.hpp"
#include "frame_options.hpp"
#include "region_option.hpp"
#include "grantraj/io/analysis_input.hpp"
#include "grantraj/io/run_length.hpp"
#include "grantraj/parallel/comm.hpp"
#include "grantraj/progress.hpp"
#include "grantraj/velocity_stats.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

std::vector<double> vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }


class Vpdf final : public Tool {
 public:
  std::string name() const override { return "vpdf"; }
  const char* ranks_note() const override {
    return "frames shared out in contiguous shares; per-frame sums gathered in frame order: bitwise equal to one process";
  }
  std::string summary() const override {
    return "velocity PDFs, variance, excess kurtosis, granular temperature, exponential-tail slope";
  }
  std::string description() const override {
    return R"(
Statistics of the fluctuation velocity dv = v - rate (z - z0) x (x flow, z gradient),
z0 chosen per frame so that the frame's mean dv_x vanishes, and the frame's mean dv_y and
dv_z removed (every grain counts once).
dv is read from /particles/all/fluctuation_velocity (written by `unshear`) when
present, else computed per frame from velocity and position with that frame's shear
rate (lees_edwards/shear_rate; the nominal rate where missing). Each component
i = x, y, z pools all particles of the selected frames (n samples); m_k are central
moments:
  variance_i  = n m_2 / (n - 1)                                     [velocity^2]
  G2_i        = [(n^2-1) m_4/m_2^2 - 3 (n-1)^2] / ((n-2)(n-3))      excess kurtosis,
                as scipy.stats.kurtosis(bias=False); NaN if n < 4 or m_2 = 0
  T           = (variance_x + variance_y + variance_z) / 3          [velocity^2]
  variance_over_shear_scale_i = variance_i / (rate d)^2, d = mean diameter
  tail_slope_i = 1 / mean(|x| - u) over |x| > u, x = dv_i/sigma_i    [1/sigma]
                (threshold MLE of p ~ exp(-beta |x|); error beta/sqrt(n_tail);
                a Gaussian gives no straight tail, a Laplace law beta = sqrt(2))
Units: those of the trajectory's velocity (d/tau in reduced granular units), so
variance and T are in (d/tau)^2; PDF axes and tail slopes are in units of each
component's sigma_i = sqrt(variance_i).
Errors: the frames are cut into --blocks contiguous blocks; error = standard
deviation of the block values / sqrt(blocks). Frames, not particles, because the
particles of one frame are correlated. How long to run: T, each variance and excess
kurtosis x +- s from this run (length S, in strain) reaches a relative error e at
S (s/(e|x|))^2 (--for 2% ..., default 1 2 5 10 %), in /analysis/velocity/run_length,
printed by `show` (grantraj/run_length.hpp; as msd-tensor's).

PDFs of x = (dv_i - mean_i)/sigma_i over [-range, range] (units of sigma, samples
beyond are counted in n_outside), normalised to unit integral over the bins:
  velocity/pdf      --bins equal bins: bin_center, bin_lower, bin_upper, count, density
  velocity/pdf_log  log-spaced |x| bins mirrored about 0 (tails on log axes): a middle
                    bin |x| < range/100, then bins/2 per side; centres are geometric means
Two passes over the frames (sigma first), memory of one frame.

Output: the input document plus /analysis/velocity/{variance, variance_error,
variance_over_shear_scale, excess_kurtosis, excess_kurtosis_error, T, T_error,
tail_slope, tail_slope_error, n_samples, mean, n_tail, n_outside, n_frames,
shear_rate, mean_diameter, pdf/..., pdf_log/...}, each with a `unit` attribute.

Example:
  grantraj import-lammps dump.gz | grantraj vpdf | grantraj export - velocity/pdf
  grantraj vpdf run.h5 --skip-strain 1 --tail-threshold 3 -o vpdf.h5)";
  }
  void configure(CLI::App& app) override {
    app.add_option("INPUT", input_, "trajectory document (- = stdin)")->capture_default_str();
    app.add_option("--bins", opt_.bins, "PDF bins (linear; the log PDF has 2*(bins/2)+1)")
        ->check(CLI::Range(size_t{2}, size_t{1} << 24))
        ->capture_default_str();
    app.add_option("--range", opt_.range, "PDF half-width in units of sigma")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--tail-threshold", opt_.tail_threshold, "u: the tail fit uses |dv|/sigma > u")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--blocks", blocks_, "contiguous blocks of frames for the error bars (>= 5)")
        ->check(CLI::Range(size_t{5}, size_t{1} << 24))
        ->capture_default_str();
    frames_.add_skip_strain(app);
    frames_.add_frames(app);
    region_.add(app, "in each frame (a bulk away from walls)");
    add_accuracy_option(app, for_, "/analysis/velocity");
  }
  void run() override {
    accuracies_ = io::parse_accuracies(for_);
    io::AnalysisInput in(input_);
    const io::SelectedFrames frames = frames_.select(in);
    const std::vector<size_t>& use = frames.index;
    in.open_fluctuation();
    const size_t n = in.particles();
    Progress progress("vpdf");
    const double total = 2.0 * static_cast<double>(parallel::world().share(use.size()).size());
    const std::optional<Region> region = region_.get(io::region_axis(in.document().file(), in.reader().periodic()));
    std::vector<double> inside;
    // Frame k's dv, or its rows inside the region.
    const auto load = [&](size_t k) -> std::pair<const double*, size_t> {
      if (!region) {
        in.load_fluctuation(k);
        return {in.fluctuation(), n};
      }
      in.load_grains(k);
      const size_t m = rows_inside(*region, in.position(), in.fluctuation(), n, inside);
      return {inside.data(), m};
    };
    // Under mpirun each rank takes a contiguous share of the frames; rank 0's first frame
    // sets the moments' reference for all, and the per-frame sums are gathered in order.
    const parallel::Comm& comm = parallel::world();
    const parallel::Share mine = comm.share(use.size());
    VelocityMoments moments(blocks_);
    const auto add_moments = [&](size_t i) {
      const auto [dv, m] = load(use[i]);
      moments.add(dv, m);
      progress.update(static_cast<double>(i + 1 - mine.begin) / total, "moments, frame " + std::to_string(use[i]));
    };
    size_t i = mine.begin;
    if (comm.root() && i < mine.end) add_moments(i++);
    moments.share_reference(comm);
    for (; i < mine.end; ++i) add_moments(i);
    moments.gather(comm);
    const VelocityMomentsResult mr = moments.result();
    VelocityDistribution dist(mr, opt_);
    for (i = mine.begin; i < mine.end; ++i) {
      const auto [dv, m] = load(use[i]);
      dist.add(dv, m);
      progress.update((static_cast<double>(mine.size() + i - mine.begin) + 1) / total, "PDFs, frame " + std::to_string(use[i]));
    }
    dist.gather(comm);
    progress.finish();
    write(in, frames, mr, dist.result());
  }

 private:
  //! T, the variances and the excess kurtoses: their predicted run lengths for --for.
  io::RunLengthTable run_lengths(const io::AnalysisInput& in, const std::vector<size_t>& use,
                                 const VelocityMomentsResult& mr) const {
    io::RunLengthTable t;
    io::set_span(t, in.reader(), use.front(), use.back(), in.time_unit());
    t.blocks = mr.blocks;
    t.accuracy = accuracies_;
    io::add_result(t, "T", mr.temperature, mr.temperature_error, mr.temperature_blocks);
    static const char* ax = "xyz";
    for (int c = 0; c < 3; ++c)
      io::add_result(t, std::string("var_") + ax[c], mr.variance[c], mr.variance_error[c], mr.variance_blocks[c]);
    for (int c = 0; c < 3; ++c)
      io::add_result(t, std::string("G2_") + ax[c], mr.excess_kurtosis[c], mr.excess_kurtosis_error[c],
                     mr.excess_kurtosis_blocks[c]);
    return t;
  }
  void write(const io::AnalysisInput& in, const io::SelectedFrames& frames, const VelocityMomentsResult& mr,
             const VelocityDistributionResult& dr) const {
    // The shear scale: the nominal rate, else the mean rate of the frames used.
    const std::vector<size_t>& use = frames.index;
    double rate = in.reader().shear().nominal_rate;
    if (!std::isfinite(rate) || rate == 0) {
      rate = 0;
      for (size_t k : use) rate += in.shear_rate(k) / static_cast<double>(use.size());
    }
    if (rate == 0 && std::isfinite(io::measured_shear_rate(in.document().file())))
      rate = io::measured_shear_rate(in.document().file());  // a wall-driven flow: the bulk's slope
    const double d = io::mean_diameter_termwise(in.reader().properties().diameter);
    const auto scaled = variance_over_shear_scale(mr.variance, rate, d);
    const std::string& vel_unit = in.velocity_unit();
    auto out = derive_output(in.document(), {"analysis/velocity"});
    const std::string v2 = "(" + vel_unit + ")^2";
    const std::string len_unit = in.length_unit();
    h5::Handle g = h5::create_group(out.file(), "/analysis/velocity");
    h5::write_attr(g, "source", in.fluctuation_stored() ? "/particles/all/fluctuation_velocity"
                                                        : "velocity and position, per-frame z0");
    h5::write_attr(g, "frames", frames.range());
    h5::write_attr(g, "skip_strain", frames_.sel.skip_strain);
    h5::write_attr(g, "blocks", static_cast<int64_t>(blocks_));
    h5::write_attr(g, "range_sigma", opt_.range);
    h5::write_attr(g, "tail_threshold_sigma", opt_.tail_threshold);
    if (!region_.bounds.empty()) h5::write_dataset(g, io::region_name(io::region_axis(in.document().file(), in.reader().periodic())), region_.bounds, {2}, len_unit);
    h5::write_dataset(g, "mean", vec(mr.mean), {3}, vel_unit);
    h5::write_dataset(g, "variance", vec(mr.variance), {3}, v2);
    h5::write_dataset(g, "variance_error", vec(mr.variance_error), {3}, v2);
    h5::write_dataset(g, "variance_over_shear_scale", vec(scaled), {3}, "1");
    h5::write_dataset(g, "excess_kurtosis", vec(mr.excess_kurtosis), {3}, "1");
    h5::write_dataset(g, "excess_kurtosis_error", vec(mr.excess_kurtosis_error), {3}, "1");
    h5::write_scalar<double>(g, "T", mr.temperature, v2);
    h5::write_scalar<double>(g, "T_error", mr.temperature_error, v2);
    h5::write_dataset(g, "tail_slope", vec(dr.tail_slope), {3}, "1/sigma");
    h5::write_dataset(g, "tail_slope_error", vec(dr.tail_slope_error), {3}, "1/sigma");
    h5::write_dataset(g, "n_tail", std::vector<int64_t>(dr.n_tail.begin(), dr.n_tail.end()), {3}, "1");
    h5::write_dataset(g, "n_outside", std::vector<int64_t>(dr.linear.outside.begin(), dr.linear.outside.end()), {3}, "1");
    h5::write_scalar<int64_t>(g, "n_samples", static_cast<int64_t>(mr.n_samples), "1");
    h5::write_scalar<int64_t>(g, "n_frames", static_cast<int64_t>(mr.frames), "1");
    h5::write_scalar<double>(g, "shear_rate", rate, "1/" + in.time_unit());
    if (mr.blocks > 1 && !use.empty()) io::write_run_length(g, run_lengths(in, use, mr));
    h5::write_scalar<double>(g, "mean_diameter", d, len_unit);
    write_pdf(out.file(), "/analysis/velocity/pdf", dr.linear);
    write_pdf(out.file(), "/analysis/velocity/pdf_log", dr.log);
    finish_output(out, in.document().identity());
  }
  static void write_pdf(hid_t file, const std::string& path, const Histogram& h) {
    const hsize_t k = h.size();
    h5::Handle g = h5::create_group(file, path);
    h5::write_dataset(g, "bin_center", h.center, {k}, "sigma");
    h5::write_dataset(g, "bin_lower", std::vector<double>(h.edges.begin(), h.edges.end() - 1), {k}, "sigma");
    h5::write_dataset(g, "bin_upper", std::vector<double>(h.edges.begin() + 1, h.edges.end()), {k}, "sigma");
    h5::write_dataset(g, "density", h.density, {k, 3}, "1/sigma");
    h5::write_dataset(g, "count", std::vector<int64_t>(h.count.begin(), h.count.end()), {k, 3}, "1");
  }
  std::string input_ = "-";
  DistributionOptions opt_;
  size_t blocks_ = 10;
  std::vector<std::string> for_;
  std::vector<double> accuracies_;
  FrameOptions frames_;
  RegionOption region_;
};

}  // namespace

std::unique_ptr<Tool> make_vpdf() { return std::make_unique<Vpdf>(); }

}  // namespace grantraj::cli
