#include "grantraj/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "grantraj/error.hpp"

namespace grantraj {
namespace {

// floor(t / n) for n > 0 (C++ division truncates towards zero).
int floor_div(int t, int n) { return t >= 0 ? t / n : -((-t + n - 1) / n); }

// Bins are made this much wider than the bin radius, so a query of that radius needs
// only one bin either side even when rounding moves a point across a bin edge.
constexpr double kBinSlack = 1e-9;

}  // namespace

std::array<double, 3> box_widths(const Box& box) {
  const Eigen::Vector3d a = box.edges.row(0), b = box.edges.row(1), c = box.edges.row(2);
  const double v = std::abs(a.dot(b.cross(c)));
  return {v / b.cross(c).norm(), v / c.cross(a).norm(), v / a.cross(b).norm()};
}

Eigen::Vector3d minimum_image(const Box& box, Eigen::Vector3d d) {
  if (!box.is_restricted()) {
    const Eigen::Matrix3d et = box.edges.transpose();
    Eigen::Vector3d s = et.partialPivLu().solve(d);
    for (int k = 0; k < 3; ++k) s[k] -= std::round(s[k]);
    return et * s;
  }
  // Domain::minimum_image's order: z (by c), then y (by b), then x (by a). A far
  // displacement is first brought within one length (trunc), then LAMMPS's test
  // |d| > L/2 decides the last shift, so the result matches its while loops.
  for (int ax = 2; ax >= 0; --ax) {
    const double len = box.edges(ax, ax);
    const Eigen::Vector3d e = box.edges.row(ax).transpose();
    if (!(std::abs(d[ax]) > 0.5 * len)) continue;
    d -= std::trunc(d[ax] / len) * e;
    if (d[ax] > 0.5 * len)
      d -= e;
    else if (d[ax] < -0.5 * len)
      d += e;
  }
  return d;
}

CellList::CellList(const Box& box, const double* positions, size_t n, double bin_radius)
    : edges_(box.edges), bin_radius_(bin_radius) {
  if (!(bin_radius > 0) || !std::isfinite(bin_radius))
    throw std::invalid_argument("CellList: the bin radius must be positive and finite");
  const double volume = std::abs(box.edges.determinant());
  if (!(volume > 0) || !std::isfinite(volume) || !box.edges.allFinite())
    throw DataError(
        "the cell is degenerate (zero volume or non-finite edges); a neighbour search needs a 3-D periodic "
        "cell");
  if (n >= std::numeric_limits<uint32_t>::max())
    throw DataError("too many particles for the neighbour search (" + std::to_string(n) + ")");
  width_ = box_widths(box);

  // Bins per axis: as many as fit with a width >= the bin radius, but no more bins in
  // all than ~2 per particle, so memory and the empty-bin scan stay linear in N.
  const double max_bins = std::max(64.0, 2.0 * static_cast<double>(n));
  std::array<double, 3> nb{};
  for (int a = 0; a < 3; ++a)
    nb[a] = std::clamp(std::floor(width_[a] / (bin_radius * (1 + kBinSlack))), 1.0, 1e6);
  if (nb[0] * nb[1] * nb[2] > max_bins) {
    const double f = std::cbrt(max_bins / (nb[0] * nb[1] * nb[2]));
    for (double& x : nb) x = std::max(1.0, std::floor(x * f));
    while (nb[0] * nb[1] * nb[2] > max_bins) *std::max_element(nb.begin(), nb.end()) -= 1;
  }
  for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(nb[a]);

  // Fractional coordinates wrapped into [0, 1): the positions may sit just outside.
  const Eigen::Matrix3d et = box.edges.transpose();
  const Eigen::Matrix3d inv = et.inverse();
  std::vector<Eigen::Vector3d> s(n);
  std::vector<uint32_t> bin(n);
  bin_of_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    if (!x.allFinite()) throw DataError("the position of row " + std::to_string(i) + " is not finite");
    Eigen::Vector3d f = inv * (x - box.origin);
    for (int a = 0; a < 3; ++a) {
      f[a] -= std::floor(f[a]);
      if (f[a] >= 1) f[a] = 0;  // -1e-17 wraps to 1 - 1e-17, which rounds to 1
      bin_of_[i][a] = std::min(n_[a] - 1, static_cast<int>(f[a] * n_[a]));
    }
    s[i] = f;
    bin[i] = static_cast<uint32_t>((bin_of_[i][0] * n_[1] + bin_of_[i][1]) * n_[2] + bin_of_[i][2]);
  }

  // Counting sort by bin, stable in the row order: the enumeration order is fixed.
  const size_t nbins = static_cast<size_t>(n_[0]) * n_[1] * n_[2];
  start_.assign(nbins + 1, 0);
  for (size_t i = 0; i < n; ++i) ++start_[bin[i] + 1];
  for (size_t b = 0; b < nbins; ++b) start_[b + 1] += start_[b];
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  x_.resize(n);
  index_.resize(n);
  slot_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = fill[bin[i]]++;
    x_[k] = et * s[i];
    index_[k] = static_cast<uint32_t>(i);
    slot_[i] = k;
  }
}

std::array<int, 3> CellList::reach(double radius) const {
  std::array<int, 3> m{};
  // The tiny factor keeps the count conservative against rounding of R n / w.
  for (int a = 0; a < 3; ++a) m[a] = static_cast<int>(std::ceil(radius * n_[a] / width_[a] * (1 + 1e-12)));
  return m;
}

void CellList::within(size_t i, double radius, std::vector<Bond>& out) const {
  const auto m = reach(radius);
  // A radius far above the cell's size would visit an absurd number of images.
  const double visits = (2.0 * m[0] + 1) * (2.0 * m[1] + 1) * (2.0 * m[2] + 1);
  if (visits > 1e7)
    throw DataError("a neighbour search radius of " + std::to_string(radius) +
                    " spans too many periodic images of a cell " + "of widths " + std::to_string(width_[0]) +
                    ", " + std::to_string(width_[1]) + ", " + std::to_string(width_[2]) +
                    " (lower the cutoff or the number of neighbours)");
  const auto& b = bin_of_[i];
  const Eigen::Vector3d xi = x_[slot_[i]];
  const double r2max = radius * radius;
  const Eigen::Vector3d ea = edges_.row(0), eb = edges_.row(1), ec = edges_.row(2);
  // Each offset t = b + d is a distinct (bin, image) pair, so no image is seen twice
  // even when the reach exceeds the number of bins (small cells).
  for (int d0 = -m[0]; d0 <= m[0]; ++d0) {
    const int t0 = b[0] + d0, s0 = floor_div(t0, n_[0]), c0 = t0 - s0 * n_[0];
    for (int d1 = -m[1]; d1 <= m[1]; ++d1) {
      const int t1 = b[1] + d1, s1 = floor_div(t1, n_[1]), c1 = t1 - s1 * n_[1];
      for (int d2 = -m[2]; d2 <= m[2]; ++d2) {
        const int t2 = b[2] + d2, s2 = floor_div(t2, n_[2]), c2 = t2 - s2 * n_[2];
        const Eigen::Vector3d shift = s0 * ea + s1 * eb + s2 * ec;
        const bool home = s0 == 0 && s1 == 0 && s2 == 0;
        const size_t cell = (static_cast<size_t>(c0) * n_[1] + c1) * n_[2] + c2;
        for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
          if (home && index_[k] == i) continue;
          const Eigen::Vector3d r = x_[k] + shift - xi;
          const double r2 = r.squaredNorm();
          if (r2 < r2max) out.push_back(Bond{r, r2, index_[k], {s0, s1, s2}});
        }
      }
    }
  }
}

void CellList::nearest(size_t i, size_t k, std::vector<Bond>& out) const {
  out.clear();
  if (k == 0) return;
  // Terminates: the images of i alone fill any sphere as it grows.
  for (double radius = bin_radius_;; radius *= 1.5) {
    out.clear();
    within(i, radius, out);
    if (out.size() >= k) break;
  }
  std::partial_sort(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(k), out.end(),
                    [](const Bond& x, const Bond& y) {
                      if (x.r2 != y.r2) return x.r2 < y.r2;
                      if (x.j != y.j) return x.j < y.j;
                      return x.image < y.image;
                    });
  out.resize(k);
}

}  // namespace grantraj
