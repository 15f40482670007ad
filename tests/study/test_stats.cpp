#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/study/stats.h"

namespace aquapath::core {
namespace {

// The CI is mean ± t(0.975, n−1)·s/√n. For 1…5: mean 3, s = √2.5, t(4) = 2.776445 (tables give
// 2.7764), so the half width is 2.776445·1.581139/√5 = 1.963243. Tolerance 1e-4: the table's
// four decimals.
TEST(Stats, ConfidenceIntervalOfASmallSample) {
  const Summary s = summarize({1, 2, 3, 4, 5});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci_lo, 3.0 - 1.963243, 1e-4);
  EXPECT_NEAR(s.ci_hi, 3.0 + 1.963243, 1e-4);
  EXPECT_DOUBLE_EQ(s.q1, 2.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.q3, 4.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
}

// Beyond the table, the Cornish-Fisher expansion: published quantiles for df = 40, 60, 120,
// 1000 within 1e-4, and the normal quantile in the limit.
TEST(Stats, StudentQuantileBeyondTheTable) {
  EXPECT_NEAR(t_quantile_975(1), 12.7062, 1e-4);
  EXPECT_NEAR(t_quantile_975(30), 2.0423, 1e-4);
  EXPECT_NEAR(t_quantile_975(40), 2.0211, 1e-4);
  EXPECT_NEAR(t_quantile_975(60), 2.0003, 1e-4);
  EXPECT_NEAR(t_quantile_975(120), 1.9799, 1e-4);
  EXPECT_NEAR(t_quantile_975(1000), 1.9623, 1e-4);
  EXPECT_NEAR(t_quantile_975(100000000), 1.959964, 1e-5);
}

// Large samples: the half width is 1.96·s/√n to the expansion's accuracy.
TEST(Stats, LargeSampleHalfWidth) {
  std::vector<double> v;
  for (int i = 0; i < 1000; ++i) v.push_back(i % 2 ? 1.0 : -1.0);
  const Summary s = summarize(v);
  const double half = 1.962339 * s.sd / std::sqrt(1000.0);  // t(0.975, 999)
  EXPECT_NEAR(s.ci_hi - s.mean, half, 1e-5);
}

TEST(Stats, NonFiniteValuesAreLeftOut) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Summary s = summarize({nan, 2.0, 4.0, INFINITY});
  EXPECT_EQ(s.n, 2);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_EQ(summarize({nan}).n, 0);
  const Summary one = summarize({7.0});
  EXPECT_DOUBLE_EQ(one.ci_lo, 7.0);  // no spread from one value
  EXPECT_DOUBLE_EQ(one.ci_hi, 7.0);
}

TEST(Stats, Spearman) {
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {10, 20, 25, 100}), 1.0);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {5, 5, 5}), 0.0);  // constant: no correlation defined
  // Ties take average ranks: x ranks 1, 2, 3, 4; y ranks 1.5, 1.5, 3, 4 → ρ = 4.5 / √(5 · 4.5).
  EXPECT_NEAR(spearman({1, 2, 3, 4}, {1, 1, 2, 3}), 4.5 / std::sqrt(5.0 * 4.5), 1e-12);
}

}  // namespace
}  // namespace aquapath::core
