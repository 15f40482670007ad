// Scenario parsing and validation: every kind of bad value is refused with its key named.

#include <gtest/gtest.h>

#include <string>

#include "core/model/posterior.h"
#include "core/io/scenario.h"

namespace aquapath::core {
namespace {

const std::string kMinimal = R"(
sensors: {spacing_m: 15, depths_m: [10, 10, 10]}
)";

std::string refusal(const std::string& yaml) {
  try {
    parse_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expect_refused(const std::string& yaml, const std::string& key, const std::string& value = "") {
  const std::string msg = refusal(yaml);
  ASSERT_FALSE(msg.empty()) << "accepted: " << yaml;
  EXPECT_NE(msg.find(key), std::string::npos) << "message does not name " << key << ": " << msg;
  if (!value.empty()) {
    EXPECT_NE(msg.find(value), std::string::npos) << "message does not show " << value << ": " << msg;
  }
}

TEST(Scenario, DefaultFileLoadsWithThesisDefaults) {
  const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/default.yaml");
  EXPECT_EQ(s.layout.sensors.size(), 10u);
  EXPECT_EQ(s.layout.waypoints.size(), 27u);
  EXPECT_DOUBLE_EQ(s.layout.waypoints.front().x_m, 18.75);
  EXPECT_DOUBLE_EQ(s.column.x_max_m, 165.0);
  EXPECT_DOUBLE_EQ(s.adaptive.alpha, 0.1);
  EXPECT_EQ(s.algorithm, Algorithm::kAdaptive);
  ASSERT_TRUE(s.robot.start.has_value());
  EXPECT_DOUBLE_EQ(s.robot.end->x_m, 165.0);
}

TEST(Scenario, EveryShippedScenarioLoads) {
  for (const char* name : {"default", "thesis-5-9-5-missing", "thesis-5-9-6-roi", "thesis-5-7-zigzag"}) {
    EXPECT_NO_THROW(load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml")) << name;
  }
}

TEST(Scenario, MissingSensorsKeepTheirWaypoints) {
  const Scenario s = parse_scenario("sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10], missing: [2]}\nrobot_waypoints: {per_gap: 1}\n", "t");
  ASSERT_EQ(s.layout.sensors.size(), 3u);
  EXPECT_EQ(s.layout.sensor_ids, (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(s.layout.waypoints.size(), 3u);  // 22.5, 37.5, 52.5 as in the full deployment
}

TEST(Scenario, PositionsAndPerWaypointDepths) {
  const Scenario s = parse_scenario(R"(
sensors: {positions: [{x_m: 10, z_m: 5}, {x_m: 30, z_m: 25}], count: 2}
robot_waypoints: {per_gap: 2, depths_m: [3, 4]}
)", "t");
  EXPECT_DOUBLE_EQ(s.layout.waypoints[1].z_m, 4.0);
  EXPECT_DOUBLE_EQ(s.column.x_max_m, 40.0);  // last sensor + the first sensor's margin
}

TEST(Scenario, RefusesBadValuesNamingTheKey) {
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, -1]}", "sensors.depths_m[1]", "-1");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 31]}", "sensors.depths_m[1]", "31");
  expect_refused(kMinimal + "covariance: {sigma_s: 0}", "covariance.sigma_s", "0");
  expect_refused(kMinimal + "covariance: {sigma_d: -2}", "covariance.sigma_d", "-2");
  expect_refused(kMinimal + "adaptive: {alpha: 1.5}", "adaptive.alpha", "1.5");
  expect_refused(kMinimal + "adaptive: {alpha: -0.1}", "adaptive.alpha");
  expect_refused(kMinimal + "adaptive: {hops: 0}", "adaptive.hops", "0");
  expect_refused(kMinimal + "adaptive: {hops: 1.5}", "adaptive.hops", "1.5");
  expect_refused(kMinimal + "adaptive: {schedule: random}", "adaptive.schedule", "random");
  expect_refused(kMinimal + "robot_waypoints: {depths_m: 40}", "robot_waypoints.depths_m", "40");
  expect_refused(kMinimal + "robot: {start: {x_m: 0, z_m: -3}}", "robot.start.z_m", "-3");
  expect_refused(kMinimal + "channel: {loss: {model: fixed, probability: 2}}", "channel.loss.probability", "2");
  expect_refused(kMinimal + "channel: {loss: {model: gaussian}}", "channel.loss.model", "gaussian");
  expect_refused(kMinimal + "algorithm: astar", "algorithm", "astar");
  expect_refused(kMinimal + "water_column: {depth_m: 0}", "water_column.depth_m");
}

TEST(Scenario, RefusesUnknownKeysAndWrongTypes) {
  expect_refused(kMinimal + "adaptive: {alpah: 0.1}", "adaptive.alpah", "unknown key");
  expect_refused(kMinimal + "colour: blue", "colour", "unknown key");
  expect_refused(kMinimal + "adaptive: {k: fast}", "adaptive.k", "fast");
  expect_refused(kMinimal + "adaptive: [1, 2]", "adaptive", "mapping");
  expect_refused(kMinimal + "channel: {ideal: maybe}", "channel.ideal", "maybe");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, ten]}", "sensors.depths_m[1]", "ten");
}

TEST(Scenario, RefusesListsThatDisagreeWithTheirCount) {
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10, 10], count: 4}", "sensors.count", "4");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10, 10]}\nrobot_waypoints: {per_gap: 1, depths_m: [1, 2, 3]}",
                 "robot_waypoints.depths_m", "3 depths for 2 waypoints");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10], missing: [3]}", "sensors.missing[0]", "3");
  expect_refused("sensors: {spacing_m: 15, depths_m: [10, 10], missing: [1, 2]}", "sensors.missing", "no sensor");
  expect_refused("seed: 1", "sensors", "missing");
}

TEST(Scenario, PosteriorOfDefaultScenarioMatchesTable57) {
  const Scenario s = load_scenario(std::string(AQUAPATH_SOURCE_DIR) + "/deploy/scenarios/default.yaml");
  const PosteriorError pe(s.column, s.covariance);
  EXPECT_NEAR(pe.mean(s.layout.nodes()), 0.790, 5e-4);
  EXPECT_NEAR(pe.mean(s.layout.sensors), 0.873, 5e-4);
}

}  // namespace
}  // namespace aquapath::core
