#pragma once
/// The optional central planner at the shore (VORONOI_PATH, Alg. 2).
///
///   state     | event                                    | action                            | next
///   ----------|------------------------------------------|-----------------------------------|---------
///   Gathering | PositionReport (any sensor's, relayed)   | Ack; note the positions it holds  | Gathering
///   Gathering | ... the last missing position            | plan; send the plan to the robot  | Planned
///             |                                          | over the surface link (or note    |
///             |                                          | why there is no path)             |
///   Planned   | PositionReport                           | Ack (a retransmission)            | Planned

#include <string>
#include <vector>

#include "core/net/agent.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

/// The optional central planner at the shore: collects the sensors' positions and plans
/// VORONOI_PATH, then hands the plan to the robot over the surface link.
class PlannerAgent : public Agent {
 public:
  /// What the planner is doing; transitions in the table above.
  enum class State : std::uint8_t { kGathering, kPlanned };

  explicit PlannerAgent(const NetworkPlan& plan) : plan_(plan) {}
  NodeId id() const override { return kPlannerId; }
  Point position(SimTime) const override { return plan_.planner_position; }
  void on_start(AgentContext&) override {}
  void on_frame(const Frame& frame, AgentContext& ctx) override;
  void on_timer(std::uint32_t, AgentContext&) override {}
  bool done() const override { return planned(); }

  State state() const { return state_; }
  /// It has every position and planned (with or without a path: see message()).
  bool planned() const { return state_ == State::kPlanned; }
  const std::vector<Point>& sensors() const { return positions_; }
  const std::vector<Point>& sensing_points() const { return sensing_; }
  /// Why there is no path (empty when there is one).
  const std::string& message() const { return message_; }

 private:
  void plan_path(std::uint16_t seq, AgentContext& ctx);

  const NetworkPlan& plan_;
  std::vector<Point> positions_;
  std::vector<bool> have_;
  std::vector<Point> sensing_;
  State state_ = State::kGathering;
  std::string message_;
};

}  // namespace aquapath::core
