// grantraj spectrum: shell-averaged energy spectrum E(k) of the velocity-fluctuation
// field on a grid in the sheared cell (docs/physics.md f; the library's spectrum.hpp).
#include "grantraj/spectrum.hpp"

#include <cmath>
#include <numbers>

#include "accuracy_option.hpp"
#include "field_input.hpp"
#include "grantraj/error.hpp"
#include "grantraj/io/run_length.hpp"
#include "tool.hpp"

namespace grantraj::cli {
namespace {

namespace fi = field_input;

class SpectrumTool final : public Tool {
 public:
  std::string name() const override { return "spectrum"; }
  const char* ranks_note() const override {
    return "frames shared out in contiguous shares; each frame's shell sums gathered and summed in frame order: "
           "bitwise equal to one process with the same --threads";
  }
  std::string summary() const override {
    return "energy spectrum E(k) of the velocity-fluctuation field (grid in the sheared cell, FFTW)";
  }
  std::string description() const override {
    return R"(
The field: u(x) = (1/rho) sum_i m_i dv_i W(x - x_i), rho = M/V the mean mass density
(momentum density over the mean density: a velocity, linear in the grains; for equal
masses, one grain on each grid node, u = dv). dv = v - rate (z - z0) x is read from
/particles/all/fluctuation_velocity (written by `unshear`) when present, else computed
per frame as `unshear` does. Momentum m dv and mass are deposited with the kernel W
(--assignment ngp, cic or tsc) on N1 x N2 x N3 nodes in the cell's fractional
coordinates s = H^-1 (x - o), so the grid follows the tilt; the mass grid only gives
empty_cell_fraction (momentum/local mass is not used: nonlinear, and most cells of
d/2 are empty).
Modes (FFTW r2c, one plan for all frames, --threads): u_hat(m) = (1/N) sum_g u_g e^(-2 pi i m.g/N),
physical wavevectors k = 2 pi H^-T m (the reciprocal basis: a box flip relabels m and
leaves every |k|). Per mode and component a, w = 2 pi m/N per fractional index:
  raw_a   = |u_hat_a|^2
  S_a     = sum m_i^2 dv_ia^2 / M^2            the white self term (shot noise)
  C       = prod c(w): ngp 1, cic 1 - 2/3 s, tsc 1 - s + 2/15 s^2, s = sin^2(w/2)
  W2      = prod sinc(w/2)^(2p), p = 1, 2, 3   the kernel's window
  P_a     = (raw_a - S_a C) / W2              default: shot noise removed, deconvolved
            (+ S_a with --keep-shot-noise; raw_a - S_a C or raw_a with --no-deconvolve)
  E_a(k)  = sum_{|k(m)| in shell} (1/2) mbar P_a / dk,  shells n = round(|k|/dk), n >= 1,
            dk = 2 pi / max(Lx, Ly, Lz), mbar = M/N_grains;  E = E_x + E_y + E_z
E(k) dk is the kinetic energy per grain in the shell: sum E_raw dk + energy_mean =
energy_field = (1/2) mbar <|u|^2>_grid, which is (1/2) <m dv^2> for equal masses on the
nodes (Parseval; the k = 0 mean is left out of the shells).
--shells mode-mean: E_a(k) = (mean of (1/2) mbar P_a over the shell's modes) times
4 pi k^2 dk V/(2 pi)^3, the count of a continuum shell, frame by frame. The sum's count
moves with the tilt (shell 1 of a cube holds 18 modes untilted, 12 at some tilts), so
its E(2 pi/L) depends on which tilts were sampled; the mean's does not. The energy sum
then no longer equals Parseval's.
Units: k in 1/length (1/d), E in mass velocity^2 length (m (d/tau)^2 d), E_normalised
= E / E(k = 2 pi/L) dimensionless.
Trusted: only k <= pi/d (d = mean diameter) describes the flow; beyond it the grains'
discreteness dominates (the cut is stored as k_trusted and per shell as trusted). A
shell counts when its centre n dk is at most pi/d to a relative 1e-9, so that at an
even L/d the shell at pi/d counts whatever the last bits of d: a cube of side L has
floor(L/(2d)) trusted shells (10 at L = 20 d, 4 for the shipped 8 d demo).
Default grid: cells of about --cell = d/2 along each axis, N_i = round(L_i/(d/2));
any N (not only powers of two). The grid must fit in memory (checked first).
Errors: the frames (--frames, --every) are cut into --blocks contiguous blocks;
error = standard deviation of the block means / sqrt(blocks). How long to run: E(k)
+- s of each trusted shell reaches a relative error e at S (s/(e E))^2, S this run's
length in strain (--for 2% ..., default 1 2 5 10 %): /analysis/spectrum/run_length,
printed by `show` (as msd-tensor's).

Output: the input document plus /analysis/spectrum/{k, k_mean, n_modes, E, E_error,
E_component [3][K], E_component_error [3][K], E_normalised, E_normalised_error, E_raw,
shot_noise, trusted, k_trusted, delta_k, grid, energy_*, empty_cell_fraction, ...},
each with a `unit` attribute.

Example:
  grantraj import-lammps dump.gz | grantraj unshear | grantraj spectrum -o s.h5
  grantraj export s.h5 spectrum/E_normalised
  grantraj spectrum run.h5 --grid 32,32,48 --assignment tsc --every 10 -o s.h5)";
  }
  void configure(CLI::App& app) override {
    io_.add(app, "d/2");
    add_accuracy_option(app, for_, "/analysis/spectrum");
    app.add_flag("!--no-deconvolve", opt_.field.deconvolve, "do not divide by the kernel's window");
    app.add_flag("!--keep-shot-noise", opt_.field.subtract_shot_noise,
                 "keep the white self term of the grains");
    app.add_option("--blocks", opt_.blocks, "contiguous blocks of frames for the error bars (>= 2)")
        ->check(CLI::Range(size_t{2}, size_t{1} << 24))
        ->capture_default_str();
    app.add_option("--shells", shells_, "a shell's E from the sum over its modes, or their mean times the continuum count")
        ->check(CLI::IsMember({"sum", "mode-mean"}))
        ->capture_default_str();
  }
  void run() override {
    accuracies_ = io::parse_accuracies(for_);
    opt_.shells = shells_ == "mode-mean" ? ShellNorm::mode_mean : ShellNorm::sum;
    fi::FieldRun run(io_, 0.5, opt_.blocks);
    const double d = run.d;
    opt_.field.assignment = run.assignment;
    opt_.k_trusted = std::numbers::pi / d;
    SpectrumEstimator est(opt_, run.use.size());
    run.add_frames(est, common_.threads, "spectrum");
    const SpectrumResult r = est.result();
    if (!r.E.empty() && !(r.E[0] > 0))
      warn("E(k = 2 pi/L) = " + std::to_string(r.E[0]) +
           " is not positive (shot noise removed): E_normalised means nothing; use more frames or "
           "--keep-shot-noise");
    write(run, r);
  }

 private:
  //! E(k) of each trusted shell: its predicted run length for --for.
  io::RunLengthTable run_lengths(const fi::FieldRun& run, const SpectrumResult& r) const {
    io::RunLengthTable t;
    io::set_span(t, run.in.reader(), run.use.front(), run.use.back(), run.in.time_unit());
    t.blocks = r.blocks;
    t.accuracy = accuracies_;
    for (size_t s = 0; s < r.k.size() && r.trusted[s]; ++s) {
      const auto b = r.E_blocks.begin() + static_cast<std::ptrdiff_t>(s * r.blocks);
      io::add_result(t, "E(k" + std::to_string(s + 1) + ")", r.E[s], r.E_error[s],
                     std::vector<double>(b, b + static_cast<std::ptrdiff_t>(r.blocks)));
    }
    return t;
  }
  void write(const fi::FieldRun& run, const SpectrumResult& r) const {
    const auto& grid = run.grid;
    auto out = derive_output(run.in.document(), {"analysis/spectrum"});
    const std::string L = run.in.length_unit();
    const std::string v2 = "(" + run.in.velocity_unit() + ")^2";
    const std::string mass_unit = run.in.units().mass;
    const std::string e_unit = mass_unit + "*" + v2 + "*" + L;  // energy per unit k
    const std::string energy = mass_unit + "*" + v2;
    const std::string inv_l = "1/" + L;
    const hsize_t K = r.k.size();
    h5::Handle g = h5::create_group(out.file(), "/analysis/spectrum");
    h5::write_attr(g, "field",
                   "u = (1/rho) sum_i m_i dv_i W(x - x_i), rho = M/V (momentum over the mean density)");
    h5::write_attr(g, "source", fi::field_source(run.in));
    h5::write_attr(g, "assignment", std::string(to_string(opt_.field.assignment)));
    h5::write_attr(g, "deconvolved", static_cast<int64_t>(opt_.field.deconvolve));
    h5::write_attr(g, "shot_noise_subtracted", static_cast<int64_t>(opt_.field.subtract_shot_noise));
    if (opt_.shells == ShellNorm::mode_mean) h5::write_attr(g, "shells", std::string("mode-mean"));
    h5::write_attr(g, "frames", io_.frames.sel.range);
    h5::write_attr(g, "every", static_cast<int64_t>(io_.frames.sel.every));
    h5::write_dataset(g, "k", r.k, {K}, inv_l);
    h5::write_dataset(g, "k_mean", r.k_mean, {K}, inv_l);
    h5::write_dataset(g, "n_modes", r.n_modes, {K}, "1");
    h5::write_dataset(g, "E", r.E, {K}, e_unit);
    h5::write_dataset(g, "E_error", r.E_error, {K}, e_unit);
    h5::write_dataset(g, "E_component", r.E_component, {3, K}, e_unit);
    h5::write_dataset(g, "E_component_error", r.E_component_error, {3, K}, e_unit);
    h5::write_dataset(g, "E_normalised", r.E_normalised, {K}, "1");
    h5::write_dataset(g, "E_normalised_error", r.E_normalised_error, {K}, "1");
    h5::write_dataset(g, "E_raw", r.E_raw, {K}, e_unit);
    h5::write_dataset(g, "shot_noise", r.shot_noise, {K}, e_unit);
    h5::write_dataset(g, "trusted", r.trusted, {K}, "1");
    h5::write_scalar<double>(g, "k_trusted", r.k_trusted, inv_l);
    h5::write_scalar<double>(g, "delta_k", r.dk, inv_l);
    h5::write_dataset(g, "grid",
                      std::vector<int64_t>{static_cast<int64_t>(grid[0]), static_cast<int64_t>(grid[1]),
                                           static_cast<int64_t>(grid[2])},
                      {3}, "1");
    h5::write_scalar<double>(g, "energy_spectrum", r.energy_spectrum, energy);
    h5::write_scalar<double>(g, "energy_raw", r.energy_raw, energy);
    h5::write_scalar<double>(g, "energy_field", r.energy_field, energy);
    h5::write_scalar<double>(g, "energy_mean", r.energy_mean, energy);
    h5::write_scalar<double>(g, "energy_particles", r.energy_particles, energy);
    h5::write_scalar<double>(g, "empty_cell_fraction", r.empty_cell_fraction, "1");
    h5::write_scalar<double>(g, "mean_diameter", run.d, L);
    h5::write_scalar<int64_t>(g, "n_frames", static_cast<int64_t>(run.use.size()), "1");
    h5::write_scalar<int64_t>(g, "blocks", static_cast<int64_t>(r.blocks), "1");
    if (r.blocks > 1 && !run.use.empty()) io::write_run_length(g, run_lengths(run, r));
    finish_output(out, run.in.document().identity());
  }

  fi::GridOptions io_;
  SpectrumOptions opt_;
  std::string shells_ = "sum";
  std::vector<std::string> for_;
  std::vector<double> accuracies_;
};

}  // namespace

std::unique_ptr<Tool> make_spectrum() { return std::make_unique<SpectrumTool>(); }

}  // namespace grantraj::cli
