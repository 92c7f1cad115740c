#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "grantraj/error.hpp"
#include "grantraj/kinetic_theory.hpp"

using namespace grantraj::kt;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
const G0 kTorquato{G0Model::torquato, 0.64};
const G0 kCS{G0Model::carnahan_starling, 0.64};
const G0 kChialvo{G0Model::chialvo_sundaresan, 0.64};

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

// CS = 1 + 5/2 phi + 4 phi^2 + ...: at 1e-8 the phi^2 term is 4e-16, so a few ulps of 1.
TEST(G0, DiluteLimitIsOne) {
  for (const G0& m : {kTorquato, kCS, kChialvo})
    EXPECT_NEAR(g0(1e-8, m), 1 + 2.5e-8, 4 * kEps) << model_name(m.model);
}

// Hand values: CS(0.1) = 0.95/0.729 = 950/729, CS(0.3) = 0.85/0.343 = 850/343; a few ulps.
TEST(G0, CarnahanStarlingHandValues) {
  EXPECT_LT(rel(g0(0.1, kCS), 950.0 / 729.0), 4 * kEps);
  EXPECT_LT(rel(g0(0.3, kCS), 850.0 / 343.0), 4 * kEps);
  EXPECT_LT(rel(g0(0.3, kTorquato), 850.0 / 343.0), 4 * kEps);  // Torquato is CS below 0.49
}

// g_f = CS(0.49) = 0.755/0.51^3 = 755000/132651 = 5.691626900664149 (docs/physics.md g).
TEST(G0, TorquatoPrefactorAtFreezing) {
  EXPECT_NEAR(carnahan_starling(0.49), 5.691626900664, 1e-12);
  EXPECT_NEAR(g0(0.49, kTorquato), 5.691626900664, 1e-12);
}

// Across 0.49 +- 1e-12 the slope (about 30 per unit phi) moves g0 by ~1e-11 relative;
// a wrong prefactor would jump by O(1).
TEST(G0, TorquatoContinuousAtFreezing) {
  const double below = g0(0.49 - 1e-12, kTorquato), above = g0(0.49 + 1e-12, kTorquato);
  EXPECT_LT(std::abs(above - below) / below, 1e-9);
}

// Above freezing: g_f (0.64 - 0.49)/(0.64 - phi); at 0.55 that is g_f 5/3, at 0.6 g_f 15/4
// (the wrong copy in docs/physics.md g gives 1.92x the latter). Rounding of 0.64 - phi: ~1e-15.
TEST(G0, TorquatoDenseHandValues) {
  EXPECT_LT(rel(g0(0.55, kTorquato), 755000.0 / 132651.0 * 5 / 3), 1e-14);
  EXPECT_LT(rel(g0(0.6, kTorquato), 755000.0 / 132651.0 * 15 / 4), 1e-14);
}

// Torquato ~ 1/(phi_c - phi): gaps 1e-3 and 1e-4 give a ratio of exactly 10, up to the
// representation of phi (5.5e-17 absolute, so 5.5e-13 relative on a 1e-4 gap).
TEST(G0, TorquatoDivergesLikeInverseGap) {
  EXPECT_NEAR(g0(0.64 - 1e-4, kTorquato) / g0(0.64 - 1e-3, kTorquato), 10.0, 1e-10);
}

// C-S ~ 0.58 phi^2 gap^(-3/2): gaps 1e-4 and 1e-6 give 1000 (phi2/phi1)^2, less the
// regular CS part (14.6 against 2.4e5 at the wider gap: 6e-5 relative).
TEST(G0, ChialvoSundaresanDivergesLikeGapToThreeHalves) {
  const double p1 = 0.64 - 1e-4, p2 = 0.64 - 1e-6;
  EXPECT_NEAR(g0(p2, kChialvo) / g0(p1, kChialvo) / (1000 * (p2 / p1) * (p2 / p1)), 1.0, 1e-4);
}

// CS(0.55) = 0.725/0.091125 = 5800/729; 0.58 * 0.55^2 / 0.09^1.5 = 0.17545/0.027 = 3509/540.
TEST(G0, ChialvoSundaresanHandValue) {
  EXPECT_LT(rel(g0(0.55, kChialvo), 5800.0 / 729.0 + 3509.0 / 540.0), 1e-14);
}

TEST(G0, RejectsOutsideDomain) {
  for (const G0& m : {kTorquato, kCS, kChialvo}) {
    EXPECT_THROW(g0(0.0, m), grantraj::DataError);
    EXPECT_THROW(g0(-0.1, m), grantraj::DataError);
    EXPECT_THROW(g0(0.64, m), grantraj::DataError);
    EXPECT_THROW(g0(0.7, m), grantraj::DataError);
    EXPECT_THROW(g0(std::nan(""), m), grantraj::DataError);
  }
  EXPECT_THROW(g0(0.3, G0{G0Model::torquato, 0.45}), grantraj::DataError);  // phi_c below freezing
  EXPECT_THROW(g0(0.3, G0{G0Model::torquato, 1.2}), grantraj::DataError);
  EXPECT_NO_THROW(g0(0.586, G0{G0Model::torquato, 0.587}));
  EXPECT_THROW(g0(0.587, G0{G0Model::torquato, 0.587}), grantraj::DataError);
}

// e = 1: D_KT = sqrt(pi) d sqrt(T) / (16 phi g0) is Enskog's 3/(8 n d^2 g0) sqrt(T/pi),
// n = 6 phi/(pi d^3) (docs/physics.md g); the two differ only by rounding.
TEST(KineticDiffusivity, ElasticLimitIsFirstEnskog) {
  for (double phi : {0.05, 0.3, 0.49, 0.55, 0.6})
    for (double d : {1.0, 0.9, 2.5e-3})
      for (double t : {1e-6, 0.3, 4.0}) {
        const StatePoint s{phi, 1.0, d, kTorquato};
        const double n = 6 * phi / (std::numbers::pi * d * d * d);
        const double enskog = 3 / (8 * n * d * d * g0(phi, kTorquato)) * std::sqrt(t / std::numbers::pi);
        EXPECT_LT(rel(kt_diffusivity(s, t), enskog), 1e-14) << phi << " " << d << " " << t;
      }
}

// e -> 0: the prefactor sqrt(pi)/(8(1+e)) tends to sqrt(pi)/8, twice the elastic value;
// at e = 1e-12 the difference is 1e-12 relative.
TEST(KineticDiffusivity, InelasticLimitIsFinite) {
  const StatePoint s0{0.55, 1e-12, 1.0, kTorquato};
  const StatePoint s1{0.55, 1.0, 1.0, kTorquato};
  const double d0 = kt_diffusivity(s0, 0.01);
  EXPECT_TRUE(std::isfinite(d0));
  EXPECT_NEAR(d0 / kt_diffusivity(s1, 0.01), 2.0, 2 * 1e-12 + 1e-15);
  EXPECT_LT(rel(d0, std::sqrt(std::numbers::pi) / 8 * 0.1 / (0.55 * g0(0.55))), 2e-12);
}

TEST(KineticDiffusivity, RejectsBadArguments) {
  EXPECT_THROW(kt_diffusivity(StatePoint{0.55, 0.0, 1.0}, 0.01), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.55, 1.1, 1.0}, 0.01), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.55, -0.5, 1.0}, 0.01), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.55, 0.9, 0.0}, 0.01), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.55, 0.9, 1.0}, 0.0), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.64, 0.9, 1.0}, 0.01), grantraj::DataError);
  EXPECT_THROW(kt_diffusivity(StatePoint{0.0, 0.9, 1.0}, 0.01), grantraj::DataError);
}

// First-order propagation against central differences of xi(D, T): with steps 1e-5
// relative the truncation error is ~1e-10 and rounding ~eps/1e-5 = 2e-11.
TEST(KineticRatio, ErrorMatchesFiniteDifferences) {
  const StatePoint s{0.57, 0.7, 1.0, kTorquato};
  const Estimate dyy{3.2e-5, 4e-6}, t{2.5e-6, 3e-7};
  const Estimate xi = kt_ratio(dyy, t, s);
  auto f = [&](double dv, double tv) { return dv / kt_diffusivity(s, tv); };
  const double hd = 1e-5 * dyy.value, ht = 1e-5 * t.value;
  const double dfd = (f(dyy.value + hd, t.value) - f(dyy.value - hd, t.value)) / (2 * hd);
  const double dft = (f(dyy.value, t.value + ht) - f(dyy.value, t.value - ht)) / (2 * ht);
  EXPECT_LT(rel(xi.value, f(dyy.value, t.value)), 4 * kEps);
  EXPECT_LT(rel(xi.error, std::hypot(dfd * dyy.error, dft * t.error)), 1e-8);
}

// D_yy = 0 (no mass transport) must still give a finite error: sigma_D / D_KT.
TEST(KineticRatio, ZeroDiffusivityKeepsItsError) {
  const StatePoint s{0.5, 0.9, 1.0, kTorquato};
  const Estimate xi = kt_ratio({0.0, 1e-6}, {1e-4, 1e-5}, s);
  EXPECT_EQ(xi.value, 0.0);
  EXPECT_LT(rel(xi.error, 1e-6 / kt_diffusivity(s, 1e-4)), 4 * kEps);
}

// D_KT's own error comes from T alone: sqrt(T) gives sigma_T/(2T) relative.
TEST(KineticDiffusivity, ErrorFromTemperature) {
  const StatePoint s{0.5, 0.9, 1.0, kTorquato};
  const Estimate d = kt_diffusivity(s, Estimate{4e-4, 4e-5});
  EXPECT_LT(rel(d.error / d.value, 0.05), 4 * kEps);
}

namespace {
TensorEstimate sample_tensor() {
  TensorEstimate d;
  d.value = {2e-4, 0, -3e-5, 0, 8e-5, 0, -3e-5, 0, 1.2e-4};
  d.error = {2e-5, 1e-6, 4e-6, 1e-6, 9e-6, 1e-6, 4e-6, 1e-6, 1e-5};
  return d;
}
}  // namespace

// gdot = 1e-3 (sign ignored), d = 1: D/(gdot d^2) is D * 1000 exactly up to rounding.
TEST(Scaling, ShearScale) {
  const auto d = sample_tensor();
  const auto s = over_shear_scale(d, -1e-3, 1.0);
  EXPECT_LT(rel(s.value[0], 0.2), 4 * kEps);
  EXPECT_LT(rel(s.value[2], -0.03), 4 * kEps);
  EXPECT_LT(rel(s.error[4], 9e-3), 4 * kEps);
  EXPECT_THROW(over_shear_scale(d, 0.0, 1.0), grantraj::DataError);
}

// T = 4e-6, d = 2: scale d sqrt(T) = 4e-3; error sqrt(sD^2 + (D sT/(2T))^2)/scale.
TEST(Scaling, TemperatureScale) {
  const auto d = sample_tensor();
  const Estimate t{4e-6, 4e-7};
  const auto s = over_temperature_scale(d, t, 2.0);
  EXPECT_LT(rel(s.value[0], 2e-4 / 4e-3), 4 * kEps);
  EXPECT_LT(rel(s.error[0], std::sqrt(2e-5 * 2e-5 + 1e-5 * 1e-5) / 4e-3), 4 * kEps);
  EXPECT_LT(rel(s.error[1], 1e-6 / 4e-3), 4 * kEps);  // D_xy = 0: its own error only
}

// tr D / 3 = (2e-4 + 8e-5 + 1.2e-4)/3 = 4e-4/3; over 0.05 * 1e-3 * 1 it is 8/3.
TEST(Scaling, EmpiricalRatio) {
  const auto r = empirical_ratio(sample_tensor(), 1e-3, 1.0);
  EXPECT_LT(rel(r.value, 8.0 / 3.0), 4 * kEps);
  EXPECT_LT(rel(r.error, std::sqrt(4e-10 + 81e-12 + 1e-10) / 3 / 5e-5), 4 * kEps);
}

// compare() is the functions above together; D_yy = 8e-5 against D_KT by hand (e = 1,
// d = 1: sqrt(pi) sqrt(T) / (16 phi g0)).
TEST(Scaling, CompareBundlesTheRatios) {
  const StatePoint s{0.3, 1.0, 1.0, kCS};
  const auto c = compare(s, sample_tensor(), Estimate{4e-6, 0.0}, 1e-3);
  const double dkt = std::sqrt(std::numbers::pi) * 2e-3 / (16 * 0.3 * (850.0 / 343.0));
  EXPECT_LT(rel(c.g0, 850.0 / 343.0), 4 * kEps);
  EXPECT_LT(rel(c.d_kt.value, dkt), 1e-14);
  EXPECT_LT(rel(c.xi.value, 8e-5 / dkt), 1e-14);
  EXPECT_LT(rel(c.xi.error, 9e-6 / dkt), 1e-14);  // sigma_T = 0: sigma_D / D_KT
  EXPECT_LT(rel(c.empirical.value, 8.0 / 3.0), 4 * kEps);
}

// 8 unit spheres in a 4^3 cell: 8 (pi/6) / 64 = pi/48.
TEST(Scaling, SolidFraction) {
  EXPECT_LT(rel(solid_fraction(std::vector<double>(8, 1.0), 64.0), std::numbers::pi / 48), 4 * kEps);
  EXPECT_THROW(solid_fraction({1.0}, 0.0), grantraj::DataError);
}

// (tr D/3)/(0.05 gdot d^2) outside 0.1..10 warns (the 161: advection left in D).
TEST(KineticTheory, EmpiricalRatioGuard) {
  EXPECT_FALSE(check_empirical_ratio(0.92));
  EXPECT_FALSE(check_empirical_ratio(0.1));
  EXPECT_TRUE(check_empirical_ratio(161));
  EXPECT_TRUE(check_empirical_ratio(0.05));
}
