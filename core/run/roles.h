#pragma once
/// Which processes take part in a run: the one answer for the in-process network run, the channel
/// emulator and deploy/run.sh (through `aquapath-sim roles`).

#include <vector>

#include "core/io/scenario.h"
#include "core/net/messages.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

/// What a node process hosts: sensors, the robot or the central planner.
enum class Role { kSensor, kRobot, kPlanner };

/// The role's name as `aquapath-sim roles` prints it and reports list it: "sensor", "robot", "planner".
const char* to_string(Role role);

/// The role of the node with id `id` (the robot's, the planner's or a sensor's).
Role role_of(NodeId id);

/// The protocol that runs `algorithm` over the network (kAll: its sub-runs each have their own).
Protocol protocol_of(Algorithm algorithm);

/// Whether a run of `protocol` needs a node of `role`: the one rule behind roles_of, node_ids and
/// the agents a run creates.
bool needs(Protocol protocol, Role role);

/// The roles a run of `algorithm` needs, sensors first, then the planner, then the robot;
/// kAll: the union over its §5.10 sub-runs (depth, then voronoi, tanbug and adaptive per V).
std::vector<Role> roles_of(Algorithm algorithm);

/// The node ids of a run of `algorithm` over the sensors `sensor_ids` (in the layout's order), in
/// the order the in-process simulator adds their agents: the sensors, then the planner, then the
/// robot. The order fixes the order of simultaneous events, so keep it. kAll: the union as above.
std::vector<NodeId> node_ids(const std::vector<int>& sensor_ids, Algorithm algorithm);

}  // namespace aquapath::core
