// The lees-edwards shear method against known answers: forces across the z boundary see
// the offset of the current time (fix deform's see the previous step's), the offset is
// gamma_dot Lz t at every step through many re-basings, unwrapped motion is continuous,
// and written positions lie in the orthogonal box.
#include <gtest/gtest.h>

#include <cmath>

#include "grantraj/generator/cell_math.hpp"
#include "grantraj/generator/engine.hpp"
#include "grantraj/generator/plan.hpp"
#include "generator_fixtures.hpp"

using namespace grantraj::gen;

namespace {

constexpr double kL = 4;

// Two unit grains overlapping by 0.1 across the z faces: A at the top, B at the bottom.
System straddling_pair() {
  return fixtures::unit_grains(kL, {2.0, 2.0, kL - 0.45, 2.0, 2.0, 0.45}, std::vector<double>(6, 0.0));
}

ContactModel elastic() {  // e_n = 1, mu = 0: F = kn (r_i + r_j - r) n, no history
  ContactModel m;
  m.kn = 1;
  m.mu = 0;
  m.gamma_n = 0;
  m.dt = 0.01;
  return m;
}

// The Hooke force on A from B's image above it, for a tilt xz.
double force_x_on_a(const System& s, double xz) {
  const double dx = s.x[0] - (s.x[3] + xz), dy = s.x[1] - s.x[4], dz = s.x[2] - (s.x[5] + kL);
  const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
  return (1.0 - r) * dx / r;
}

}  // namespace

TEST(LeesEdwards, ForcesSeeTheOffsetOfTheCurrentStep) {
  const double rate = 0.5;  // large, so that one step's tilt is well above round-off
  for (ShearMethod method : {ShearMethod::lees_edwards, ShearMethod::deform}) {
    System s = straddling_pair();
    Engine e(elastic(), rate, 0.2, s, RebuildRule::sheared, method);
    e.begin_segment(10);
    e.step();
    const double now = rate * kL * s.time, before = rate * kL * (s.time - 0.01);
    // Lees-Edwards: the tilt of t_1; fix deform: forces at step n see the tilt of n - 1.
    const double expect = force_x_on_a(s, method == ShearMethod::lees_edwards ? now : before);
    const double other = force_x_on_a(s, method == ShearMethod::lees_edwards ? before : now);
    EXPECT_NEAR(s.f[0], expect, 1e-14) << (method == ShearMethod::lees_edwards ? "lees-edwards" : "deform");
    // The two differ by about kn * gamma_dot Lz dt / 2 = 1e-2: the check can tell them apart.
    EXPECT_GT(std::fabs(expect - other), 1e-3);
    EXPECT_NEAR(s.f[3], -s.f[0], 1e-15);
  }
}

TEST(LeesEdwards, OffsetIsExactThroughManyRebasingsAndMotionIsContinuous) {
  // A dilute gas of 27 grains on a lattice with random-ish velocities, sheared hard
  // enough for 30 re-basings in 6000 steps.
  std::vector<double> x, v;
  for (int i = 0; i < 27; ++i) {
    x.insert(x.end(), {0.3 + 1.3 * (i % 3), 0.3 + 1.3 * ((i / 3) % 3), 0.3 + 1.3 * (i / 9)});
    v.insert(v.end(), {0.01 * std::sin(i), 0.01 * std::cos(3 * i), 0.02 * std::sin(7 * i)});
  }
  System s = fixtures::unit_grains(kL, x, v);
  const double rate = 30 * kL / (kL * 6000 * 0.01);  // offset = rate Lz t = 30 Lx after 6000 steps
  Engine e(elastic(), rate, 0.2, s, RebuildRule::sheared, ShearMethod::lees_edwards);
  e.begin_segment(6000);
  auto unwrapped = [&](size_t i, int k) {
    const int32_t* img = &s.image[3 * i];
    return s.x[3 * i + k] + (k == 0 ? img[0] * kL + img[2] * s.cell.xz : k == 1 ? img[1] * kL : img[2] * kL);
  };
  std::vector<double> prev(81);
  for (size_t i = 0; i < 27; ++i)
    for (int k = 0; k < 3; ++k) prev[3 * i + k] = unwrapped(i, k);
  double worst_offset = 0, worst_jump = 0;
  for (int n = 0; n < 6000; ++n) {
    e.step();
    worst_offset = std::max(worst_offset, std::fabs(s.offset - rate * kL * s.time));
    ASSERT_LE(std::fabs(s.cell.xz), 0.5 * kL + 1e-12);
    ASSERT_NEAR(s.offset, s.cell.xz + static_cast<double>(s.flips) * kL, 1e-12);
    for (size_t i = 0; i < 27; ++i)
      for (int k = 0; k < 3; ++k) {
        const double u = unwrapped(i, k);
        // The unwrapped x streams with the image velocity, vx + iz gamma_dot Lz.
        worst_jump = std::max(worst_jump, std::fabs(u - prev[3 * i + k]));
        prev[3 * i + k] = u;
      }
  }
  EXPECT_EQ(s.flips, 30);
  EXPECT_LT(worst_offset, 1e-12);
  // Per step a grain moves |v| dt plus iz gamma_dot Lz dt: at most a few 1e-2 here,
  // where a missed shift at a re-basing or a wrap would jump by Lx = 4.
  EXPECT_LT(worst_jump, 0.1);
}

TEST(LeesEdwards, WrapOrthogonalKeepsTheUnwrappedPosition) {
  Cell c;
  for (double& l : c.L) l = kL;
  c.xz = 1.7;
  for (double x0 : {-3.9, -0.1, 0.0, 1.0, 3.99, 4.0, 5.5, 9.0}) {
    double x[3] = {x0, -0.5, 2.0};
    int32_t img[3] = {2, -1, 3};
    const double before = x[0] + img[0] * kL + img[2] * c.xz, before_y = x[1] + img[1] * kL;
    wrap_orthogonal(c, x, img);
    EXPECT_GE(x[0], 0.0);
    EXPECT_LT(x[0], kL);
    EXPECT_GE(x[1], 0.0);
    EXPECT_LT(x[1], kL);
    EXPECT_NEAR(x[0] + img[0] * kL + img[2] * c.xz, before, 1e-12);
    EXPECT_NEAR(x[1] + img[1] * kL, before_y, 1e-12);
    EXPECT_EQ(img[2], 3);
  }
}

TEST(LeesEdwards, PlanHasNoSegmentsAtFlips) {
  Scene sc;
  sc.L = 10;
  sc.shear_rate = 1e-3;
  sc.dt = 0.02;
  sc.prep_strain = 1;
  sc.prod_strain = 5;  // 6 strain units: deform's plan cuts at each of the 6 flips
  sc.method = ShearMethod::deform;
  EXPECT_EQ(make_plan(sc).segments.size(), 8u);
  sc.method = ShearMethod::lees_edwards;
  const Plan p = make_plan(sc);
  ASSERT_EQ(p.segments.size(), 2u);
  EXPECT_EQ(p.segments[0].steps, p.prep_steps);
  EXPECT_EQ(p.segments[1].steps, p.prod_steps);
}
