#include "grantraj/msd.hpp"

#include <omp.h>
#include <sys/mman.h>

#include <cstdlib>

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace grantraj::msd {

namespace {
std::mutex g_plan_mutex;  // FFTW planning is not thread-safe; execution is
}

size_t fft_size(size_t n) {
  for (size_t m = std::max<size_t>(n, 1);; ++m) {
    size_t r = m;
    for (size_t p : {2, 3, 5, 7})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

TensorFFT::TensorFFT(size_t frames) : t_(frames), m_(fft_size(2 * std::max<size_t>(frames, 1) - 1)) {
  std::lock_guard<std::mutex> lk(g_plan_mutex);
  in_ = fftw_alloc_real(m_);
  out_ = fftw_alloc_real(m_);
  for (auto& s : spec_) s = fftw_alloc_complex(m_ / 2 + 1);
  cross_ = fftw_alloc_complex(m_ / 2 + 1);
  const int m = static_cast<int>(m_);
  forward_ = fftw_plan_dft_r2c_1d(m, in_, spec_[0], FFTW_ESTIMATE);
  backward_ = fftw_plan_dft_c2r_1d(m, cross_, out_, FFTW_ESTIMATE);
  centered_.resize(3 * t_);
  spec_sum_.assign(6 * (m_ / 2 + 1), 0.0);
  r_sum_.assign(6 * t_, 0.0);
}

TensorFFT::~TensorFFT() {
  std::lock_guard<std::mutex> lk(g_plan_mutex);
  fftw_destroy_plan(forward_);
  fftw_destroy_plan(backward_);
  fftw_free(in_);
  fftw_free(out_);
  for (auto& s : spec_) fftw_free(s);
  fftw_free(cross_);
}

void TensorFFT::accumulate(const double* series) {
  const size_t t = t_, half = m_ / 2 + 1;
  for (int d = 0; d < 3; ++d) {
    double mean = 0;
    for (size_t k = 0; k < t; ++k) mean += series[3 * k + d];
    mean /= static_cast<double>(t);
    double* c = &centered_[static_cast<size_t>(d) * t];
    for (size_t k = 0; k < t; ++k) c[k] = series[3 * k + d] - mean;
    std::memcpy(in_, c, t * sizeof(double));
    std::fill(in_ + t, in_ + m_, 0.0);
    fftw_execute_dft_r2c(forward_, in_, spec_[d]);
  }
  for (size_t c = 0; c < 6; ++c) {
    const auto [a, b] = kPairs[c];
    const fftw_complex* A = spec_[a];
    const fftw_complex* B = spec_[b];
    double* S = &spec_sum_[c * half];
    for (size_t j = 0; j < half; ++j) S[j] += 2.0 * (A[j][0] * B[j][0] + A[j][1] * B[j][1]);
    // Q(m) is linear in the products x_k y_k: sum them over particles (a vector loop)
    // and run Q's serial recursion once, in finish.
    const double* x = &centered_[static_cast<size_t>(a) * t];
    const double* y = &centered_[static_cast<size_t>(b) * t];
    double* R = &r_sum_[c * t];
    for (size_t k = 0; k < t; ++k) R[k] += x[k] * y[k];
  }
  ++pending_;
}

void TensorFFT::finish(double* acc) {
  if (pending_ == 0) return;
  const size_t t = t_, half = m_ / 2 + 1;
  const double inv_m = 1.0 / static_cast<double>(m_);
  for (size_t c = 0; c < 6; ++c) {
    for (size_t j = 0; j < half; ++j) {
      cross_[j][0] = spec_sum_[c * half + j];
      cross_[j][1] = 0.0;
    }
    fftw_execute_dft_c2r(backward_, cross_, out_);
    // Q(m) = sum over k < t - m of (x_{k+m} y_{k+m} + x_k y_k) = 2 sum_k r_k minus the
    // first m and the last m products.
    const double* r = &r_sum_[c * t];
    double q = 0;
    for (size_t k = 0; k < t; ++k) q += r[k];
    q *= 2;
    for (size_t m = 0; m < t; ++m) {
      if (m > 0) q -= r[m - 1] + r[t - m];
      acc[m * 6 + c] += (q - out_[m] * inv_m) / static_cast<double>(t - m);
    }
  }
  std::fill(spec_sum_.begin(), spec_sum_.end(), 0.0);
  std::fill(r_sum_.begin(), r_sum_.end(), 0.0);
  pending_ = 0;
}

void add_direct(const double* s, size_t t, double* acc) {
  for (size_t m = 0; m < t; ++m)
    for (size_t c = 0; c < 6; ++c) {
      const auto [a, b] = kPairs[c];
      double sum = 0;
      for (size_t k = 0; k + m < t; ++k)
        sum += (s[3 * (k + m) + a] - s[3 * k + a]) * (s[3 * (k + m) + b] - s[3 * k + b]);
      acc[m * 6 + c] += sum / static_cast<double>(t - m);
    }
}

std::vector<Result> compute_groups(size_t frames, size_t particles,
                                   const std::function<void(size_t, size_t, double*)>& read_block,
                                   const Options& opt, const std::vector<int>& group, size_t ngroups,
                                   const std::function<void(double)>& progress) {
  if (opt.blocks < 1) throw std::invalid_argument("msd: blocks must be >= 1");
  if (group.size() != particles) throw std::invalid_argument("msd: one group index per particle");
  const size_t block_frames = opt.blocks > 1 ? frames / opt.blocks : 0;
  const size_t nb = block_frames >= 2 ? opt.blocks : 0;
  std::vector<Result> res(ngroups);
  std::vector<size_t> members(ngroups, 0);
  for (int g : group)
    if (g >= 0) ++members.at(static_cast<size_t>(g));
  for (size_t g = 0; g < ngroups; ++g) {
    res[g].frames = frames;
    res[g].particles = members[g];
    res[g].full.assign(frames * 6, 0.0);
    res[g].block_frames = block_frames;
    res[g].blocks.assign(nb, std::vector<double>(block_frames * 6, 0.0));
  }
  if (frames == 0 || particles == 0) return res;
  const size_t per_particle = frames * 3 * sizeof(double);
  const size_t chunk = std::clamp<size_t>(opt.memory_bytes / std::max<size_t>(per_particle, 1), 1, particles);
  // Not zero-filled, 2 MiB-aligned and advised for huge pages: first-touch page faults
  // of a zeroed vector cost as much as the read itself (bench/README.md section 3).
  const size_t bytes = ((chunk * frames * 3 * sizeof(double)) | ((size_t{2} << 20) - 1)) + 1;
  std::unique_ptr<double, decltype(&std::free)> mem(static_cast<double*>(std::aligned_alloc(size_t{2} << 20, bytes)),
                                                    &std::free);
  if (!mem) throw std::bad_alloc();
  ::madvise(mem.get(), bytes, MADV_HUGEPAGE);
  double* const buf = mem.get();
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  for (size_t p0 = 0; p0 < particles; p0 += chunk) {
    const size_t p1 = std::min(particles, p0 + chunk), np = p1 - p0;
    read_block(p0, p1, buf);
    std::vector<std::vector<std::vector<double>>> partial_full(static_cast<size_t>(threads));
    std::vector<std::vector<std::vector<std::vector<double>>>> partial_blocks(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      std::vector<std::vector<double>> acc(ngroups, std::vector<double>(frames * 6, 0.0));
      std::vector<std::vector<std::vector<double>>> bacc(
          ngroups, std::vector<std::vector<double>>(nb, std::vector<double>(block_frames * 6, 0.0)));
      // Per group: one transform for the whole run and one per time block, whose sums
      // are transformed back once at the end of this particle block.
      std::vector<std::unique_ptr<TensorFFT>> fft(ngroups);
      std::vector<std::vector<std::unique_ptr<TensorFFT>>> bfft(ngroups);
      auto whole = [&](size_t g) -> TensorFFT& {
        if (!fft[g]) fft[g] = std::make_unique<TensorFFT>(frames);
        return *fft[g];
      };
      auto block = [&](size_t g, size_t b) -> TensorFFT& {
        if (bfft[g].empty()) bfft[g].resize(nb);
        if (!bfft[g][b]) bfft[g][b] = std::make_unique<TensorFFT>(block_frames);
        return *bfft[g][b];
      };
      // Particles in tiles: a particle's frames lie np*24 bytes apart in the block, so
      // gathering one particle alone misses the cache on every frame; a tile of kTile
      // shares each frame's lines.
      constexpr size_t kTile = 8;
      std::vector<double> tile(kTile * frames * 3);
#pragma omp for schedule(static)
      for (size_t i0 = 0; i0 < np; i0 += kTile) {
        const size_t nt = std::min(kTile, np - i0);
        for (size_t k = 0; k < frames; ++k) {
          const double* row = &buf[(k * np + i0) * 3];
          for (size_t j = 0; j < nt; ++j)
            for (size_t d = 0; d < 3; ++d) tile[(j * frames + k) * 3 + d] = row[j * 3 + d];
        }
        for (size_t j = 0; j < nt; ++j) {
          const int g = group[p0 + i0 + j];
          if (g < 0) continue;
          const size_t gi = static_cast<size_t>(g);
          const double* series = &tile[j * frames * 3];
          if (opt.direct) add_direct(series, frames, acc[gi].data());
          else whole(gi).accumulate(series);
          for (size_t b = 0; b < nb; ++b) {
            const double* seg = &series[3 * b * block_frames];
            if (opt.direct) add_direct(seg, block_frames, bacc[gi][b].data());
            else block(gi, b).accumulate(seg);
          }
        }
      }
      for (size_t g = 0; g < ngroups; ++g) {
        if (fft[g]) fft[g]->finish(acc[g].data());
        for (size_t b = 0; b < bfft[g].size(); ++b)
          if (bfft[g][b]) bfft[g][b]->finish(bacc[g][b].data());
      }
      const size_t me = static_cast<size_t>(omp_get_thread_num());
      partial_full[me] = std::move(acc);
      partial_blocks[me] = std::move(bacc);
    }
    // Summed in thread order, not in the order threads finish: the same bytes every run.
    for (size_t th = 0; th < partial_full.size(); ++th) {
      for (size_t g = 0; g < ngroups && !partial_full[th].empty(); ++g) {
        for (size_t j = 0; j < partial_full[th][g].size(); ++j) res[g].full[j] += partial_full[th][g][j];
        for (size_t b = 0; b < nb; ++b)
          for (size_t j = 0; j < partial_blocks[th][g][b].size(); ++j) res[g].blocks[b][j] += partial_blocks[th][g][b][j];
      }
      partial_full[th].clear();
      partial_blocks[th].clear();
    }
    if (progress) progress(static_cast<double>(p1) / static_cast<double>(particles));
  }
  for (size_t g = 0; g < ngroups; ++g) {
    if (members[g] == 0) continue;
    const double inv = 1.0 / static_cast<double>(members[g]);
    for (double& v : res[g].full) v *= inv;
    for (auto& b : res[g].blocks)
      for (double& v : b) v *= inv;
  }
  return res;
}

Result compute(size_t frames, size_t particles, const std::function<void(size_t, size_t, double*)>& read_block,
               const Options& opt, const std::function<void(double)>& progress) {
  return compute_groups(frames, particles, read_block, opt, std::vector<int>(particles, 0), 1, progress).at(0);
}

}  // namespace grantraj::msd
