// Algorithm 1 and Algorithm 4: behaviours the thesis reports (§5.9), the step cap and bounds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/model/adaptive.h"
#include "core/model/posterior.h"
#include "test_support.h"

namespace aquapath::core {
namespace {

using test::straight_layout;
using test::thesis_column;
using test::thesis_layout;

double depth_spread(const std::vector<Point>& pts) {
  double mean = 0.0;
  for (const Point& p : pts) mean += p.z_m;
  mean /= static_cast<double>(pts.size());
  double var = 0.0;
  for (const Point& p : pts) var += (p.z_m - mean) * (p.z_m - mean);
  return std::sqrt(var / static_cast<double>(pts.size()));
}

struct Outcome {
  AdaptiveResult result;
  double posterior_initial = 0, posterior_final = 0;
};

Outcome run(const WaterColumn& column, const CovarianceModel& cov, const Layout& layout, const AdaptiveParams& params) {
  const SensingObjective obj(column, cov);
  Outcome r;
  r.result = run_adaptive(obj, layout, params, make_normalization(obj, layout), {}, true);
  r.posterior_initial = r.result.history.front().posterior;
  r.posterior_final = r.result.history.back().posterior;
  return r;
}

const CovarianceModel kThesisCov(Sigmas{5, 4}, {});

TEST(Algorithm1, MovesSensorsOffAStraightLineAt10mAndLowersH) {
  // 15 m apart with σs = 5 the sensors barely interact, so each one heads for the middle of its
  // own column, where its Gaussian leaves the least water uncovered; H falls by over 10x.
  AdaptiveParams p;
  p.alpha = 0.0;
  const Outcome r = run(thesis_column(10), kThesisCov, straight_layout(10, 0), p);
  double mean = 0.0;
  for (const Point& s : r.result.final.sensors) mean += s.z_m / 10.0;
  EXPECT_NEAR(mean, 14.5, 1.5);  // the grid's rows run 0..29: mid-depth 14.5
  EXPECT_LT(r.result.history.back().sensing, 0.1 * r.result.history.front().sensing);
  EXPECT_TRUE(r.result.converged);
}

TEST(Algorithm1, SpreadsSensorsThatShareWater) {
  // 4 m apart they compete for the same water: from one line they split into layers.
  const WaterColumn column{30.0, 1.0, 0.0, 44.0};
  Layout start;
  for (int i = 1; i <= 10; ++i) start.sensors.push_back({4.0 * i, 10.0});
  AdaptiveParams p;
  p.alpha = 0.0;
  const Outcome r = run(column, kThesisCov, start, p);
  EXPECT_GT(depth_spread(r.result.final.sensors), 3.0);
  EXPECT_LT(r.posterior_final, r.posterior_initial - 0.02);
}

TEST(Algorithm4, DefaultScenarioLowersThePosteriorIntoTheThesisRange) {
  // Erratum 10: 10 sensors, V = 3, from 10 m: the thesis goes 0.790 -> about 0.65-0.69.
  AdaptiveParams p;  // α 0.1, k 2000, hops 1, min 20, patience 5
  const Outcome r = run(thesis_column(10), kThesisCov, straight_layout(10, 3), p);
  EXPECT_NEAR(r.posterior_initial, 0.790, 5e-4);
  EXPECT_GE(r.posterior_final, 0.62);
  EXPECT_LE(r.posterior_final, 0.70);
  EXPECT_TRUE(r.result.converged);
  EXPECT_GE(r.result.iterations, p.min_iterations + p.patience);
  EXPECT_LT(r.result.iterations, p.max_iterations);
}

TEST(Algorithm4, AlphaOnePullsWaypointsTowardsAStraightLine) {
  // Waypoints start zigzagging between 5 and 25 m; with α = 1 only the path cost acts on them.
  Layout start = straight_layout(5, 3);
  for (size_t w = 0; w < start.waypoints.size(); ++w) start.waypoints[w].z_m = w % 2 ? 25.0 : 5.0;
  AdaptiveParams p;
  p.alpha = 1.0;
  const Outcome r = run(thesis_column(5), kThesisCov, start, p);
  EXPECT_LT(path_cost(r.result.final.waypoints), 0.5 * path_cost(start.waypoints));
  EXPECT_LT(depth_spread(r.result.final.waypoints), 0.5 * depth_spread(start.waypoints));
}

TEST(Algorithm4, AlphaZeroSpreadsTheWaypoints) {
  AdaptiveParams p;
  p.alpha = 0.0;
  const Layout start = straight_layout(10, 3);
  const Outcome r = run(thesis_column(10), kThesisCov, start, p);
  EXPECT_GT(path_cost(r.result.final.waypoints), path_cost(start.waypoints) + 1.0);
  EXPECT_GT(depth_spread(r.result.final.waypoints), 1.0);
}

TEST(Algorithm4, LargerAlphaGivesAShorterPath) {
  const Layout start = straight_layout(10, 3);
  double previous = 1e9;
  for (double alpha : {0.0, 0.5, 1.0}) {
    AdaptiveParams p;
    p.alpha = alpha;
    const double length = path_cost(run(thesis_column(10), kThesisCov, start, p).result.final.waypoints);
    EXPECT_LE(length, previous + 1e-9) << "alpha " << alpha;
    previous = length;
  }
}

TEST(Algorithm4, RegionOfInterestDrawsNodesIntoIt) {
  // §5.9.6: top right quadrant with σs, σd = 5, 2 in water of 10, 4; V = 1, 40 iterations.
  const Region roi{82.5, 165.0, 0.0, 15.0, Sigmas{5, 2}};
  const CovarianceModel base(Sigmas{10, 4}, {});
  const CovarianceModel with_roi(Sigmas{10, 4}, {roi});
  AdaptiveParams p;
  p.max_iterations = 40;
  p.min_iterations = 40;
  auto inside = [&](const Layout& l) {
    int count = 0;
    for (const Point& q : l.nodes()) count += roi.contains(q) ? 1 : 0;
    return count;
  };
  int gained = 0;
  for (double z : {10.0, 20.0, 25.0}) {  // starting depths of the thesis' experiment
    const Layout start = straight_layout(10, 1, z);
    const int without = inside(run(thesis_column(10), base, start, p).result.final);
    const int with = inside(run(thesis_column(10), with_roi, start, p).result.final);
    EXPECT_GT(with, without) << "start at " << z << " m: " << with << " nodes in the region with it, " << without
                             << " without";
    gained += with - without;
  }
  EXPECT_GE(gained, 4);  // measured: 1, 2 and 1 more of the 19 nodes in the region (starts 10, 20, 25 m)
}

TEST(Algorithm4, WaypointsMoveIntoTheGapsOfMissingSensors) {
  // §5.9.5: sensors 4 (x = 60) and 9 (x = 135) absent; the waypoints next to them cover the gap.
  const Layout full = straight_layout(10, 3);
  Layout missing = full;
  for (int id : {9, 4}) {
    missing.sensors.erase(missing.sensors.begin() + (id - 1));
    missing.sensor_ids.erase(missing.sensor_ids.begin() + (id - 1));
  }
  AdaptiveParams p;
  p.alpha = 0.1;
  const Outcome with_all = run(thesis_column(10), kThesisCov, full, p);
  const Outcome with_gaps = run(thesis_column(10), kThesisCov, missing, p);
  auto near_gap_motion = [&](const Layout& final) {
    double total = 0.0;
    for (size_t w = 0; w < full.waypoints.size(); ++w) {
      const double x = full.waypoints[w].x_m;
      if (std::abs(x - 60.0) < 8.0 || std::abs(x - 135.0) < 8.0) total += std::abs(final.waypoints[w].z_m - 10.0);
    }
    return total;
  };
  EXPECT_GT(near_gap_motion(with_gaps.result.final), near_gap_motion(with_all.result.final) + 1.0);
  // And the network without those sensors still ends better than it started.
  EXPECT_LT(with_gaps.posterior_final, with_gaps.posterior_initial - 0.05);
}

TEST(Algorithm4, StepCapAndColumnBoundsAlwaysHold) {
  // A large gain and layouts on the boundaries make every move want to exceed the cap.
  for (const Schedule schedule : {Schedule::kSequential, Schedule::kSynchronous}) {
    AdaptiveParams p;
    p.k = 1e7;
    p.max_step_m = 1.5;
    p.max_iterations = 30;
    p.schedule = schedule;
    const SensingObjective obj(thesis_column(6), kThesisCov);
    Layout layout = thesis_layout(
        6, 2, [](int i) { return i % 2 ? 0.0 : 30.0; }, 29.5);
    AdaptiveController c(obj, layout, p, make_normalization(obj, layout));
    for (int it = 0; it < p.max_iterations; ++it) {
      const Layout before = c.layout();
      const double largest = c.iterate().largest_move_m;
      EXPECT_LE(largest, p.max_step_m + 1e-12);
      for (size_t k = 0; k < before.node_count(); ++k) {
        EXPECT_LE(std::abs(c.layout().node(k).z_m - before.node(k).z_m), p.max_step_m + 1e-12);
        EXPECT_GE(c.layout().node(k).z_m, 0.0);
        EXPECT_LE(c.layout().node(k).z_m, 30.0);
      }
    }
  }
}

TEST(Algorithm4, SynchronousScheduleConvergesAndLowersThePosterior) {
  // Layout 5 of §5.9 (Fig. 5.28): sensors zigzag 7/23, waypoints at 10 m.
  AdaptiveParams p;
  p.schedule = Schedule::kSynchronous;
  const Layout start = thesis_layout(10, 3, [](int i) { return i % 2 ? 7.0 : 23.0; });
  const Outcome r = run(thesis_column(10), kThesisCov, start, p);
  EXPECT_TRUE(r.result.converged);
  EXPECT_LT(r.posterior_final, r.posterior_initial - 0.03);
}

TEST(Algorithm4, SynchronousRoundsKeepASymmetricLineALine) {
  // Rounds move every interior node from the same state: a straight line stays straight (a
  // saddle of H), while the sequential order breaks the symmetry. Documented in docs/algorithms.md.
  AdaptiveParams p;
  p.schedule = Schedule::kSynchronous;
  p.max_iterations = 30;
  const Outcome r = run(thesis_column(10), kThesisCov, straight_layout(10, 3), p);
  const auto& s = r.result.final.sensors;
  for (size_t i = 3; i + 3 < s.size(); ++i) EXPECT_NEAR(s[i].z_m, s[3].z_m, 1e-9);
}

TEST(Neighbourhoods, HopsOneKnowsNeighboursAndTheirWaypoints) {
  const Layout l = straight_layout(5, 3);  // 5 sensors, 12 waypoints; node 5 + w is waypoint w
  const auto hoods = make_neighbourhoods(l, 1, 0.0, 90.0);
  // Sensor 3 (index 2) hears sensors 2..4 and the waypoints they own (nearest sensor, ties left).
  const auto& s3 = hoods[2];
  EXPECT_EQ(s3.x_lo_m, 30.0);
  EXPECT_EQ(s3.x_hi_m, 60.0);
  for (size_t k : {1u, 2u, 3u}) EXPECT_TRUE(std::count(s3.known.begin(), s3.known.end(), k));
  EXPECT_FALSE(std::count(s3.known.begin(), s3.known.end(), 0u));
  EXPECT_FALSE(std::count(s3.known.begin(), s3.known.end(), 4u));
  // Waypoint at x = 22.5 (w = 1) is owned by sensor 1 (tie goes left) and knows what it knows.
  EXPECT_EQ(waypoint_owners(l)[1], 0u);
  EXPECT_EQ(hoods[5 + 1].known, hoods[0].known);
  // With hops >= N everybody knows everybody.
  for (const auto& nb : make_neighbourhoods(l, 5, 0.0, 90.0)) EXPECT_EQ(nb.known.size(), l.node_count());
}

TEST(Convergence, NeedsMinimumIterationsAndPatience) {
  AdaptiveParams p;
  p.min_iterations = 5;
  p.patience = 3;
  p.tolerance = 1e-3;
  ConvergenceRule rule(p);
  EXPECT_FALSE(rule.update(0, 1.0));
  // Quiet from the start, but not converged before min_iterations.
  for (int it = 1; it < 5; ++it) EXPECT_FALSE(rule.update(it, 1.0)) << it;
  EXPECT_TRUE(rule.update(5, 1.0));
  // Steady progress (more than the tolerance each time) never converges.
  ConvergenceRule improving(p);
  for (int it = 0; it <= 20; ++it) EXPECT_FALSE(improving.update(it, 1.0 - 0.01 * it)) << it;
  // A limit cycle between two layouts makes no progress: converged after `patience` iterations.
  ConvergenceRule cycling(p);
  for (int it = 0; it <= 5; ++it) cycling.update(it, 1.0 - 0.1 * it);
  EXPECT_FALSE(cycling.update(6, 0.6));
  EXPECT_FALSE(cycling.update(7, 0.5));
  EXPECT_TRUE(cycling.update(8, 0.6));
}

}  // namespace
}  // namespace aquapath::core
