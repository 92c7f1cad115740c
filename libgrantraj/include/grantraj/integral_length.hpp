// Two-point velocity correlations and integral length scales of the gridded field
// (spectrum.hpp's VelocityField), frame by frame (docs/physics.md f.6, "Integral scale"):
//   R_aa(r e_i) = sum_{m != 0} P_a(m) cos(r k(m).e_i)   Wiener-Khinchin: the inverse
//                 transform of the mode power, taken at r along the physical axis e_i
//                 (in a tilted cell z is no grid line, so not only at grid nodes)
//   L_ia        = int_0^{r0} R_aa(r e_i) / R_aa(0) dr, r0 = the first zero crossing
//                 (linear between samples; the half box L_i/2 if R stays positive),
//                 trapezoid rule on samples r_j = j dr; i = a longitudinal, else transverse
//   L_iso       = (3 pi/4) sum_m P(m)/|k| / sum_m P(m)   the isotropic estimate
//                 (3 pi/4) int E/k dk / int E dk (Pope; Batchelor eq. 3.2.5), by modes,
//                 so no shell binning enters; P = P_x + P_y + P_z.
// The flow is anisotropic: L_iso is indicative only, the directional L_ia are the result.
// Values: of the frame-averaged R (and of the frame-summed mode sums); errors: the same
// quantities computed per contiguous block of frames, standard deviation / sqrt(B).
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "grantraj/spectrum.hpp"

namespace grantraj {

struct CorrelationOptions {
  //! The coarse-grained field by default: the kernel is the coarse-graining function,
  //! the grains' own (self) term is kept, nothing is deconvolved; so R is the
  //! correlation of an actual smooth field and R(0) its variance (see integral-length --help).
  FieldOptions field{Assignment::cic, false, false};
  size_t blocks = 10;  //!< contiguous blocks of frames for the error bars
};

struct IntegralLengthResult {
  double dr = 0;  //!< sample spacing (length)
  size_t frames = 0, blocks = 0;
  std::vector<double> r;                  //!< [R] j dr
  std::array<double, 3> r_max{};          //!< half box along x, y, z: lines end there
  std::vector<double> correlation;        //!< [R][3][3] R_aa(r e_i) at [j][i][a] (velocity^2), NaN past r_max
  std::vector<double> correlation_error;  //!< [R][3][3]
  std::vector<double> coefficient;        //!< [R][3][3] R / R(0)
  std::array<double, 9> length{};         //!< [3][3] L_ia (length), i = direction, a = component
  std::array<double, 9> length_error{};
  std::array<double, 9> crossing{};  //!< [3][3] first zero crossing r0 (NaN if none before r_max)
  double isotropic = 0, isotropic_error = 0;
  //! [3][3] L_ia that uncorrelated grains would give with this grid, kernel and options
  //! (the resolution floor; NaN when the self term is subtracted, as it then vanishes).
  std::array<double, 9> white_noise_length{};
  double white_noise_isotropic = 0;
};

//! int_0^{r0} R/R(0) dr over samples R[0..n) spaced dr (see above); NaN if R(0) <= 0.
//! `crossing` gets r0, or NaN when R stays positive (the integral then ends at (n-1) dr).
double integral_to_first_zero(const double* R, size_t n, double dr, double* crossing = nullptr);

//! Averages R lines of `frames` frames (one add() each, in order) with block errors.
class CorrelationEstimator {
 public:
  CorrelationEstimator(const CorrelationOptions& opt, size_t frames);
  //! Spacing and line lengths come from the first frame: dr = min_i L_i/N_i, lines to L_i/2.
  void add(const VelocityField& field);
  IntegralLengthResult result() const;
  size_t blocks() const { return blocks_; }
  //! Under MPI (contiguous shares of the frames), as SpectrumEstimator::share: the line
  //! spacing and lengths from the selection's first frame; gather() sums every rank's
  //! frames in frame order and takes rank 0's white-noise floor (its first frame's).
  void share(const parallel::Comm& comm, const Box& first, const std::array<size_t, 3>& grid);
  void gather();

 private:
  void setup(const Box& box, const std::array<size_t, 3>& grid);
  void accumulate(const double* lines, size_t n, const std::array<double, 2>& iso);
  const parallel::Comm* comm_ = nullptr;
  std::vector<double> records_;  //!< under share(): this rank's frames, flattened
  CorrelationOptions opt_;
  size_t frames_, blocks_, added_ = 0, nr_ = 0;
  double dr_ = 0;
  std::array<double, 3> r_max_{};
  std::vector<std::vector<double>> lines_;  //!< per block: summed [3][3][nr]
  std::vector<std::array<double, 2>> iso_;  //!< per block: summed sum P/|k|, sum P
  std::vector<size_t> block_frames_;
  std::vector<double> white_;  //!< floor lines [3][3][nr] (first frame's cell)
  std::array<double, 2> white_iso_{};
};

}  // namespace grantraj
