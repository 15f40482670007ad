#pragma once
/// Layouts of the thesis used across the tests.

#include "core/model/layout.h"
#include "core/model/water_column.h"

namespace aquapath::test {

/// n sensors 15 m apart (x = 15 i) at the depths `depth_of(i)` (i 1-based) and V waypoints per gap.
template <typename DepthFn>
core::Layout thesis_layout(int n, int v, DepthFn depth_of, double waypoint_depth_m = 10.0) {
  core::Layout l;
  for (int i = 1; i <= n; ++i) {
    l.sensors.push_back({15.0 * i, depth_of(i)});
    l.sensor_ids.push_back(i);
  }
  for (int i = 1; i < n; ++i) {
    for (int k = 1; k <= v; ++k) l.waypoints.push_back({15.0 * i + 15.0 * k / (v + 1), waypoint_depth_m});
  }
  return l;
}

inline core::Layout straight_layout(int n, int v, double z_m = 10.0) {
  return thesis_layout(
      n, v, [z_m](int) { return z_m; }, z_m);
}

/// The thesis column for n sensors: 30 m deep, x in [0, 15 (n + 1)), 1 m grid.
inline core::WaterColumn thesis_column(int n) {
  core::WaterColumn c;
  c.depth_m = 30.0;
  c.grid_m = 1.0;
  c.x_min_m = 0.0;
  c.x_max_m = 15.0 * (n + 1);
  return c;
}

}  // namespace aquapath::test
