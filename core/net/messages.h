#pragma once
/// What travels on the acoustic medium: the in-process mirror of idl/aquapath.idl. Positions and
/// depths are quantized as on the wire (x in the run's x quantum, decimetres by default; z in
/// centimetres) so that the agents compute on exactly the values a real receiver decodes.

#include <cstdint>
#include <iterator>
#include <variant>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/geometry/quanta.h"

namespace aquapath::core {

/// Node ids on the medium: sensors keep their 1-based scenario ids.
using NodeId = std::uint16_t;
constexpr NodeId kBroadcast = 0xFFFF;
constexpr NodeId kRobotId = 0xFFFE;
constexpr NodeId kPlannerId = 0xFFFD;

/// One node's depth: `node` is a sensor id, or kWaypointFlag | waypoint index (0-based).
struct DepthEntry {
  std::uint16_t node = 0;
  std::uint16_t depth_cm = 0;
};
constexpr std::uint16_t kWaypointFlag = 0x8000;

/// A position on the wire.
struct WirePoint {
  std::uint16_t x_dm = 0;  ///< x in quanta of the run's `channel.x_quantum_m` (decimetres by default, hence the name)
  std::uint16_t z_cm = 0;
};

/// A position as the wire carries it (x in quanta of `x_quantum_m`, z in centimetres), and back.
inline WirePoint to_wire(const Point& p, double x_quantum_m) {
  return {x_to_wire(p.x_m, x_quantum_m), depth_to_wire(p.z_m)};
}
inline Point from_wire(const WirePoint& w, double x_quantum_m) {
  return {x_from_wire(w.x_dm, x_quantum_m), depth_from_wire(w.z_cm)};
}

/// The token holder's task, DepthUpdate::phase on the wire (the values are the IDL's; 2 is unused).
enum class TokenPhase : std::uint8_t {
  kSensorsMove = 0,    ///< outwards: each sensor moves itself
  kWaypointsMove = 1,  ///< back: each sensor moves its waypoints and adds its objective term
  /// back, as kWaypointsMove, and a sensor found a loss in this sweep (the chain was re-linked):
  /// the first sensor re-opens its convergence test (docs/faults.md, "re-opening")
  kWaypointsMoveRelinked = 2,
  kConverged = 3,  ///< outwards: the first sensor decided the network converged
  kStopped = 4,    ///< outwards: max_iterations reached without converging
  // The parallel schedule has no token: the phase is the sender's state (core/model/parallel.h).
  kActive = 5,  ///< parallel: still moving
  kQuiet = 6,   ///< parallel: its term stopped improving
  kFinal = 7,   ///< parallel: settled for good
};

/// DepthUpdate.objective_partial of an outward token (kSensorsMove), which carries no sum: this
/// sweep restarts the adaptation from the plan (docs/faults.md, "the restart on the token chain").
/// Any other value there is 0, as before.
inline constexpr float kRestartFromPlan = 1.0f;

/// DepthEntry::depth_cm of a sensor entry that names a sensor the sender knows lost, no depth
/// (docs/faults.md, "the names of the lost"): tokens of a sweep that re-links or restarts list
/// them after the sender's own entries, so that every sensor adapts to the same live layout.
/// Runs without a loss never send one.
inline constexpr std::uint16_t kLostDepthCm = 0xFFFF;

/// Depth controller state (Alg. 1 and Alg. 4): the sender's depth, its waypoints' depths and the
/// depths it relays for nodes up to hops-1 away; the sweep token and its partial objective.
struct DepthUpdate {
  std::uint16_t iteration = 0;
  std::uint8_t phase = 0;      ///< a TokenPhase: 0 sensors move, 1 waypoints move, 3 converged, 4 stopped; 5-7 parallel
  std::uint16_t token_to = 0;  ///< the sensor whose turn is next (0: none)
  float objective_partial =
      0.0f;  ///< back tokens: running sum of the sweep's local objectives; outward: kRestartFromPlan or 0
  std::vector<DepthEntry> entries;
};

/// VORONOI: positions convergecast towards the planner at the shore, hop by hop.
struct PositionReport {
  std::uint16_t relay_to = 0;  ///< next hop (a sensor id or kPlannerId)
  std::vector<std::uint16_t> ids;
  std::vector<WirePoint> positions;
};

/// TANBUG: the sensor the robot reached names the next one (id 0: none, head for the end).
struct NextSensor {
  std::uint16_t next_id = 0;
  WirePoint position;
};

/// ADAPTIVE: a sensor hands the robot the waypoints it owns.
struct WaypointHandoff {
  std::vector<std::uint16_t> indices;  ///< 0-based waypoint indices, ascending
  std::vector<WirePoint> waypoints;
};

/// RobotQuery::want: what the robot asks for (the values are the IDL's).
constexpr std::uint8_t kWantNextSensor = 0;  ///< TANBUG: name the next sensor
constexpr std::uint8_t kWantWaypoints = 1;   ///< ADAPTIVE: your waypoints
/// ADAPTIVE: your waypoints; the robot gave up on the sensor it asked before you (docs/faults.md,
/// "After the stop"). A sensor that does not act on it answers as for kWantWaypoints.
constexpr std::uint8_t kWantWaypointsAfterLoss = 2;

/// The robot asks the sensor it is at for what it needs (next sensor or waypoints).
struct RobotQuery {
  std::uint8_t want = 0;  ///< kWantNextSensor, kWantWaypoints or kWantWaypointsAfterLoss
  WirePoint position;
};

/// Receipt of a frame with sequence number `seq` (for the retries).
struct Ack {
  std::uint16_t seq = 0;
};

using Payload = std::variant<DepthUpdate, PositionReport, NextSensor, WaypointHandoff, RobotQuery, Ack>;

/// The name of each message type, in Payload's order: the ledger's, and the IDL's without "aquapath::".
inline constexpr const char* kPayloadNames[] = {"DepthUpdate",     "PositionReport", "NextSensor",
                                                "WaypointHandoff", "RobotQuery",     "Ack"};
static_assert(std::size(kPayloadNames) == std::variant_size_v<Payload>, "one name per Payload type");

/// The name of the payload's message type, for the ledger.
inline const char* payload_name(const Payload& p) { return kPayloadNames[p.index()]; }

/// The entry names a lost sensor (a sensor entry of kLostDepthCm), no depth.
inline bool names_lost(const DepthEntry& e) { return e.depth_cm == kLostDepthCm && !(e.node & kWaypointFlag); }

/// The sensor a parallel DepthUpdate's objective_partial names lost (docs/faults.md, "the names of
/// the lost"): the id if it is a whole number 1 … 65535, else 0 (none, or no id).
inline NodeId lost_name(float partial) {
  return partial >= 1.0f && partial <= 65535.0f && partial == static_cast<float>(static_cast<NodeId>(partial))
             ? static_cast<NodeId>(partial)
             : NodeId{0};
}

/// One frame on the medium.
struct Frame {
  NodeId src = 0;
  NodeId dst = kBroadcast;
  std::uint16_t seq = 0;
  Payload payload;
};

}  // namespace aquapath::core
