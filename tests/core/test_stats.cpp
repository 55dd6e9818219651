// Wilson score interval on worked values, computed independently from the formula
// (centre (p + z^2/2n) / (1 + z^2/n), half-width z/(1 + z^2/n) sqrt(p(1-p)/n + z^2/4n^2)).
#include <crease/error.hpp>
#include <crease/stats.hpp>
#include <gtest/gtest.h>

using crease::wilson_interval;

TEST(WilsonInterval, MatchesWorkedValues) {
  auto [lo, hi] = wilson_interval(5, 10);
  EXPECT_NEAR(lo, 0.2366, 1e-4);
  EXPECT_NEAR(hi, 0.7634, 1e-4);
  std::tie(lo, hi) = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.2775, 1e-4);
  std::tie(lo, hi) = wilson_interval(10, 10);
  EXPECT_NEAR(lo, 0.7225, 1e-4);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  std::tie(lo, hi) = wilson_interval(76, 100);  // the paper's overall figure
  EXPECT_NEAR(lo, 0.6677, 1e-4);
  EXPECT_NEAR(hi, 0.8331, 1e-4);
}

TEST(WilsonInterval, NoTrialsSayNothingAndBadCountsAreRefused) {
  auto [lo, hi] = wilson_interval(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
  EXPECT_THROW(wilson_interval(3, 2), crease::Error);
  EXPECT_THROW(wilson_interval(-1, 2), crease::Error);
}

// Exact binomial tails worked by hand: 2 * sum_{i<=k} C(n,i) / 2^n.
TEST(SignTest, MatchesWorkedValues) {
  EXPECT_NEAR(crease::sign_test_p(0, 5), 2.0 / 32, 1e-12);
  EXPECT_NEAR(crease::sign_test_p(5, 0), 2.0 / 32, 1e-12);
  EXPECT_NEAR(crease::sign_test_p(1, 3), 2.0 * (1 + 4) / 16, 1e-12);              // 0.625
  EXPECT_NEAR(crease::sign_test_p(2, 20), 2.0 * (1 + 22 + 231) / 4194304, 1e-12);  // 1.2e-4
  EXPECT_DOUBLE_EQ(crease::sign_test_p(9, 9), 1.0);
  EXPECT_DOUBLE_EQ(crease::sign_test_p(0, 0), 1.0);
  EXPECT_GT(crease::sign_test_p(2000, 2000), 0.9);
  EXPECT_LT(crease::sign_test_p(1000, 1300), 1e-3);
  EXPECT_THROW(crease::sign_test_p(-1, 2), crease::Error);
}
