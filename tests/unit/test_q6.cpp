// Steinhardt q_l and the cell list under it: perfect lattices in orthogonal, tilted and
// primitive (one-atom) cells, an ideal gas against its analytic Q6 and q6, the cell
// list against a brute-force image sum in strongly tilted and tiny cells, and the
// spherical harmonics against std::sph_legendre.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "grantraj/cell_list.hpp"
#include "grantraj/error.hpp"
#include "grantraj/steinhardt.hpp"

using namespace grantraj;

namespace {

// Reference q6 of the perfect lattices, computed independently with scipy.special.sph_harm
// (double precision) from the neighbour shells; docs/physics.md h quotes them to 4 digits and
// freud's test constant for fcc is 0.57452416 (float32, 1e-7 below). A perfect lattice
// gives every particle the same bonds, so the only error is round-off (~1e-15): 1e-12.
constexpr double kFcc = 0.5745242597140697;    // 12 nn
constexpr double kHcp = 0.48476168522368324;   // 12 nn, ideal c/a = sqrt(8/3)
constexpr double kBcc14 = 0.5106882308569509;  // 8 + 6 nn
constexpr double kBcc8 = 0.6285393610547088;   // 8 nn
constexpr double kSc = 0.35355339059327373;    // 6 nn (= sqrt(2)/4)
constexpr double kIco = 0.6633249580710797;    // the centre of a 13-atom icosahedron
constexpr double kExact = 1e-12;

struct Config {
  Box box;
  std::vector<double> x;  // [N][3]
  size_t size() const { return x.size() / 3; }
};

Eigen::Matrix3d rows(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Matrix3d m;
  m.row(0) = a;
  m.row(1) = b;
  m.row(2) = c;
  return m;
}

// Every site of the crystal (Bravais rows `prim`, basis in fractional coordinates of
// prim) inside the cell whose rows `super` are lattice vectors, plus `shift`.
Config crystal(const Eigen::Matrix3d& prim, const std::vector<Eigen::Vector3d>& basis,
               const Eigen::Matrix3d& super, const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  const Eigen::Matrix3d m = super * prim.inverse();  // super = m prim, m integer
  EXPECT_LT((m - m.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-9)
      << "cell is not a lattice supercell";
  int lo[3], hi[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = hi[j] = 0;
    for (int i = 0; i < 3; ++i) {
      lo[j] += static_cast<int>(std::floor(std::min(0.0, m(i, j)))) - 1;
      hi[j] += static_cast<int>(std::ceil(std::max(0.0, m(i, j)))) + 1;
    }
  }
  Config c;
  c.box.edges = super;
  const Eigen::Matrix3d to_s = super.inverse();
  for (int i = lo[0]; i <= hi[0]; ++i)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (const auto& b : basis) {
          const Eigen::RowVector3d p = (Eigen::RowVector3d(i, j, k) + b.transpose()) * prim;
          const Eigen::RowVector3d s = p * to_s;
          if ((s.array() >= -1e-9).all() && (s.array() < 1 - 1e-9).all())
            for (int d = 0; d < 3; ++d) c.x.push_back(p[d] + shift[d]);
        }
  const double expect =
      std::abs(super.determinant() / prim.determinant()) * static_cast<double>(basis.size());
  EXPECT_EQ(static_cast<double>(c.size()), std::round(expect));
  return c;
}

// The same configuration rotated into LAMMPS's restricted form a = (Lx,0,0), b = (xy,Ly,0).
Config restricted(const Config& in) {
  const Eigen::Vector3d a = in.box.edges.row(0), b = in.box.edges.row(1);
  const Eigen::Vector3d e1 = a.normalized(), e2 = (b - b.dot(e1) * e1).normalized(), e3 = e1.cross(e2);
  const Eigen::Matrix3d rot = rows(e1, e2, e3);
  Config out;
  out.box.edges = in.box.edges * rot.transpose();
  out.box.edges(0, 1) = out.box.edges(0, 2) = out.box.edges(1, 2) = 0;  // exact zeros
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d x = rot * Eigen::Vector3d(in.x[3 * i], in.x[3 * i + 1], in.x[3 * i + 2]);
    for (int d = 0; d < 3; ++d) out.x.push_back(x[d]);
  }
  return out;
}

Eigen::Matrix3d cube(double n, double xy = 0, double xz = 0, double yz = 0) {
  return rows({n, 0, 0}, {xy, n, 0}, {xz, yz, n});
}
const std::vector<Eigen::Vector3d> kFccBasis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
const std::vector<Eigen::Vector3d> kBccBasis = {{0, 0, 0}, {0.5, 0.5, 0.5}};
const std::vector<Eigen::Vector3d> kOne = {{0, 0, 0}};
const double kC = std::sqrt(8.0 / 3.0);
const Eigen::Matrix3d kHexPrim = rows({1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0, 0, kC});
// With a2 at 60 degrees to a1 the B site is (1/3, 1/3, 1/2): 6 in-plane and 3 + 3
// out-of-plane neighbours, all at 1 for c/a = sqrt(8/3).
const std::vector<Eigen::Vector3d> kHcpBasis = {{0, 0, 0}, {1.0 / 3, 1.0 / 3, 0.5}};
const Eigen::Matrix3d kFccPrim = rows({0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0});

SteinhardtResult q6(const Config& c, size_t nn, double cutoff = 0) {
  SteinhardtOptions o;
  o.neighbours = nn;
  o.cutoff = cutoff;
  return steinhardt(c.box, c.x.data(), c.size(), o);
}

// Every particle and the global value equal `want`; and the 4-digit value of the issue to 1e-4.
void expect_lattice(const Config& c, size_t nn, double want, double doc, double cutoff = 0) {
  const auto r = q6(c, nn, cutoff);
  ASSERT_EQ(r.q.size(), c.size());
  double worst = 0;
  for (double q : r.q) worst = std::max(worst, std::abs(q - want));
  EXPECT_LT(worst, kExact) << "per-particle q6";
  EXPECT_NEAR(r.Q, want, kExact) << "global Q6";
  EXPECT_NEAR(r.q_mean, want, kExact);
  EXPECT_NEAR(r.Q, doc, 1e-4);
  if (cutoff == 0) {
    EXPECT_EQ(r.bonds_mean, static_cast<double>(nn));
  }
}

}  // namespace

TEST(SphericalHarmonics, MatchStdSphLegendre) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> dirs = {{0, 0, 1}, {0, 0, -2}, {1, 0, 0}, {0, -3, 0}, {0.1, 0, 1}};
  for (int k = 0; k < 50; ++k) dirs.emplace_back(g(rng), g(rng), g(rng));
  for (int l : {0, 1, 2, 4, 6, 8, 12, 20}) {
    SphericalHarmonics y(l);
    std::vector<std::complex<double>> out(l + 1);
    for (const auto& r : dirs) {
      y.evaluate(r, out.data());
      const double theta = std::acos(r.z() / r.norm()), phi = std::atan2(r.y(), r.x());
      for (int m = 0; m <= l; ++m) {
        const std::complex<double> want =
            std::sph_legendre(static_cast<unsigned>(l), static_cast<unsigned>(m), theta) *
            std::polar(1.0, m * phi);
        EXPECT_LT(std::abs(out[m] - want), 1e-13) << "l " << l << " m " << m;
      }
    }
  }
  // Near a pole std::sph_legendre loses sin(theta) (cos(1e-9) rounds to 1); ours keeps
  // it: Y_l1 / sin(theta) is smooth, so theta = 1e-9 and 1e-4 agree to O(theta^2).
  SphericalHarmonics y6(6);
  std::complex<double> a[7], b[7];
  y6.evaluate({1e-9, 0, 1}, a);
  y6.evaluate({1e-4, 0, 1}, b);
  EXPECT_NEAR(a[1].real() / 1e-9, b[1].real() / std::sin(std::atan(1e-4)), 1e-6);
  EXPECT_NE(a[1].real(), 0.0);
}

TEST(Steinhardt, FccCubicTiltedAndPrimitive) {
  expect_lattice(crystal(cube(1), kFccBasis, cube(3)), 12, kFcc, 0.5745);
  // freud's PERFECT_FCC_Q6 (float32 arithmetic there).
  EXPECT_NEAR(q6(crystal(cube(1), kFccBasis, cube(3)), 12).Q, 0.57452416, 2e-7);
  // Tilts that map the lattice onto itself: c = (xz, yz, L) with xz + yz an integer,
  // b = (xy, L, 0) with xy an integer. xz = Lx/2 exactly, and xz = 2.5 > Lx/2.
  expect_lattice(crystal(cube(1), kFccBasis, cube(4, 0, 2, 0)), 12, kFcc, 0.5745);
  // (Half-integer tilts are fcc but not simple-cubic vectors: built from the primitive cell.)
  expect_lattice(crystal(kFccPrim, kOne, cube(4, 1, 2.5, 0.5), {0.13, -0.27, 0.31}), 12, kFcc, 0.5745);
  expect_lattice(crystal(kFccPrim, kOne, cube(4, -3, -2.5, 1.5), {0.05, 0.05, 0.05}), 12, kFcc, 0.5745);
  // Cutoff between the first (0.707) and second (1) shells.
  expect_lattice(crystal(kFccPrim, kOne, cube(4, 1, 2.5, 0.5)), 0, kFcc, 0.5745, 0.85);
  // The rhombohedral primitive cell: one atom, all 12 neighbours are its own images
  // (the cell's widths, 0.577, are below the search radius). General and restricted forms.
  const Eigen::Matrix3d& fcc_prim = kFccPrim;
  const Config prim = crystal(fcc_prim, kOne, fcc_prim);
  ASSERT_FALSE(prim.box.is_restricted());
  expect_lattice(prim, 12, kFcc, 0.5745);
  const Config prim_r = restricted(prim);
  ASSERT_TRUE(prim_r.box.is_restricted());
  EXPECT_GT(prim_r.box.xy(), 0);
  EXPECT_GT(prim_r.box.xz(), 0);
  expect_lattice(prim_r, 12, kFcc, 0.5745);
  expect_lattice(prim_r, 0, kFcc, 0.5745, 0.85);
  // A primitive supercell 2x3x2 with its rhombohedral tilts.
  expect_lattice(restricted(crystal(fcc_prim, kOne,
                                    rows(2 * fcc_prim.row(0), 3 * fcc_prim.row(1), 2 * fcc_prim.row(2)))),
                 12, kFcc, 0.5745);
}

TEST(Steinhardt, HcpIdeal) {
  // Orthorhombic cell (a, sqrt3 a, c), no tilt.
  const Eigen::Matrix3d ortho =
      rows(4 * kHexPrim.row(0), 3 * (2 * kHexPrim.row(1) - kHexPrim.row(0)), 3 * kHexPrim.row(2));
  expect_lattice(crystal(kHexPrim, kHcpBasis, ortho, {0.1, 0.2, 0.3}), 12, kHcp, 0.4848);
  // The hexagonal supercell: xy = Lx/2; then also xz = 1 and xz = Lx/2 + 1/2 (with yz).
  const Eigen::Matrix3d hex = rows(4 * kHexPrim.row(0), 4 * kHexPrim.row(1), 3 * kHexPrim.row(2));
  const Config h = crystal(kHexPrim, kHcpBasis, hex);
  EXPECT_NEAR(h.box.xy(), h.box.lx() / 2, 1e-15);
  expect_lattice(h, 12, kHcp, 0.4848);
  Eigen::Matrix3d tilted = hex;
  tilted.row(2) += kHexPrim.row(0);
  expect_lattice(crystal(kHexPrim, kHcpBasis, tilted), 12, kHcp, 0.4848);
  tilted.row(2) += kHexPrim.row(0) + kHexPrim.row(1);  // xz = 2.5 > Lx/2, yz = sqrt3/2
  const Config t = crystal(kHexPrim, kHcpBasis, tilted, {-0.3, 0.1, 0.7});
  EXPECT_GT(t.box.xz(), t.box.lx() / 2);
  expect_lattice(t, 12, kHcp, 0.4848);
  // Cutoff between 1 and the next shell (sqrt2 = 1.414).
  expect_lattice(t, 0, kHcp, 0.4848, 1.2);
  // The 2-atom hexagonal cell itself (tiny: images of both atoms).
  expect_lattice(crystal(kHexPrim, kHcpBasis, kHexPrim), 12, kHcp, 0.4848);
}

TEST(Steinhardt, Bcc8And14) {
  const Config c = crystal(cube(1), kBccBasis, cube(4));
  expect_lattice(c, 14, kBcc14, 0.5107);
  expect_lattice(c, 8, kBcc8, 0.6285);
  // The two neighbour counts differ: only 14 gives the tabulated bcc value.
  EXPECT_GT(std::abs(q6(c, 8).Q - q6(c, 14).Q), 0.1);
  const Config t = crystal(cube(1), kBccBasis, cube(4, 1, 2, 3), {0.2, 0.3, 0.1});  // xz = Lx/2
  expect_lattice(t, 14, kBcc14, 0.5107);
  expect_lattice(t, 8, kBcc8, 0.6285);
  expect_lattice(t, 0, kBcc14, 0.5107, 1.2);  // shells 0.866, 1, 1.414
  const Eigen::Matrix3d bcc_prim = rows({-0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0.5, 0.5, -0.5});
  const Config p = restricted(crystal(bcc_prim, kOne, bcc_prim));
  expect_lattice(p, 14, kBcc14, 0.5107);
  expect_lattice(p, 8, kBcc8, 0.6285);
}

TEST(Steinhardt, SimpleCubic) {
  expect_lattice(crystal(cube(1), kOne, cube(5)), 6, kSc, 0.3536);
  expect_lattice(crystal(cube(1), kOne, cube(5, 1, 2, 3), {0.5, 0.5, 0.5}), 6, kSc, 0.3536);
  expect_lattice(crystal(cube(1), kOne, cube(5, 1, 3, 2)), 0, kSc, 0.3536, 1.2);
  // One atom in a unit cube: its 6 neighbours are its images at exactly the box length.
  expect_lattice(crystal(cube(1), kOne, cube(1)), 6, kSc, 0.3536);
  expect_lattice(crystal(cube(1), kOne, cube(1)), 0, kSc, 0.3536, 1.2);
}

TEST(Steinhardt, IcosahedronCentre) {
  Config c;
  c.box = Box::from_lammps(-10, 10, -10, 10, -10, 10);
  const double p = std::numbers::phi;
  c.x = {0, 0, 0};
  for (double s1 : {1.0, -1.0})
    for (double s2 : {1.0, -1.0})
      for (const Eigen::Vector3d& v :
           {Eigen::Vector3d(0, s1, s2 * p), Eigen::Vector3d(s1, s2 * p, 0), Eigen::Vector3d(s2 * p, 0, s1)})
        for (int d = 0; d < 3; ++d) c.x.push_back(v[d] / std::hypot(1.0, p));
  const auto r = q6(c, 12);
  EXPECT_NEAR(r.q[0], kIco, kExact);
  EXPECT_NEAR(r.q[0], 0.6633, 1e-4);
}

TEST(Steinhardt, InvariantUnderFlipPermutationAndThreads) {
  // A random dense-ish configuration in a cell with xz just above Lx/2 (LAMMPS's
  // flip frame) and the same points in the flipped cell xz - Lx: the same periodic
  // system, so the same q6 for every particle.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.02, 1.02);
  const Box a = Box::from_lammps(0, 7, 0, 7, 0, 7, 0, std::nextafter(3.5, 4.0), 0);
  const Box b = Box::from_lammps(0, 7, 0, 7, 0, 7, 0, std::nextafter(3.5, 4.0) - 7, 0);
  Config c{a, {}};
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d x = a.from_fractional({u(rng), u(rng), u(rng)});
    for (int d = 0; d < 3; ++d) c.x.push_back(x[d]);
  }
  const auto ra = q6(c, 12);
  Config cb = c;
  cb.box = b;
  const auto rb = q6(cb, 12);
  for (size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(ra.q[i], rb.q[i], 1e-12) << i;
  EXPECT_NEAR(ra.Q, rb.Q, 1e-12);
  // Reversed rows: the same per-particle values, Q to round-off.
  Config rev = c;
  for (size_t i = 0; i < c.size(); ++i)
    for (int d = 0; d < 3; ++d) rev.x[3 * i + d] = c.x[3 * (c.size() - 1 - i) + d];
  const auto rr = q6(rev, 12);
  for (size_t i = 0; i < c.size(); ++i) EXPECT_NEAR(rr.q[c.size() - 1 - i], ra.q[i], 1e-12);
  EXPECT_NEAR(rr.Q, ra.Q, 1e-13);
  // The same bits with 1 and with 3 threads (5000 particles: small frames run serially).
  const Box big = Box::from_lammps(0, 17, 0, 17, 0, 17, 0, 8.5, 0);
  Config many{big, {}};
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d x = big.from_fractional({u(rng), u(rng), u(rng)});
    for (int d = 0; d < 3; ++d) many.x.push_back(x[d]);
  }
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto r1 = q6(many, 12);
  omp_set_num_threads(3);
  const auto r3 = q6(many, 12);
  omp_set_num_threads(saved);
  EXPECT_EQ(r1.q, r3.q);
  EXPECT_EQ(r1.Q, r3.Q);
  EXPECT_EQ(r1.q_mean, r3.q_mean);
}

// An ideal gas (uniform points, independent). For q_lm(i) = (1/k) sum_j Y_lm(r_ij) the
// bond directions are uniform and, given the neighbour sets, independent except that a
// mutual pair (i in j's list and j in i's) enters twice with Y(-r) = Y(r) (l even):
//   E[Q6^2] = (1/N^2) sum over pairs of (w_ij + w_ji)^2, w = 1/N_b(i) if a bond
// = (1 + f)/(N k) for k nearest with f the fraction of bonds that are mutual, and
// 2/(N N_b) for a cutoff (all mutual). So Q6 ~ 1/sqrt(N N_b) up to sqrt(1+f) in [1, sqrt2].
// That neglects that a neighbour list depends on the neighbours' neighbours (j and k
// close to each other change N_b(j) or j's k-nearest list), an O(1/N_b) correlation:
// measured <Q6^2>/E = 0.965 +- 0.027 (12 nn) and 0.968 +- 0.027 (cutoff) over 200 seeds
// of N = 512 (0.94 and 0.93 +- 0.025 with N = 1000), so the test allows 0.15 around 1;
// the naive 1/(N N_b) would be off by the factor 1 + f = 1.7 (12 nn) or 2 (cutoff).
// Q6^2/E[Q6^2] is chi^2 with 2l+1 = 13 degrees of freedom over 13: spread sqrt(2/13) =
// 0.39 per seed, checked to 0.1 (the sample spread of 200 seeds is good to 0.02).
// Locally <q6(i)^2> = 1/N_b exactly (iid uniform bonds); <q6> for 12 such bonds is
// 0.28363 +- 0.00012 (Monte Carlo over 2e5 sets with scipy.special.sph_harm), so the
// local q6 of a gas is ~0.28, not small.
TEST(Steinhardt, IdealGas) {
  constexpr int kSeeds = 200;
  constexpr size_t kN = 512, kK = 12;
  const Box box = Box::from_lammps(0, 8, 0, 8, 0, 8, 2, 4, -1);  // density 1
  for (const bool cutoff : {false, true}) {
    std::vector<double> ratio, scaled;
    double q2k = 0, qsum = 0, count = 0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      std::mt19937_64 rng(1000 + seed);
      std::uniform_real_distribution<double> u(0, 1);
      Config c{box, {}};
      for (size_t i = 0; i < kN; ++i) {
        const Eigen::Vector3d x = box.from_fractional({u(rng), u(rng), u(rng)});
        for (int d = 0; d < 3; ++d) c.x.push_back(x[d]);
      }
      const double rc = 1.4;  // ~11.5 neighbours at density 1
      const auto r = cutoff ? q6(c, 0, rc) : q6(c, kK);
      // The prediction from this sample's neighbour lists.
      const CellList cl(box, c.x.data(), kN, cutoff ? rc : 1.5);
      std::vector<std::vector<uint32_t>> nb(kN);
      std::vector<Bond> bonds;
      for (size_t i = 0; i < kN; ++i) {
        bonds.clear();
        if (cutoff)
          cl.within(i, rc, bonds);
        else
          cl.nearest(i, kK, bonds);
        for (const Bond& b : bonds) nb[i].push_back(b.j);
        std::sort(nb[i].begin(), nb[i].end());
      }
      double e = 0;
      for (size_t i = 0; i < kN; ++i)
        for (uint32_t j : nb[i]) {
          const bool mutual = std::binary_search(nb[j].begin(), nb[j].end(), static_cast<uint32_t>(i));
          if (mutual && j < i) continue;  // the pair once
          const double w = 1.0 / static_cast<double>(nb[i].size()) +
                           (mutual ? 1.0 / static_cast<double>(nb[j].size()) : 0.0);
          e += w * w;
        }
      e /= static_cast<double>(r.counted) * static_cast<double>(r.counted);
      EXPECT_NEAR(r.Q_random * r.Q_random, e, 1e-12 * e) << "the library's baseline is this sum";
      ratio.push_back(r.Q * r.Q / e);
      scaled.push_back(r.Q * std::sqrt(static_cast<double>(kN) * r.bonds_mean));
      for (size_t i = 0; i < kN; ++i) {
        if (r.bonds[i] == 0) continue;  // a cutoff leaves ~e^-11.5 of them isolated
        q2k += r.q[i] * r.q[i] * r.bonds[i];
        qsum += r.q[i];
        ++count;
      }
      if (!cutoff) {
        EXPECT_EQ(r.isolated, 0u);
      }
    }
    double mean = 0, var = 0, smean = 0;
    for (double x : ratio) mean += x / kSeeds;
    for (double x : ratio) var += (x - mean) * (x - mean) / (kSeeds - 1);
    for (double x : scaled) smean += x / kSeeds;
    const double sd = std::sqrt(var);
    EXPECT_NEAR(sd, std::sqrt(2.0 / 13), 0.1) << "spread of Q6^2/E[Q6^2] over seeds (chi^2_13/13)";
    EXPECT_NEAR(mean, 1.0, 0.15) << (cutoff ? "cutoff" : "12 nearest");
    // Q6 sqrt(N N_b): ~sqrt(1 + f) in [1, sqrt2], allowing 4 standard errors of the seed
    // mean (0.27/sqrt(200) = 0.02 each) outside; no seed near fcc's 0.5745 sqrt(N N_b) = 45.
    EXPECT_GT(smean, 1.0 - 0.08);
    EXPECT_LT(smean, std::sqrt(2.0) + 0.08);
    EXPECT_LT(*std::max_element(scaled.begin(), scaled.end()), 3.0);
    // Local q6 of random bonds is NOT small.
    EXPECT_NEAR(q2k / count, 1.0, 0.01) << "<q6^2 N_b>";
    if (!cutoff) {
      EXPECT_NEAR(qsum / count, 0.28363, 0.002) << "<q6>, 12 random bonds";
    }
    std::printf(
        "ideal gas (%s): <Q6^2/E> = %.4f +- %.4f (sd %.3f), <Q6 sqrt(N N_b)> = %.4f, <q6^2 N_b> = %.4f, <q6> "
        "= %.4f\n",
        cutoff ? "cutoff 1.4" : "12 nn", mean, sd / std::sqrt(kSeeds), sd, smean, q2k / count, qsum / count);
  }
}

TEST(Steinhardt, DegenerateInput) {
  const Box box = Box::from_lammps(0, 5, 0, 5, 0, 5);
  SteinhardtOptions o;
  const auto empty = steinhardt(box, nullptr, 0, o);
  EXPECT_TRUE(empty.q.empty());
  EXPECT_TRUE(std::isnan(empty.Q));
  // Two particles at the same place: no bond direction.
  std::vector<double> x = {1, 1, 1, 2, 2, 2, 1, 1, 1, 3, 3, 3};
  EXPECT_THROW(steinhardt(box, x.data(), 4, o), DataError);
  // A cutoff below every distance: all isolated, q NaN, Q NaN.
  const std::vector<double> y = {1, 1, 1, 3, 3, 3};
  o.cutoff = 0.5;
  const auto iso = steinhardt(box, y.data(), 2, o);
  EXPECT_EQ(iso.isolated, 2u);
  EXPECT_TRUE(std::isnan(iso.q[0]) && std::isnan(iso.Q));
  // One particle, 12 nearest: its images (a simple cubic box: 6 at 5, then 12 at 5 sqrt2).
  o.cutoff = 0;
  o.neighbours = 6;
  EXPECT_NEAR(steinhardt(box, y.data(), 1, o).Q, kSc, kExact);
  Box flat = box;
  flat.edges(2, 2) = 0;
  EXPECT_THROW(steinhardt(flat, y.data(), 2, o), DataError);
  // A cutoff spanning ~1e9 images: a DataError out of the (parallel) loop, not a crash.
  o.cutoff = 5000;
  std::vector<double> many;
  for (int i = 0; i < 5000; ++i) many.insert(many.end(), {0.001 * i, 0.002 * i, 0.003 * i});
  EXPECT_THROW(steinhardt(box, many.data(), 5000, o), DataError);
  o.cutoff = 0;
  const std::vector<double> nan = {1, std::nan(""), 1};
  EXPECT_THROW(steinhardt(box, nan.data(), 1, o), DataError);
}

// ---- the cell list against a brute-force sum over images ----

namespace {

struct Found {
  uint32_t j;
  Eigen::Vector3d r;
};
// Images of one j can share a component exactly (i a + j b + k c with zero x), where
// round-off would order them either way: compare on a 1e-9 grid.
bool operator<(const Found& a, const Found& b) {
  if (a.j != b.j) return a.j < b.j;
  for (int d = 0; d < 3; ++d) {
    const auto x = std::llround(a.r[d] * 1e9), y = std::llround(b.r[d] * 1e9);
    if (x != y) return x < y;
  }
  return false;
}

// All images of all particles within rc of particle i: sum over enough shifts.
std::vector<Found> brute(const Box& box, const std::vector<double>& x, size_t i, double rc) {
  const auto w = box_widths(box);
  const int m = static_cast<int>(std::ceil(rc / std::min({w[0], w[1], w[2]}))) + 2;
  std::vector<Found> out;
  const Eigen::Vector3d xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  for (size_t j = 0; j < x.size() / 3; ++j)
    for (int a = -m; a <= m; ++a)
      for (int b = -m; b <= m; ++b)
        for (int c = -m; c <= m; ++c) {
          if (j == i && a == 0 && b == 0 && c == 0) continue;
          const Eigen::Vector3d r = Eigen::Vector3d(x[3 * j], x[3 * j + 1], x[3 * j + 2]) +
                                    box.edges.transpose() * Eigen::Vector3d(a, b, c) - xi;
          if (r.squaredNorm() < rc * rc) out.push_back({static_cast<uint32_t>(j), r});
        }
  std::sort(out.begin(), out.end());
  return out;
}

void compare_with_brute(const Box& box, const std::vector<double>& x, double rc, const std::string& what) {
  const size_t n = x.size() / 3;
  const CellList cl(box, x.data(), n, rc);
  // The covering condition the bins are built on: n_a bins of perpendicular width >= rc.
  for (int a = 0; a < 3; ++a) EXPECT_TRUE(cl.bins()[a] == 1 || cl.widths()[a] / cl.bins()[a] >= rc) << what;
  const auto w = box_widths(box);
  const double half = 0.5 * std::min({w[0], w[1], w[2]});
  std::vector<Bond> bonds;
  size_t total = 0, checked_mi = 0;
  for (size_t i = 0; i < n; ++i) {
    bonds.clear();
    cl.within(i, rc, bonds);
    std::vector<Found> got;
    for (const Bond& b : bonds) {
      got.push_back({b.j, b.r});
      EXPECT_NEAR(b.r2, b.r.squaredNorm(), 1e-12);
      // LAMMPS's minimum image gives the same vector for bonds below half the smallest width.
      if (b.r.norm() < half - 1e-9) {
        const Eigen::Vector3d d(x[3 * b.j] - x[3 * i], x[3 * b.j + 1] - x[3 * i + 1],
                                x[3 * b.j + 2] - x[3 * i + 2]);
        EXPECT_LT((minimum_image(box, d) - b.r).norm(), 1e-9) << what;
        ++checked_mi;
      }
    }
    std::sort(got.begin(), got.end());
    const auto want = brute(box, x, i, rc);
    ASSERT_EQ(got.size(), want.size()) << what << ", particle " << i;
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].j, want[k].j) << what;
      EXPECT_LT((got[k].r - want[k].r).norm(), 1e-9) << what;
    }
    total += got.size();
    // k nearest: the same distances as the brute-force list sorted.
    for (size_t k : {size_t{1}, size_t{12}}) {
      cl.nearest(i, k, bonds);
      const auto all = want.size() >= k ? want : brute(box, x, i, 3 * rc);
      std::vector<double> d2;
      for (const auto& f : all) d2.push_back(f.r.squaredNorm());
      std::sort(d2.begin(), d2.end());
      ASSERT_GE(d2.size(), k);
      ASSERT_EQ(bonds.size(), k);
      for (size_t q = 0; q < k; ++q) EXPECT_NEAR(bonds[q].r2, d2[q], 1e-9) << what << " nearest " << k;
    }
  }
  EXPECT_GT(total, 0u) << what;
  std::printf("%s: bins %d %d %d, %zu bonds, %zu checked against minimum_image\n", what.c_str(), cl.bins()[0],
              cl.bins()[1], cl.bins()[2], total, checked_mi);
}

std::vector<double> random_points(const Box& box, size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.05, 1.05);  // some outside the cell
  std::vector<double> x;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = box.from_fractional({u(rng), u(rng), u(rng)});
    for (int d = 0; d < 3; ++d) x.push_back(p[d]);
  }
  return x;
}

}  // namespace

TEST(CellList, MatchesBruteForceInStronglyTiltedCells) {
  // xz = Lx/2, just above it (a flip frame), 0.6 Lx; with xy and yz as well. The
  // perpendicular width along a* is then well below Lx: binning by Lx would miss bonds.
  for (double xz : {3.0, std::nextafter(3.0, 4.0), 3.6, -3.0}) {
    const Box box = Box::from_lammps(-1, 5, 2, 7, 0.5, 7.5, 1.3, xz, -1.1);
    EXPECT_LT(box_widths(box)[0], 0.95 * box.lx());
    const auto x = random_points(box, 150, 3);
    char name[64];
    std::snprintf(name, sizeof name, "xz %.17g", xz);
    compare_with_brute(box, x, 1.7, std::string(name) + ", rc 1.7");
    // floor(Lx / 1.9) = 3 but floor(w_a / 1.9) = 2: bins of Lx/3 would miss bonds.
    compare_with_brute(box, x, 1.9, std::string(name) + ", rc 1.9");
    if (xz > 0) {
      EXPECT_EQ(CellList(box, x.data(), 150, 1.9).bins()[0], 2);
    }
    compare_with_brute(box, x, 2.45, std::string(name) + ", rc 2.45");
  }
}

TEST(CellList, TinyCellsFindEveryImage) {
  // Cutoffs above the cell's size: every particle meets several images of each other
  // particle and of itself.
  const Box box = Box::from_lammps(0, 1.0, 0, 1.2, 0, 0.9, 0.3, 0.5, -0.2);
  const auto x = random_points(box, 5, 5);
  compare_with_brute(box, x, 2.5, "tiny cell, rc 2.5");
  compare_with_brute(box, x, 0.45, "tiny cell, rc 0.45");
  const auto one = random_points(box, 1, 6);
  compare_with_brute(box, one, 1.9, "one particle, rc 1.9");
  // A cutoff of 1000 cells: refused with a message, not a hang.
  std::vector<Bond> bonds;
  EXPECT_THROW(CellList(box, one.data(), 1, 1.0).within(0, 1000.0, bonds), DataError);
}

TEST(CellList, MinimumImageFollowsLammpsOrder) {
  // z first (by c, carrying xz and yz), then y (by b, carrying xy), then x.
  const Box box = Box::from_lammps(0, 10, 0, 8, 0, 6, 1, 3, -2);
  const Eigen::Vector3d d = minimum_image(box, {0.5, 0.5, 4.0});
  EXPECT_NEAR(d.z(), 4.0 - 6, 1e-15);
  EXPECT_NEAR(d.y(), 0.5 + 2, 1e-15);
  EXPECT_NEAR(d.x(), 0.5 - 3, 1e-15);
  // Ten c and one a away: (40.5, -23.5, 64) - 11 c - a = (-2.5, -1.5, -2).
  const Eigen::Vector3d far = minimum_image(box, {0.5 + 40, 0.5 - 24, 4.0 + 60});
  EXPECT_LT((far - Eigen::Vector3d(-2.5, -1.5, -2)).norm(), 1e-12);
  EXPECT_LE(std::abs(far.z()), 3.0);
  EXPECT_LE(std::abs(far.y()), 4.0);
  EXPECT_LE(std::abs(far.x()), 5.0);
}
