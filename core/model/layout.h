#pragma once
/// The nodes of a network: anchored sensors and the robot waypoints they own (thesis §4.4.1).

#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

/// Sensors (present ones, ascending x) and robot waypoints (ascending x). Node index k runs over
/// sensors first, then waypoints: the thesis' order {p_1 … p_N, p^R_1 … p^R_M} (Alg. 4 line 37).
struct Layout {
  std::vector<Point> sensors;
  std::vector<int> sensor_ids;  ///< 1-based scenario ids, parallel to sensors
  std::vector<Point> waypoints;

  size_t node_count() const { return sensors.size() + waypoints.size(); }
  bool is_sensor(size_t k) const { return k < sensors.size(); }
  const Point& node(size_t k) const { return is_sensor(k) ? sensors[k] : waypoints[k - sensors.size()]; }
  Point& node(size_t k) { return is_sensor(k) ? sensors[k] : waypoints[k - sensors.size()]; }
  /// Every node, sensors then waypoints.
  std::vector<Point> nodes() const;
};

/// What one node knows and where it integrates (see Neighbourhoods).
struct Neighbourhood {
  std::vector<size_t> known;  ///< node indices, ascending (the thesis order); includes the node itself
  size_t self_position = 0;   ///< position of the node itself in `known`
  double x_lo_m = 0.0;        ///< integration range [x_lo_m, x_hi_m)
  double x_hi_m = 0.0;
  std::vector<size_t> chain_prev_next;  ///< waypoint indices adjacent in the robot's chain (waypoints only)
};

/// Who knows whom with a given `hops` (thesis §4.4.8, §5.3).
///
/// Each waypoint is owned by its nearest sensor (ties go to the sensor with the smaller x),
/// which computes its updates and hands it to the robot ("each sensor node is responsible for …
/// the robot sensing locations closest to it"). A sensor hears the sensors up to `hops` places
/// away on either side and the waypoints they own; a waypoint knows what its owner knows.
/// The node's gradient integrates only over x in [x of the farthest known sensor on the left,
/// x of the farthest on the right] — the cells its neighbourhood covers, where the partial sum
/// of covariances is close to the full one — extended to the column's edge at the network's
/// ends. With hops ≥ the number of sensors every node knows everything and integrates the whole
/// grid: the exact global gradient.
std::vector<Neighbourhood> make_neighbourhoods(const Layout& layout, int hops, double x_min_m, double x_max_m);

/// What one sensor contributes to the sweep objective (the convergence test needs no global
/// knowledge): the cells of its slab — x from the midpoint with its left neighbour to the midpoint
/// with its right one, the column's edges at the network's ends — and the chain segments that
/// start at the waypoints it owns. The slabs partition the grid, the segments the chain.
struct SensorShare {
  double slab_lo_m = 0.0;
  double slab_hi_m = 0.0;
  std::vector<size_t> owned;  ///< waypoint indices, ascending
};

/// The shares of every sensor.
std::vector<SensorShare> make_shares(const Layout& layout, double x_min_m, double x_max_m);

/// Owner sensor (index into layout.sensors) of every waypoint.
std::vector<size_t> waypoint_owners(const Layout& layout);

}  // namespace aquapath::core
