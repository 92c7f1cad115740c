#include "grantraj/spectrum.hpp"

#include <fftw3.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <new>
#include <numbers>
#include <stdexcept>

#include "grantraj/error.hpp"

namespace grantraj {
namespace {

std::mutex g_planner;  // FFTW's planner is not thread-safe (execution is)

void init_fftw_threads() {
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
  static std::once_flag once;
  std::call_once(once, [] { fftw_init_threads(); });
#endif
}

double sinc(double x) { return x == 0 ? 1.0 : std::sin(x) / x; }

// Mode sums are taken in this many fixed chunks of first-axis planes and added in
// order, so the result does not depend on the number of threads.
constexpr size_t kChunks = 64;
// Shell n = round(|k|/dk). Sheared cells at rational strains put modes exactly on a
// shell boundary; they go up, and not by the last bit of |k| (same shells before and
// after a flip, and in any other correct implementation).
constexpr double kTieUp = 0.5 + 1e-9;
// Below these sizes threads cost more than they save (and spin on a busy machine).
constexpr size_t kParallelCells = size_t{1} << 15;
constexpr size_t kParallelGrains = size_t{1} << 14;
// FFTW's threads synchronise many times per transform: worth it from about 64^3.
constexpr size_t kParallelFft = size_t{1} << 18;

// inv_w2 = 1/W2(m): a product of per-axis tables, so no division per mode.
double corrected(double raw, double s, double c, double inv_w2, const FieldOptions& o) {
  if (o.deconvolve) return (raw - s * c) * inv_w2 + (o.subtract_shot_noise ? 0.0 : s);
  return o.subtract_shot_noise ? raw - s * c : raw;
}

// The 1-D kernel weights of a grain at offset f from its first node (grid units).
template <int P>
void kernel_weights(double f, double* w) {
  if constexpr (P == 1) {
    w[0] = 1;
  } else if constexpr (P == 2) {
    w[0] = 1 - f;
    w[1] = f;
  } else {
    w[0] = 0.5 * (0.5 - f) * (0.5 - f);
    w[1] = 0.75 - f * f;
    w[2] = 0.5 * (0.5 + f) * (0.5 + f);
  }
}

}  // namespace

const char* to_string(Assignment a) {
  switch (a) {
    case Assignment::ngp:
      return "ngp";
    case Assignment::cic:
      return "cic";
    case Assignment::tsc:
      return "tsc";
  }
  return "?";
}

Assignment parse_assignment(const std::string& name) {
  if (name == "ngp") return Assignment::ngp;
  if (name == "cic") return Assignment::cic;
  if (name == "tsc") return Assignment::tsc;
  throw std::invalid_argument("assignment must be ngp, cic or tsc, not '" + name + "'");
}

std::array<size_t, 3> grid_for_cell(const Box& box, double cell) {
  std::array<size_t, 3> g{};
  for (int i = 0; i < 3; ++i) {
    const double len = box.is_restricted() ? box.edges(i, i) : box.edges.row(i).norm();
    g[static_cast<size_t>(i)] = static_cast<size_t>(std::max(1.0, std::round(len / cell)));
  }
  return g;
}

double velocity_field_bytes(const std::array<size_t, 3>& g) {
  const double cells = static_cast<double>(g[0]) * static_cast<double>(g[1]) * static_cast<double>(g[2]);
  const double half =
      static_cast<double>(g[0]) * static_cast<double>(g[1]) * static_cast<double>(g[2] / 2 + 1);
  // the mass and 3 input grids (double), 3 complex half-spectra, FFTW's scratch (at
  // most one complex half-spectrum), the row index of the sort.
  const double rows = static_cast<double>(g[0]) * static_cast<double>(g[1]);
  return 8 * cells * 4 + 16 * half * (3 + 1) + 16 * rows;
}

struct VelocityField::Plan {
  size_t cells = 0, half = 0;
  double* mass = nullptr;       // [cells]: rho / rho-bar
  double* mom = nullptr;        // [3][cells]: u, the transform's input
  fftw_complex* out = nullptr;  // [3][half]
  fftw_plan forward = nullptr;
  ~Plan() {
    std::lock_guard<std::mutex> lk(g_planner);
    if (forward) fftw_destroy_plan(forward);
    fftw_free(mass);
    fftw_free(mom);
    fftw_free(out);
  }
};

VelocityField::VelocityField(const std::array<size_t, 3>& grid, Assignment assignment, int threads)
    : grid_(grid), assignment_(assignment), threads_(threads > 0 ? threads : omp_get_max_threads()) {
  for (size_t n : grid)
    if (n == 0 || n > (size_t{1} << 30)) throw std::invalid_argument("grid sizes must be in 1 .. 2^30");
  if (static_cast<double>(grid[0]) * static_cast<double>(grid[1]) * static_cast<double>(grid[2]) > 0x1p48)
    throw std::invalid_argument("more than 2^48 grid nodes");  // no size_t overflow below
  plan_ = std::make_unique<Plan>();
  Plan& p = *plan_;
  const size_t h2 = grid[2] / 2 + 1;
  p.cells = grid[0] * grid[1] * grid[2];
  p.half = grid[0] * grid[1] * h2;
  p.mass = fftw_alloc_real(p.cells);
  p.mom = fftw_alloc_real(3 * p.cells);
  p.out = fftw_alloc_complex(3 * p.half);
  if (!p.mass || !p.mom || !p.out) throw std::bad_alloc();
  // Three r2c transforms (x, y, z momentum) in one plan; the 64-bit interface, so
  // grids above 2^31 cells are planned too (memory permitting).
  const auto i64 = [](size_t v) { return static_cast<ptrdiff_t>(v); };
  fftw_iodim64 dims[3] = {{i64(grid[0]), i64(grid[1] * grid[2]), i64(grid[1] * h2)},
                          {i64(grid[1]), i64(grid[2]), i64(h2)},
                          {i64(grid[2]), 1, 1}};
  fftw_iodim64 many = {3, i64(p.cells), i64(p.half)};
  {
    std::lock_guard<std::mutex> lk(g_planner);
    init_fftw_threads();
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
    fftw_plan_with_nthreads(p.cells >= kParallelFft ? threads_ : 1);
#endif
    // ESTIMATE: the plan (hence the rounding) is the same on every run; MEASURE is
    // not deterministic, and planning it costs seconds on large grids.
    p.forward = fftw_plan_guru64_dft_r2c(3, dims, 1, &many, p.mom, p.out, FFTW_ESTIMATE);
#ifdef GRANTRAJ_HAVE_FFTW3_OMP
    fftw_plan_with_nthreads(1);  // leave other FFTW users (msd) single-threaded
#endif
  }
  if (!p.forward) throw std::runtime_error("FFTW could not plan the grid transform");

  // Per-axis tables: signed index, window and aliasing factors of each stored row.
  const int order = static_cast<int>(assignment);
  for (int a = 0; a < 3; ++a) {
    const size_t n = grid[a], rows = a < 2 ? n : h2;
    m_[a].resize(rows);
    inv_window2_[a].resize(rows);
    alias_[a].resize(rows);
    for (size_t i = 0; i < rows; ++i) {
      const int64_t m = (a < 2 && i >= (n + 1) / 2) ? static_cast<int64_t>(i) - static_cast<int64_t>(n)
                                                    : static_cast<int64_t>(i);
      m_[a][i] = m;
      const double half_w = std::numbers::pi * static_cast<double>(m) / static_cast<double>(n);
      inv_window2_[a][i] = 1 / std::pow(sinc(half_w), 2 * order);  // sinc >= 2/pi here
      const double s = std::sin(half_w) * std::sin(half_w);
      alias_[a][i] = assignment == Assignment::ngp   ? 1.0
                     : assignment == Assignment::cic ? 1 - 2.0 / 3.0 * s
                                                     : 1 - s + 2.0 / 15.0 * s * s;
    }
  }
}

VelocityField::~VelocityField() = default;

// A grain as the deposition reads it, in the order it is read (sorted by grid row).
namespace {

// Adds grains [q0, q1) into the mass and the three u grids; P = kernel order. The
// grains come sorted by grid row, so the writes stay in a few rows (cache).
template <int P, class G>
void deposit(const std::array<size_t, 3>& g, const G* grains, size_t q0, size_t q1, double* mass, double* u,
             size_t cells) {
  double w[3][3];
  size_t idx[3][3];
  for (size_t q = q0; q < q1; ++q) {
    const G& gr = grains[q];
    for (int a = 0; a < 3; ++a) {
      kernel_weights<P>(gr.frac[a], w[a]);
      for (int t = 0; t < P; ++t) {
        const size_t v = static_cast<size_t>(gr.first[a]) + static_cast<size_t>(t);
        idx[a][t] = v >= g[a] ? v - g[a] : v;
      }
    }
    for (int t0 = 0; t0 < P; ++t0) {
      const size_t o0 = idx[0][t0] * g[1];
      for (int t1 = 0; t1 < P; ++t1) {
        const size_t o1 = (o0 + idx[1][t1]) * g[2];
        const double w01 = w[0][t0] * w[1][t1];
        for (int t2 = 0; t2 < P; ++t2) {
          const size_t c = o1 + idx[2][t2];
          const double ww = w01 * w[2][t2];
          mass[c] += gr.m * ww;
          u[c] += gr.p[0] * ww;
          u[cells + c] += gr.p[1] * ww;
          u[2 * cells + c] += gr.p[2] * ww;
        }
      }
    }
  }
}

}  // namespace

void VelocityField::compute(const Box& box, const double* x, const double* dv, const double* mass, size_t n) {
  if (n == 0) throw DataError("no grains to deposit on the grid");
  if (n > UINT32_MAX) throw DataError("more than 2^32 grains to deposit on the grid");
  Plan& p = *plan_;
  const double det = box.edges.determinant();
  if (!std::isfinite(det) || det == 0) throw DataError("the cell is degenerate (its edges span no volume)");
  box_ = box;
  const Eigen::Matrix3d inv = box.edges.inverse();  // E^-1
  const Eigen::Matrix3d to_frac = inv.transpose();  // s = E^-T (x - o), since x - o = E^T s
  for (int j = 0; j < 3; ++j) recip_[j] = 2 * std::numbers::pi * inv.col(j);

  // Positions within 1e15 cells of the origin (the node arithmetic below is integer).
  const double reach = 1e15 / inv.norm();
  double total = 0, e = 0;
  std::array<double, 3> s2{};
  for (size_t i = 0; i < n; ++i) {
    const double m = mass[i];
    if (!(m > 0) || !std::isfinite(m)) throw DataError("the mass of row " + std::to_string(i) + " is not positive");
    const Eigen::Vector3d r = Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - box.origin;
    if (!(r.norm() < reach))
      throw DataError("the position of row " + std::to_string(i) + " is not finite or over 1e15 cells from the origin");
    if (!std::isfinite(dv[3 * i] + dv[3 * i + 1] + dv[3 * i + 2]))
      throw DataError("the fluctuation velocity of row " + std::to_string(i) + " is not finite");
    total += m;
    for (int a = 0; a < 3; ++a) {
      const double v = dv[3 * i + a];
      s2[a] += m * m * v * v;
      e += m * v * v;
    }
  }
  mean_mass_ = total / static_cast<double>(n);
  particle_energy_ = 0.5 * e / static_cast<double>(n);
  for (int a = 0; a < 3; ++a) shot_[a] = s2[a] / (total * total);

  // First kernel node and offset of grain i along each axis.
  const int order = static_cast<int>(assignment_);
  const auto place = [&](size_t i, int32_t* first, double* frac) {
    const Eigen::Vector3d s = to_frac * (Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - box.origin);
    for (int a = 0; a < 3; ++a) {
      // floor by truncation (no libm call, no division: this runs twice per grain)
      double fl = static_cast<double>(static_cast<long long>(s[a]));
      if (fl > s[a]) fl -= 1;
      const long long nn = static_cast<long long>(grid_[a]);
      const double u = static_cast<double>(nn) * (s[a] - fl);                // [0, N], N only by rounding
      const long long g = static_cast<long long>(order == 2 ? u : u + 0.5);  // u >= 0
      frac[a] = u - static_cast<double>(g);
      long long f = g - (order == 3 ? 1 : 0);  // in [-1, N]
      if (f < 0) f += nn;
      if (f >= nn) f -= nn;
      first[a] = static_cast<int32_t>(f);
    }
  };
  // Grains sorted (stably, counting sort) by their first grid row (axis 0, axis 1) and
  // packed, so the deposition reads them in sequence and writes to a few rows of the
  // grid at a time (cache); a range of planes is a range of grains.
  const size_t n0 = grid_[0], n1 = grid_[1], rows = n0 * n1;
  const bool many = n >= kParallelGrains;
  row_.resize(n);
#pragma omp parallel for num_threads(threads_) schedule(static) if (many)
  for (size_t i = 0; i < n; ++i) {
    int32_t first[3];
    double frac[3];
    place(i, first, frac);
    row_[i] = static_cast<size_t>(first[0]) * n1 + static_cast<size_t>(first[1]);
  }
  row_start_.assign(rows + 1, 0);
  for (size_t i = 0; i < n; ++i) ++row_start_[row_[i] + 1];
  for (size_t k = 0; k < rows; ++k) row_start_[k + 1] += row_start_[k];
  next_.assign(row_start_.begin(), row_start_.end() - 1);
  for (size_t i = 0; i < n; ++i) row_[i] = next_[row_[i]]++;  // now the grain's place
  // Deposited already scaled: u = (N/M) sum m dv w, momentum per cell over the mean
  // mass per cell (and the mass grid in units of the mean).
  const double scale = static_cast<double>(p.cells) / total;
  sorted_.resize(n);
#pragma omp parallel for num_threads(threads_) schedule(static) if (many)
  for (size_t i = 0; i < n; ++i) {
    Grain& gr = sorted_[row_[i]];
    place(i, gr.first, gr.frac);
    gr.m = scale * mass[i];
    for (int a = 0; a < 3; ++a) gr.p[a] = gr.m * dv[3 * i + a];
  }
  const auto plane_start = [&](size_t plane) { return row_start_[plane * n1]; };

  // Slabs of >= `order` planes: a slab's grains touch only it and the next slab, so
  // even slabs run in parallel, then odd ones (an even count, so the wrap-around
  // neighbours differ in parity). The sums per node come in a fixed order.
  const size_t slab_pairs = n0 / (2 * static_cast<size_t>(order));
  const size_t slabs = slab_pairs >= 1 ? 2 * slab_pairs : 1;  // same order for any thread count
  auto run = [&](size_t q0, size_t q1) {
    switch (assignment_) {
      case Assignment::ngp:
        deposit<1>(grid_, sorted_.data(), q0, q1, p.mass, p.mom, p.cells);
        break;
      case Assignment::cic:
        deposit<2>(grid_, sorted_.data(), q0, q1, p.mass, p.mom, p.cells);
        break;
      case Assignment::tsc:
        deposit<3>(grid_, sorted_.data(), q0, q1, p.mass, p.mom, p.cells);
        break;
    }
  };
  std::memset(p.mass, 0, p.cells * sizeof(double));
  std::memset(p.mom, 0, 3 * p.cells * sizeof(double));
  if (slabs == 1) {
    run(0, n);
  } else {
    for (size_t parity = 0; parity < 2; ++parity) {
#pragma omp parallel for num_threads(threads_) schedule(dynamic) if (many)
      for (size_t b = parity; b < slabs; b += 2)
        run(plane_start(b * n0 / slabs), plane_start((b + 1) * n0 / slabs));
    }
  }

  // Empty cells and <|u|^2> in real space (Parseval is checked against the modes).
  std::array<size_t, kChunks> empties{};
  std::array<double, kChunks> u2s{};
  const bool big = p.cells >= kParallelCells;
#pragma omp parallel for num_threads(threads_) schedule(static) if (big)
  for (size_t ch = 0; ch < kChunks; ++ch) {
    size_t none = 0;  // locals: no store-to-load chain through the arrays
    double sum = 0;
    const double *ux = p.mom, *uy = p.mom + p.cells, *uz = p.mom + 2 * p.cells;
    for (size_t c = ch * p.cells / kChunks; c < (ch + 1) * p.cells / kChunks; ++c) {
      none += p.mass[c] == 0;
      sum += ux[c] * ux[c] + uy[c] * uy[c] + uz[c] * uz[c];
    }
    empties[ch] = none;
    u2s[ch] = sum;
  }
  size_t empty = 0;
  double u2 = 0;
  for (size_t ch = 0; ch < kChunks; ++ch) {  // in order: the same sum for any thread count
    empty += empties[ch];
    u2 += u2s[ch];
  }
  empty_fraction_ = static_cast<double>(empty) / static_cast<double>(p.cells);
  field_energy_ = 0.5 * mean_mass_ * u2 / static_cast<double>(p.cells);
  fftw_execute(p.forward);
  const double inv_n2 = 1.0 / (static_cast<double>(p.cells) * static_cast<double>(p.cells));
  double m0 = 0;
  for (int a = 0; a < 3; ++a) {
    const fftw_complex& z = p.out[static_cast<size_t>(a) * p.half];
    m0 += (z[0] * z[0] + z[1] * z[1]) * inv_n2;
  }
  mean_energy_ = 0.5 * mean_mass_ * m0;
}

ShellSums VelocityField::shells(const FieldOptions& opt, double dk) const {
  if (!(dk > 0)) throw std::invalid_argument("shell width must be positive");
  const Plan& p = *plan_;
  const size_t n0 = grid_[0], n1 = grid_[1], h2 = grid_[2] / 2 + 1;
  const bool even2 = grid_[2] % 2 == 0;
  double kmax = 0;
  for (int a = 0; a < 3; ++a) {
    int64_t mm = 0;
    for (int64_t v : m_[a]) mm = std::max<int64_t>(mm, v < 0 ? -v : v);
    kmax += static_cast<double>(mm) * recip_[a].norm();
  }
  const size_t nsh = static_cast<size_t>(std::floor(kmax / dk + 0.5)) + 1;
  const double inv_n2 = 1.0 / (static_cast<double>(p.cells) * static_cast<double>(p.cells));
  const double half_m = 0.5 * mean_mass_;
  const double s_tot = shot_[0] + shot_[1] + shot_[2];
  const double inv_dk = 1 / dk;
  // Per chunk: [nsh][9] = energy xyz, raw xyz, shot, modes, sum |k|.
  const size_t chunks = std::min(n0, kChunks);
  sums_.assign(chunks * nsh * 9, 0.0);  // reused: no page faults per frame
  double* acc = sums_.data();
  const bool parallel = p.cells >= kParallelCells;
#pragma omp parallel for num_threads(threads_) schedule(dynamic) if (parallel)
  for (size_t ch = 0; ch < chunks; ++ch) {
    double* A = &acc[ch * nsh * 9];
    for (size_t i0 = ch * n0 / chunks; i0 < (ch + 1) * n0 / chunks; ++i0) {
      const Eigen::Vector3d k0 = static_cast<double>(m_[0][i0]) * recip_[0];
      for (size_t i1 = 0; i1 < n1; ++i1) {
        const Eigen::Vector3d k01 = k0 + static_cast<double>(m_[1][i1]) * recip_[1];
        const double w01 = inv_window2_[0][i0] * inv_window2_[1][i1], c01 = alias_[0][i0] * alias_[1][i1];
        const size_t row = (i0 * n1 + i1) * h2;
        for (size_t i2 = 0; i2 < h2; ++i2) {
          if (i0 == 0 && i1 == 0 && i2 == 0) continue;
          const double kk = (k01 + static_cast<double>(m_[2][i2]) * recip_[2]).norm();
          size_t sh = static_cast<size_t>(kk * inv_dk + kTieUp);  // kk >= 0: truncation is floor
          sh = std::clamp<size_t>(sh, 1, nsh) - 1;
          // Hermitian half-spectrum: the rows 0 < m3 < N3/2 stand for m and -m.
          const double mult = (i2 == 0 || (even2 && i2 == h2 - 1)) ? 1.0 : 2.0;
          const double w2 = w01 * inv_window2_[2][i2], c = c01 * alias_[2][i2];
          double* B = A + sh * 9;
          for (size_t a = 0; a < 3; ++a) {
            const fftw_complex& z = p.out[a * p.half + row + i2];
            const double raw = (z[0] * z[0] + z[1] * z[1]) * inv_n2;
            B[a] += mult * half_m * corrected(raw, shot_[a], c, w2, opt);
            B[3 + a] += mult * half_m * raw;
          }
          B[6] += mult * half_m * s_tot * (opt.deconvolve ? 1.0 : c);
          B[7] += mult;
          B[8] += mult * kk;
        }
      }
    }
  }
  ShellSums out;
  out.dk = dk;
  out.n_modes.assign(nsh, 0);
  out.k_sum.assign(nsh, 0);
  out.energy.assign(3 * nsh, 0);
  out.raw.assign(3 * nsh, 0);
  out.shot.assign(nsh, 0);
  for (size_t ch = 0; ch < chunks; ++ch)
    for (size_t s = 0; s < nsh; ++s) {
      const double* B = &acc[(ch * nsh + s) * 9];
      for (size_t a = 0; a < 3; ++a) {
        out.energy[3 * s + a] += B[a];
        out.raw[3 * s + a] += B[3 + a];
      }
      out.shot[s] += B[6];
      out.n_modes[s] += B[7];
      out.k_sum[s] += B[8];
    }
  // Drop empty shells at the top (the bound on |k| is loose).
  size_t last = nsh;
  while (last > 0 && out.n_modes[last - 1] == 0) --last;
  out.n_modes.resize(last);
  out.k_sum.resize(last);
  out.energy.resize(3 * last);
  out.raw.resize(3 * last);
  out.shot.resize(last);
  return out;
}

void VelocityField::correlation_lines(const FieldOptions& opt, double dr, size_t nr, std::vector<double>& out,
                                      std::array<double, 2>& iso, bool white) const {
  const Plan& p = *plan_;
  const size_t n0 = grid_[0], n1 = grid_[1], h2 = grid_[2] / 2 + 1;
  const bool even2 = grid_[2] % 2 == 0;
  const double inv_n2 = 1.0 / (static_cast<double>(p.cells) * static_cast<double>(p.cells));
  const size_t line = 9 * nr;  // [dir][a][j]
  // k.e_d = sum_a m_a b_a[d], so exp(i j dr k.e_d) is a product of one factor per
  // axis: tables [dir][row][j] (re, im) per axis, multiplied per mode.
  std::array<std::vector<double>, 3> tre, tim;
  for (size_t a = 0; a < 3; ++a) {
    const size_t rows = m_[a].size();
    tre[a].resize(3 * rows * nr);
    tim[a].resize(3 * rows * nr);
    for (size_t d = 0; d < 3; ++d)
      for (size_t i = 0; i < rows; ++i) {
        const double th = dr * static_cast<double>(m_[a][i]) * recip_[a][static_cast<Eigen::Index>(d)];
        for (size_t j = 0; j < nr; ++j) {
          tre[a][(d * rows + i) * nr + j] = std::cos(static_cast<double>(j) * th);
          tim[a][(d * rows + i) * nr + j] = std::sin(static_cast<double>(j) * th);
        }
      }
  }
  const size_t chunks = std::min(n0, kChunks);
  sums_.assign(chunks * (line + 2), 0.0);
  double* acc = sums_.data();
  const bool parallel = p.cells >= kParallelCells;
#pragma omp parallel for num_threads(threads_) schedule(dynamic) if (parallel)
  for (size_t ch = 0; ch < chunks; ++ch) {
    double* A = &acc[ch * (line + 2)];
    std::vector<double> are(3 * nr), aim(3 * nr);  // phase of (i0, i1) per direction
    for (size_t i0 = ch * n0 / chunks; i0 < (ch + 1) * n0 / chunks; ++i0) {
      const Eigen::Vector3d k0 = static_cast<double>(m_[0][i0]) * recip_[0];
      for (size_t i1 = 0; i1 < n1; ++i1) {
        const Eigen::Vector3d k01 = k0 + static_cast<double>(m_[1][i1]) * recip_[1];
        const double w01 = inv_window2_[0][i0] * inv_window2_[1][i1], c01 = alias_[0][i0] * alias_[1][i1];
        const size_t row = (i0 * n1 + i1) * h2;
        for (size_t d = 0; d < 3; ++d) {
          const double* r0 = &tre[0][(d * n0 + i0) * nr];
          const double* q0 = &tim[0][(d * n0 + i0) * nr];
          const double* r1 = &tre[1][(d * n1 + i1) * nr];
          const double* q1 = &tim[1][(d * n1 + i1) * nr];
          for (size_t j = 0; j < nr; ++j) {
            are[d * nr + j] = r0[j] * r1[j] - q0[j] * q1[j];
            aim[d * nr + j] = r0[j] * q1[j] + q0[j] * r1[j];
          }
        }
        for (size_t i2 = 0; i2 < h2; ++i2) {
          if (i0 == 0 && i1 == 0 && i2 == 0) continue;
          const Eigen::Vector3d k = k01 + static_cast<double>(m_[2][i2]) * recip_[2];
          const double mult = (i2 == 0 || (even2 && i2 == h2 - 1)) ? 1.0 : 2.0;
          const double w2 = w01 * inv_window2_[2][i2], c = c01 * alias_[2][i2];
          double pw[3];
          for (size_t a = 0; a < 3; ++a) {
            const fftw_complex& z = p.out[a * p.half + row + i2];
            pw[a] = white ? mult * corrected(c, 1.0, c, w2, opt)
                          : mult * corrected((z[0] * z[0] + z[1] * z[1]) * inv_n2, shot_[a], c, w2, opt);
          }
          const double ptot = pw[0] + pw[1] + pw[2];
          A[line] += ptot / k.norm();
          A[line + 1] += ptot;
          for (size_t d = 0; d < 3; ++d) {
            const double* r2 = &tre[2][(d * h2 + i2) * nr];
            const double* q2 = &tim[2][(d * h2 + i2) * nr];
            const double* ar = &are[d * nr];
            const double* ai = &aim[d * nr];
            double* L = A + d * 3 * nr;
            for (size_t j = 0; j < nr; ++j) {
              const double cj = ar[j] * r2[j] - ai[j] * q2[j];  // cos(j dr k.e_d)
              L[j] += pw[0] * cj;
              L[nr + j] += pw[1] * cj;
              L[2 * nr + j] += pw[2] * cj;
            }
          }
        }
      }
    }
  }
  out.assign(line, 0.0);
  iso = {0, 0};
  for (size_t ch = 0; ch < chunks; ++ch) {
    const double* A = &acc[ch * (line + 2)];
    for (size_t i = 0; i < line; ++i) out[i] += A[i];
    iso[0] += A[line];
    iso[1] += A[line + 1];
  }
}

// ---- frame averages ----

size_t trusted_shells(double dk, double k_trusted) {
  if (!(dk > 0)) throw std::invalid_argument("trusted_shells: the shell width must be positive");
  if (std::isinf(k_trusted) && k_trusted > 0) return std::numeric_limits<size_t>::max();
  // 1e-9: far above the round-off of pi/d and of 2 pi/L (1e-15), far below any
  // physical change of d or L.
  const double n = std::floor(k_trusted / dk * (1 + 1e-9));
  return n > 0 ? static_cast<size_t>(n) : 0;
}

SpectrumEstimator::SpectrumEstimator(const SpectrumOptions& opt, size_t frames)
    : opt_(opt), frames_(frames), blocks_(std::max<size_t>(1, std::min(opt.blocks, frames))) {
  if (frames == 0) throw std::invalid_argument("SpectrumEstimator: no frames");
  energy_.resize(blocks_);
  raw_.resize(blocks_);
  shot_.resize(blocks_);
  n_modes_.resize(blocks_);
  k_sum_.resize(blocks_);
  block_frames_.assign(blocks_, 0);
}

namespace {
void add_into(std::vector<double>& acc, const std::vector<double>& v) {
  if (acc.size() < v.size()) acc.resize(v.size(), 0.0);
  for (size_t i = 0; i < v.size(); ++i) acc[i] += v[i];
}
double at(const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : 0.0; }

// Each shell's sums times (continuum modes)/(modes present): the mean mode's power times
// 4 pi k^2 dk V/(2 pi)^3 at k = n dk. n_modes keeps the count present.
void per_mode(ShellSums& s, double volume) {
  const double density = volume / std::pow(2 * std::numbers::pi, 3);
  for (size_t i = 0; i < s.shells(); ++i) {
    if (s.n_modes[i] == 0) continue;
    const double k = static_cast<double>(i + 1) * s.dk;
    const double f = 4 * std::numbers::pi * k * k * s.dk * density / s.n_modes[i];
    for (size_t a = 0; a < 3; ++a) {
      s.energy[3 * i + a] *= f;
      s.raw[3 * i + a] *= f;
    }
    s.shot[i] *= f;
  }
}

}  // namespace

std::pair<double, double> block_stats(const std::vector<double>& x) {
  const double b = static_cast<double>(x.size());
  double mean = 0;
  for (double v : x) mean += v / b;
  if (x.size() < 2) return {mean, std::nan("")};
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, std::sqrt(ss / (b - 1) / b)};
}

double SpectrumEstimator::default_dk(const Box& box) {
  const Eigen::Matrix3d& e = box.edges;
  return 2 * std::numbers::pi / std::max({e(0, 0), e(1, 1), e(2, 2)});
}

void SpectrumEstimator::add(const VelocityField& field) {
  if (added_ >= frames_) throw std::logic_error("SpectrumEstimator: more frames than announced");
  if (dk_ == 0) dk_ = opt_.dk > 0 ? opt_.dk : default_dk(field.box());
  ShellSums s = field.shells(opt_.field, dk_);
  if (opt_.shells == ShellNorm::mode_mean) per_mode(s, std::abs(field.box().edges.determinant()));
  const std::array<double, 4> scalars{field.field_energy(), field.mean_energy(), field.particle_energy(),
                                      field.empty_cell_fraction()};
  if (!comm_) return accumulate(s, scalars);
  records_.push_back(static_cast<double>(s.shells()));
  for (const auto* v : {&s.n_modes, &s.k_sum, &s.energy, &s.raw, &s.shot}) records_.insert(records_.end(), v->begin(), v->end());
  records_.insert(records_.end(), scalars.begin(), scalars.end());
  ++added_;
}

void SpectrumEstimator::accumulate(const ShellSums& s, const std::array<double, 4>& scalars) {
  const size_t b = added_ * blocks_ / frames_;
  // Summed as ShellSums lays them out ([K][3]); result() reorders to [3][K].
  add_into(energy_[b], s.energy);
  add_into(raw_[b], s.raw);
  add_into(shot_[b], s.shot);
  add_into(n_modes_[b], s.n_modes);
  add_into(k_sum_[b], s.k_sum);
  ++block_frames_[b];
  ++added_;
  energy_field_ += scalars[0];
  energy_mean_ += scalars[1];
  energy_particles_ += scalars[2];
  empty_ += scalars[3];
}

SpectrumResult SpectrumEstimator::result() const {
  if (added_ == 0) throw std::logic_error("SpectrumEstimator: no frames added");
  SpectrumResult r;
  r.dk = dk_;
  r.k_trusted = opt_.k_trusted;
  r.frames = added_;
  size_t nb = 0;  // blocks that received frames
  for (size_t b = 0; b < blocks_; ++b) nb += block_frames_[b] > 0;
  r.blocks = nb;
  size_t K = 0;
  for (size_t b = 0; b < blocks_; ++b) K = std::max(K, n_modes_[b].size());
  const double F = static_cast<double>(added_);
  r.k.resize(K);
  r.k_mean.resize(K);
  r.n_modes.resize(K);
  r.E.resize(K);
  r.E_error.resize(K);
  r.E_component.resize(3 * K);
  r.E_component_error.resize(3 * K);
  r.E_normalised.resize(K);
  r.E_normalised_error.resize(K);
  r.E_raw.resize(K);
  r.shot_noise.resize(K);
  r.trusted.resize(K);
  // Block means of E per shell (and component), from which the errors come.
  std::vector<std::vector<double>> eb(nb, std::vector<double>(4 * K, 0.0));
  size_t bi = 0;
  for (size_t b = 0; b < blocks_; ++b) {
    if (block_frames_[b] == 0) continue;
    const double f = static_cast<double>(block_frames_[b]);
    for (size_t s = 0; s < K; ++s) {
      double tot = 0;
      for (size_t a = 0; a < 3; ++a) {
        const double v = at(energy_[b], 3 * s + a) / (f * dk_);
        eb[bi][(a + 1) * K + s] = v;
        tot += v;
      }
      eb[bi][s] = tot;
    }
    ++bi;
  }
  std::vector<double> x(nb);
  const size_t n_trusted = trusted_shells(dk_, opt_.k_trusted);
  for (size_t s = 0; s < K; ++s) {
    double n = 0, ks = 0, raw = 0, shot = 0;
    std::array<double, 3> comp{};
    for (size_t b = 0; b < blocks_; ++b) {
      n += at(n_modes_[b], s);
      ks += at(k_sum_[b], s);
      shot += at(shot_[b], s);
      for (size_t a = 0; a < 3; ++a) {
        comp[a] += at(energy_[b], 3 * s + a);
        raw += at(raw_[b], 3 * s + a);
      }
    }
    r.k[s] = static_cast<double>(s + 1) * dk_;
    r.k_mean[s] = n > 0 ? ks / n : std::nan("");
    r.n_modes[s] = n / F;
    r.E_raw[s] = raw / (F * dk_);
    r.shot_noise[s] = shot / (F * dk_);
    r.E[s] = 0;
    for (size_t a = 0; a < 3; ++a) {
      r.E_component[a * K + s] = comp[a] / (F * dk_);
      r.E[s] += r.E_component[a * K + s];
      for (size_t b = 0; b < nb; ++b) x[b] = eb[b][(a + 1) * K + s];
      r.E_component_error[a * K + s] = block_stats(x).second;
    }
    for (size_t b = 0; b < nb; ++b) x[b] = eb[b][s];
    r.E_error[s] = block_stats(x).second;
    r.E_blocks.insert(r.E_blocks.end(), x.begin(), x.begin() + static_cast<std::ptrdiff_t>(nb));
    r.trusted[s] = s < n_trusted ? 1 : 0;
    r.energy_spectrum += r.E[s] * dk_;
    r.energy_raw += r.E_raw[s] * dk_;
  }
  for (size_t s = 0; s < K; ++s) {
    r.E_normalised[s] = r.E[s] / r.E[0];
    for (size_t b = 0; b < nb; ++b) x[b] = eb[b][s] / eb[b][0];
    r.E_normalised_error[s] = block_stats(x).second;
  }
  r.energy_field = energy_field_ / F;
  r.energy_mean = energy_mean_ / F;
  r.energy_particles = energy_particles_ / F;
  r.empty_cell_fraction = empty_ / F;
  return r;
}

}  // namespace grantraj
