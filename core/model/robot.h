#pragma once
/// The robot's kinematics and route ends (§3.2).

#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/geometry/interval.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// The robot (§3.2).
struct RobotConfig {
  double speed_mps = 1.0;
  std::optional<Point> start;
  std::optional<Point> end;
};

/// What validate(RobotConfig) accepts; the scenario key table documents it.
namespace robot_limits {
inline constexpr Interval kSpeed_mps = Interval::above(0.0);  ///< speed_mps
}  // namespace robot_limits

/// The first field of `robot` that cannot be used in `column` (name, value, what is accepted), or
/// nullopt: the speed, and the depth of a given start or end (which must lie in the water column).
inline std::optional<FieldError> validate(const RobotConfig& robot, const WaterColumn& column) {
  if (auto error = check_field("speed_mps", robot.speed_mps, robot_limits::kSpeed_mps)) return error;
  std::ostringstream in_column;
  in_column << "in the water column [0, " << column.depth_m << "] m";
  const Interval depths = Interval::closed(0.0, column.depth_m);
  for (const auto& [name, end] : {std::pair{"start.z_m", robot.start}, std::pair{"end.z_m", robot.end}}) {
    if (end && !depths.contains(end->z_m)) return FieldError{name, end->z_m, in_column.str()};
  }
  return std::nullopt;
}

/// The robot's start and end: the configured ones, else the column's ends at the first and last
/// sensor's depth.
inline std::pair<Point, Point> robot_route_ends(const RobotConfig& robot, const WaterColumn& column,
                                                const std::vector<Point>& sensors) {
  const double z_first = sensors.empty() ? 0.0 : sensors.front().z_m;
  const double z_last = sensors.empty() ? 0.0 : sensors.back().z_m;
  return {robot.start.value_or(Point{column.x_min_m, z_first}), robot.end.value_or(Point{column.x_max_m, z_last})};
}

}  // namespace aquapath::core
