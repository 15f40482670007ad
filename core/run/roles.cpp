#include "core/run/roles.h"

#include <algorithm>
#include <iterator>

#include "core/run/runner.h"

namespace aquapath::core {

Protocol protocol_of(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kDepth:
      return Protocol::kDepth;
    case Algorithm::kVoronoi:
      return Protocol::kVoronoi;
    case Algorithm::kTanBug:
      return Protocol::kTanBug;
    default:
      return Protocol::kAdaptive;
  }
}

bool needs(Protocol protocol, Role role) {
  switch (role) {
    case Role::kSensor:
      return true;
    case Role::kPlanner:
      return protocol == Protocol::kVoronoi;  // VORONOI_PATH plans at the shore
    case Role::kRobot:
      return protocol != Protocol::kDepth;  // Alg. 1 moves the sensors only
  }
  return false;
}

namespace {
bool needs_any(Algorithm algorithm, Role role) {
  if (algorithm != Algorithm::kAll) return needs(protocol_of(algorithm), role);
  // §5.10: Algorithm 1 first, then each of the comparison's planners.
  auto by = [&](Algorithm a) { return needs(protocol_of(a), role); };
  return by(Algorithm::kDepth) || std::any_of(std::begin(kComparisonPlanners), std::end(kComparisonPlanners), by);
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
