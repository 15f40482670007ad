// Gradients of H, P and H^R against central finite differences; robustness of H (erratum 11).

#include <gtest/gtest.h>

#include <cmath>

#include "core/model/adaptive.h"
#include "core/model/objective.h"
#include "test_support.h"

namespace aquapath::core {
namespace {

using test::thesis_column;
using test::thesis_layout;

// Central differences with h = 1e-3 m have truncation error ~h² H'''/6; relative to the gradient
// that is ~1e-6 for σd = 4 m, so 1e-4 relative (plus a small absolute floor) is a safe bound that
// still catches a wrong sign, a missing factor or a wrong σ.
constexpr double kStep = 1e-3;
constexpr double kRelTol = 1e-4;

void expect_h_gradients_match(const SensingObjective& obj, std::vector<Point> nodes) {
  const auto grad = obj.gradient_all(nodes);
  for (size_t i = 0; i < nodes.size(); ++i) {
    auto plus = nodes, minus = nodes;
    plus[i].z_m += kStep;
    minus[i].z_m -= kStep;
    const double fd = (obj.value(plus) - obj.value(minus)) / (2.0 * kStep);
    EXPECT_NEAR(grad[i], fd, kRelTol * std::abs(fd) + 1e-6 * obj.value(nodes) / nodes.size()) << "node " << i;
  }
}

TEST(SensingObjective, GradientMatchesFiniteDifferencesForSensorsAndWaypoints) {
  const SensingObjective obj(thesis_column(5), CovarianceModel(Sigmas{5, 4}, {}));
  // Sensors zigzag and waypoints at assorted depths: no symmetry hides an error.
  auto layout = thesis_layout(5, 2, [](int i) { return i % 2 ? 7.0 : 21.0; });
  for (size_t w = 0; w < layout.waypoints.size(); ++w) layout.waypoints[w].z_m = 4.0 + 3.1 * w;
  expect_h_gradients_match(obj, layout.nodes());
}

TEST(SensingObjective, GradientMatchesFiniteDifferencesWithRegionOfInterest) {
  // The thesis' §5.9.6 region: top right quadrant with σd halved.
  const Region roi{37.5, 90.0, 0.0, 15.0, Sigmas{5, 2}};
  const SensingObjective obj(thesis_column(5), CovarianceModel(Sigmas{10, 4}, {roi}));
  auto layout = thesis_layout(5, 1, [](int i) { return 3.0 + 5.0 * i; });
  // Keep nodes off the region's horizontal edge so finite differences do not straddle it.
  expect_h_gradients_match(obj, layout.nodes());
}

TEST(PathCost, GradientMatchesFiniteDifferences) {
  std::vector<Point> wp{{22.5, 3.0}, {37.5, 17.0}, {52.5, 9.0}, {67.5, 28.0}};
  for (size_t i = 0; i < wp.size(); ++i) {
    auto plus = wp, minus = wp;
    plus[i].z_m += kStep;
    minus[i].z_m -= kStep;
    const double fd = (path_cost(plus) - path_cost(minus)) / (2.0 * kStep);
    EXPECT_NEAR(path_cost_gradient_z(wp, i), fd, 1e-7) << "waypoint " << i;
  }
  // Coincident neighbours: a subgradient of 0, not NaN.
  EXPECT_EQ(path_cost_gradient_z({{1, 1}, {1, 1}}, 0), 0.0);
}

TEST(CombinedObjective, GradientOfNormalizedHRMatchesFiniteDifferences) {
  const SensingObjective obj(thesis_column(4), CovarianceModel(Sigmas{5, 4}, {}));
  auto layout = thesis_layout(4, 3, [](int i) { return 5.0 + 4.0 * i; });
  for (size_t w = 0; w < layout.waypoints.size(); ++w) layout.waypoints[w].z_m = 6.0 + 2.0 * (w % 4);
  const Normalization norm = make_normalization(obj, layout);
  AdaptiveParams params;
  params.alpha = 0.3;
  params.hops = 100;  // global knowledge: the local gradient is the exact one
  const auto hoods = make_neighbourhoods(layout, params.hops, 0.0, 75.0);
  for (size_t k = 0; k < layout.node_count(); ++k) {
    std::vector<Point> known, chain;
    for (size_t j : hoods[k].known) known.push_back(layout.node(j));
    for (size_t w : hoods[k].chain_prev_next) chain.push_back(layout.waypoints[w]);
    const double g = combined_gradient_z(obj, params, norm, known, hoods[k].self_position, hoods[k].x_lo_m,
                                         hoods[k].x_hi_m, !layout.is_sensor(k), chain);
    Layout plus = layout, minus = layout;
    plus.node(k).z_m += kStep;
    minus.node(k).z_m -= kStep;
    const double fd =
        (combined_objective(obj, norm, params.alpha, plus) - combined_objective(obj, norm, params.alpha, minus)) /
        (2.0 * kStep);
    EXPECT_NEAR(g, fd, kRelTol * std::abs(fd) + 1e-9) << "node " << k;
  }
}

TEST(SensingObjective, StaysFiniteForExtremeLayouts) {
  // σd = 0.3 m: a cell 30 m from every node has Σf ≈ e^-5000, far below the smallest double.
  const SensingObjective obj(thesis_column(3), CovarianceModel(Sigmas{0.5, 0.3}, {}));
  const std::vector<Point> all_at_surface{{15, 0}, {30, 0}, {45, 0}};
  const double h = obj.value(all_at_surface);
  EXPECT_TRUE(std::isfinite(h));
  EXPECT_GT(h, 0.0);
  for (double g : obj.gradient_all(all_at_surface)) EXPECT_TRUE(std::isfinite(g));
  // Coincident nodes are fine too.
  for (double g : obj.gradient_all({{15, 10}, {15, 10}})) EXPECT_TRUE(std::isfinite(g));
}

TEST(SensingObjective, ThesisMagnitudeOfStraightLayout) {
  // Erratum 11: 10 sensors + 27 waypoints at z = 10 on the thesis grid give H ≈ 4.3e7.
  const SensingObjective obj(thesis_column(10), CovarianceModel(Sigmas{5, 4}, {}));
  EXPECT_NEAR(obj.value(test::straight_layout(10, 3).nodes()), 4.3e7, 0.05e7);
}

}  // namespace
}  // namespace aquapath::core
