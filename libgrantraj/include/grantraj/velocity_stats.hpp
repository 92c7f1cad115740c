// Statistics of the fluctuation velocity dv [N][3], streamed frame by frame (one
// vocabulary for every streaming compute: add(frame) ... result()). Two passes over the frames, because the PDFs
// and the tail fit are in units of each component's sigma, known only after the first:
//   VelocityMoments       pass 1: count, mean, variance, excess kurtosis, T, block errors
//   VelocityDistribution  pass 2: linear and log-spaced PDFs of (dv_i - mean_i)/sigma_i,
//                         exponential-tail slope
// Each component i = x, y, z pools all particles of all frames (n samples):
//   m_k      = (1/n) sum (dv_i - mean_i)^k                       central moments
//   variance = n m_2 / (n - 1)                                    (unbiased; numpy ddof=1)
//   G2       = [(n^2 - 1) m_4/m_2^2 - 3 (n - 1)^2] / ((n - 2)(n - 3))
//            = (n - 1)/((n - 2)(n - 3)) * ((n + 1) g2 + 6),  g2 = m_4/m_2^2 - 3
//            the bias-corrected excess kurtosis, scipy.stats.kurtosis(bias=False);
//            NaN (with a warning) for n < 4 or zero variance
//   T        = (variance_x + variance_y + variance_z) / 3       granular temperature
// Errors (variance, G2, T) by block averaging over frames: the frames are split into
// B contiguous blocks, the quantity is computed in each, and
//   error = s_B / sqrt(B),  s_B = sample standard deviation (ddof 1) of the B values.
// Frames, not particles: particles of one frame share the same collective motion
// (shear bands, clusters), so their samples are correlated and a per-particle error
// would be far too small; frames far enough apart are nearly independent, and
// contiguous blocks absorb the remaining correlation in time.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grantraj {

namespace parallel {
class Comm;
}

struct VelocityMomentsResult {
  uint64_t n_samples = 0;  //!< per component: particles summed over frames
  size_t frames = 0;       //!< frames accumulated
  size_t blocks = 0;       //!< blocks the errors were computed from
  std::array<double, 3> mean{};                   //!< velocity unit
  std::array<double, 3> variance{};               //!< velocity unit squared
  std::array<double, 3> variance_error{};         //!< block error, velocity unit squared
  std::array<double, 3> excess_kurtosis{};        //!< G2, dimensionless
  std::array<double, 3> excess_kurtosis_error{};  //!< block error of G2
  double temperature = 0;                         //!< T, velocity unit squared
  double temperature_error = 0;                   //!< block error of T
  //! Each block's values, the errors' source (empty without errors).
  std::array<std::vector<double>, 3> variance_blocks, excess_kurtosis_blocks;
  std::vector<double> temperature_blocks;
  std::array<double, 3> sigma() const;            //!< sqrt(variance)
};

//! Pass 1. Memory: a few numbers per frame (the block errors are formed in result()).
class VelocityMoments {
 public:
  //! `blocks` >= 2 (5 or more for a usable error); throws std::invalid_argument otherwise.
  explicit VelocityMoments(size_t blocks = 10);
  //! One frame of dv, row-major [n][3]; n may be 0 or 1.
  void add(const double* dv, size_t n);
  void add(const std::vector<double>& dv) { add(dv.data(), dv.size() / 3); }
  size_t frames() const { return frames_.size(); }
  //! Undefined values are NaN, each reported once through grantraj::warn.
  VelocityMomentsResult result() const;
  //! Under MPI, each rank adding a contiguous share of the frames in order: rank 0's
  //! reference (set by its first frame) on every rank, called once rank 0 has added it
  //! and before the others add any (src/parallel/velocity_stats.cpp).
  void share_reference(const parallel::Comm& comm);
  //! Then every rank's frames, in rank order, on every rank: result() is one process's.
  void gather(const parallel::Comm& comm);

  //! Moments of one frame (or of a pool of frames), about a fixed reference value.
  struct Sums {
    double count = 0;
    std::array<std::array<double, 4>, 3> raw{};  //!< (1/count) sum (dv_i - ref_i)^(k+1), k = 0..3
    std::array<double, 3> min{}, max{};          //!< exact zero-variance test: max == min
  };

 private:
  size_t blocks_;
  bool have_reference_ = false;
  std::array<double, 3> reference_{};  //!< mean of the first frame: keeps raw moments well conditioned
  std::vector<Sums> frames_;
};

struct DistributionOptions {
  size_t bins = 101;          //!< linear bins over [-range, range]; odd puts a bin centre at 0
  double range = 8;           //!< half-width of the PDFs, in units of sigma
  double tail_threshold = 2;  //!< u: the tail fit uses |dv|/sigma > u
};

//! One PDF per component over shared bins of the standardised variable (dv_i - mean_i)/sigma_i.
struct Histogram {
  std::vector<double> edges;     //!< [K+1], ascending, in units of sigma
  std::vector<double> center;    //!< [K]: midpoint (linear) or geometric mean of |edges| (log; 0 for the middle bin)
  std::vector<uint64_t> count;   //!< [K][3]
  std::vector<double> density;   //!< [K][3], count / (n_in width): sum_k density width = 1
  std::array<uint64_t, 3> outside{};  //!< samples beyond +-range, not part of the normalisation
  size_t size() const { return center.size(); }
  double width(size_t k) const { return edges[k + 1] - edges[k]; }
};

struct VelocityDistributionResult {
  Histogram linear;  //!< `bins` equal bins over [-range, range]
  //! Symmetric log-spaced bins so the tails are resolved: a middle bin [-a, a) with
  //! a = range/100, then bins/2 bins per side with edges a r^j up to range.
  Histogram log;
  //! Threshold MLE of an exponential tail p(|x|) ~ exp(-beta |x|), x = dv/sigma:
  //! beta = 1 / mean(|x| - u) over the n_tail samples with |x| > u; error beta/sqrt(n_tail).
  std::array<double, 3> tail_slope{};        //!< 1/sigma
  std::array<double, 3> tail_slope_error{};  //!< 1/sigma
  std::array<uint64_t, 3> n_tail{};
};

//! Pass 2. Memory: the histograms.
class VelocityDistribution {
 public:
  //! Components with sigma not finite or <= 0 get NaN densities and slopes (with a warning).
  //! Throws std::invalid_argument for bins < 2, range <= 0 or tail_threshold < 0.
  VelocityDistribution(const std::array<double, 3>& mean, const std::array<double, 3>& sigma,
                       const DistributionOptions& options = {});
  explicit VelocityDistribution(const VelocityMomentsResult& moments, const DistributionOptions& options = {})
      : VelocityDistribution(moments.mean, moments.sigma(), options) {}
  void add(const double* dv, size_t n);
  void add(const std::vector<double>& dv) { add(dv.data(), dv.size() / 3); }
  VelocityDistributionResult result() const;
  //! Under MPI (contiguous shares of the frames): every rank's counts and tail sums, the
  //! latter folded in frame order, on every rank.
  void gather(const parallel::Comm& comm);

 private:
  std::array<double, 3> mean_, sigma_;
  std::array<bool, 3> valid_;
  double threshold_;
  double log_ratio_;  //!< log of the ratio of consecutive log-bin edges
  size_t per_side_;   //!< log bins on each side of the middle bin
  Histogram linear_, log_;
  std::array<double, 3> tail_sum_{};
  std::vector<std::array<double, 3>> frame_tail_;  //!< each frame's tail sums, for gather
  std::array<uint64_t, 3> n_tail_{};
};

//! variance_i / (rate d)^2, the paper's <dv_i^2>/(shear rate * mean diameter)^2;
//! NaN (with a warning) where rate * d is zero or not finite.
std::array<double, 3> variance_over_shear_scale(const std::array<double, 3>& variance, double rate, double diameter);

}  // namespace grantraj
