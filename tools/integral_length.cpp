// grantraj integral-length: two-point velocity correlations along x, y, z and the
// integral length scales of the velocity-fluctuation field (docs/physics.md f.6); with --pairs,
// from pairs of grains instead of a grid.
#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "field_input.hpp"
#include "grantraj/cell_list.hpp"
#include "grantraj/integral_length.hpp"
#include "grantraj/pair_correlation.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

namespace fi = field_input;

class IntegralLengthTool final : public Tool {
 public:
  std::string name() const override { return "integral-length"; }
  const char* ranks_note() const override {
    return "frames shared out in contiguous shares; each frame's correlation lines gathered and summed in frame "
           "order: bitwise equal to one process with the same --threads (--pairs runs as one process)";
  }
  std::string summary() const override {
    return "two-point velocity correlations R_ii(r) along x, y, z and the integral length scales";
  }
  std::string description() const override {
    return R"(
The field is `spectrum`'s: u(x) = (1/rho) sum_i m_i dv_i W(x - x_i), rho = M/V,
deposited (--assignment, --grid as there) in the sheared cell's fractional
coordinates and transformed with FFTW; P_a(m) is its mode power. Then
  R_aa(r e_i) = sum_{m != 0} P_a(m) cos(r k(m).e_i)         [velocity^2]
by Wiener-Khinchin (the inverse transform of |u_hat|^2), at r = j dr along the
physical axis e_i = x, y, z (dr = the finest grid spacing; in a tilted cell z is no
grid line, so the sum is taken at those r, not read off grid nodes), to half the box;
  L_ia  = int_0^{r0} R_aa(r e_i) / R_aa(0) dr                [length]
to the first zero crossing r0 (linear between samples; to L_i/2 if there is none,
then crossing = NaN), trapezoid rule. a = i is longitudinal (L_xx, L_yy, L_zz), the
others transverse. And the isotropic estimate
  L_iso = (3 pi/4) int E/k dk / int E dk = (3 pi/4) sum_m P/|k| / sum_m P,
which is L_11 of isotropic solenoidal turbulence only; the flow here is anisotropic,
so read it as indicative and the directional L_ia as the result.
Which field (default: the field coarse-grained at the grain scale): cells of about
--cell = d (the mean diameter; a continuum field exists only above d, and k <= pi/d is
what `spectrum` trusts), the kernel W as the coarse-graining function, the grains' own
(self) term kept and nothing deconvolved, so R is the correlation of an actual smooth
field and R(0) its variance. The coarse-graining sets a floor: uncorrelated grains give
L of 0.5 h (NGP), 0.75 h (CIC), 0.91 h (TSC) along grid axes, h = the cell; it is
written as white_noise_length, and L depends on --cell and --assignment (measured on
the shipped LAMMPS dump, datasets/lammps/sheared_box: L_xx = 0.61 d with cells of d/2, 1.42 d with cells of d, CIC).
--subtract-shot-noise removes the self term S_a C(m), leaving the correlation between
distinct grains only (no floor, but R(0) then averages the few pairs within the kernel
and is noisy for cells below d); --deconvolve divides by the kernel's window.
Units: r and L in the trajectory's length (d); R in velocity^2 ((d/tau)^2).
Errors: the frames (--frames, --every) are cut into --blocks contiguous blocks;
error = standard deviation of the block values / sqrt(blocks).

Without a grid (--pairs): the correlation between pairs of grains. In every frame,
for every ordered pair of distinct grains (i, j), r = the minimum image of x_j - x_i
in the sheared cell and r^ = r/|r|; pairs are binned by |r| in bins of --dr (default
d/20) below --r-max (default: 6 d, or half the smallest perpendicular width of the
selected frames' cells if that is less), and
  f(r)   = <dv_i . dv_j>_r / <|dv|^2>                                   total
  f_L(r) = <(dv_i . r^)(dv_j . r^)>_r / (<|dv|^2>/3)                    longitudinal
  f_T(r) = <(dv_i . dv_j - (dv_i . r^)(dv_j . r^))/2>_r / (<|dv|^2>/3)  transverse
(per transverse direction), <>_r the mean over the pairs in r's bin, <|dv|^2> over
all grains; numerators and denominators are summed over all frames, then divided.
Grains are not weighted by mass. L, L_L, L_T: the trapezoid integral, to its first
zero crossing (linear between samples; else to the last bin holding pairs, and
crossing = NaN), of the straight-line curve through (0, 1), the exact self-correlation,
and f at the centre of every bin that holds pairs. No two grains are closer than about
d: the bins below contact are empty, and the curve bridges that gap with a straight
line from 1 to the first populated bin. The bridge is a choice, not a measurement
(uncorrelated grains give L = half the first populated bin's centre, about d/2).
Nothing here depends on a grid or a kernel: --grid, --cell and --assignment do not
apply. f's errors come from the same --blocks (a bin's over the blocks holding pairs
there). Measured on the shipped LAMMPS dump (datasets/lammps/sheared_box): L = 0.74 d, L_L = 0.98 d, L_T = 0.63 d, each
+- 0.01 and the same within it for --dr from d/10 to d/40. Cost: 8.4 M ordered pairs,
about 0.2 s, per frame of 8600 grains at 6 d.

Output: the input document plus /analysis/integral_length/{r [R], correlation
[R][3][3] (R_aa(r e_i) at [j][i][a]), correlation_error, coefficient (R/R(0)),
length [3][3] (L_ia), length_error, crossing [3][3], longitudinal [3],
longitudinal_error [3], isotropic, isotropic_error, white_noise_length [3][3],
white_noise_isotropic, r_max [3], grid, ...}, each with a `unit` attribute.
With --pairs, /analysis/pair_correlation/{r [R] (bin centres), pairs [R] (ordered
pairs per frame), f, f_error, f_longitudinal(_error), f_transverse(_error),
length(_error), length_longitudinal(_error), length_transverse(_error), crossing,
crossing_longitudinal, crossing_transverse, variance (<|dv|^2>), dr, r_max,
mean_diameter, n_frames, blocks} instead.

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj integral-length -o l.h5
  grantraj export l.h5 integral_length/longitudinal
  grantraj integral-length --pairs u.h5 -o p.h5 && grantraj export p.h5 pair_correlation/length)";
  }
  void configure(CLI::App& app) override {
    io_.add(app, "d");
    app.add_flag("--deconvolve", opt_.field.deconvolve, "divide the correlated part by the kernel's window");
    app.add_flag("--subtract-shot-noise", opt_.field.subtract_shot_noise,
                 "remove the grains' own (self) term");
    app.add_option("--blocks", opt_.blocks, "contiguous blocks of frames for the error bars (>= 2)")
        ->check(CLI::Range(size_t{2}, size_t{1} << 24))
        ->capture_default_str();
    auto* pairs = app.add_flag("--pairs", pairs_, "from pairs of grains, without a grid (see below)");
    app.add_option("--r-max", pair_opt_.r_max, "with --pairs: largest separation (length; default 6 d)")
        ->check(CLI::PositiveNumber)
        ->needs(pairs);
    app.add_option("--dr", pair_opt_.dr, "with --pairs: bin width (length; default d/20)")
        ->check(CLI::PositiveNumber)
        ->needs(pairs);
    for (const char* grid_only :
         {"--grid", "--cell", "--assignment", "--deconvolve", "--subtract-shot-noise"})
      pairs->excludes(app.get_option(grid_only));
  }
  void run() override {
    if (pairs_) {
      run_pairs();
      return;
    }
    fi::FieldRun run(io_, 1.0, opt_.blocks);
    opt_.field.assignment = run.assignment;
    CorrelationEstimator est(opt_, run.use.size());
    run.add_frames(est, common_.threads, "integral-length");
    write(run, est.result());
  }

 private:
  void write(const fi::FieldRun& run, const IntegralLengthResult& r) const {
    const auto& grid = run.grid;
    auto out = derive_output(run.in.document(), {"analysis/integral_length"});
    const std::string L = run.in.length_unit();
    const std::string v2 = "(" + run.in.velocity_unit() + ")^2";
    const hsize_t R = r.r.size();
    h5::Handle g = h5::create_group(out.file(), "/analysis/integral_length");
    h5::write_attr(g, "field",
                   "u = (1/rho) sum_i m_i dv_i W(x - x_i), rho = M/V (momentum over the mean density)");
    h5::write_attr(g, "source", fi::field_source(run.in));
    h5::write_attr(g, "assignment", std::string(to_string(opt_.field.assignment)));
    h5::write_attr(g, "deconvolved", static_cast<int64_t>(opt_.field.deconvolve));
    h5::write_attr(g, "shot_noise_subtracted", static_cast<int64_t>(opt_.field.subtract_shot_noise));
    h5::write_attr(g, "indices",
                   "correlation[j][i][a] = R_aa(r_j e_i); length[i][a]: i = direction, a = component");
    h5::write_attr(g, "frames", io_.frames.sel.range);
    h5::write_attr(g, "every", static_cast<int64_t>(io_.frames.sel.every));
    h5::write_dataset(g, "r", r.r, {R}, L);
    h5::write_dataset(g, "correlation", r.correlation, {R, 3, 3}, v2);
    h5::write_dataset(g, "correlation_error", r.correlation_error, {R, 3, 3}, v2);
    h5::write_dataset(g, "coefficient", r.coefficient, {R, 3, 3}, "1");
    const auto vec = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
    h5::write_dataset(g, "length", vec(r.length), {3, 3}, L);
    h5::write_dataset(g, "length_error", vec(r.length_error), {3, 3}, L);
    h5::write_dataset(g, "crossing", vec(r.crossing), {3, 3}, L);
    h5::write_dataset(g, "longitudinal", std::vector<double>{r.length[0], r.length[4], r.length[8]}, {3}, L);
    h5::write_dataset(g, "longitudinal_error",
                      std::vector<double>{r.length_error[0], r.length_error[4], r.length_error[8]}, {3}, L);
    h5::write_scalar<double>(g, "isotropic", r.isotropic, L);
    h5::write_scalar<double>(g, "isotropic_error", r.isotropic_error, L);
    h5::write_dataset(g, "white_noise_length", vec(r.white_noise_length), {3, 3}, L);
    h5::write_scalar<double>(g, "white_noise_isotropic", r.white_noise_isotropic, L);
    h5::write_dataset(g, "r_max", vec(r.r_max), {3}, L);
    h5::write_dataset(g, "grid",
                      std::vector<int64_t>{static_cast<int64_t>(grid[0]), static_cast<int64_t>(grid[1]),
                                           static_cast<int64_t>(grid[2])},
                      {3}, "1");
    h5::write_scalar<double>(g, "mean_diameter", run.d, L);
    h5::write_scalar<int64_t>(g, "n_frames", static_cast<int64_t>(run.use.size()), "1");
    h5::write_scalar<int64_t>(g, "blocks", static_cast<int64_t>(r.blocks), "1");
    finish_output(out, run.in.document().identity());
  }
  void run_pairs() {
    if (parallel::world().size() > 1) throw UsageError("--pairs runs as one process: start it without mpirun");
    fi::FieldRun run(io_, 1.0, opt_.blocks);  // the grid it also sizes is not used
    const PairCorrelationOptions po = pair_options(run);
    PairCorrelationEstimator est(po, run.use.size());
    run.each_frame("integral-length", [&](size_t k) {
      est.add(run.in.reader().boxes()[k], run.in.position(), run.in.fluctuation(), run.in.particles());
    });
    write_pairs(run, est.result());
  }
  //! The defaults: dr = d/20, r_max = min(6 d, half the smallest width of any selected
  //! frame's cell), so that in every frame a bin's whole shell is seen.
  PairCorrelationOptions pair_options(const fi::FieldRun& run) const {
    double half = std::numeric_limits<double>::infinity();
    for (const size_t k : run.use) {
      const auto w = box_widths(run.in.reader().boxes()[k]);
      half = std::min(half, 0.5 * std::min({w[0], w[1], w[2]}));
    }
    PairCorrelationOptions po = pair_opt_;
    po.blocks = opt_.blocks;
    if (!(po.dr > 0)) po.dr = run.d / 20;
    if (!(po.r_max > 0)) {
      po.r_max = std::min(6 * run.d, half);
    } else if (po.r_max > half) {
      warn("--r-max " + std::to_string(po.r_max) + " is above half the smallest cell width (" +
           std::to_string(half) +
           "): beyond it, pairs count by their shortest image and bins see only part of their shell");
    }
    return po;
  }
  void write_pairs(const fi::FieldRun& run, const PairCorrelationResult& r) const {
    auto out = derive_output(run.in.document(), {"analysis/pair_correlation"});
    const std::string L = run.in.length_unit();
    const std::string v2 = "(" + run.in.velocity_unit() + ")^2";
    const hsize_t R = r.r.size();
    h5::Handle g = h5::create_group(out.file(), "/analysis/pair_correlation");
    h5::write_attr(g, "method",
                   "pairs of grains, minimum image, binned by |r|; f = <dv_i.dv_j>_r / <|dv|^2>, f_L and "
                   "f_T over <|dv|^2>/3; L = int_0^{r0} of the line through (0,1) and the populated bins");
    h5::write_attr(g, "source", fi::field_source(run.in));
    h5::write_attr(g, "frames", io_.frames.sel.range);
    h5::write_attr(g, "every", static_cast<int64_t>(io_.frames.sel.every));
    h5::write_dataset(g, "r", r.r, {R}, L);
    h5::write_dataset(g, "pairs", r.pairs, {R}, "1");
    const std::pair<const char*, const std::vector<double>*> curves[] = {
        {"f", &r.f},
        {"f_error", &r.f_error},
        {"f_longitudinal", &r.f_longitudinal},
        {"f_longitudinal_error", &r.f_longitudinal_error},
        {"f_transverse", &r.f_transverse},
        {"f_transverse_error", &r.f_transverse_error}};
    for (const auto& [name, v] : curves) h5::write_dataset(g, name, *v, {R}, "1");
    const std::pair<const char*, double> lengths[] = {
        {"length", r.length},
        {"length_error", r.length_error},
        {"length_longitudinal", r.length_longitudinal},
        {"length_longitudinal_error", r.length_longitudinal_error},
        {"length_transverse", r.length_transverse},
        {"length_transverse_error", r.length_transverse_error},
        {"crossing", r.crossing},
        {"crossing_longitudinal", r.crossing_longitudinal},
        {"crossing_transverse", r.crossing_transverse},
        {"dr", r.dr},
        {"r_max", r.r_max},
        {"mean_diameter", run.d}};
    for (const auto& [name, v] : lengths) h5::write_scalar<double>(g, name, v, L);
    h5::write_scalar<double>(g, "variance", r.variance, v2);
    h5::write_scalar<int64_t>(g, "n_frames", static_cast<int64_t>(r.frames), "1");
    h5::write_scalar<int64_t>(g, "blocks", static_cast<int64_t>(r.blocks), "1");
    finish_output(out, run.in.document().identity());
  }
  fi::GridOptions io_;
  CorrelationOptions opt_;
  bool pairs_ = false;
  PairCorrelationOptions pair_opt_;
};

}  // namespace

std::unique_ptr<Tool> make_integral_length() { return std::make_unique<IntegralLengthTool>(); }

}  // namespace grantraj::cli
