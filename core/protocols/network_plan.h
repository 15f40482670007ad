#pragma once
/// What every node of a network run is configured with before the deployment: the protocol, the
/// initial layout, the controller set-up and the retry timing. Shared read-only by the agents.

#include <optional>
#include <vector>

#include "core/model/adaptive.h"
#include "core/model/robot.h"
#include "core/net/channel.h"
#include "core/net/messages.h"
#include "core/net/netsim.h"
#include "core/planners/tanbug_path.h"
#include "core/planners/voronoi_path.h"

namespace aquapath::core {

/// What a protocol run does after (or instead of) the depth controller.
enum class Protocol { kDepth, kVoronoi, kTanBug, kAdaptive };

/// What every node is configured with before a deployment (the scenario's settings).
struct ProtocolConfig {
  std::uint64_t seed = 1;   ///< seeds the retry back-off of every node
  AdaptiveParams adaptive;  ///< Alg. 1 / Alg. 4
  TanBugParams tanbug;      ///< start and end: the robot's route ends
  VoronoiOptions voronoi;   ///< start and end: the robot's
  RobotConfig robot;
  ChannelConfig channel;  ///< the scenario's, or SCENARIO.md's defaults when it has none
};

/// The deployment every node is configured with before the run: its configuration, the initial
/// layout (the deployment plan: sensors' and waypoints' x and commanded depths), the controller
/// set-up. Shared read-only by the agents of one in-process run; a DDS process builds its own copy.
struct NetworkPlan {
  Protocol protocol = Protocol::kAdaptive;
  bool run_controller = true;  ///< run Alg. 1 / Alg. 4 first (depth, adaptive)
  ProtocolConfig config;
  const SensingObjective* objective = nullptr;
  AdaptiveParams params;  ///< α = 0 for Alg. 1
  Normalization norm;
  Layout initial;  ///< quantized to the wire
  std::vector<Neighbourhood> hoods;
  std::vector<SensorShare> shares;
  std::vector<size_t> owners;      ///< waypoint -> sensor index
  std::vector<double> sense_at_x;  ///< VORONOI / TANBUG sense at these x (§5.10), else their own rule
  Point planner_position;          ///< at the surface at the shore end
  double sensor_speed_mps = 0.5;   ///< §3.2
  double timeout_s = 1.0;          ///< first retry after 1-2 timeouts, then exponential back-off (x16 at most)
  int max_retries = 30;

  /// Builds the plan for `protocol` on `initial` (sensors at their current depths); `payload_bytes`
  /// sizes the largest frames for the retry timeout (idl/wire.h's cdr_size in the tools).
  static NetworkPlan make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                          const Layout& initial, bool run_controller, const FrameSizer& payload_bytes);
  size_t sensor_count() const { return initial.sensors.size(); }
  NodeId sensor_id(size_t s) const { return static_cast<NodeId>(initial.sensor_ids[s]); }
  /// Index of a sensor id, or nullopt.
  std::optional<size_t> sensor_index(NodeId id) const;
};

}  // namespace aquapath::core
