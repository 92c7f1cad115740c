// Overlap-free initial states at any solid fraction up to 0.61: uniform random centres,
// overlaps removed by FIRE (overlap_relax.hpp), O(N). Deterministic for a seed: a
// portable generator, no std:: distributions.
#pragma once
#include <cstdint>

#include "grantraj/generator/scene.hpp"
#include "grantraj/generator/system.hpp"

namespace grantraj::gen {

struct PackingReport {
  double phi = 0;            //!< achieved solid fraction
  double min_gap = 0;        //!< smallest (r - r_i - r_j) / (r_i + r_j) over pairs
  int stages = 0;             //!< 1 (the overlap removal is one FIRE minimisation)
  int64_t iterations = 0;    //!< FIRE force evaluations
  double q6 = 0;             //!< global Steinhardt Q6 (12 nearest neighbours): ~0.57 would be fcc
};

//! Portable 64-bit generator (splitmix64) and the few draws the generator needs.
class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  uint64_t next();
  double uniform();   //!< [0, 1)
  double normal();    //!< standard normal (Box-Muller)
  uint64_t below(uint64_t n);  //!< [0, n)

 private:
  uint64_t state_;
};

//! Number of grains for the scene: phi L^3 / (pi <d^3> / 6), rounded.
size_t grain_count(const Scene& scene);
//! Subtracts the mass-weighted mean velocity from every grain: zero net momentum.
void remove_net_momentum(System& s);
//! Positions, radii, masses, and velocities (the stream profile rate (z - zlo) plus
//! Gaussian noise of rms rate * d_mean per component, its net momentum removed);
//! omega = 0, images 0, xz = 0.
System make_initial_state(const Scene& scene, PackingReport* report = nullptr);
//! The packing's velocities (as make_initial_state draws them) from rng, for the grains of s.
void draw_velocities(const Scene& scene, System& s, Random& rng);
//! Smallest (r - r_i - r_j) / (r_i + r_j) over pairs within 0.1 of contact (1e300: none);
//! negative where grains overlap. x wrapped into the cell.
double smallest_gap(const System& s);
//! Global Steinhardt Q6 of the centres (12 nearest neighbours); 0 for 12 grains or fewer.
double packing_q6(const System& s);

}  // namespace grantraj::gen
