// converge's targets and stopping rule (grantraj/convergence.hpp): parsing, a target
// checked against a result, and the next length (margin, least and most growth, budget).
#include <gtest/gtest.h>

#include <cmath>

#include "grantraj/convergence.hpp"
#include "grantraj/error.hpp"

using namespace grantraj;
namespace cv = grantraj::convergence;

TEST(Convergence, Targets) {
  const cv::Target a = cv::parse_target("D_yy=2%");
  EXPECT_EQ(a.name, "D_yy");
  EXPECT_TRUE(a.relative);
  EXPECT_DOUBLE_EQ(a.accuracy, 0.02);
  const cv::Target b = cv::parse_target("T=1e-3");
  EXPECT_FALSE(b.relative);
  EXPECT_DOUBLE_EQ(b.accuracy, 1e-3);
  EXPECT_EQ(cv::table_of("D_xz"), "diffusion");
  EXPECT_EQ(cv::table_of("G2_y"), "velocity");
  EXPECT_EQ(cv::table_of("E(k2)"), "spectrum");
  EXPECT_EQ(cv::table_of("xi"), "kinetic_theory");
  for (const char* bad : {"D_yy", "D_yy=", "=2%", "D_yy=0%", "D_yy=-1", "D_yy=2%%", "D_qq=2%", "Xi=2%", "T=abc"})
    EXPECT_THROW(cv::parse_target(bad), UsageError) << bad;
}

TEST(Convergence, CheckAndNextLength) {
  // 0.034 +- 4.7 % from strain 20 against 3 %: short; needs 20 (4.7/3)^2 = 49.1.
  const cv::Target t = cv::parse_target("D_yy=3%");
  const cv::Check c = cv::check(t, 20, 0.034, 0.034 * 0.047);
  EXPECT_FALSE(c.holds);
  EXPECT_NEAR(c.achieved, 0.047, 1e-12);
  EXPECT_NEAR(c.needed, 20 * std::pow(4.7 / 3, 2), 1e-9);
  EXPECT_TRUE(cv::check(t, 20, 0.034, 0.034 * 0.029).holds);
  EXPECT_TRUE(cv::check(cv::parse_target("T=0.01"), 20, 5.0, 0.009).holds);  // absolute
  const cv::Rule r;
  EXPECT_NEAR(cv::next_length(r, 20, {c.needed}, 200), 1.2 * c.needed, 1e-9);  // the margin
  EXPECT_DOUBLE_EQ(cv::next_length(r, 20, {10}, 200), 25);                   // at least 1.25 x
  EXPECT_DOUBLE_EQ(cv::next_length(r, 20, {1000}, 200), 80);                 // at most 4 x
  EXPECT_DOUBLE_EQ(cv::next_length(r, 20, {NAN}, 200), 80);                  // no prediction
  EXPECT_DOUBLE_EQ(cv::next_length(r, 190, {1000}, 200), 200);               // the budget
  EXPECT_DOUBLE_EQ(cv::next_length(r, 200, {1000}, 200), 200);               // spent
}
