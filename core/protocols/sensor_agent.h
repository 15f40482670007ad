#pragma once
/// One anchored sensor: its share of the depth controller (Alg. 1 / Alg. 4), the relay of the
/// positions to the planner (VORONOI) and the robot's guide (TANBUG, ADAPTIVE).
///
/// The controller is a token passed along the chain of sensors (docs/network.md). A turn is
/// atomic (one event), so "holding the token" is never a state; what remains is:
///
///   state        | event                                     | action                                 | next
///   -------------|-------------------------------------------|----------------------------------------|------------
///   Idle         | start, first sensor                       | iteration 1: move itself, pass token   | Passing
///   Idle         | start, controller off                     | after-stop duties (hand-off, report)   | Stopped
///   Idle,        | fresh token, phase SensorsMove            | move itself, pass outwards; the last   | Passing
///   WaitingToken,|                                           | sensor turns back (as WaypointsMove)   |
///   Passing      | fresh token, phase WaypointsMove          | move waypoints, add its term, pass back| Passing
///                |   ... at the first sensor                 | decide: go on (broadcast, next sweep)  | Passing
///                |                                           |   or stop (Converged / Stopped)        | see below
///                |   ... in a network of one, go on          | its next turn on a zero-delay timer    | NextTurn
///                | fresh token, phase Converged / Stopped    | pass the stop on (the last Acks it)    |
///                Stopping/Stopped
///   NextTurn     | self timer                                | the next iteration's turn              |
///   NextTurn/Stopped Passing      | answer of the token's receiver            | cancel the token timer | WaitingToken
///   Stopping     | answer of the stop's receiver             | cancel the token timer                 | Stopped
///   Passing,     | token timer                               | resend the token with back-off         | (same)
///   Stopping     | token timer, give_up_after exceeded       | the receiver is lost: hand the token   | (same)
///                |                                           | past it (route_around, docs/faults.md) |
///   any          | retransmitted token (not fresh)           | Ack it to its sender alone             | (same)
///
/// "Fresh" is newer in sequence space than the last token this sensor sent or handled; the
/// answer is any newer DepthUpdate of the receiver, or its Ack. A give-up is an outcome, not a
/// state: the sensor keeps serving the chain. Stopping and Stopped are final for the decision, but
/// for the robot's notice of a loss after the stop (RobotQuery want 2, ADAPTIVE: docs/faults.md):
/// the told sensor re-links and starts a sweep numbered past the stop's, and a stopped sensor that
/// takes a fresh token of a later iteration than its stop's adapts again (Passing), never moving
/// the waypoints it handed to the robot; until it stops again it answers the robot with an Ack.
/// (A neighbour's watchdog sweep of a later iteration, from one that missed the stop on a lossy
/// channel, re-opens it the same way; none of the shipped lossy scenarios has one.) Any other
/// fresh token after the stop (only a misbehaving neighbour sends one) still runs its turn, and
/// the sensor stays stopped. Beside the controller: the sensor's winch (moving until the motion
/// timer), and in VORONOI the position report in flight (resent until its Ack).
///
/// After a loss found before the stop, the sweep that re-linked (phase 2) is not judged and the
/// next restarts from the plan (its outward token marked kRestartFromPlan); the tokens of both
/// name the sensors their sender knows lost (kLostDepthCm entries), and a sensor that hears a
/// name takes the live layout's plan and normalization, so that the chain re-adapts as the
/// missing-sensor run does (docs/faults.md, "the names of the lost").

#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "core/net/agent.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

/// One anchored sensor: depth controller, relay of positions to the planner, the robot's guide.
class SensorAgent : public Agent {
 public:
  /// Where the sensor is in the depth controller; transitions in the table above.
  enum class State : std::uint8_t {
    kIdle,          ///< before its first turn
    kWaitingToken,  ///< its turn is over and answered; the token is elsewhere
    kPassing,       ///< handed the token on; resending it until the receiver answers
    kNextTurn,      ///< a network of one: its next turn runs from a zero-delay timer
    kStopping,      ///< stopped; resending the stop until the receiver answers
    kStopped,       ///< stopped (converged or at max_iterations), nothing outstanding
  };

  SensorAgent(const NetworkPlan& plan, size_t index);
  /// A sensor that restarts after a crash (docs/faults.md, "restart"): a fresh agent at its
  /// anchored x and the depth `depth_m` its winch stopped at, with no memory of the protocol. It
  /// announces itself (a join: a DepthUpdate of iteration 0 naming itself as token_to, with its
  /// own depth) and waits for the chain to take it back; its waypoints stay with the sensors that
  /// adopt them (NetworkPlan::relinked).
  static std::unique_ptr<SensorAgent> restarted(const NetworkPlan& plan, size_t index, double depth_m);
  NodeId id() const override { return plan_->sensor_id(index_); }
  Point position(SimTime t) const override { return motion().at(t); }
  Motion motion() const override;
  void on_start(AgentContext& ctx) override;
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t id, AgentContext& ctx) override;
  bool done() const override;

  /// The controller's state.
  State state() const { return state_; }
  /// The depth this sensor believes node k has (its own nodes: exact).
  double known_depth(size_t k) const { return known(k).cur; }
  /// The network stopped (converged or at max_iterations), as far as this sensor knows.
  bool controller_finished() const { return state_ == State::kStopping || state_ == State::kStopped; }
  /// It gave up on a node that never answered (see unanswered()).
  bool failed() const { return unanswered_.has_value(); }
  /// Who did not answer when this sensor gave up.
  NodeId unanswered() const { return unanswered_.value_or(0); }
  int iterations() const { return iteration_; }
  /// The stop was "converged" (not "max_iterations reached").
  bool converged() const { return converged_; }
  SimTime converged_at() const { return converged_at_; }
  /// Frames rejected as malformed or foreign (bad ids, depths, lengths).
  int rejected() const { return rejected_; }
  /// The sweep objective per iteration (kept by the first sensor, which decides).
  const std::vector<double>& objectives() const { return objectives_; }
  /// The plan as this sensor now knows it: re-linked around the sensors it found lost (a replaced
  /// plan lives to the end of the callback that replaced it: RelinkablePlan).
  const NetworkPlan& plan() const { return *plan_; }
  /// The sensors it found lost (a neighbour that never answered the token, or that the token
  /// skipped), with the simulated time it found out.
  const std::vector<std::pair<NodeId, SimTime>>& lost() const { return lost_at_; }
  /// Times this sensor, as the first, re-opened its convergence test after a loss (docs/faults.md).
  int reopened() const { return reopened_; }
  /// The objective's normalization it steps and sums with: the live layout's once it knows of a
  /// loss (found, or named in a token: docs/faults.md, "the names of the lost").
  const Normalization& normalization() const { return norm_; }
  /// Sweeps in which it went back to its planned depths (the restart on the token chain).
  int restarts() const { return restarts_; }
  /// It is a restarted sensor (see restarted()).
  bool rejoined() const { return restarted_[index_]; }

 private:
  struct Known {
    double cur = 0.0;
    double prev = 0.0;
    int cur_iter = 0;
    bool direct = false;
  };
  /// A frame resent with back-off until `awaited` answers.
  struct Outstanding {
    Frame frame;
    NodeId awaited = 0;
    int retries = 0;
  };

  bool awaiting_answer() const { return state_ == State::kPassing || state_ == State::kStopping; }
  void on_depth_update(const Frame& frame, const DepthUpdate& update, AgentContext& ctx);
  void on_answer(const Frame& frame, AgentContext& ctx);
  void on_robot_query(const Frame& frame, const RobotQuery& query, AgentContext& ctx);
  void take_turn(TokenPhase phase, float partial, AgentContext& ctx);
  void move_self(AgentContext& ctx);
  /// The restart on the token chain, before its outward step: back to its planned depth, and its
  /// waypoints too but those the robot has (docs/faults.md).
  void restart_from_plan(SimTime now);
  void turn_back(float partial, AgentContext& ctx);
  void close_sweep(float partial, AgentContext& ctx);
  void stop(TokenPhase phase, AgentContext& ctx);
  void move_node(size_t k, AgentContext& ctx);
  void pass_token(size_t to, TokenPhase phase, float partial, AgentContext& ctx);
  void broadcast_state(TokenPhase phase, AgentContext& ctx);
  void after_stop(AgentContext& ctx);
  void retry(Outstanding& out, std::uint32_t timer, AgentContext& ctx);
  void give_up(NodeId who);
  void learn(const Frame& frame, const DepthUpdate& update);
  double view(size_t k) const;
  void set_own(size_t k, double z, SimTime now);
  std::vector<DepthEntry> entries() const;
  bool valid(const Frame& frame) const;
  void send_report(AgentContext& ctx);
  void handoff(NodeId to, AgentContext& ctx);
  /// What it hands the robot: its waypoints, and those of sensors lost after the stop that the
  /// re-link gave to sensors behind it (the robot is past those; docs/faults.md).
  std::vector<size_t> robot_waypoints() const;
  /// It handed waypoint w to the robot: w stays where it is.
  bool frozen(size_t w) const;
  /// The robot gave up on a sensor and tells this one (kWantWaypointsAfterLoss): mark it lost and,
  /// the network having stopped, start a sweep that re-opens the adaptation.
  void on_loss_notice(const RobotQuery& q, AgentContext& ctx);
  bool expected_token(const Frame& frame, const DepthUpdate& update, SimTime now);
  /// The nearest live sensor after / before s on the chain, as far as this sensor knows.
  std::optional<size_t> live_after(size_t s) const;
  std::optional<size_t> live_before(size_t s) const;
  /// Sensor s is gone: re-link the chain around it (NetworkPlan::relinked).
  void mark_lost(size_t s, SimTime now);
  /// Recomputes plan_ from lost_ and restarted_, and norm_ from lost_ and named_.
  void relink();
  /// The names of the lost (kLostDepthCm entries) in a DepthUpdate heard: sensors it has not
  /// found lost itself join named_ (they change its plan and normalization, not the token's way).
  void learn_names(const Frame& frame, const DepthUpdate& update);
  /// Appends a kLostDepthCm entry for every sensor it knows lost (found or named).
  void append_names(std::vector<DepthEntry>& entries) const;
  /// A join from sensor s (it restarted): take it back into the chain; a stopped sensor next to
  /// it hands it the stop.
  void on_join(size_t s, AgentContext& ctx);
  /// The token's receiver never answered: hand the token on past it.
  void route_around(AgentContext& ctx);
  /// No token came for so long that every sensor before this one must be gone.
  void on_idle_watchdog(AgentContext& ctx);
  void arm_watchdog(AgentContext& ctx);

  const NetworkPlan& base_;
  RelinkablePlan plan_;  // base_, or re-linked once a sensor was lost
  std::vector<bool> lost_;
  std::vector<bool> restarted_;  // sensors known to have restarted (in the chain, owning no waypoints)
  std::vector<std::pair<NodeId, SimTime>> lost_at_;
  // Sensors named lost in a token it heard (docs/faults.md, "the names of the lost") and not
  // found so by itself: its plan and the objective's normalization leave them out (the live
  // layout's, as every sensor that knows of the loss has them); the token goes by lost_ alone.
  std::vector<bool> named_;
  Normalization norm_;  // the live layout's as far as it knows (lost_ and named_), else the plan's
  size_t index_;
  // What it knows of each node's depth, kept only for the nodes it has heard of or moved: a node
  // it never heard of is at the plan's initial depth (Known's defaults). A dense table of every
  // node in every sensor grew as N^2: 2.4 GB for 10 000 sensors.
  std::unordered_map<size_t, Known> table_;
  /// Node k as this sensor knows it (the plan's initial depth if it never heard of it).
  Known known(size_t k) const;
  /// Node k's entry, made from the plan's initial depth on first use.
  Known& known_mut(size_t k);
  // the winch: from z_from_ at t_cmd_ towards z_to_; moving_ until the motion timer fires
  double z_from_ = 0.0, z_to_ = 0.0;
  SimTime t_cmd_ = 0.0;
  bool moving_ = false;
  // controller
  State state_ = State::kIdle;
  int iteration_ = 0;
  std::uint16_t turn_seq_ = 0;  // sequence number of the last token frame sent or handled (not in Idle)
  Outstanding token_;           // the token or stop last handed on (Passing, Stopping)
  bool converged_ = false;      // which stop: converged, or max_iterations reached
  SimTime converged_at_ = 0.0;
  ConvergenceRule rule_;
  int rule_from_ = 0;    // the iterations before the rule's (re)start: it counts from rule_from_ + 1
  bool reopen_ = false;  // a loss found in this sweep, not yet passed back (or, the first: not yet acted on)
  int restarts_ = 0;     // sweeps it restarted from the plan in
  int reopened_ = 0;     // times the first sensor re-opened its convergence test
  std::vector<double> objectives_;
  std::optional<NodeId> unanswered_;  // set when it gave up on a node
  // after the stop (docs/faults.md, "After the stop")
  bool handed_ = false;                  // it handed its waypoints to the robot
  std::vector<size_t> frozen_;           // the waypoints it handed: where the robot went, fixed
  bool readapting_ = false;              // the network re-opened after the stop
  bool owes_handoff_ = false;            // it acknowledged a query while re-adapting: hand over at the stop
  std::vector<size_t> lost_after_stop_;  // sensors it found lost through the robot's notice or since
  // relays
  std::vector<std::uint16_t> report_ids_;
  std::vector<WirePoint> report_points_;
  std::optional<Outstanding> report_;  // the position report awaiting its Ack (VORONOI)
  std::uint16_t next_seq_ = 0x8000;
  std::vector<std::pair<NodeId, std::uint16_t>> handled_;  // (src, seq) of reports already relayed
  int rejected_ = 0;
  std::uint64_t rng_;
};

}  // namespace aquapath::core
