#pragma once
/// The three algorithms as protocols (issue 4): SensorAgent, RobotAgent and PlannerAgent, each an
/// event-driven state machine over AgentContext (no DDS, no wall clock). The same classes run in
/// the in-process simulator and, later, inside the DDS processes.

#include <memory>
#include <optional>
#include <vector>

#include "core/model/adaptive.h"
#include "core/model/robot.h"
#include "core/net/agent.h"
#include "core/net/channel.h"
#include "core/planners/tanbug_path.h"
#include "core/planners/voronoi_path.h"

namespace aquapath::core {

/// What a protocol run does after (or instead of) the depth controller.
enum class Protocol { kDepth, kVoronoi, kTanBug, kAdaptive };

/// What every node is configured with before a deployment (the scenario's settings).
struct ProtocolConfig {
  std::uint64_t seed = 1;      ///< seeds the retry back-off of every node
  AdaptiveParams adaptive;     ///< Alg. 1 / Alg. 4
  TanBugParams tanbug;         ///< start and end: the robot's route ends
  VoronoiOptions voronoi;      ///< start and end: the robot's
  RobotConfig robot;
  ChannelConfig channel;       ///< the scenario's, or SCENARIO.md's defaults when it has none
};

/// The deployment every node is configured with before the run: its configuration, the initial
/// layout (the deployment plan: sensors' and waypoints' x and commanded depths), the controller
/// set-up. Shared read-only by the agents of one in-process run; a DDS process builds its own copy.
struct NetworkPlan {
  Protocol protocol = Protocol::kAdaptive;
  bool run_controller = true;  ///< run Alg. 1 / Alg. 4 first (depth, adaptive)
  ProtocolConfig config;
  const SensingObjective* objective = nullptr;
  AdaptiveParams params;       ///< α = 0 for Alg. 1
  Normalization norm;
  Layout initial;              ///< quantized to the wire
  std::vector<Neighbourhood> hoods;
  std::vector<SensorShare> shares;
  std::vector<size_t> owners;  ///< waypoint -> sensor index
  std::vector<double> sense_at_x;  ///< VORONOI / TANBUG sense at these x (§5.10), else their own rule
  Point planner_position;      ///< at the surface at the shore end
  double sensor_speed_mps = 0.5;   ///< §3.2
  double timeout_s = 1.0;      ///< first retry after 1-2 timeouts, then exponential back-off (x16 at most)
  int max_retries = 30;

  /// Builds the plan for `protocol` on `initial` (sensors at their current depths).
  static NetworkPlan make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                          const Layout& initial, bool run_controller);
  size_t sensor_count() const { return initial.sensors.size(); }
  NodeId sensor_id(size_t s) const { return static_cast<NodeId>(initial.sensor_ids[s]); }
  /// Index of a sensor id, or nullopt.
  std::optional<size_t> sensor_index(NodeId id) const;
};

/// One anchored sensor: depth controller, relay of positions to the planner, the robot's guide.
class SensorAgent : public Agent {
 public:
  SensorAgent(const NetworkPlan& plan, size_t index);
  NodeId id() const override { return plan_.sensor_id(index_); }
  Point position(SimTime t) const override { return motion().at(t); }
  Motion motion() const override;
  void on_start(AgentContext& ctx) override;
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t id, AgentContext& ctx) override;
  bool done() const override;

  /// The depth this sensor believes node k has (its own nodes: exact).
  double known_depth(size_t k) const { return table_[k].cur; }
  bool controller_finished() const { return stopped_; }
  bool failed() const { return failed_; }
  /// Who did not answer when this sensor gave up.
  NodeId unanswered() const { return unanswered_; }
  int iterations() const { return iteration_; }
  bool converged() const { return converged_; }
  SimTime converged_at() const { return converged_at_; }
  /// Frames rejected as malformed or foreign (bad ids, depths, lengths).
  int rejected() const { return rejected_; }
  /// The sweep objective per iteration (kept by the first sensor, which decides).
  const std::vector<double>& objectives() const { return objectives_; }

 private:
  struct Known {
    double cur = 0.0;
    double prev = 0.0;
    int cur_iter = 0;
    bool direct = false;
  };
  void take_turn(std::uint8_t phase, float partial, AgentContext& ctx);
  void send_token(NodeId to, std::uint8_t phase, float partial, AgentContext& ctx);
  void broadcast_state(std::uint8_t phase, AgentContext& ctx);
  void after_stop(AgentContext& ctx);
  void learn(const Frame& frame, const DepthUpdate& update);
  double view(size_t k) const;
  void set_own(size_t k, double z, SimTime now);
  std::vector<DepthEntry> entries() const;
  bool valid(const Frame& frame) const;
  void send_report(AgentContext& ctx);
  void handoff(NodeId to, AgentContext& ctx);
  bool expected_token(const Frame& frame, const DepthUpdate& update) const;

  const NetworkPlan& plan_;
  size_t index_;
  std::vector<Known> table_;
  std::vector<bool> direct_nodes_;  // nodes this sensor hears first-hand (its own and neighbours')
  // motion of this sensor
  double z_from_ = 0.0, z_to_ = 0.0;
  SimTime t_cmd_ = 0.0;
  bool moving_ = false;
  // controller
  int iteration_ = 0;
  std::uint16_t turn_seq_ = 0;       // sequence number of the last token frame sent or handled
  bool have_turn_seq_ = false;
  std::optional<Frame> last_token_;  // what we last sent (for retries and lost implicit acks)
  NodeId awaiting_from_ = 0;
  int token_retries_ = 0;
  int pending_retries_ = 0;
  bool next_turn_ = false;
  bool stopped_ = false, converged_ = false, failed_ = false;
  SimTime converged_at_ = 0.0;
  ConvergenceRule rule_;
  std::vector<double> objectives_;
  // relays
  std::vector<std::uint16_t> report_ids_;
  std::vector<WirePoint> report_points_;
  std::optional<Frame> pending_;     // a report or hand-off awaiting its Ack
  std::uint16_t next_seq_ = 0x8000;
  std::vector<std::pair<NodeId, std::uint16_t>> handled_;  // (src, seq) of reports already relayed
  int rejected_ = 0;
  NodeId unanswered_ = 0;
  std::uint64_t rng_;
};

/// The robot: follows a plan (VORONOI), plans on board (TANBUG), visits the waypoints the sensors
/// hand it (ADAPTIVE).
class RobotAgent : public Agent {
 public:
  explicit RobotAgent(const NetworkPlan& plan);
  NodeId id() const override { return kRobotId; }
  Point position(SimTime t) const override { return motion().at(t); }
  Motion motion() const override;
  void on_start(AgentContext& ctx) override;
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t id, AgentContext& ctx) override;
  bool done() const override { return arrived_ || failed_; }

  const std::vector<Point>& travelled() const { return travelled_; }
  bool failed() const { return failed_; }
  const std::string& message() const { return message_; }
  SimTime dive_time() const { return dive_time_; }
  /// When it reached the end of its route.
  SimTime arrived_at() const { return arrived_at_; }
  int rejected() const { return rejected_; }

 private:
  void go(AgentContext& ctx);
  void query(AgentContext& ctx);
  void fail(const std::string& why) { failed_ = true; message_ = why; }

  const NetworkPlan& plan_;
  Point start_, end_;
  std::vector<Point> queue_;        // points still to visit, in order
  std::vector<Point> travelled_;
  Point from_;
  SimTime t_from_ = 0.0, t_to_ = 0.0;
  bool moving_ = false, arrived_ = false, failed_ = false, started_ = false;
  std::string message_;
  SimTime dive_time_ = 0.0;
  SimTime arrived_at_ = 0.0;
  // TANBUG
  std::unique_ptr<TanBugPlanner> tanbug_;
  // TANBUG / ADAPTIVE: the sensor to ask next
  std::optional<size_t> ask_;
  std::vector<bool> handed_;        // ADAPTIVE: sensors that handed over their waypoints
  bool waiting_reply_ = false;
  int retries_ = 0;
  std::uint16_t seq_ = 1;
  int rejected_ = 0;
  std::uint64_t rng_;
};

/// The optional central planner at the shore: collects the sensors' positions and plans
/// VORONOI_PATH, then hands the plan to the robot over the surface link.
class PlannerAgent : public Agent {
 public:
  explicit PlannerAgent(const NetworkPlan& plan) : plan_(plan) {}
  NodeId id() const override { return kPlannerId; }
  Point position(SimTime) const override { return plan_.planner_position; }
  void on_start(AgentContext&) override {}
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t, AgentContext&) override {}
  bool done() const override { return planned_; }

  bool planned() const { return planned_; }
  const std::vector<Point>& sensors() const { return positions_; }
  const std::vector<Point>& sensing_points() const { return sensing_; }
  const std::string& message() const { return message_; }

 private:
  const NetworkPlan& plan_;
  std::vector<Point> positions_;
  std::vector<bool> have_;
  std::vector<Point> sensing_;
  bool planned_ = false;
  std::string message_;
};

}  // namespace aquapath::core
