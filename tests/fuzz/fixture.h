#pragma once
/// The fixed network the agent fuzzers (fuzz_agent.cpp) and their seed recorder (make_seeds.cpp)
/// share: the input's first bytes pick the algorithm from the role's list and the sensor.

#include <vector>

#include "core/run/network_runner.h"

namespace aquapath::fuzz {

/// 5 sensors, V = 1, a channel with range 40 m and no loss.
constexpr const char* kScenario = R"(
seed: 3
sensors: {spacing_m: 15, depths_m: [10, 12, 10, 14, 10]}
robot_waypoints: {per_gap: 1, depths_m: 10}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 90, z_m: 10}}
adaptive: {min_iterations: 5, max_iterations: 30}
channel: {range_m: 40}
)";

/// Roles as AQUAPATH_FUZZ_ROLE numbers them.
enum Role { kSensorRole = 0, kRobotRole = 1, kPlannerRole = 2 };

/// The protocols that have `role`: the planner is VORONOI's, the robot all but depth's.
inline std::vector<core::Algorithm> algorithms_of(int role) {
  using core::Algorithm;
  if (role == kPlannerRole) return {Algorithm::kVoronoi};
  if (role == kRobotRole) return {Algorithm::kAdaptive, Algorithm::kVoronoi, Algorithm::kTanBug};
  return {Algorithm::kDepth, Algorithm::kAdaptive, Algorithm::kVoronoi, Algorithm::kTanBug};
}

/// An event's opcode: bit 3 set, a timer firing (index op % timers set so far); clear, a frame of
/// type op % kTypeCount followed by a length byte and the payload. op >> 4 advances time.
constexpr unsigned kTimerBit = 0x08;

}  // namespace aquapath::fuzz
