// Velocity correlations from pairs of grains, without a grid or a kernel (the gridded
// field of integral_length.hpp depends on its cell: the pairs do not).
// Per frame, for every ordered pair of distinct grains (i, j), r = r_ij the minimum
// image of x_j - x_i in the periodic triclinic cell, r^ = r/|r|, |r| binned by dr on
// [0, r_max):
//   count(b)  pairs in bin b
//   S(b)      sum dv_i . dv_j                          total
//   S_L(b)    sum (dv_i . r^)(dv_j . r^)                longitudinal
//   S_T(b)    (S - S_L)/2                               transverse, per transverse direction
// and per frame sum |dv_i|^2 over the grains: <|dv|^2> = sum |dv|^2 / sum N, the
// isotropic one-component variance being <|dv|^2>/3. Coefficients, each a ratio of the
// sums over ALL frames (so that a frame's sparse bins do not weigh more than its full ones):
//   f(r)   = (S/count) / <|dv|^2>
//   f_L(r) = (S_L/count) / (<|dv|^2>/3)
//   f_T(r) = (S_T/count) / (<|dv|^2>/3)
// r is the bin centre; f is NaN in a bin without pairs. Grains are not weighted by mass,
// and dv is taken as given: a mean left in it adds <dv>^2/<|dv|^2> to f at every r.
// Integral length L = int_0^{r0} f~ dr, f~ the piecewise-linear curve through (0, 1)
// (the self-correlation, exact) and (r_b, f_b) for every bin holding pairs: empty bins
// (below contact: no two grains are closer than about a diameter) are skipped, so the
// excluded-volume gap is bridged by a straight line from 1 to the first populated bin;
// bins with under 1 % of the fullest bin's pairs (overlapping pairs below contact) are
// bridged the same way, so that a handful of pairs cannot set the crossing.
// That bridge is a choice, not a measurement. Trapezoid rule up to the first zero
// crossing r0 (linear between samples), else to the last populated bin centre (crossing
// NaN). Errors: f and L of contiguous blocks of frames, std / sqrt(B) (block_stats).
#pragma once
#include <cstddef>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

struct PairCorrelationOptions {
  double dr = 0;       //!< bin width (length), > 0
  double r_max = 0;    //!< separations below it (length), > 0; floor(r_max/dr) whole bins are kept
  size_t blocks = 10;  //!< contiguous blocks of frames for the error bars
};

struct PairCorrelationResult {
  double dr = 0, r_max = 0;  //!< bin width and the end of the last bin (bins * dr)
  size_t frames = 0, blocks = 0;
  std::vector<double> r;           //!< [R] bin centres (b + 1/2) dr
  std::vector<double> pairs;       //!< [R] ordered pairs per frame in the bin (mean over frames)
  std::vector<double> f, f_error;  //!< [R] total coefficient
  std::vector<double> f_longitudinal, f_longitudinal_error;  //!< [R]
  std::vector<double> f_transverse, f_transverse_error;      //!< [R]
  double length = 0, length_error = 0;
  double length_longitudinal = 0, length_longitudinal_error = 0;
  double length_transverse = 0, length_transverse_error = 0;
  double crossing = 0, crossing_longitudinal = 0, crossing_transverse = 0;  //!< NaN: no zero before r_max
  double variance = 0;  //!< <|dv|^2> over all grains of all frames (velocity^2)
};

//! int_0^{r0} of the curve through (0, 1) and the finite (r[b], f[b]) (r ascending,
//! positive); non-finite f[b] are skipped. `crossing` gets r0, or NaN without a zero.
double integral_from_contact(const std::vector<double>& r, const std::vector<double>& f,
                             double* crossing = nullptr);

//! Sums the pairs of `frames` frames (one add() each, in order): frame k goes to block
//! k * B / frames, B = min(blocks, frames). Frames of 2048 grains or more are split into
//! fixed chunks of rows summed on OpenMP threads and added in chunk order, so the result
//! has the same bits for any thread count.
class PairCorrelationEstimator {
 public:
  //! DataError for dr or r_max not positive and finite, or dr > r_max; invalid_argument
  //! for frames == 0.
  PairCorrelationEstimator(const PairCorrelationOptions& opt, size_t frames);
  //! n grains: positions x [N][3] (wrapped here), fluctuation velocities dv [N][3].
  //! DataError for a non-finite value, two grains at the same place, or a degenerate cell.
  //! r_max may exceed half the cell's smallest width: pairs still count once, by their
  //! shortest image, but bins beyond that half width then see only part of their shell.
  void add(const Box& box, const double* x, const double* dv, size_t n);
  PairCorrelationResult result() const;
  size_t bins() const { return bins_; }
  size_t blocks() const { return blocks_; }

  //! Sums over frames (ordered pairs), of a block or of all of them.
  struct Sums {
    std::vector<double> count, total, longitudinal;  //!< [R] count, S, S_L per bin
    double dv2 = 0, grains = 0;                      //!< sum |dv|^2, sum N
    size_t frames = 0;
  };
  //! The blocks' sums added in block order: what result() divides.
  Sums totals() const;

 private:
  PairCorrelationOptions opt_;
  size_t frames_, blocks_, bins_, added_ = 0;
  std::vector<Sums> block_;
};

}  // namespace grantraj
