// The regime's warnings (docs/physics.md l): each triggered just past its threshold and
// not just below it, and nothing said for an unknown regime (an imported dump).
#include "grantraj/regime.hpp"

#include <gtest/gtest.h>

#include "grantraj/error.hpp"

using namespace grantraj;

namespace {

size_t warnings_from(const regime::Regime& r) {
  const size_t before = issued_warnings().size();
  regime::check(r, "D/(rate d^2)");
  return issued_warnings().size() - before;
}

regime::Regime hard_and_collisional() {
  regime::Regime r;
  r.inertial_number = 0.13;   // the paper's phi = 0.57 at rate 1e-3 (datasets/regime/rates.tsv)
  r.stiffness_number = 1.2e-4;
  r.mean_overlap = 3e-4;
  return r;
}

}  // namespace

TEST(Regime, NothingToSayForTheHardCollisionalRegime) {
  set_quiet(true);
  EXPECT_EQ(warnings_from(hard_and_collisional()), 0u);
  regime::Regime edge = hard_and_collisional();
  edge.inertial_number = regime::kQuasiStatic;  // at the thresholds: not past them
  edge.stiffness_number = regime::kSoft;
  EXPECT_EQ(warnings_from(edge), 0u);
}

TEST(Regime, QuasiStaticAndSoftEachWarn) {
  set_quiet(true);
  regime::Regime slow = hard_and_collisional();
  slow.inertial_number = 0.99 * regime::kQuasiStatic;
  ASSERT_EQ(warnings_from(slow), 1u);
  EXPECT_NE(issued_warnings().back().find("quasi-static"), std::string::npos);
  regime::Regime soft = hard_and_collisional();
  soft.stiffness_number = 1.9e-3;  // phi = 0.586 at rate 1e-3
  ASSERT_EQ(warnings_from(soft), 1u);
  EXPECT_NE(issued_warnings().back().find("p d/kn = 0.0019 > 0.001"), std::string::npos);
  soft.inertial_number = 1e-4;
  EXPECT_EQ(warnings_from(soft), 2u);
}

TEST(Regime, UnknownSaysNothing) {
  set_quiet(true);
  EXPECT_FALSE(regime::Regime{}.known());
  EXPECT_EQ(warnings_from(regime::Regime{}), 0u);
  EXPECT_EQ(regime::describe(hard_and_collisional()).rfind("inertial number I 0.13, stiffness p d/kn 0.00012", 0), 0u);
}
