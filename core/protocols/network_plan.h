#pragma once
/// What every node of a network run is configured with before the deployment: the protocol, the
/// initial layout, the controller set-up and the retry timing. Shared read-only by the agents.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/model/adaptive.h"
#include "core/model/robot.h"
#include "core/net/channel.h"
#include "core/net/codec.h"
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
  ChannelConfig channel;   ///< the scenario's, or SCENARIO.md's defaults when it has none
  int give_up_after = 30;  ///< `faults_detection.give_up_after` (NetworkPlan::give_up_after)
};

/// The parallel schedule's spatial-reuse TDMA (docs/network.md): rounds of `slots` slots of
/// `slot_s`; in round r the sensors of colour r mod 2 transmit, each in its own slot. Two sensors
/// of a colour share a slot only when their anchored x are more than twice the range apart, so
/// no node can hear both; a slot holds the longest frame's air time, the longest propagation
/// delay in range and the guard, so a frame has reached every receiver before the next slot.
/// A cycle is two rounds (one of each colour); with a robot (ADAPTIVE) each cycle ends with the
/// robot's slot, which no sensor uses.
struct TdmaSchedule {
  double slot_s = 0.0;
  std::size_t slots = 1;          ///< sensor slots per round (the larger colour's count)
  std::vector<std::size_t> slot;  ///< per sensor
  double robot_slot_s = 0.0;      ///< 0: no robot slot
  /// One round's sensor slots.
  double round_s() const { return slot_s * static_cast<double>(slots); }
  /// Two rounds and the robot's slot.
  double cycle_s() const { return 2.0 * round_s() + robot_slot_s; }
  /// When round r begins (computed the same way everywhere).
  double round_start(int r) const { return static_cast<double>(r / 2) * cycle_s() + (r % 2 ? round_s() : 0.0); }
  /// Sensor s's slot in round r.
  double slot_start(int r, std::size_t s) const { return round_start(r) + static_cast<double>(slot[s]) * slot_s; }
  /// The robot's slot in cycle c.
  double robot_slot_start(int c) const { return static_cast<double>(c) * cycle_s() + 2.0 * round_s(); }
  /// The first robot slot that starts at `t` or later.
  double next_robot_slot(double t) const;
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
  /// Resends of a frame to a sensor after which the sender takes that sensor for lost and goes on
  /// without it (≤ max_retries; docs/faults.md); a frame to the planner or the robot is resent
  /// max_retries times.
  int give_up_after = 30;
  /// The longest a give-up takes: every back-off of give_up_after resends (retry.h), at most.
  double give_up_s() const;
  std::shared_ptr<const PackedCodec> codec;  ///< `channel.codec: packed` (else null: CDR sizes)
  TdmaSchedule tdma;                         ///< the parallel schedule's (empty otherwise)

  /// Builds the plan for `protocol` on `initial` (sensors at their current depths); `payload_bytes`
  /// sizes the largest frames for the retry timeout (idl/wire.h's cdr_size in the tools).
  /// With `channel.codec: packed` the plan sizes frames with its own codec instead.
  static NetworkPlan make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                          const Layout& initial, bool run_controller, const FrameSizer& payload_bytes);
  /// The payload bytes of a frame on air: the codec's when packed, else `cdr_bytes`.
  FrameSizer sizer(const FrameSizer& cdr_bytes) const;
  /// The parallel schedule's sensor agents run (the controller with `schedule: parallel`).
  bool parallel() const { return run_controller && params.schedule == Schedule::kParallel; }
  size_t sensor_count() const { return initial.sensors.size(); }
  /// The largest DepthUpdate.iteration a frame carries: a sweep number (max_iterations), on the
  /// parallel schedule the sender's turns with the Final wave, or its loss count (ParallelSensorAgent).
  std::uint16_t max_wire_iteration() const;
  /// The objective's normalization of the live layout, the sensors `gone` marks left out as if
  /// they had never been deployed (the missing-sensor run's); `norm` when none is.
  Normalization norm_without(const std::vector<bool>& gone) const;
  /// The run's x quantum (`channel.x_quantum_m`): every position an agent sends or decodes.
  double x_quantum_m() const { return config.channel.x_quantum_m; }
  /// A position as the wire carries it, and back, with the run's x quantum.
  WirePoint to_wire(const Point& p) const { return core::to_wire(p, x_quantum_m()); }
  Point from_wire(const WirePoint& w) const { return core::from_wire(w, x_quantum_m()); }
  NodeId sensor_id(size_t s) const { return static_cast<NodeId>(initial.sensor_ids[s]); }
  /// What sensor `s` broadcasts: its own depth and its waypoints', then the depths it relays for
  /// the sensors up to hops - 1 away, each node's depth as `depth_of(node index)` gives it.
  std::vector<DepthEntry> depth_entries(size_t s, const std::function<double(size_t)>& depth_of) const;
  /// Index of a sensor id, or nullopt.
  std::optional<size_t> sensor_index(NodeId id) const;
  /// The plan with the chain re-linked around the sensors `lost` marks (docs/faults.md): the
  /// neighbourhoods, slabs and waypoint owners of the live sensors as if the lost ones had never
  /// been deployed (their neighbours become neighbours, their waypoints go to the nearest live
  /// sensor), node indices unchanged; a lost sensor owns nothing and its slab is empty.
  /// `restarted` marks sensors that came back (a restart fault): they are in the chain again
  /// (neighbourhoods, slabs) but own no waypoints: theirs stay with the sensors that adopted them
  /// (each waypoint goes to the nearest sensor neither lost nor restarted).
  NetworkPlan relinked(const std::vector<bool>& lost, const std::vector<bool>& restarted = {}) const;
  /// This plan with waypoint w owned by sensor s for each (w, s) of `given` (the parallel
  /// schedule's hand-over after the robot's notice: docs/faults.md). A sensor `lost` marks is named
  /// the owner but moves nothing (its share stays empty).
  NetworkPlan with_owners(const std::map<size_t, size_t>& given, const std::vector<bool>& lost) const;
};

/// The plan a sensor agent acts on: the deployment's, or one re-linked round the sensors it takes
/// for lost (NetworkPlan::relinked). A re-link replaces it; the replaced plan stays alive until the
/// agent's next callback begins (begin_callback(), the first thing in on_start, on_frame and
/// on_timer), so a reference into the plan taken in a callback lives through that callback.
class RelinkablePlan {
 public:
  /// `own`: the plan to start from (a restarted sensor's), null: the deployment's.
  explicit RelinkablePlan(const NetworkPlan& deployment, std::shared_ptr<const NetworkPlan> own = nullptr)
      : base_(deployment), relinked_(std::move(own)) {}
  const NetworkPlan& base() const { return base_; }
  const NetworkPlan& operator*() const { return relinked_ ? *relinked_ : base_; }
  const NetworkPlan* operator->() const { return &**this; }
  /// A re-linked plan is in use (not the deployment's).
  bool relinked() const { return relinked_ != nullptr; }
  /// The deployment re-linked round `lost`, with `restarted` in the chain owning no waypoints.
  /// `given`: waypoints whose owner is decided otherwise (NetworkPlan::with_owners).
  void relink(const std::vector<bool>& lost, const std::vector<bool>& restarted,
              const std::map<size_t, size_t>& given = {}) {
    retire();
    NetworkPlan p = base_.relinked(lost, restarted);
    relinked_ = std::make_shared<const NetworkPlan>(given.empty() ? std::move(p) : p.with_owners(given, lost));
  }
  /// Back to the deployment's plan (nobody lost or restarted).
  void reset() { retire(); }
  /// Frees the plans replaced in the previous callback.
  void begin_callback() { retired_.clear(); }

 private:
  void retire() {
    if (relinked_) retired_.push_back(std::move(relinked_));
  }
  const NetworkPlan& base_;
  std::shared_ptr<const NetworkPlan> relinked_;
  std::vector<std::shared_ptr<const NetworkPlan>> retired_;  // replaced in the current callback
};

}  // namespace aquapath::core
