#pragma once
/// The robot: one class per protocol over a small base that follows a route. VoronoiRobot follows
/// the planner's plan, TanBugRobot plans on board (TANBUG_PATH), AdaptiveRobot visits the waypoints
/// the sensors hand it (ADAPTIVE_PATH); make_robot builds the one the plan needs.
///
///   state      | event                                   | action                               | next
///   -----------|-----------------------------------------|--------------------------------------|---------
///   NotStarted | start                                   | the protocol's start (below)         | Still
///   Still      | points queued (go)                      | head for the first one: arrive timer | Moving
///   Moving     | arrive timer                            | record the point; the protocol's     | Still
///              |                                         | reaction; go on                      |
///   Still      | queue empty, the protocol is at its end | note the time                        | Arrived
///
///   protocol | start                        | queue empty                    | frames and timers
///   ---------|------------------------------|--------------------------------|-------------------------------
///   VORONOI  | wait for the plan            | arrive                         | the plan (surface link): queue
///            |                              |                                | its points, dive, go
///   TANBUG   | plan the first leg, dive, go | ask the sensor, or arrive when | NextSensor: plan the next leg
///            |                              | there is no one left to ask    | (TanBugPlanner), go
///   ADAPTIVE | poll the first sensor        | ask the sensor, or arrive at   | WaypointHandoff: queue, ask the
///            | (every 10 timeouts)          | the end                        | next in range, go; at a point:
///            |                              |                                | ask if in range
///
/// TANBUG and ADAPTIVE ask one sensor at a time (a query outstanding until its answer, resent with
/// back-off; after give_up_after resends the robot fails, or goes on without that sensor). An Ack
/// says "there, not ready": the resends start again (ADAPTIVE). After going on without a sensor,
/// the ADAPTIVE robot tells the next one (RobotQuery want 2, docs/faults.md). A failure is an
/// outcome, not a state: the robot finishes its leg and starts no other, and still takes in what
/// the sensors send.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/net/agent.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

/// The robot's route following, shared by the three protocols' robots.
class RobotAgent : public Agent {
 public:
  /// Where the robot is on its route; transitions in the table above.
  enum class State : std::uint8_t {
    kNotStarted,  ///< before on_start
    kStill,       ///< at a point: before the dive, or waiting for the next leg
    kMoving,      ///< on a leg towards the next queued point
    kArrived,     ///< at the end of its route (final)
  };

  explicit RobotAgent(const NetworkPlan& plan);
  NodeId id() const override { return kRobotId; }
  Point position(SimTime t) const override { return motion().at(t); }
  Motion motion() const override;
  void on_start(AgentContext& ctx) override;
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t id, AgentContext& ctx) override;
  bool done() const override { return state_ == State::kArrived || failed(); }

  State state() const { return state_; }
  const std::vector<Point>& travelled() const { return travelled_; }
  bool failed() const { return failure_.has_value(); }
  /// Why it failed; when it did not, the sensors it went on without (empty when none).
  const std::string& message() const;
  SimTime dive_time() const { return dive_time_; }
  /// When it reached the end of its route.
  SimTime arrived_at() const { return arrived_at_; }
  int rejected() const { return rejected_; }
  /// Sensors it found lost (no answer to its queries, or skipped by the chain), and when.
  const std::vector<std::pair<NodeId, SimTime>>& lost() const { return lost_at_; }

 protected:
  /// The protocol's start (the base is Still by then).
  virtual void start(AgentContext& ctx) = 0;
  /// Nothing left in the queue: ask, arrive or wait.
  virtual void at_queue_end(AgentContext& ctx) = 0;
  /// The planner's plan over the surface link; only VORONOI takes one.
  virtual void on_plan(const WaypointHandoff&, AgentContext&) { ++rejected_; }
  /// Sensor `s` handed over its waypoints (lengths checked); only ADAPTIVE takes them.
  virtual void on_handoff(size_t /*s*/, const WaypointHandoff&, AgentContext&) {}
  /// A sensor named the next one; only TANBUG asks.
  virtual void on_next_sensor(const Frame&, const NextSensor&, AgentContext&) {}
  /// Any frame it hears from sensor s (broadcasts too), before the robot's own handling.
  virtual void on_heard(size_t /*s*/, AgentContext&) {}
  /// A sensor acknowledged a query without answering it yet (the parallel schedule: not final).
  virtual void on_ack(size_t /*s*/, const Ack&, AgentContext&) {}
  /// Reached the point it was heading for (before going on).
  virtual void on_reached_point(AgentContext&) {}
  /// A timer other than the arrive timer.
  virtual void on_protocol_timer(std::uint32_t, AgentContext&) {}
  /// The sensor it asked never answered (give_up_after resends): fail, unless the protocol can go
  /// on without it.
  virtual void on_query_exhausted(AgentContext&);

  /// Heads for the next queued point, or lets the protocol decide when there is none.
  void go(AgentContext& ctx);
  void arrive(AgentContext& ctx);
  void fail(const std::string& why) { failure_ = why; }
  /// Asks sensor `ask_` (want: 0 next sensor, 1 waypoints) unless a query is outstanding.
  void query(std::uint8_t want, AgentContext& ctx);
  /// The query timer fired with a query outstanding: resend it, or give up after give_up_after.
  void retry_query(std::uint8_t want, AgentContext& ctx);
  /// Sends the frame now, or on the parallel schedule in the robot's next slot (one per slot).
  void transmit(const Frame& frame, Phase phase, AgentContext& ctx);

  const NetworkPlan& plan_;
  State state_ = State::kNotStarted;
  Point start_, end_;
  std::vector<Point> queue_;  // points still to visit, in order
  std::vector<Point> travelled_;
  Point from_;
  SimTime t_from_ = 0.0, t_to_ = 0.0;
  SimTime dive_time_ = 0.0;
  SimTime arrived_at_ = 0.0;
  std::optional<std::string> failure_;
  std::optional<size_t> ask_;   // TANBUG / ADAPTIVE: the sensor to ask next
  bool waiting_reply_ = false;  // a query to ask_ is outstanding
  int retries_ = 0;             // resends of the outstanding query
  int unheard_queries_ = 0;     // parallel: resends since the asked sensor was last heard or answered
  std::uint16_t seq_ = 1;
  int rejected_ = 0;
  std::uint64_t rng_;
  std::vector<std::pair<NodeId, SimTime>> lost_at_;
  std::string notes_;  // what message() says of lost_at_
  /// Sensor `id` is gone (found at `at`): noted for lost() and message().
  void note_lost(NodeId id, SimTime at);

 private:
  void send_query(std::uint8_t want, AgentContext& ctx);
  void arm_slot(AgentContext& ctx);
  std::vector<std::pair<Frame, Phase>> outbox_;  // waiting for the robot's slot (parallel)
  void arm_query_timer(int retry, AgentContext& ctx);
};

/// The robot `plan` needs (nullptr for the depth controller alone, which has none).
std::unique_ptr<RobotAgent> make_robot(const NetworkPlan& plan);

}  // namespace aquapath::core
