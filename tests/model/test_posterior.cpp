// The posterior error (eq. 5.1) against the thesis' fully specified layouts.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

}  // namespace
}  // namespace aquapath::core
