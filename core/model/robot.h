#pragma once
/// The robot's kinematics and route ends (§3.2).

#include <optional>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// The robot (§3.2).
struct RobotConfig {
  double speed_mps = 1.0;
  std::optional<Point> start;
  std::optional<Point> end;
};

/// The robot's start and end: the configured ones, else the column's ends at the first and last
/// sensor's depth.
inline std::pair<Point, Point> robot_route_ends(const RobotConfig& robot, const WaterColumn& column,
                                                const std::vector<Point>& sensors) {
  const double z_first = sensors.empty() ? 0.0 : sensors.front().z_m;
  const double z_last = sensors.empty() ? 0.0 : sensors.back().z_m;
  return {robot.start.value_or(Point{column.x_min_m, z_first}), robot.end.value_or(Point{column.x_max_m, z_last})};
}

}  // namespace aquapath::core
