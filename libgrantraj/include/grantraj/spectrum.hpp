// The velocity-fluctuation field of the grains on a grid in the sheared (triclinic)
// cell, its Fourier modes, and the shell-averaged energy spectrum E(k) (docs/physics.md f).
//
// Field (the definition every number here follows):
//   u(x) = (1/rho) sum_i m_i dv_i W(x - x_i),   rho = M/V the MEAN mass density,
// i.e. the momentum density over the mean density, a velocity. It is linear in the
// particles, so Parseval holds and the shot noise of point particles is a clean white
// term; for equal masses with one grain on each grid node u is dv itself. The ratio
// momentum/local mass is not used: cells of d/2 are mostly empty (the mass grid is
// deposited beside, only to report that), and the ratio has neither property.
// Grid: N1 x N2 x N3 nodes at fractional s = g/N, s = H^-1 (x - o), H's columns the
// edge vectors a, b, c (Box::edges' rows). W is the NGP, CIC or TSC kernel in
// fractional grid units (order p = 1, 2, 3), so window corrections are per fractional
// index, never per physical k.
// Modes: u_hat(m) = (1/N) sum_g u_g exp(-2 pi i m.g/N), N = N1 N2 N3, so
// (1/N) sum_g |u_g|^2 = sum_m |u_hat(m)|^2; k(m) = 2 pi H^-T m = 2 pi E^-1 m (the
// reciprocal basis): a flip c -> c - a relabels m3 -> m3 - m1 and leaves every |k|.
// Power per mode and component a = x, y, z:
//   raw_a(m)  = |u_hat_a(m)|^2
//   S_a       = sum_i m_i^2 dv_ia^2 / M^2      self term of the point grains (white)
//   C(m)      = prod_axes c(w),  w = 2 pi m/N_axis, s = sin^2(w/2): NGP c = 1,
//               CIC 1 - 2/3 s, TSC 1 - s + 2/15 s^2 (Jing 2005 eq. 20): S_a C(m) is
//               the self term as the kernel and aliasing leave it on the grid, averaged
//               over positions uniform within a cell
//   W2(m)     = prod_axes sinc(w/2)^(2p)       window of the smooth (correlated) part
//   P_a(m)    = (raw_a - S_a C) / W2 [+ S_a]   deconvolved; [+ S_a] when the shot noise
//                                              is kept: the point-grain spectrum, flat
//                                              (= S_a) for uncorrelated grains
//             = raw_a [- S_a C]                without deconvolution
//   The aliases of the correlated part are not corrected: small well below the grid's
//   Nyquist index, and the trusted k <= pi/d is half of it with the default d/2 cells.
// Energy per grain of a mode: (1/2) mbar P(m), mbar = M / N_particles. Shells
// n = floor(|k|/dk + 1/2 + 1e-9) (n >= 1 for m != 0, the k = 0 mean is left out; the
// exact ties of sheared cells at rational strains go up):
//   E_a(k_n) = sum_{m in shell n} (1/2) mbar P_a(m) / dk,   E = E_x + E_y + E_z,
// so sum_n E_raw(k_n) dk + (1/2) mbar |u_hat(0)|^2 = (1/2) mbar <|u|^2>_grid, which is
// (1/2) <m dv^2> for equal masses on the grid nodes (Parseval).
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

namespace parallel {
class Comm;
}

//! The deposition kernel; the value is its order p (window sinc^p per axis).
enum class Assignment { ngp = 1, cic = 2, tsc = 3 };
const char* to_string(Assignment a);
//! "ngp", "cic" or "tsc"; throws std::invalid_argument otherwise.
Assignment parse_assignment(const std::string& name);

//! What is done to the raw mode power before it is summed (see the header comment).
struct FieldOptions {
  Assignment assignment = Assignment::cic;
  bool deconvolve = true;           //!< divide the correlated part by W2(m)
  bool subtract_shot_noise = true;  //!< remove the self term S_a (white)
};

//! Grid nodes for cells of about `cell` (length) along each cell axis: round(L_i / cell),
//! at least 1, L_i the edge length (Lx, Ly, Lz of a restricted cell).
std::array<size_t, 3> grid_for_cell(const Box& box, double cell);

//! Bytes a VelocityField of this grid allocates (grids, transforms, FFTW's plan), as a
//! double so absurd grids do not overflow; compare it with the memory available.
double velocity_field_bytes(const std::array<size_t, 3>& grid);

//! One frame's modes summed into |k| shells (not yet divided by dk).
struct ShellSums {
  double dk = 0;
  std::vector<double> n_modes;  //!< [K] modes in shell n+1 (m and -m both counted)
  std::vector<double> k_sum;    //!< [K] sum of |k| over those modes
  std::vector<double> energy;   //!< [K][3] sum (1/2) mbar P_a (corrected by the options)
  std::vector<double> raw;      //!< [K][3] sum (1/2) mbar raw_a (no correction)
  std::vector<double> shot;     //!< [K] sum (1/2) mbar (S C or, deconvolved, S) over a
  size_t shells() const { return n_modes.size(); }
};

//! Deposits a frame's grains on the grid and transforms it; buffers and FFTW plans are
//! made once and reused for every frame (compute() may be called any number of times).
//! One thread at a time per object (shells() and correlation_lines() share a buffer).
class VelocityField {
 public:
  //! `threads`: FFTW and deposition threads (0 = OpenMP's default).
  VelocityField(const std::array<size_t, 3>& grid, Assignment assignment, int threads = 0);
  ~VelocityField();
  VelocityField(const VelocityField&) = delete;
  VelocityField& operator=(const VelocityField&) = delete;

  //! n grains: positions x [N][3] (anywhere: wrapped into the cell here), fluctuation
  //! velocities dv [N][3], masses [N] (> 0). DataError for no grains, a degenerate cell,
  //! a mass not positive, a position or velocity not finite.
  void compute(const Box& box, const double* x, const double* dv, const double* mass, size_t n);

  const std::array<size_t, 3>& grid() const { return grid_; }
  Assignment assignment() const { return assignment_; }
  const Box& box() const { return box_; }
  //! Reciprocal vectors: k(m) = m1 b[0] + m2 b[1] + m3 b[2], b = 2 pi E^-1's columns.
  const std::array<Eigen::Vector3d, 3>& reciprocal() const { return recip_; }

  // Scalars of the last frame.
  double mean_mass() const { return mean_mass_; }                    //!< mbar (mass)
  const std::array<double, 3>& shot_noise() const { return shot_; }  //!< S_a (velocity^2)
  double particle_energy() const { return particle_energy_; }        //!< (1/2) sum m dv^2 / N_p
  double field_energy() const { return field_energy_; }              //!< (1/2) mbar <|u|^2>_grid
  //! (1/2) mbar |u_hat(0)|^2: the energy of the grid mean, left out of the shells.
  double mean_energy() const { return mean_energy_; }
  double empty_cell_fraction() const { return empty_fraction_; }  //!< cells without mass

  //! The modes m != 0 summed into shells of width dk.
  ShellSums shells(const FieldOptions& opt, double dk) const;

  //! Two-point correlations along the physical axes by Wiener-Khinchin, i.e. the
  //! inverse transform of P evaluated at r = j dr e_dir (not only at grid nodes):
  //!   out[(dir*3 + a)*nr + j] = sum_{m != 0} P_a(m) cos(j dr k(m).e_dir)
  //!     = < u'_a(x) u'_a(x + j dr e_dir) >  (velocity^2, the grid mean left out)
  //! and the isotropic sums iso[0] = sum P/|k|, iso[1] = sum P (P = P_x + P_y + P_z).
  //! With `white`, raw_a is replaced by its mean for uncorrelated grains uniform in the
  //! cell, C(m) with S_a = 1: the floor that the grid and kernel alone produce.
  void correlation_lines(const FieldOptions& opt, double dr, size_t nr, std::vector<double>& out,
                         std::array<double, 2>& iso, bool white = false) const;

 private:
  struct Plan;
  std::array<size_t, 3> grid_;
  Assignment assignment_;
  int threads_;
  std::unique_ptr<Plan> plan_;
  Box box_;
  std::array<Eigen::Vector3d, 3> recip_{};
  std::array<std::vector<int64_t>, 3> m_;           //!< signed index of each stored row per axis
  std::array<std::vector<double>, 3> inv_window2_;  //!< 1/sinc(w/2)^(2p) per axis
  std::array<std::vector<double>, 3> alias_;        //!< c(w) per axis
  double mean_mass_ = 0, particle_energy_ = 0, field_energy_ = 0, mean_energy_ = 0, empty_fraction_ = 0;
  std::array<double, 3> shot_{};
  // Buffers of the deposition, kept between frames (no allocation per frame).
  struct Grain {  // defined here: a vector of an incomplete type is not portable (clang)
    int32_t first[3];  //!< first kernel node per axis
    double frac[3];    //!< offset from it (grid units)
    double m, p[3];    //!< mass and momentum m dv
  };
  std::vector<Grain> sorted_;             //!< grains packed in grid-row order
  std::vector<size_t> row_;               //!< per grain: its row, then its place in sorted_
  std::vector<size_t> row_start_, next_;  //!< counting sort over the N1 N2 rows
  mutable std::vector<double> sums_;      //!< per-chunk mode sums (shells, correlations)
};

//! How a shell's modes make E(k): their sum (the modes a frame's cell happens to put in
//! the shell), or their mean times the continuum count 4 pi k^2 dk V/(2 pi)^3, which does
//! not change with the tilt (shell 1 of a cube holds 18 modes untilted, 12 at some tilts).
enum class ShellNorm { sum, mode_mean };

struct SpectrumOptions {
  FieldOptions field;
  ShellNorm shells = ShellNorm::sum;
  double dk = 0;       //!< shell width (1/length); 0: 2 pi / max(Lx, Ly, Lz) of the first frame
  size_t blocks = 10;  //!< contiguous blocks of frames for the error bars
  double k_trusted = std::numeric_limits<double>::infinity();  //!< trusted up to (pi/d): trusted_shells
};

//! The shells n = 1 .. trusted_shells(dk, k_trusted) are trusted: those whose centre
//! n dk is at most k_trusted, to a relative 1e-9. At an even L/d the shell n = L/(2d)
//! has its centre at pi/d exactly, and pi/d_mean differs from it only in the last bits
//! of the mean diameter; the tolerance makes that shell count whatever those bits are.
//! SIZE_MAX for an infinite k_trusted, 0 for k_trusted < dk; invalid_argument for dk <= 0.
size_t trusted_shells(double dk, double k_trusted);

struct SpectrumResult {
  double dk = 0, k_trusted = 0;
  size_t frames = 0, blocks = 0;
  std::vector<double> k;                                 //!< [K] shell centres n dk, n = 1..K
  std::vector<double> k_mean;                            //!< [K] mean |k| of the shell's modes
  std::vector<double> n_modes;                           //!< [K] modes per shell, mean over frames
  std::vector<double> E, E_error;                        //!< [K] energy per grain per unit k
  std::vector<double> E_blocks;                          //!< [K][B] E of each block (E_error's source)
  std::vector<double> E_component, E_component_error;    //!< [3][K]
  std::vector<double> E_normalised, E_normalised_error;  //!< [K] E / E(k = dk)
  std::vector<double> E_raw;                             //!< [K] without any correction (Parseval)
  std::vector<double> shot_noise;  //!< [K] the white level removed (or kept), same units as E
  std::vector<int32_t> trusted;    //!< [K] 1 for the shells n <= trusted_shells(dk, k_trusted)
  double energy_spectrum = 0;      //!< sum E dk
  double energy_raw = 0;           //!< sum E_raw dk
  double energy_field = 0;         //!< (1/2) mbar <|u|^2>_grid (mean over frames)
  double energy_mean = 0;          //!< (1/2) mbar |u_hat(0)|^2 (mean over frames)
  double energy_particles = 0;     //!< (1/2) <m dv^2> (mean over frames)
  double empty_cell_fraction = 0;  //!< mean over frames
};

//! Averages the shell spectra of `frames` frames (given in order, one add() each) and
//! their block errors: frame f goes to block f * B / frames, B = min(blocks, frames);
//! error = sample standard deviation of the B block means / sqrt(B) (NaN for B < 2).
class SpectrumEstimator {
 public:
  SpectrumEstimator(const SpectrumOptions& opt, size_t frames);
  void add(const VelocityField& field);
  SpectrumResult result() const;
  size_t blocks() const { return blocks_; }
  //! Under MPI, each rank adding a contiguous share of the frames: call before add()
  //! with the box of the selection's first frame (its shells bin every rank's modes);
  //! add() then keeps each frame's sums, and gather() sums every rank's in frame order,
  //! on every rank, as one process sums them (src/parallel/field_estimators.cpp).
  void share(const parallel::Comm& comm, const Box& first);
  void gather();
  //! The default shell width 2 pi / max(Lx, Ly, Lz) of a frame's cell.
  static double default_dk(const Box& box);

 private:
  //! One frame's contribution: its shells and the four per-frame energies/fractions.
  void accumulate(const ShellSums& s, const std::array<double, 4>& scalars);
  const parallel::Comm* comm_ = nullptr;
  std::vector<double> records_;  //!< under share(): this rank's frames, flattened
  SpectrumOptions opt_;
  size_t frames_, blocks_, added_ = 0;
  double dk_ = 0;
  // Per block: sums over its frames.
  std::vector<std::vector<double>> energy_, raw_, shot_, n_modes_, k_sum_;
  std::vector<size_t> block_frames_;
  double energy_field_ = 0, energy_mean_ = 0, energy_particles_ = 0, empty_ = 0;
};

//! Mean and standard error of per-block values x[b] (NaN error for fewer than 2 blocks);
//! the error bars of spectrum and integral-length.
std::pair<double, double> block_stats(const std::vector<double>& x);

}  // namespace grantraj
