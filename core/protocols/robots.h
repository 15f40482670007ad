#pragma once
/// The three protocols' robots (the tables are in robot_agent.h). Internal to core/protocols:
/// other code builds them through make_robot.

#include <memory>
#include <vector>

#include "core/planners/tanbug_path.h"
#include "core/protocols/robot_agent.h"

namespace aquapath::core {

/// Timers of the robots (the base's arrive timer is 10).
constexpr std::uint32_t kQueryTimer = 11;
constexpr std::uint32_t kPollTimer = 12;

/// VORONOI: follows the path the central planner sends over the surface link before the dive.
class VoronoiRobot : public RobotAgent {
 public:
  using RobotAgent::RobotAgent;

 protected:
  void start(AgentContext&) override {}
  void at_queue_end(AgentContext& ctx) override { arrive(ctx); }
  void on_plan(const WaypointHandoff& plan, AgentContext& ctx) override;
};

/// TANBUG: knows only the first sensor; each sensor it reaches names the next, and the on-board
/// TanBugPlanner (Alg. 3) plans the next leg.
class TanBugRobot : public RobotAgent {
 public:
  using RobotAgent::RobotAgent;

 protected:
  void start(AgentContext& ctx) override;
  void at_queue_end(AgentContext& ctx) override;
  void on_next_sensor(const Frame& frame, const NextSensor& next, AgentContext& ctx) override;
  void on_protocol_timer(std::uint32_t timer, AgentContext& ctx) override;
  void on_query_exhausted(AgentContext& ctx) override;

 private:
  /// Plans and starts the leg towards the next sensor TanBugPlanner was given.
  void next_leg(AgentContext& ctx);
  std::unique_ptr<TanBugPlanner> tanbug_;
};

/// ADAPTIVE: visits the waypoints the sensors own (Alg. 4), as each sensor hands them over once
/// the network has converged; asks each next sensor as soon as it is in range.
class AdaptiveRobot : public RobotAgent {
 public:
  explicit AdaptiveRobot(const NetworkPlan& plan);

 protected:
  void start(AgentContext& ctx) override;
  void at_queue_end(AgentContext& ctx) override;
  void on_handoff(size_t s, const WaypointHandoff& h, AgentContext& ctx) override;
  void on_reached_point(AgentContext& ctx) override;
  void on_protocol_timer(std::uint32_t timer, AgentContext& ctx) override;
  void on_ack(size_t s, const Ack& ack, AgentContext& ctx) override;
  void on_query_exhausted(AgentContext& ctx) override;
  void on_heard(size_t s, AgentContext& ctx) override;

 private:
  /// Sensor s-1 is gone: head for its anchored x (from where the next is in range) to ask sensor s,
  /// telling it of the loss (none: on the token chain the last sensor that handed over, once;
  /// else the end).
  void skip_to(size_t s, AgentContext& ctx);
  /// The robot at `at` can reach sensor s (see adaptive_robot.cpp).
  bool hears(const Point& at, size_t s) const;
  /// What it asks sensor ask_ for: kWantWaypointsAfterLoss after a give-up, else kWantWaypoints.
  std::uint8_t want() const;
  std::vector<bool> handed_;  // sensors that handed over their waypoints
  std::vector<bool> have_;    // waypoints queued or visited
  bool any_handed_ = false;
  std::optional<size_t> last_handed_;  // the last sensor that handed over
  bool after_loss_ = false;            // it gave up on the sensor before ask_: tell ask_ (until its Ack or hand-off)
  bool asked_back_ = false;            // the last sensor was gone: it asked last_handed_ again
  int acks_ = 0;                       // Acks of the query outstanding (the token chain backs off)
  size_t poll_ = 0;                    // the sensor it polls at the start (the first it believes live)
  SimTime poll_heard_s_ = 0.0;         // when it last heard that sensor (or started polling it)
};

}  // namespace aquapath::core
