#include "core/protocols/retry.h"
#include "core/protocols/robots.h"

namespace aquapath::core {

void VoronoiRobot::on_plan(const WaypointHandoff& plan, AgentContext& ctx) {
  // The plan counts only before the dive (a repeated one is ignored).
  if (state_ == State::kNotStarted || !queue_.empty() || travelled_.size() != 1) return;
  if (!plan_.config.robot.start && !plan.waypoints.empty()) {
    // No start given: the plan's first vertex is where the robot dives (CHOOSE POINTS).
    from_ = plan_.from_wire(plan.waypoints.front());
    travelled_ = {from_};
  }
  for (const WirePoint& w : plan.waypoints) {
    const Point q = plan_.from_wire(w);
    if (q != from_) queue_.push_back(q);
  }
  dive_time_ = ctx.now();
  go(ctx);
}

}  // namespace aquapath::core
