// Steinhardt bond order (docs/physics.md h): per particle
//   q_lm(i) = (1/N_b(i)) sum_j Y_lm(r_ij / |r_ij|),   q_l(i) = sqrt(4 pi/(2l+1) sum_m |q_lm(i)|^2),
// the bonds r_ij going to the N nearest neighbours or to all within a cutoff, over the
// periodic images of the triclinic cell (CellList); and the global
//   Q_l = sqrt(4 pi/(2l+1) sum_m |<q_lm>|^2),   <q_lm> = average of q_lm(i) over particles.
// Perfect crystals (12 nn unless said): fcc 0.5745, hcp 0.4848, bcc 0.5107 (14 nn; 0.6285
// with 8), sc 0.3536 (6 nn). Disorder: local q_6 stays ~ 1/sqrt(N_b) (0.29 for 12 random
// bonds), only the global Q_6 falls, to order 1/sqrt(N N_b).
#pragma once
#include <Eigen/Dense>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "grantraj/box.hpp"

namespace grantraj {

//! Y_lm(theta, phi) for one l and m = 0..l, orthonormal on the sphere, with the
//! Condon-Shortley phase: Y_lm = std::sph_legendre(l, m, theta) e^{i m phi}
//! (Y_l,-m = (-1)^m conj Y_lm). The normalised associated Legendre functions come from
//! the stable upward recurrence in l (Numerical Recipes 3rd ed. 6.7), with sin^m(theta)
//! e^{i m phi} taken as ((x + i y)/r)^m: no trigonometric calls, no pole singularity.
class SphericalHarmonics {
 public:
  explicit SphericalHarmonics(int l);  //!< 0 <= l <= 128
  int l() const { return l_; }
  //! out[m] = Y_lm(r/|r|) for m = 0..l; r must not be zero.
  void evaluate(const Eigen::Vector3d& r, std::complex<double>* out) const;
  //! out[m] += Y_lm(r/|r|).
  void accumulate(const Eigen::Vector3d& r, std::complex<double>* out) const;

 private:
  int l_;
  std::vector<double> pmm_;    // P_mm / sin^m, normalised, m = 0..l
  std::vector<double> a_, b_;  // recurrence p_k = a_k x p_{k-1} - b_k p_{k-2}, per (m, k)
};

//! sqrt(4 pi/(2l+1) sum_{m=-l..l} |q_lm|^2) from the m = 0..l half (|q_l,-m| = |q_lm|).
double steinhardt_norm(int l, const std::complex<double>* qlm);

struct SteinhardtOptions {
  int l = 6;
  size_t neighbours = 12;        //!< the N_b nearest (images included) when cutoff is 0
  double cutoff = 0;             //!< > 0: every neighbour with |r| < cutoff instead (length)
  bool keep_qlm = false;         //!< return q_lm(i) as well
  const int64_t* ids = nullptr;  //!< particle ids for messages ([n]; rows if null)
};

struct SteinhardtResult {
  int l = 6;
  std::vector<double> q;                                //!< [N] q_l(i); NaN for a particle with no neighbour
  std::vector<uint32_t> bonds;                          //!< [N] N_b(i)
  std::vector<std::complex<double>> qlm;                //!< [N][l+1] q_lm(i), m = 0..l (keep_qlm)
  double Q = std::numeric_limits<double>::quiet_NaN();  //!< global Q_l
  double q_mean = std::numeric_limits<double>::quiet_NaN();      //!< mean of q_l(i)
  double q_std = std::numeric_limits<double>::quiet_NaN();       //!< its standard deviation over particles
  double bonds_mean = std::numeric_limits<double>::quiet_NaN();  //!< mean N_b over counted particles
  //! sqrt(E[Q_l^2]) for uniform, independent bond directions over these neighbour lists: the
  //! level of no order. sqrt(1 + f)/sqrt(N N_b) for N_b nearest with a fraction f of the bonds
  //! mutual (listed both ways), sqrt(2/(N N_b)) for a cutoff (even l).
  double Q_random = std::numeric_limits<double>::quiet_NaN();
  size_t counted = 0;   //!< particles with at least one neighbour (the averages run over these)
  size_t isolated = 0;  //!< particles with none (cutoff mode only)
};

//! q_l of every row of positions ([n][3], wrapped or not) in `box`; OpenMP over
//! particles, the same bits for any number of threads (sums run in row order).
//! Throws DataError when two particles coincide (a bond without a direction).
SteinhardtResult steinhardt(const Box& box, const double* positions, size_t n, const SteinhardtOptions& opt);

}  // namespace grantraj
