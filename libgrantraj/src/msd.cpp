#include "grantraj/msd.hpp"

#include "grantraj/parallel/comm.hpp"

#include <omp.h>
#include <sys/mman.h>

#include <cstdlib>

#include <algorithm>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <stdexcept>

namespace grantraj::msd {

namespace {
std::mutex g_plan_mutex;  // FFTW planning is not thread-safe; execution is
}

size_t fft_size(size_t n) {
  for (size_t m = std::max<size_t>(n, 1);; ++m) {
    size_t r = m;
    for (size_t p : {2, 3})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

TensorFFT::TensorFFT(size_t frames)
    : t_(frames), m_(fft_size(2 * std::max<size_t>(frames, 1) - 1)), half_(m_ / 2 + 1) {
  std::lock_guard<std::mutex> lk(g_plan_mutex);
  for (auto& in : in_) {
    in = fftw_alloc_real(m_);
    std::fill(in, in + m_, 0.0);
  }
  out_ = fftw_alloc_real(m_);
  for (auto& s : spec_) s = fftw_alloc_complex(half_);
  cross_ = fftw_alloc_complex(half_);
  const int m = static_cast<int>(m_);
  // PRESERVE_INPUT is r2c's default; stated because the zero padding relies on it.
  forward_ = fftw_plan_dft_r2c_1d(m, in_[0], spec_[0], FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
  backward_ = fftw_plan_dft_c2r_1d(m, cross_, out_, FFTW_ESTIMATE);
  spec_sum_.assign(6 * half_, 0.0);
  r_sum_.assign(6 * t_, 0.0);
}

TensorFFT::~TensorFFT() {
  std::lock_guard<std::mutex> lk(g_plan_mutex);
  fftw_destroy_plan(forward_);
  fftw_destroy_plan(backward_);
  for (auto& in : in_) fftw_free(in);
  fftw_free(out_);
  for (auto& s : spec_) fftw_free(s);
  fftw_free(cross_);
}

void TensorFFT::add(const double* series) {
  soa_.resize(3 * t_);
  for (size_t k = 0; k < t_; ++k)
    for (size_t d = 0; d < 3; ++d) soa_[d * t_ + k] = series[3 * k + d];
  add(soa_.data(), soa_.data() + t_, soa_.data() + 2 * t_);
}

void TensorFFT::add(const double* x, const double* y, const double* z) {
  const size_t t = t_;
  const double* comp[3] = {x, y, z};
  for (int d = 0; d < 3; ++d) {
    const double* v = comp[d];
    double mean = 0;
    for (size_t k = 0; k < t; ++k) mean += v[k];
    mean /= static_cast<double>(t);
    double* c = in_[d];  // the zero padding beyond t stays: r2c preserves its input
    for (size_t k = 0; k < t; ++k) c[k] = v[k] - mean;
    fftw_execute_dft_r2c(forward_, c, spec_[d]);
  }
  // All six cross spectra in one pass over the three spectra, in kPairs order.
  const fftw_complex *A = spec_[0], *B = spec_[1], *C = spec_[2];
  double* S = spec_sum_.data();
  for (size_t j = 0; j < half_; ++j, S += 6) {
    const double ar = A[j][0], ai = A[j][1], br = B[j][0], bi = B[j][1], cr = C[j][0], ci = C[j][1];
    S[0] += 2.0 * (ar * ar + ai * ai);
    S[1] += 2.0 * (br * br + bi * bi);
    S[2] += 2.0 * (cr * cr + ci * ci);
    S[3] += 2.0 * (ar * br + ai * bi);
    S[4] += 2.0 * (ar * cr + ai * ci);
    S[5] += 2.0 * (br * cr + bi * ci);
  }
  // Q(m) is linear in the products x_k y_k: sum them over particles and run Q's serial
  // recursion once, in result.
  const double *cx = in_[0], *cy = in_[1], *cz = in_[2];
  double* R = r_sum_.data();
  for (size_t k = 0; k < t; ++k, R += 6) {
    R[0] += cx[k] * cx[k];
    R[1] += cy[k] * cy[k];
    R[2] += cz[k] * cz[k];
    R[3] += cx[k] * cy[k];
    R[4] += cx[k] * cz[k];
    R[5] += cy[k] * cz[k];
  }
  ++pending_;
}

void TensorFFT::result(double* acc) {
  if (pending_ == 0) return;
  const size_t t = t_;
  const double inv_m = 1.0 / static_cast<double>(m_);
  for (size_t c = 0; c < 6; ++c) {
    for (size_t j = 0; j < half_; ++j) {
      cross_[j][0] = spec_sum_[j * 6 + c];
      cross_[j][1] = 0.0;
    }
    fftw_execute_dft_c2r(backward_, cross_, out_);
    // Q(m) = sum over k < t - m of (x_{k+m} y_{k+m} + x_k y_k) = 2 sum_k r_k minus the
    // first m and the last m products.
    const double* r = &r_sum_[c];
    double q = 0;
    for (size_t k = 0; k < t; ++k) q += r[6 * k];
    q *= 2;
    for (size_t m = 0; m < t; ++m) {
      if (m > 0) q -= r[6 * (m - 1)] + r[6 * (t - m)];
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

namespace {

//! A block buffer for `count` doubles, not zero-filled: it is read into at once.
struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};
using Buffer = std::unique_ptr<double, FreeDeleter>;
Buffer block_buffer(size_t count) {
  const size_t bytes = ((std::max<size_t>(count, 1) * sizeof(double)) | ((size_t{2} << 20) - 1)) + 1;
  Buffer b(static_cast<double*>(std::aligned_alloc(size_t{2} << 20, bytes)));
  if (!b) throw std::bad_alloc();
  ::madvise(b.get(), bytes, MADV_HUGEPAGE);
  return b;
}

//! One thread's sums for one particle block: per group, the whole run and each time block.
struct Partial {
  std::vector<std::vector<double>> full;                 //!< [group][T*6]
  std::vector<std::vector<std::vector<double>>> blocks;  //!< [group][block][Tb*6]
};

//! The MSD sums of the particles [0, np) of one block `buf` ([T][np][3]), whose first
//! particle is `p0` of the run, on `threads` threads; one Partial per thread.
std::vector<Partial> analyse_block(const double* buf, size_t np, size_t p0, size_t frames, size_t block_frames,
                                   size_t nb, const Options& opt, const std::vector<int>& group, size_t ngroups,
                                   int threads) {
  std::vector<Partial> partial(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    Partial mine;
    mine.full.assign(ngroups, std::vector<double>(frames * 6, 0.0));
    mine.blocks.assign(ngroups, std::vector<std::vector<double>>(nb, std::vector<double>(block_frames * 6, 0.0)));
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
    // shares each frame's lines. The tile holds each component contiguously: [j][3][T].
    constexpr size_t kTile = 8, kAhead = 8;
    std::vector<double> tile(kTile * 3 * frames), series(opt.direct ? 3 * frames : 0);
#pragma omp for schedule(static)
    for (size_t i0 = 0; i0 < np; i0 += kTile) {
      const size_t nt = std::min(kTile, np - i0);
      for (size_t k = 0; k < frames; ++k) {
        const double* row = &buf[(k * np + i0) * 3];
        // Each frame's row is on another page: the hardware prefetcher does not follow.
        if (k + kAhead < frames) {
          const char* ahead = reinterpret_cast<const char*>(row + kAhead * np * 3);
          for (size_t off = 0; off < nt * 3 * sizeof(double); off += 64) __builtin_prefetch(ahead + off);
        }
        for (size_t j = 0; j < nt; ++j)
          for (size_t d = 0; d < 3; ++d) tile[(j * 3 + d) * frames + k] = row[j * 3 + d];
      }
      if (opt.direct) {  // the O(T^2) sums, on each particle's interleaved series
        for (size_t j = 0; j < nt; ++j) {
          const int g = group[p0 + i0 + j];
          if (g < 0) continue;
          const size_t gi = static_cast<size_t>(g);
          const double* x = &tile[j * 3 * frames];
          for (size_t k = 0; k < frames; ++k)
            for (size_t d = 0; d < 3; ++d) series[3 * k + d] = x[d * frames + k];
          add_direct(series.data(), frames, mine.full[gi].data());
          for (size_t b = 0; b < nb; ++b)
            add_direct(&series[3 * b * block_frames], block_frames, mine.blocks[gi][b].data());
        }
        continue;
      }
      // The whole run for the tile, then each time block for the tile: one transform's
      // sums stay in cache for the tile's particles.
      for (size_t b = 0; b <= nb; ++b) {
        for (size_t j = 0; j < nt; ++j) {
          const int g = group[p0 + i0 + j];
          if (g < 0) continue;
          const size_t gi = static_cast<size_t>(g);
          const double* x = &tile[j * 3 * frames];
          const double *y = x + frames, *z = y + frames;
          const size_t o = b == 0 ? 0 : (b - 1) * block_frames;
          TensorFFT& f = b == 0 ? whole(gi) : block(gi, b - 1);
          f.add(x + o, y + o, z + o);
        }
      }
    }
    for (size_t g = 0; g < ngroups; ++g) {
      if (fft[g]) fft[g]->result(mine.full[g].data());
      for (size_t b = 0; b < bfft[g].size(); ++b)
        if (bfft[g][b]) bfft[g][b]->result(mine.blocks[g][b].data());
    }
    partial[static_cast<size_t>(omp_get_thread_num())] = std::move(mine);
  }
  return partial;
}


// Summed in thread order, not in the order threads finish: the same bytes every run.
void fold(std::vector<Result>& res, const std::vector<Partial>& partial, size_t nb) {
  for (const Partial& th : partial) {
    for (size_t g = 0; g < res.size() && !th.full.empty(); ++g) {
      for (size_t j = 0; j < th.full[g].size(); ++j) res[g].full[j] += th.full[g][j];
      for (size_t b = 0; b < nb; ++b)
        for (size_t j = 0; j < th.blocks[g][b].size(); ++j) res[g].blocks[b][j] += th.blocks[g][b][j];
    }
  }
}

//! One round of blocks, one per rank: each rank's partials (a count, then each partial's
//! sums) are gathered to rank 0 and folded there in rank order, which is block order.
void fold_round(const parallel::Comm& comm, std::vector<Result>& res, const std::vector<Partial>& partial, size_t nb) {
  std::vector<double> mine{0.0};
  for (const Partial& th : partial) {
    if (th.full.empty()) continue;
    mine[0] += 1;
    for (size_t g = 0; g < res.size(); ++g) {
      mine.insert(mine.end(), th.full[g].begin(), th.full[g].end());
      for (size_t b = 0; b < nb; ++b) mine.insert(mine.end(), th.blocks[g][b].begin(), th.blocks[g][b].end());
    }
  }
  const std::vector<double> all = comm.gather(mine);
  for (size_t at = 0; at < all.size();) {
    const auto count = static_cast<size_t>(all[at++]);
    for (size_t c = 0; c < count; ++c)
      for (size_t g = 0; g < res.size(); ++g) {
        for (double& v : res[g].full) v += all[at++];
        for (size_t b = 0; b < nb; ++b)
          for (double& v : res[g].blocks[b]) v += all[at++];
      }
  }
}

//! Rank 0's sums on every rank.
void share_results(const parallel::Comm& comm, std::vector<Result>& res) {
  std::vector<double> flat;
  for (const Result& r : res) {
    flat.insert(flat.end(), r.full.begin(), r.full.end());
    for (const auto& b : r.blocks) flat.insert(flat.end(), b.begin(), b.end());
  }
  comm.broadcast(flat);
  size_t at = 0;
  for (Result& r : res) {
    for (double& v : r.full) v = flat[at++];
    for (auto& b : r.blocks)
      for (double& v : b) v = flat[at++];
  }
}

}  // namespace

size_t block_particles(const Options& opt, size_t frames, size_t particles) {
  const size_t per_particle = std::max<size_t>(frames * 3 * sizeof(double), 1);
  size_t n = std::clamp<size_t>(opt.memory_bytes / 2 / per_particle, 1, particles);
  const size_t grain = std::max<size_t>(opt.particle_grain, 1);
  if (n >= grain && n < particles) n -= n % grain;
  return n;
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
  const size_t chunk = block_particles(opt, frames, particles);
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  // Under MPI the particle blocks are dealt out in turn (block i to rank i mod K); each
  // round's per-thread partials are folded on rank 0 in the order one process folds them.
  const size_t ranks = opt.comm ? static_cast<size_t>(opt.comm->size()) : 1;
  const size_t me = opt.comm ? static_cast<size_t>(opt.comm->rank()) : 0;
  const size_t nblocks = (particles + chunk - 1) / chunk;
  // Two buffers: the next particle block is read on its own thread while this one is
  // analysed, so the read is hidden behind the FFTs.
  Buffer buf[2] = {block_buffer(me < nblocks ? chunk * frames * 3 : 0),
                   block_buffer(me + ranks < nblocks ? chunk * frames * 3 : 0)};
  auto read = [&](size_t i, double* into) {
    const size_t p0 = i * chunk, p1 = std::min(particles, p0 + chunk);
    read_block(p0, p1, into);
    parallel::count("particle_frames_read", (p1 - p0) * frames);
  };
  if (me < nblocks) read(me, buf[0].get());
  for (size_t q = 0, i = me; q * ranks < nblocks; ++q, i += ranks) {
    std::vector<Partial> partial;
    if (i < nblocks) {
      const size_t p0 = i * chunk, p1 = std::min(particles, p0 + chunk);
      std::exception_ptr read_error;
      std::thread next;
      if (i + ranks < nblocks)
        next = std::thread([&, i, q] {
          try {
            read(i + ranks, buf[(q + 1) % 2].get());
          } catch (...) {
            read_error = std::current_exception();
          }
        });
      try {
        partial = analyse_block(buf[q % 2].get(), p1 - p0, p0, frames, block_frames, nb, opt, group, ngroups, threads);
      } catch (...) {
        if (next.joinable()) next.join();
        throw;
      }
      if (next.joinable()) next.join();
      if (read_error) std::rethrow_exception(read_error);
    }
    if (ranks == 1) fold(res, partial, nb);
    else fold_round(*opt.comm, res, partial, nb);
    const size_t done = std::min(particles, (q + 1) * ranks * chunk);
    if (progress) progress(static_cast<double>(done) / static_cast<double>(particles));
  }
  if (ranks > 1) share_results(*opt.comm, res);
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
