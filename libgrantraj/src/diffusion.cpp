#include "grantraj/diffusion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj::diffusion {

double anisotropy(const Eigen::Vector3d& e) {
  const double den = 2 * e.squaredNorm();
  if (!(den > 0)) return 0.0;
  const double num = std::pow(e[0] - e[1], 2) + std::pow(e[1] - e[2], 2) + std::pow(e[2] - e[0], 2);
  return std::sqrt(num / den);
}

Eigen::Matrix3d tensor(const double* six) {
  Eigen::Matrix3d m;
  for (size_t c = 0; c < 6; ++c) {
    const auto [a, b] = msd::kPairs[c];
    m(a, b) = six[c];
    m(b, a) = six[c];
  }
  return m;
}

std::vector<size_t> lags(size_t frames, size_t count) {
  std::vector<size_t> out;
  if (frames == 0) return out;
  if (count == 0 || count >= frames) {
    for (size_t m = 0; m < frames; ++m) out.push_back(m);
    return out;
  }
  out.push_back(0);
  const double top = std::log(static_cast<double>(frames - 1));
  for (size_t i = 0; i < count; ++i) {
    const size_t m = static_cast<size_t>(std::llround(std::exp(top * static_cast<double>(i) / static_cast<double>(count - 1))));
    if (m > out.back() && m < frames) out.push_back(m);
  }
  return out;
}

std::vector<double> alpha(const std::vector<double>& msd6, size_t frames, const std::vector<size_t>& at) {
  std::vector<double> out(at.size() * 3, std::nan(""));
  for (size_t i = 0; i < at.size(); ++i) {
    const size_t m = at[i];
    if (m == 0) continue;
    const size_t lo = std::max<size_t>(1, static_cast<size_t>(std::floor(static_cast<double>(m) / 1.2)));
    const size_t hi = std::min(frames - 1, static_cast<size_t>(std::ceil(static_cast<double>(m) * 1.2)));
    if (hi <= lo) continue;
    for (int d = 0; d < 3; ++d) {
      const double a = msd6[lo * 6 + d], b = msd6[hi * 6 + d];
      if (a > 0 && b > 0)
        out[i * 3 + d] = std::log(b / a) / std::log(static_cast<double>(hi) / static_cast<double>(lo));
    }
  }
  return out;
}

std::array<double, 3> window_exponent(const std::vector<double>& msd6, size_t lo, size_t hi) {
  std::array<double, 3> e{std::nan(""), std::nan(""), std::nan("")};
  if (lo < 1 || hi <= lo || (hi + 1) * 6 > msd6.size()) return e;
  for (size_t d = 0; d < 3; ++d) {
    const double a = msd6[lo * 6 + d], b = msd6[hi * 6 + d];
    if (a > 0 && b > 0) e[d] = std::log(b / a) / std::log(static_cast<double>(hi) / static_cast<double>(lo));
  }
  return e;
}

int check_window(const std::array<double, 3>& exponent, const std::array<bool, 3>& periodic) {
  int raised = 0;
  char buf[64];
  for (size_t d = 0; d < 3; ++d) {
    const std::string c(2, "xyz"[d]);
    std::snprintf(buf, sizeof buf, "%.3g", exponent[d]);
    if (exponent[d] > 1.6) {
      warn("advective, not diffusive: is the mean flow removed? M_" + c + " grows as lag^" + buf +
           " across the fit window (diffusion: 1); for a flow the box does not impose, unshear --mean-flow profile");
      ++raised;
    } else if (!periodic[d] && exponent[d] < 0.85) {
      warn("the MSD along " + c.substr(0, 1) + ", a bounded direction (walls), saturates: M_" + c + " grows as lag^" +
           buf + " across the fit window, so D_" + c + " is too low; fit an earlier window (--fit-time)");
      ++raised;
    } else if (exponent[d] > kDiffusiveExponent) {
      warn("not yet diffusive: M_" + c + " grows as lag^" + buf + " across the fit window (diffusion: 1), so D_" + c +
           " is biased high; fit a later window (--fit-strain, fit_strain=)");
      ++raised;
    }
  }
  return raised;
}

double frame_interval(const std::vector<double>& time) {
  const size_t t = time.size();
  if (t < 2) throw DataError("need at least 2 frames for a frame interval, found " + std::to_string(t));
  const double dt = (time.back() - time.front()) / static_cast<double>(t - 1);
  for (size_t k = 1; k < t; ++k)
    if (std::abs((time[k] - time[k - 1]) - dt) > 1e-6 * std::abs(dt))
      throw DataError("frames are not evenly spaced in time (frame " + std::to_string(k) + ")");
  return dt;
}

std::array<double, 2> window_time(const std::optional<std::array<double, 2>>& time,
                                  const std::optional<std::array<double, 2>>& strain, double rate) {
  if (time) return *time;
  const double r = std::abs(rate);
  if (!(r > 0)) throw std::invalid_argument("an unsheared run (rate 0) needs the diffusive window in lag time");
  const std::array<double, 2> s = strain ? *strain : kDefaultFitStrain;
  return {s[0] / r, s[1] / r};
}

std::array<size_t, 2> window_lags(const std::array<double, 2>& lag_time, double dt, size_t block_frames,
                                  size_t frames) {
  // Ends within 1e-6 of a frame land on it: a rate from a float32 box (MDAnalysis) is
  // ~1e-7 off, which must not move the window by a frame.
  const size_t lo = static_cast<size_t>(std::ceil(lag_time[0] / dt - 1e-6));
  const size_t hi = static_cast<size_t>(std::floor(lag_time[1] / dt + 1e-6));
  if (lo >= frames) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the diffusive window (lag time %.6g..%.6g) starts %zu frames of %.6g in, beyond "
                  "the run's %zu frames", lag_time[0], lag_time[1], lo, dt, frames);
    throw DataError(std::string(buf) + ": is the frame interval the MD time step? It is the time between frames "
                    "(steps between dumps x time step)");
  }
  if (lo < 1 || hi <= lo || hi >= (block_frames / 2) * 2 || hi >= frames)
    throw DataError("the diffusive window (lags " + std::to_string(lo) + ".." + std::to_string(hi) +
                    " frames) does not fit in a block of " + std::to_string(block_frames) + " frames");
  return {lo, hi};
}

std::vector<double> row_major(const Eigen::Matrix3d& m) {
  std::vector<double> v(9);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) v[static_cast<size_t>(3 * a + b)] = m(a, b);
  return v;
}

LagAxis lag_axis(const std::vector<size_t>& lags, size_t frames, double dt, double rate) {
  LagAxis ax;
  for (size_t m : lags) {
    ax.time.push_back(static_cast<double>(m) * dt);
    ax.strain.push_back(ax.time.back() * std::abs(rate));
    ax.origins.push_back(static_cast<int64_t>(frames - m));
  }
  return ax;
}

std::vector<double> tensors_at(const std::vector<double>& msd6, const std::vector<size_t>& lags) {
  std::vector<double> out;
  out.reserve(lags.size() * 9);
  for (size_t m : lags) {
    const std::vector<double> v = row_major(tensor(&msd6[m * 6]));
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

namespace {

Eigen::Matrix3d slope_fit(const std::vector<double>& msd6, double dt, size_t lo, size_t hi) {
  double st = 0, st2 = 0;
  double sy[6] = {}, sty[6] = {};
  const double n = static_cast<double>(hi - lo + 1);
  for (size_t m = lo; m <= hi; ++m) {
    const double t = static_cast<double>(m) * dt;
    st += t;
    st2 += t * t;
    for (size_t c = 0; c < 6; ++c) {
      sy[c] += msd6[m * 6 + c];
      sty[c] += t * msd6[m * 6 + c];
    }
  }
  const double den = n * st2 - st * st;
  double six[6];
  for (size_t c = 0; c < 6; ++c) six[c] = den > 0 ? 0.5 * (n * sty[c] - st * sy[c]) / den : std::nan("");
  return tensor(six);
}

struct Eig {
  Eigen::Vector3d values;
  Eigen::Matrix3d vectors;
};
Eig eigen_descending(const Eigen::Matrix3d& d) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d);
  Eig e;
  for (int i = 0; i < 3; ++i) {  // Eigen sorts ascending
    e.values[i] = es.eigenvalues()[2 - i];
    e.vectors.col(i) = es.eigenvectors().col(2 - i);
    // A sign convention so that blocks and runs compare: largest component positive.
    Eigen::Index k;
    e.vectors.col(i).cwiseAbs().maxCoeff(&k);
    if (e.vectors(k, i) < 0) e.vectors.col(i) *= -1;
  }
  return e;
}

}  // namespace

Fit fit(const msd::Result& r, double dt, size_t lo, size_t hi) {
  if (lo < 1 || hi < lo + 1 || hi >= r.frames) throw std::invalid_argument("fit window outside the lags");
  Fit f;
  f.lag_lo = lo;
  f.lag_hi = hi;
  f.D = slope_fit(r.full, dt, lo, hi);
  const Eig e = eigen_descending(f.D);
  f.eigenvalues = e.values;
  f.eigenvectors = e.vectors;
  f.anisotropy = anisotropy(e.values);
  if (hi >= r.block_frames || r.blocks.size() < 2) return f;
  const size_t nb = r.blocks.size();
  std::vector<Eigen::Matrix3d> Ds;
  std::vector<Eigen::Vector3d> evs;
  std::vector<double> an;
  for (const auto& b : r.blocks) {
    Ds.push_back(slope_fit(b, dt, lo, hi));
    const Eig eb = eigen_descending(Ds.back());
    evs.push_back(eb.values);
    an.push_back(anisotropy(eb.values));
  }
  auto sem = [&](auto get) {
    double mean = 0, ss = 0;
    for (size_t b = 0; b < nb; ++b) mean += get(b);
    mean /= static_cast<double>(nb);
    for (size_t b = 0; b < nb; ++b) ss += std::pow(get(b) - mean, 2);
    return std::sqrt(ss / static_cast<double>(nb - 1) / static_cast<double>(nb));
  };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) f.D_error(i, j) = sem([&](size_t b) { return Ds[b](i, j); });
    f.eigenvalues_error[i] = sem([&](size_t b) { return evs[b][i]; });
  }
  f.anisotropy_error = sem([&](size_t b) { return an[b]; });
  f.blocks = nb;
  f.block_D = std::move(Ds);
  return f;
}

}  // namespace grantraj::diffusion
