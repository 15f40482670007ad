// Reference runs of whole scenarios: the planners' sensing points help, the §5.10 protocol, reports.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/run/runner.h"

namespace aquapath::core {
namespace {

Scenario shipped(const std::string& name) {
  return load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml");
}

TEST(Runner, PlannersSensingPointsLowerThePosterior) {
  for (const char* name : {"default", "thesis-5-7-zigzag"}) {
    const Scenario s = shipped(name);
    for (const RunRecord& r : {run_voronoi(s, s.layout.sensors, s.layout.sensor_ids),
                               run_tanbug(s, s.layout.sensors, s.layout.sensor_ids)}) {
      ASSERT_EQ(r.status, "ok") << name << " " << r.algorithm << ": " << r.message;
      EXPECT_FALSE(r.sensing_points.empty());
      // Adding points can only lower the posterior; by 0.02 at least for these layouts.
      EXPECT_LT(r.posterior_final, r.posterior_final_without_robot - 0.02) << name << " " << r.algorithm;
      EXPECT_NEAR(r.path_length_m, polyline_length_m(r.robot_path), 1e-9);
      // The path runs from the scenario's start to its end.
      EXPECT_NEAR(distance_m(r.robot_path.front(), *s.robot.start), 0.0, 1e-9);
      EXPECT_NEAR(distance_m(r.robot_path.back(), *s.robot.end), 0.0, 1e-9);
    }
  }
}

TEST(Runner, VoronoiZigzagMatchesTable51WithinTheSensingPointRule) {
  // Table 5.1 layout 1: 0.9365 without the robot; with the path's vertices as sensing points the
  // thesis reports 0.8097 (its intermediate points are unstated: we accept 0.80-0.84).
  const Scenario s = shipped("thesis-5-7-zigzag");
  const RunRecord r = run_voronoi(s, s.layout.sensors, s.layout.sensor_ids);
  EXPECT_NEAR(r.posterior_final_without_robot, 0.9365, 5e-4);
  EXPECT_GT(r.posterior_final, 0.80);
  EXPECT_LT(r.posterior_final, 0.84);
}

TEST(Runner, ComparisonSensesAtTheWaypointsX) {
  Scenario s = with_waypoints_per_gap(shipped("thesis-5-10"), 2);
  s.comparison_per_gap.clear();  // one V: depth, voronoi, tanbug, adaptive
  const auto runs = run_reference(s, Algorithm::kAll).runs;
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].algorithm, "depth");
  for (size_t i = 1; i < 3; ++i) {
    ASSERT_EQ(runs[i].sensing_points.size(), s.layout.waypoints.size()) << runs[i].algorithm;
    for (size_t k = 0; k < s.layout.waypoints.size(); ++k) {
      EXPECT_NEAR(runs[i].sensing_points[k].x_m, s.layout.waypoints[k].x_m, 1e-9);
    }
    // Planned on Algorithm 1's layout.
    EXPECT_NEAR(runs[i].sensors[3].z_m, runs[0].sensors[3].z_m, 1e-12);
  }
  EXPECT_EQ(runs[3].algorithm, "adaptive");
  EXPECT_NEAR(runs[3].sensors_initial[3].z_m, runs[0].sensors[3].z_m, 1e-12);
}

TEST(Runner, AdaptiveOnTheDefaultScenarioLowersThePosteriorAndReportsIt) {
  const Scenario s = shipped("default");
  const Report report = run_reference(s, Algorithm::kAdaptive);
  ASSERT_EQ(report.runs.size(), 1u);
  const RunRecord& r = report.runs[0];
  EXPECT_LT(r.posterior_final, r.posterior_initial - 0.05);
  const auto j = nlohmann::json::parse(to_json(report));
  const auto& run = j["runs"][0];
  for (const char* key : {"algorithm", "converged", "iterations", "posterior_error", "objective", "path_length_m",
                          "sensors", "robot_path", "sensing_points", "ledger", "sim_time_s"}) {
    EXPECT_TRUE(run.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(run["posterior_error"]["final"].get<double>(), r.posterior_final);
  EXPECT_EQ(run["sensors"].size(), 10u);
  EXPECT_EQ(run["ledger"]["bytes_sent"].get<long long>(), 0);
}

TEST(Report, RefusesToWriteNonFiniteNumbers) {
  Report report;
  RunRecord r;
  r.posterior_final = std::nan("");
  report.runs.push_back(r);
  EXPECT_THROW(to_json(report), std::domain_error);
}

TEST(Report, AFailedNetworkRunHasNoNull) {
  // A distributed run that failed before its ledger was read carries no breakdown: the report
  // shows an empty ledger's (zeros), never null.
  Report report;
  RunRecord r;
  r.mode = "network";
  r.status = "failed";
  r.message = "sensor 4 did not answer step 107";
  report.runs.push_back(r);
  const auto j = nlohmann::json::parse(to_json(report));
  const auto& b = j["runs"][0]["ledger_breakdown"];
  ASSERT_TRUE(b.is_object());
  EXPECT_EQ(b["totals"]["bytes_sent"].get<long long>(), 0);
  EXPECT_NO_THROW(require_no_null(j, "report"));
}

TEST(Report, RequireNoNullNamesThePath) {
  nlohmann::json j = {{"runs", {{{"ledger", {{"x", nullptr}}}}}}};
  try {
    require_no_null(j, "report");
    FAIL() << "a null passed";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("report.runs[0].ledger.x is null"), std::string::npos) << e.what();
  }
  j = {{"v", std::numeric_limits<double>::infinity()}};
  EXPECT_THROW(require_no_null(j, "report"), std::domain_error);
  j = {{"v", 1.5}, {"w", {1, 2, "a", true}}};
  EXPECT_NO_THROW(require_no_null(j, "report"));
}

}  // namespace
}  // namespace aquapath::core
