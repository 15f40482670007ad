// Which processes a run needs (core/run/roles.h): the one answer of the network runner, the
// channel emulator and deploy/run.sh.

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/run/roles.h"

namespace aquapath::core {
namespace {

const std::vector<int> kSensors = {1, 2, 4, 7};  // sensor 3, 5 and 6 absent

TEST(Roles, PerAlgorithm) {
  using R = std::vector<Role>;
  EXPECT_EQ(roles_of(Algorithm::kDepth), (R{Role::kSensor}));
  EXPECT_EQ(roles_of(Algorithm::kAdaptive), (R{Role::kSensor, Role::kRobot}));
  EXPECT_EQ(roles_of(Algorithm::kTanBug), (R{Role::kSensor, Role::kRobot}));
  EXPECT_EQ(roles_of(Algorithm::kVoronoi), (R{Role::kSensor, Role::kPlanner, Role::kRobot}));
  // §5.10: the union of depth, voronoi, tanbug and adaptive.
  EXPECT_EQ(roles_of(Algorithm::kAll), (R{Role::kSensor, Role::kPlanner, Role::kRobot}));
}

TEST(Roles, NodeIdsInTheOrderTheSimulatorAddsTheAgents) {
  using Ids = std::vector<NodeId>;
  EXPECT_EQ(node_ids(kSensors, Algorithm::kDepth), (Ids{1, 2, 4, 7}));
  EXPECT_EQ(node_ids(kSensors, Algorithm::kAdaptive), (Ids{1, 2, 4, 7, kRobotId}));
  EXPECT_EQ(node_ids(kSensors, Algorithm::kTanBug), (Ids{1, 2, 4, 7, kRobotId}));
  EXPECT_EQ(node_ids(kSensors, Algorithm::kVoronoi), (Ids{1, 2, 4, 7, kPlannerId, kRobotId}));
  EXPECT_EQ(node_ids(kSensors, Algorithm::kAll), (Ids{1, 2, 4, 7, kPlannerId, kRobotId}));
}

TEST(Roles, NamesAndIds) {
  EXPECT_STREQ(to_string(Role::kSensor), "sensor");
  EXPECT_STREQ(to_string(Role::kRobot), "robot");
  EXPECT_STREQ(to_string(Role::kPlanner), "planner");
  EXPECT_EQ(role_of(kRobotId), Role::kRobot);
  EXPECT_EQ(role_of(kPlannerId), Role::kPlanner);
  EXPECT_EQ(role_of(1), Role::kSensor);
}

TEST(Roles, AQuotedVoronoiGetsThePlanner) {
  // deploy/run.sh once grepped `^algorithm:` and missed the planner of a quoted name.
  const Scenario s =
      parse_scenario("sensors: {spacing_m: 15, depths_m: [10, 12, 10]}\nalgorithm: \"voronoi\"\n", "test");
  ASSERT_EQ(s.algorithm, Algorithm::kVoronoi);
  const std::vector<Role> roles = roles_of(s.algorithm);
  EXPECT_NE(std::find(roles.begin(), roles.end(), Role::kPlanner), roles.end());
}

}  // namespace
}  // namespace aquapath::core
