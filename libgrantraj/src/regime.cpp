#include "grantraj/regime.hpp"

#include <cstdio>

#include "grantraj/error.hpp"

namespace grantraj::regime {
namespace {
std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

void check(const Regime& r, const std::string& what) {
  if (!r.known()) return;
  if (r.inertial_number < kQuasiStatic)
    warn("inertial number I = " + g3(r.inertial_number) + " < " + g3(kQuasiStatic) +
         ": a quasi-static flow, whose stresses no longer scale as rate^2, so " + what +
         " may depend on the rate (docs/physics.md l)");
  if (r.stiffness_number > kSoft)
    warn("stiffness number p d/kn = " + g3(r.stiffness_number) + " > " + g3(kSoft) + " (mean overlap " +
         g3(r.mean_overlap) + " d): the contact stiffness, not only the collisions, sets the stresses, so " + what +
         " are not the hard-grain values; use a stiffer contact or a slower rate (docs/physics.md l)");
}

std::string describe(const Regime& r) {
  return "inertial number I " + g3(r.inertial_number) + ", stiffness p d/kn " + g3(r.stiffness_number) +
         ", p/(rho d^2 rate^2) " + g3(r.scaled_pressure) + ", overlap/d mean " + g3(r.mean_overlap) + ", largest " +
         g3(r.max_overlap);
}

}  // namespace grantraj::regime
