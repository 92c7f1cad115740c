// Mean squared displacement tensor over all time origins (docs/physics.md d):
//   M_ab(m) = 1/(T-m) sum_{k=0}^{T-m-1} (a_{k+m} - a_k)(b_{k+m} - b_k)
//           = [Q_ab(m) - (C_ab + C_ba)(m)] / (T-m),
//   Q_ab(0) = 2 sum_k a_k b_k,  Q_ab(m) = Q_ab(m-1) - a_{m-1}b_{m-1} - a_{T-m}b_{T-m},
//   (C_ab + C_ba)(m) = IFFT(2 Re[conj(FFT a) FFT b])[m], zero-padded to M >= 2T-1.
// Double precision throughout; each series has its mean removed first, because the
// cancellation between Q and C loses eps*max|x|^2.
#pragma once
#include <fftw3.h>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace grantraj::parallel {
class Comm;
}

namespace grantraj::msd {

//! The six independent components, in this order.
inline constexpr std::array<std::array<int, 2>, 6> kPairs = {{{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};

//! Smallest M >= n of the form 2^a 3^b: FFTW's fastest sizes (at T = 2001 and its
//! 250-frame blocks, 4096 and 512 points ran 4-37 % faster than 4032 and 500:
//! bench/fft_sizes.cpp).
size_t fft_size(size_t n);

//! FFT evaluation for series of length T; one instance per thread (owns plans and buffers).
//! The inverse transform is linear, so the cross spectra and the Q sums of many
//! particles are summed first and transformed once (3 forward FFTs per particle,
//! 6 inverse ones per result()).
class TensorFFT {
 public:
  explicit TensorFFT(size_t frames);
  ~TensorFFT();
  TensorFFT(const TensorFFT&) = delete;
  TensorFFT& operator=(const TensorFFT&) = delete;
  //! Adds one particle's series, given as three contiguous components x[T], y[T], z[T].
  void add(const double* x, const double* y, const double* z);
  //! Adds one particle's series [T][3] (interleaved) to the pending sums.
  void add(const double* series);
  //! Adds sum over the added particles of M_ab(m) into acc[m * 6 + c], then clears them.
  void result(double* acc);
  size_t frames() const { return t_; }

 private:
  size_t t_, m_, half_;
  double* in_[3];  //!< the centred components, zero-padded to M (r2c leaves its input intact)
  fftw_complex* spec_[3];
  fftw_complex* cross_;
  double* out_;
  fftw_plan forward_, backward_;
  std::vector<double> spec_sum_;  //!< [M/2+1][6] summed 2 Re(conj(A) B)
  std::vector<double> r_sum_;     //!< [T][6] summed x_k y_k (Q_ab(m) is formed from it in result)
  std::vector<double> soa_;       //!< an interleaved series split into components
  size_t pending_ = 0;
};

//! The same sums by the O(T^2) definition (the --direct method, for checking).
void add_direct(const double* series, size_t frames, double* acc);

struct Options {
  size_t blocks = 8;                    //!< independent time blocks for the error bars
  bool direct = false;                  //!< O(T^2) definition instead of FFT
  //! Budget for the particle blocks in memory: two, one read while the other is analysed.
  size_t memory_bytes = size_t{512} << 20;
  //! Blocks hold a multiple of this many particles when the budget allows (the input's
  //! chunk width: whole chunks read fastest).
  size_t particle_grain = 1;
  int threads = 0;                      //!< 0 = OpenMP default
  //! Shares the particle blocks over these MPI ranks (block i to rank i mod K); every
  //! rank gets the result, equal to the bit to one process's with the same threads and
  //! memory_bytes. nullptr: this process alone.
  const parallel::Comm* comm = nullptr;
};

struct Result {
  size_t frames = 0, particles = 0;
  std::vector<double> full;                 //!< [T][6] particle average over the whole run
  size_t block_frames = 0;                  //!< frames per block (T / blocks)
  std::vector<std::vector<double>> blocks;  //!< per block [Tb][6]
};

//! Particles per block of compute_groups: two blocks fit opt.memory_bytes, in multiples
//! of opt.particle_grain where one fits (at least 1, at most `particles`).
size_t block_particles(const Options& opt, size_t frames, size_t particles);

//! Reads particles in blocks through `read_block(p0, p1, out[T][p1-p0][3])` and averages
//! the MSD tensor over particles, for the whole run and for each time block. The next
//! block is read on another thread while one is analysed; `read_block` is only ever
//! called from one thread at a time.
//! With `group` (one index in [0, G) per particle, or -1 to leave it out) the averages
//! are taken per group instead, one Result per group, in the same pass over the data.
std::vector<Result> compute_groups(size_t frames, size_t particles,
                                   const std::function<void(size_t, size_t, double*)>& read_block,
                                   const Options& opt, const std::vector<int>& group, size_t groups,
                                   const std::function<void(double)>& progress = {});
//! All particles in one group.
Result compute(size_t frames, size_t particles, const std::function<void(size_t, size_t, double*)>& read_block,
               const Options& opt, const std::function<void(double)>& progress = {});

}  // namespace grantraj::msd
