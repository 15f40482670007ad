// The posterior error (eq. 5.1) against the thesis' fully specified layouts.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/model/posterior.h"
#include "test_support.h"

namespace aquapath::core {
namespace {

using test::thesis_column;
using test::thesis_layout;

// The thesis prints 3-4 digits; 5e-4 accepts its rounding and nothing coarser.
constexpr double kThesisTol = 5e-4;

PosteriorError thesis_posterior(int n) { return PosteriorError(thesis_column(n), CovarianceModel(Sigmas{5, 4}, {})); }

TEST(Posterior, Table51ZigzagAtTheEdges) {
  const auto l = thesis_layout(10, 0, [](int i) { return i % 2 ? 0.0 : 30.0; });
  EXPECT_NEAR(thesis_posterior(10).mean(l.sensors), 0.9365, kThesisTol);
}

TEST(Posterior, Table51ZigzagAt5And25) {
  const auto l = thesis_layout(10, 0, [](int i) { return i % 2 ? 5.0 : 25.0; });
  EXPECT_NEAR(thesis_posterior(10).mean(l.sensors), 0.8780, kThesisTol);
}

TEST(Posterior, Table57StraightLayouts) {
  // 10 sensors + 3 waypoints per gap, all at 10 m: 0.790 with the waypoints, 0.873 without.
  const auto l10 = test::straight_layout(10, 3);
  EXPECT_NEAR(thesis_posterior(10).mean(l10.nodes()), 0.790, kThesisTol);
  EXPECT_NEAR(thesis_posterior(10).mean(l10.sensors), 0.873, kThesisTol);
  const auto l5 = test::straight_layout(5, 3);
  EXPECT_NEAR(thesis_posterior(5).mean(l5.nodes()), 0.811, kThesisTol);
  EXPECT_NEAR(thesis_posterior(5).mean(l5.sensors), 0.884, kThesisTol);
}

TEST(Posterior, FallsAsPointsAreAdded) {
  // Thesis Fig. 5.1: two sensors 15 m apart, then 1, 2 and 3 more between them.
  WaterColumn column = thesis_column(2);
  const PosteriorError pe(column, CovarianceModel(Sigmas{5, 4}, {}));
  std::vector<Point> points{{15, 10}, {30, 20}};
  double previous = pe.mean(points);
  for (int added = 1; added <= 3; ++added) {
    points.push_back({15.0 + 15.0 * added / 4.0, 5.0 + 5.0 * added});
    const double now = pe.mean(points);
    EXPECT_LT(now, previous - 1e-3) << added << " points added";
    previous = now;
  }
}

TEST(Posterior, CoincidentPointsDoNotBreakTheSolve) {
  const PosteriorError pe(thesis_column(2), CovarianceModel(Sigmas{5, 4}, {}));
  const double one = pe.mean({{15, 10}});
  const double twice = pe.mean({{15, 10}, {15, 10}, {15, 10 + 1e-12}});
  ASSERT_TRUE(std::isfinite(twice));
  // A repeated point adds no information: the same posterior to within the jitter's effect.
  EXPECT_NEAR(twice, one, 1e-6);
}

TEST(Posterior, VarianceMapIsWithinPriorAndZeroAtASensedCell) {
  const PosteriorError pe(thesis_column(2), CovarianceModel(Sigmas{5, 4}, {}));
  const auto map = pe.map({{15, 10}});
  for (double v : map.variance) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_NEAR(map.variance[15 * pe.grid().nz() + 10], 0.0, 1e-9);  // the cell holding the sensor
}

// Issue 13: a cell count beyond size_t was cast unchecked (undefined behaviour), or reserved
// until std::length_error ("vector::reserve"); the grid refuses it before allocating.
TEST(Grid, RefusesMoreCellsThanItsBudgetBeforeAllocating) {
  WaterColumn c;
  c.x_max_m = 1e19;
  EXPECT_THROW(Grid{c}, std::invalid_argument);
  c.x_max_m = 1e30;
  c.x_min_m = -1e300;
  EXPECT_THROW(Grid{c}, std::invalid_argument);
  c = WaterColumn{};
  c.x_max_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Grid{c}, std::invalid_argument);
  c = WaterColumn{};
  c.x_max_m = c.x_min_m + 1e-12;  // positive extent, no grid line
  EXPECT_THROW(Grid{c}, std::invalid_argument);
  c = WaterColumn{};
  EXPECT_EQ(Grid{c}.size(), 165u * 30u);
  EXPECT_EQ(Grid::axis_counts(c), (std::pair<double, double>{165.0, 30.0}));
}

// Issue 13: a NaN covariance (σ² underflowing to 0) left the factorization failed and the mean
// NaN (printed as null); the posterior now refuses instead of answering NaN.
TEST(Posterior, RefusesRatherThanAnsweringNaN) {
  const PosteriorError p(thesis_column(3), CovarianceModel(Sigmas{1e-300, 4}, {}));
  EXPECT_THROW(p.mean({{15, 10}, {30, 10}}), std::runtime_error);
}

TEST(Posterior, RefusesMorePointsThanItsBudget) {
  const PosteriorError p(thesis_column(3), CovarianceModel(Sigmas{5, 4}, {}));
  const std::vector<Point> many(30000, Point{15, 10});  // 30000² doubles for Σ_PP alone: 7 GB
  EXPECT_THROW(p.mean(many), std::length_error);
  EXPECT_GT(PosteriorError::doubles_needed(30000, 45 * 30), PosteriorError::kMaxDoubles);
}

// The local form (banded, blockwise) against the dense one. The local form leaves out covariances
// below e⁻⁴⁰·A (1/26 of the unit roundoff), so the two differ by rounding order mostly: measured at
// most 1.3e-13 per cell (σs = 12, a band of 60 points) and 3.3e-16 on the mean; 1e-11 and 1e-12
// leave a margin of about a hundred (and catch any wrong band, window or tail, which shows at
// 1e-3 or more).
constexpr double kCellTol = 1e-11;
constexpr double kMeanTol = 1e-12;

void expect_local_matches_dense(const WaterColumn& column, const CovarianceModel& cov, const std::vector<Point>& points,
                                const char* what) {
  const PosteriorError dense(column, cov, PosteriorMethod::kDense);
  const PosteriorError local(column, cov, PosteriorMethod::kLocal);
  const PosteriorMap d = dense.map(points);
  const PosteriorMap l = local.map(points);
  ASSERT_EQ(d.variance.size(), l.variance.size()) << what;
  double worst = 0.0;
  for (size_t c = 0; c < d.variance.size(); ++c) worst = std::max(worst, std::abs(d.variance[c] - l.variance[c]));
  EXPECT_LE(worst, kCellTol) << what;
  EXPECT_NEAR(l.mean, d.mean, kMeanTol) << what;
}

TEST(PosteriorLocal, MatchesDenseOnTheThesisLayouts) {
  const CovarianceModel cov(Sigmas{5, 4}, {});
  expect_local_matches_dense(thesis_column(10), cov,
                             thesis_layout(10, 0, [](int i) { return i % 2 ? 0.0 : 30.0; }).sensors, "Table 5.1 edges");
  expect_local_matches_dense(thesis_column(10), cov, test::straight_layout(10, 3).nodes(), "Table 5.7, 10 + 3/gap");
  expect_local_matches_dense(thesis_column(10), cov, test::straight_layout(10, 3).sensors, "Table 5.7, sensors");
  expect_local_matches_dense(thesis_column(5), cov, test::straight_layout(5, 3).nodes(), "Table 5.7, 5 + 3/gap");
}

TEST(PosteriorLocal, KeepsTheThesisValuesWithin1e6) {
  // Tables 5.1 and 5.7 through the local form, against the dense form (the brief's 1e-6) and
  // against the thesis' printed digits.
  const CovarianceModel cov(Sigmas{5, 4}, {});
  const PosteriorError local(thesis_column(10), cov, PosteriorMethod::kLocal);
  const PosteriorError dense(thesis_column(10), cov, PosteriorMethod::kDense);
  const auto zigzag = thesis_layout(10, 0, [](int i) { return i % 2 ? 5.0 : 25.0; }).sensors;
  EXPECT_NEAR(local.mean(zigzag), 0.8780, kThesisTol);
  EXPECT_NEAR(local.mean(zigzag), dense.mean(zigzag), 1e-6);
  const auto straight = test::straight_layout(10, 3).nodes();
  EXPECT_NEAR(local.mean(straight), 0.790, kThesisTol);
  EXPECT_NEAR(local.mean(straight), dense.mean(straight), 1e-6);
}

TEST(PosteriorLocal, MatchesDenseWhereTheWindowIsShorterThanTheLine) {
  // 60 sensors over 900 m: a block reaches ~390 m of points, so the solve starts inside the
  // line and the tail factor carries the points after the window (both parts of the form).
  const CovarianceModel cov(Sigmas{5, 4}, {});
  expect_local_matches_dense(thesis_column(60), cov, test::straight_layout(60, 3).nodes(), "60 + 3/gap");
  expect_local_matches_dense(thesis_column(60), cov, test::straight_layout(60, 0).sensors, "60 sensors");
  // Wider scales: a band of many points.
  expect_local_matches_dense(thesis_column(60), CovarianceModel(Sigmas{12, 6}, {}),
                             test::straight_layout(60, 1).nodes(), "sigma_s 12");
}

TEST(PosteriorLocal, MatchesDenseOnRandomLayoutsWithRegions) {
  // Points anywhere in the column (unsorted, some close together), with a region of its own
  // scales (§5.9.6): the cut-off follows the largest σs.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.0, 600.0);
  std::uniform_real_distribution<double> z(0.0, 30.0);
  const CovarianceModel cov(Sigmas{5, 4}, {Region{200, 400, 0, 15, Sigmas{9, 2}}});
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<Point> points;
    for (int i = 0; i < 120; ++i) points.push_back({x(rng), z(rng)});
    expect_local_matches_dense(thesis_column(40), cov, points, "random");
  }
}

TEST(PosteriorLocal, CoincidentPointsTakeTheSameJitter) {
  const CovarianceModel cov(Sigmas{5, 4}, {});
  expect_local_matches_dense(thesis_column(2), cov, {{15, 10}, {15, 10}, {15, 10 + 1e-12}}, "coincident");
}

TEST(PosteriorLocal, AutoIsDenseForTheThesisAndLocalBeyond) {
  // kAuto: bit-identical to the dense form below kDenseAutoDoubles (the thesis layouts) ...
  const CovarianceModel cov(Sigmas{5, 4}, {});
  const auto points = test::straight_layout(10, 3).nodes();
  EXPECT_EQ(PosteriorError(thesis_column(10), cov).mean(points),
            PosteriorError(thesis_column(10), cov, PosteriorMethod::kDense).mean(points));
  // ... and the local form beyond: 300 sensors with V = 3 would hold 3.4e8 doubles dense.
  const auto many = test::straight_layout(300, 3).nodes();
  const PosteriorError big(thesis_column(300), cov);
  EXPECT_GT(PosteriorError::doubles_needed(static_cast<double>(many.size()), static_cast<double>(big.grid().size())),
            PosteriorError::kDenseAutoDoubles);
  const double mean = big.mean(many);
  EXPECT_EQ(mean, PosteriorError(thesis_column(300), cov, PosteriorMethod::kLocal).mean(many));
  // Table 5.7's trend: a longer line has relatively less edge, so a lower mean (5: 0.811, 10: 0.790).
  EXPECT_LT(mean, 0.790);
  EXPECT_GT(mean, 0.5);
}

}  // namespace
}  // namespace aquapath::core
