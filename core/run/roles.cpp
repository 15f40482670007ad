#include "core/run/roles.h"

#include <algorithm>
#include <iterator>

#include "core/run/runner.h"

namespace aquapath::core {

namespace {
bool needs(Algorithm algorithm, Role role) {
  switch (role) {
    case Role::kSensor:
      return true;
    case Role::kPlanner:
      return algorithm == Algorithm::kVoronoi;  // VORONOI_PATH plans at the shore
    case Role::kRobot:
      return algorithm != Algorithm::kDepth;  // Alg. 1 moves the sensors only
  }
  return false;
}

bool needs_any(Algorithm algorithm, Role role) {
  if (algorithm != Algorithm::kAll) return needs(algorithm, role);
  // §5.10: Algorithm 1 first, then each of the comparison's planners.
  return needs(Algorithm::kDepth, role) || std::any_of(std::begin(kComparisonPlanners), std::end(kComparisonPlanners),
                                                       [&](Algorithm a) { return needs(a, role); });
}
}  // namespace

const char* to_string(Role role) {
  switch (role) {
    case Role::kSensor:
      return "sensor";
    case Role::kRobot:
      return "robot";
    case Role::kPlanner:
      return "planner";
  }
  return "unknown";
}

Role role_of(NodeId id) {
  if (id == kRobotId) return Role::kRobot;
  if (id == kPlannerId) return Role::kPlanner;
  return Role::kSensor;
}

std::vector<Role> roles_of(Algorithm algorithm) {
  std::vector<Role> roles;
  // The simulator's order: sensors, planner, robot.
  for (Role r : {Role::kSensor, Role::kPlanner, Role::kRobot}) {
    if (needs_any(algorithm, r)) roles.push_back(r);
  }
  return roles;
}

std::vector<NodeId> node_ids(const std::vector<int>& sensor_ids, Algorithm algorithm) {
  std::vector<NodeId> ids;
  for (Role r : roles_of(algorithm)) {
    switch (r) {
      case Role::kSensor:
        for (int id : sensor_ids) ids.push_back(static_cast<NodeId>(id));
        break;
      case Role::kPlanner:
        ids.push_back(kPlannerId);
        break;
      case Role::kRobot:
        ids.push_back(kRobotId);
        break;
    }
  }
  return ids;
}

}  // namespace aquapath::core
