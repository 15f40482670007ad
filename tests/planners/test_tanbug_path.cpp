// TANBUG_PATH (thesis Alg. 3, Appendix Alg. 5, experiments §5.8).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/planners/tanbug_path.h"

namespace aquapath::core {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The thesis set-up (§5.4): 10 sensors at x = 15 i, a 30 m column, x in [0, 165].
WaterColumn thesis_column() { return WaterColumn{30.0, 1.0, 0.0, 165.0}; }

std::vector<Point> alternating(double first_z_m, double second_z_m, int n = 10, double spacing_m = 15.0,
                               double x0_m = 0.0) {
  std::vector<Point> sensors;
  for (int i = 1; i <= n; ++i) {
    sensors.push_back({x0_m + spacing_m * i, i % 2 == 1 ? first_z_m : second_z_m});
  }
  return sensors;
}

TanBugParams thesis_params(double r_s_m = 5.0, double r_r_m = 5.0, double interval_m = 1.0) {
  TanBugParams p;
  p.r_s_m = r_s_m;
  p.r_r_m = r_r_m;
  p.interval_m = interval_m;
  p.start = {0.0, 10.0};
  p.end = {165.0, 10.0};
  return p;
}

// Deepest a straight chord between two boundary points `interval` of arc apart cuts into the bubble
// (its sagitta); the planner caps the arc step at pi/8.
double chord_sagitta_m(double r_m, double interval_m) {
  const double step_rad = std::min(interval_m / r_m, kPi / 8.0);
  return r_m * (1.0 - std::cos(step_rad / 2.0));
}

bool bubbles_disjoint_and_in_column(const std::vector<Point>& sensors, double r_m, const WaterColumn& col) {
  for (size_t i = 0; i < sensors.size(); ++i) {
    const Point& s = sensors[i];
    if (s.z_m - r_m < 0.0 || s.z_m + r_m > col.depth_m) return false;
    for (size_t j = i + 1; j < sensors.size(); ++j) {
      if (distance_m(s, sensors[j]) <= 2.0 * r_m) return false;
    }
  }
  return true;
}

// The properties every TANBUG path must have (start, end, column, step length, bounded length).
void expect_valid_path(const TanBugResult& r, const TanBugParams& p, const WaterColumn& col, size_t n_sensors) {
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.message.empty());
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), p.start);
  // The planner lands on the end point itself; 1e-9 only allows for a clamped rounding error.
  EXPECT_LE(distance_m(r.path.back(), p.end), 1e-9);
  EXPECT_EQ(r.contacts.size(), n_sensors);
  // Every point is constructed inside the column; 1e-9 m is rounding.
  for (const Point& q : r.path) {
    EXPECT_GE(q.x_m, col.x_min_m - 1e-9);
    EXPECT_LE(q.x_m, col.x_max_m + 1e-9);
    EXPECT_GE(q.z_m, -1e-9);
    EXPECT_LE(q.z_m, col.depth_m + 1e-9);
  }
  // No step is longer than the clamped interval (straight steps = interval, arc chords < interval).
  const double step_m = std::min(p.interval_m, p.r_r_m);
  for (size_t i = 1; i < r.path.size(); ++i) EXPECT_LE(distance_m(r.path[i - 1], r.path[i]), step_m + 1e-9);
  EXPECT_NEAR(r.length_m, polyline_length_m(r.path), 1e-9);
  EXPECT_LE(r.length_m, 3.0 * distance_m(p.start, p.end));
}

// Vertices are on or outside each bubble (1e-6 m = the contact tolerance); segments may cut in
// only by the sagitta of a boundary-following chord.
void expect_no_bubble_entry(const TanBugResult& r, const std::vector<Point>& sensors, double r_s_m, double interval_m) {
  const double sagitta_m = chord_sagitta_m(r_s_m, interval_m);
  for (const Point& s : sensors) {
    for (size_t i = 0; i < r.path.size(); ++i) {
      ASSERT_GE(distance_m(r.path[i], s), r_s_m - 1e-6) << "point " << i << " inside bubble at x=" << s.x_m;
      if (i > 0) {
        ASSERT_GE(tanbug::distance_to_segment_m(s, r.path[i - 1], r.path[i]), r_s_m - sagitta_m - 1e-6)
            << "segment " << i << " cuts bubble at x=" << s.x_m;
      }
    }
  }
}

// Progress: contacts are made in route order, left to right, and the robot never doubles back by
// more than a bubble radius (boundary following may move it back at most r_S in x).
void expect_progress(const TanBugResult& r, double r_s_m) {
  for (size_t i = 1; i < r.contacts.size(); ++i) EXPECT_GE(r.contacts[i].x_m, r.contacts[i - 1].x_m);
  double max_x = -std::numeric_limits<double>::infinity();
  for (const Point& q : r.path) {
    EXPECT_GE(q.x_m, max_x - r_s_m - 1e-9);
    max_x = std::max(max_x, q.x_m);
  }
}

struct NamedLayout {
  const char* name;
  std::vector<Point> sensors;
};

std::vector<NamedLayout> thesis_layouts() {
  return {{"zigzag_7_23", alternating(7.0, 23.0)},
          {"flat_10", alternating(10.0, 10.0)},
          {"alternating_5_25", alternating(5.0, 25.0)}};
}

TEST(TanBugGeometry, TangentPointsArePerpendicularToTheRadius) {
  const Point c{10.0, 10.0};
  const Point from{25.0, 3.0};
  const auto t = tanbug::tangent_points(from, c, 5.0);
  ASSERT_TRUE(t.has_value());
  for (const Point& q : {t->first, t->second}) {
    // Closed-form construction: exact to rounding (1e-12 on 10 m numbers).
    EXPECT_NEAR(distance_m(q, c), 5.0, 1e-12);
    const double dot = (q.x_m - c.x_m) * (from.x_m - q.x_m) + (q.z_m - c.z_m) * (from.z_m - q.z_m);
    EXPECT_NEAR(dot, 0.0, 1e-10);
  }
  EXPECT_FALSE(tanbug::tangent_points({12.0, 10.0}, c, 5.0).has_value());  // inside: no tangent
}

TEST(TanBugGeometry, CircleIntersectionsAndSegmentTest) {
  const auto x = tanbug::circle_intersections({0.0, 0.0}, 5.0, {8.0, 0.0}, 5.0);
  ASSERT_TRUE(x.has_value());
  // Equal radii: the intersections are at x = 4, z = +-3 (3-4-5 triangle), exact to rounding.
  EXPECT_NEAR(x->first.x_m, 4.0, 1e-12);
  EXPECT_NEAR(std::abs(x->first.z_m), 3.0, 1e-12);
  EXPECT_NEAR(x->second.z_m, -x->first.z_m, 1e-12);
  EXPECT_FALSE(tanbug::circle_intersections({0.0, 0.0}, 5.0, {11.0, 0.0}, 5.0).has_value());  // apart
  EXPECT_FALSE(tanbug::circle_intersections({0.0, 0.0}, 5.0, {1.0, 0.0}, 1.0).has_value());   // nested
  EXPECT_FALSE(tanbug::circle_intersections({0.0, 0.0}, 5.0, {0.0, 0.0}, 5.0).has_value());   // same

  EXPECT_TRUE(tanbug::segment_enters_disc({-10.0, 0.0}, {10.0, 0.0}, {0.0, 0.0}, 5.0, 1e-9));
  EXPECT_FALSE(tanbug::segment_enters_disc({-10.0, 5.0}, {10.0, 5.0}, {0.0, 0.0}, 5.0, 1e-9));  // grazes
  EXPECT_FALSE(tanbug::segment_enters_disc({-10.0, 0.0}, {-6.0, 0.0}, {0.0, 0.0}, 5.0, 1e-9));  // short
}

TEST(TanBugPath, ThesisLayoutsReachTheEndWithoutEnteringBubbles) {
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  for (const auto& layout : thesis_layouts()) {
    SCOPED_TRACE(layout.name);
    const TanBugResult r = tanbug_path(layout.sensors, p, col);
    expect_valid_path(r, p, col, layout.sensors.size());
    expect_no_bubble_entry(r, layout.sensors, p.r_s_m, p.interval_m);
    expect_progress(r, p.r_s_m);
    // The tangent bug path wraps round bubbles, so it is longer than the straight line, but it
    // does not wander: within 2x the 165 m straight distance (measured: see the report).
    EXPECT_GT(r.length_m, 165.0);
    EXPECT_LT(r.length_m, 2.0 * 165.0);
    RecordProperty(std::string(layout.name) + "_length_m", std::to_string(r.length_m));
  }
}

TEST(TanBugPath, ThesisLayoutLengthsAreStable) {
  // Regression values of this implementation (r_S = r_R = 5, interval 1). The computation is
  // deterministic; 1e-6 m leaves room only for libm rounding differences between platforms.
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  const std::vector<double> expected_m{184.244400435, 171.995729927, 204.064478868};
  const auto layouts = thesis_layouts();
  for (size_t i = 0; i < layouts.size(); ++i) {
    SCOPED_TRACE(layouts[i].name);
    const TanBugResult r = tanbug_path(layouts[i].sensors, p, col);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_NEAR(r.length_m, expected_m[i], 1e-6);
  }
}

TEST(TanBugPath, RandomLayoutsAlwaysReachTheEnd) {
  // Fixed seed: 2000 random layouts (0-15 sensors anywhere in the column, in random or x order,
  // bubbles from 0.5 to 15 m, r_R 0.5-12 m, interval 0.2-8 m). The planner must always get there.
  std::mt19937 rng(20140601);
  std::uniform_real_distribution<double> ux(0.0, 165.0), uz(0.0, 30.0), urs(0.5, 15.0), urr(0.5, 12.0), uiv(0.2, 8.0);
  std::uniform_int_distribution<int> un(0, 15);
  const WaterColumn col = thesis_column();
  for (int it = 0; it < 2000; ++it) {
    std::vector<Point> sensors(static_cast<size_t>(un(rng)));
    for (Point& s : sensors) s = {ux(rng), uz(rng)};
    if (it % 2 == 1) {
      std::sort(sensors.begin(), sensors.end(), [](const Point& a, const Point& b) { return a.x_m < b.x_m; });
    }
    TanBugParams p;
    p.r_s_m = urs(rng);
    p.r_r_m = urr(rng);
    p.interval_m = uiv(rng);
    p.start = {0.0, uz(rng)};
    p.end = {165.0, uz(rng)};
    const TanBugResult r = tanbug_path(sensors, p, col);
    SCOPED_TRACE("case " + std::to_string(it));
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.path.back(), p.end);
    ASSERT_EQ(r.contacts.size(), sensors.size());
    const double step_m = std::min(p.interval_m, p.r_r_m);
    for (size_t i = 0; i < r.path.size(); ++i) {
      const Point& q = r.path[i];
      // Inside the column exactly: points are clamped, so no tolerance is needed.
      ASSERT_TRUE(q.x_m >= col.x_min_m && q.x_m <= col.x_max_m && q.z_m >= 0.0 && q.z_m <= col.depth_m);
      if (i > 0) {
        ASSERT_LE(distance_m(r.path[i - 1], q), step_m + 1e-9);  // 1e-9: rounding
      }
    }
  }
}

TEST(TanBugPath, ContactsAreOnTheBubbles) {
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  const auto sensors = alternating(7.0, 23.0);
  const TanBugResult r = tanbug_path(sensors, p, col);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.contacts.size(), sensors.size());
  for (size_t i = 0; i < sensors.size(); ++i) {
    // Disjoint bubbles: contact is on the boundary, exact up to the 1e-6 m contact tolerance.
    EXPECT_NEAR(distance_m(r.contacts[i], sensors[i]), p.r_s_m, 1e-6);
  }
}

// §5.8.1-5.8.3 parameter sweep: r_R in {2, 5, 7, 10}, interval in {1, 5}, r_S in {3, 5, 7}.
class TanBugSweep : public ::testing::TestWithParam<std::tuple<int, double, double, double>> {};

TEST_P(TanBugSweep, ReachesTheEnd) {
  const auto [layout_index, r_s_m, r_r_m, interval_m] = GetParam();
  const auto layout = thesis_layouts()[static_cast<size_t>(layout_index)];
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params(r_s_m, r_r_m, interval_m);
  const TanBugResult r = tanbug_path(layout.sensors, p, col);
  SCOPED_TRACE(layout.name);
  expect_valid_path(r, p, col, layout.sensors.size());
  if (bubbles_disjoint_and_in_column(layout.sensors, r_s_m, col)) {
    expect_no_bubble_entry(r, layout.sensors, r_s_m, std::min(interval_m, r_r_m));
  }
}

INSTANTIATE_TEST_SUITE_P(Thesis, TanBugSweep,
                         ::testing::Combine(::testing::Values(0, 1, 2), ::testing::Values(3.0, 5.0, 7.0),
                                            ::testing::Values(2.0, 5.0, 7.0, 10.0), ::testing::Values(1.0, 5.0)));

TEST(TanBugPath, OverlappingBubblesReachTheEnd) {
  // §5.8.3: r_S >= half the 15 m spacing makes neighbouring bubbles overlap (one big obstacle).
  const WaterColumn col = thesis_column();
  for (double r_s_m : {7.5, 8.0, 10.0}) {
    for (const auto& layout : thesis_layouts()) {
      SCOPED_TRACE(std::string(layout.name) + " r_S=" + std::to_string(r_s_m));
      const TanBugParams p = thesis_params(r_s_m, 5.0, 1.0);
      const TanBugResult r = tanbug_path(layout.sensors, p, col);
      expect_valid_path(r, p, col, layout.sensors.size());
    }
  }
}

TEST(TanBugPath, SensorsCloseTogetherReachTheEnd) {
  // §5.8.4: sensors 2 m apart, zigzag at 10 m and 12 m, r_S = 5, r_R from 2 to 10.
  const WaterColumn col = thesis_column();
  const auto sensors = alternating(10.0, 12.0, 10, 2.0, 70.0);
  for (double r_r_m : {2.0, 5.0, 7.0, 10.0}) {
    SCOPED_TRACE("r_R=" + std::to_string(r_r_m));
    const TanBugParams p = thesis_params(5.0, r_r_m, 1.0);
    const TanBugResult r = tanbug_path(sensors, p, col);
    expect_valid_path(r, p, col, sensors.size());
    // Every contact is within (or on) the sensor's bubble: 1e-6 m contact tolerance.
    for (size_t i = 0; i < sensors.size(); ++i) EXPECT_LE(distance_m(r.contacts[i], sensors[i]), 5.0 + 1e-6);
  }
}

TEST(TanBugPath, CoincidentAndDegenerateSensorsReachTheEnd) {
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  // Duplicates, a sensor on the surface, one at the bottom, one out of route order.
  const std::vector<Point> sensors{{20.0, 10.0}, {20.0, 10.0}, {40.0, 0.0}, {60.0, 30.0}, {50.0, 15.0}, {165.0, 10.0}};
  const TanBugResult r = tanbug_path(sensors, p, col);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LE(distance_m(r.path.back(), p.end), 1e-9);
  EXPECT_EQ(r.contacts.size(), sensors.size());
}

TEST(TanBugPath, VerticalRouteStepsAlongTheDirectionOfTravel) {
  // Erratum 9: stepping `interval` along x would never leave x = 10; the planner steps along the
  // direction of travel and goes round the sensor in the way.
  const WaterColumn col = thesis_column();
  TanBugParams p = thesis_params();
  p.start = {10.0, 0.0};
  p.end = {10.0, 30.0};
  const std::vector<Point> sensors{{10.0, 15.0}};
  const TanBugResult r = tanbug_path(sensors, p, col);
  expect_valid_path(r, p, col, sensors.size());
  expect_no_bubble_entry(r, sensors, p.r_s_m, p.interval_m);
}

TEST(TanBugPath, NoSensorsIsTheStraightLine) {
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  const TanBugResult r = tanbug_path({}, p, col);
  ASSERT_TRUE(r.ok) << r.message;
  // 165 unit steps; the length is a sum of 165 ones, exact to rounding.
  EXPECT_EQ(r.path.size(), 166u);
  EXPECT_NEAR(r.length_m, 165.0, 1e-9);
}

TEST(TanBugPath, IntervalLargerThanRobotRadiusIsClamped) {
  // §5.8.2: interval > r_R is set to r_R.
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params(5.0, 2.0, 5.0);
  const TanBugPlanner planner(p, col);
  EXPECT_EQ(planner.interval_m(), 2.0);
  const TanBugResult r = tanbug_path(alternating(7.0, 23.0), p, col);
  ASSERT_TRUE(r.ok) << r.message;
  double longest_m = 0.0;
  for (size_t i = 1; i < r.path.size(); ++i) longest_m = std::max(longest_m, distance_m(r.path[i - 1], r.path[i]));
  // Straight steps are exactly r_R long (1e-9: rounding).
  EXPECT_NEAR(longest_m, 2.0, 1e-9);
  EXPECT_EQ(TanBugPlanner(thesis_params(5.0, 5.0, 3.0), col).interval_m(),
            3.0);  // no clamp below r_R
}

TEST(TanBugPlanner, FeedingOneSensorAtATimeMatchesTheBatch) {
  const WaterColumn col = thesis_column();
  const TanBugParams p = thesis_params();
  for (const auto& layout : thesis_layouts()) {
    SCOPED_TRACE(layout.name);
    TanBugPlanner planner(p, col);
    std::vector<Point> path;
    // The robot enters the water and asks for the first sensor.
    EXPECT_EQ(planner.advance(path), TanBugPlanner::Status::NeedSensor);
    ASSERT_EQ(path.size(), 1u);
    EXPECT_EQ(path.front(), p.start);
    for (const Point& s : layout.sensors) {
      ASSERT_TRUE(planner.set_next_sensor(s));
      ASSERT_EQ(planner.advance(path), TanBugPlanner::Status::NeedSensor);
      // NeedSensor means in contact: on the bubble (1e-6 m contact tolerance).
      EXPECT_NEAR(distance_m(planner.position(), s), p.r_s_m, 1e-6);
      EXPECT_EQ(planner.position(), path.back());
      // Asking again without news changes nothing.
      const size_t n = path.size();
      EXPECT_EQ(planner.advance(path), TanBugPlanner::Status::NeedSensor);
      EXPECT_EQ(path.size(), n);
    }
    ASSERT_TRUE(planner.set_next_sensor(std::nullopt));
    ASSERT_EQ(planner.advance(path), TanBugPlanner::Status::ReachedEnd);
    // Same code, same inputs: bit-identical to the batch function (tolerance 0).
    const TanBugResult batch = tanbug_path(layout.sensors, p, col);
    ASSERT_TRUE(batch.ok);
    ASSERT_EQ(path.size(), batch.path.size());
    for (size_t i = 0; i < path.size(); ++i) ASSERT_EQ(path[i], batch.path[i]) << i;
    // Finished: nothing more to plan, no new target accepted.
    EXPECT_EQ(planner.advance(path), TanBugPlanner::Status::ReachedEnd);
    EXPECT_EQ(path.size(), batch.path.size());
    EXPECT_FALSE(planner.set_next_sensor(Point{20.0, 10.0}));
  }
}

TEST(TanBugPlanner, RejectsBadSensorsAndParameters) {
  const WaterColumn col = thesis_column();
  TanBugPlanner planner(thesis_params(), col);
  EXPECT_FALSE(planner.set_next_sensor(Point{std::nan(""), 10.0}));
  EXPECT_FALSE(planner.set_next_sensor(Point{20.0, -1.0}));
  EXPECT_FALSE(planner.set_next_sensor(Point{200.0, 10.0}));
  EXPECT_TRUE(planner.set_next_sensor(Point{20.0, 30.0}));  // on the bottom is inside

  TanBugParams bad = thesis_params();
  bad.interval_m = 0.0;
  EXPECT_THROW(TanBugPlanner(bad, col), std::invalid_argument);
  const TanBugResult r = tanbug_path(alternating(7.0, 23.0), bad, col);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("interval_m"), std::string::npos) << r.message;

  bad = thesis_params();
  bad.end = {165.0, 31.0};
  EXPECT_NE(validate_tanbug_params(bad, col).value_or("").find("end"), std::string::npos);
  bad = thesis_params();
  bad.r_s_m = -1.0;
  EXPECT_NE(validate_tanbug_params(bad, col).value_or("").find("r_s_m"), std::string::npos);

  const TanBugResult r2 = tanbug_path({{20.0, 10.0}, {40.0, 50.0}}, thesis_params(), col);
  EXPECT_FALSE(r2.ok);
  EXPECT_NE(r2.message.find("sensor 1"), std::string::npos) << r2.message;
}

TEST(TanBugPlanner, StepCapEndsALegWithAFailureNotAHang) {
  const WaterColumn col = thesis_column();
  TanBugParams p = thesis_params();
  EXPECT_GT(TanBugPlanner(p, col).max_steps_per_leg(), 165);  // derived: longer than any sane leg
  p.max_steps_per_leg = 3;
  const TanBugResult r = tanbug_path(alternating(7.0, 23.0), p, col);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("steps"), std::string::npos) << r.message;
  TanBugPlanner planner(p, col);
  std::vector<Point> path;
  ASSERT_TRUE(planner.set_next_sensor(Point{15.0, 7.0}));
  EXPECT_EQ(planner.advance(path), TanBugPlanner::Status::Failed);
  EXPECT_EQ(planner.advance(path), TanBugPlanner::Status::Failed);  // stays failed
  EXPECT_FALSE(planner.set_next_sensor(std::nullopt));
}

TEST(TanBugSensing, EveryNthAndAtX) {
  const WaterColumn col = thesis_column();
  const TanBugResult r = tanbug_path(alternating(7.0, 23.0), thesis_params(), col);
  ASSERT_TRUE(r.ok);
  // §5.8.1: N_sense = 9, every floor(N_path / 9)-th point.
  const auto every = tanbug_sensing_points(r.path, 9);
  ASSERT_EQ(every.size(), 9u);
  const size_t step = r.path.size() / 9;
  for (size_t k = 0; k < every.size(); ++k) EXPECT_EQ(every[k], r.path[(k + 1) * step - 1]);

  const std::vector<double> xs{22.5, 37.5, 52.5, 67.5, 82.5, 97.5, 112.5, 127.5, 142.5};
  const auto at_x = tanbug_sensing_points(r.path, xs);
  ASSERT_EQ(at_x.size(), xs.size());
  for (size_t k = 0; k < xs.size(); ++k) EXPECT_DOUBLE_EQ(at_x[k].x_m, xs[k]);
}

}  // namespace
}  // namespace aquapath::core
