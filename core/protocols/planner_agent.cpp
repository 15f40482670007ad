#include "core/protocols/planner_agent.h"

#include <algorithm>

#include "core/model/path_sampling.h"
#include "core/planners/voronoi_path.h"
#include "core/protocols/retry.h"

namespace aquapath::core {

void PlannerAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  if (frame.dst != kPlannerId) return;
  const auto* r = std::get_if<PositionReport>(&frame.payload);
  if (!r || !plan_.sensor_index(frame.src)) return;
  ctx.send(Frame{kPlannerId, frame.src, frame.seq, Ack{frame.seq}}, Phase::kSetup);
  if (planned() || r->ids.size() != r->positions.size()) return;
  const size_t n = plan_.sensor_count();
  if (positions_.empty()) {
    positions_.resize(n);
    have_.assign(n, false);
  }
  for (size_t i = 0; i < r->ids.size(); ++i) {
    if (depth_from_wire(r->positions[i].z_cm) > plan_.objective->column().depth_m) continue;
    if (const auto s = plan_.sensor_index(r->ids[i])) {
      positions_[*s] = plan_.from_wire(r->positions[i]);
      have_[*s] = true;
    }
  }
  // Only the first live sensor relays to the planner, once it holds the whole convergecast: what
  // it brings is every sensor that is left (a lost one's relay went past it, docs/faults.md).
  if (std::count(have_.begin(), have_.end(), true) > 0) plan_path(frame.seq, ctx);
}

void PlannerAgent::plan_path(std::uint16_t seq, AgentContext& ctx) {
  VoronoiOptions opt = plan_.config.voronoi;
  opt.start = plan_.config.robot.start;
  opt.end = plan_.config.robot.end;
  std::vector<Point> present;
  for (size_t s = 0; s < positions_.size(); ++s) {
    if (have_[s]) present.push_back(positions_[s]);
  }
  const VoronoiPathResult res = voronoi_path(present, plan_.objective->column(), opt);
  state_ = State::kPlanned;
  if (!res.ok) {
    message_ = res.message;
    return;
  }
  sensing_ = plan_.sense_at_x.empty() ? res.sensing_points : points_at_x(res.path, plan_.sense_at_x);
  WaypointHandoff plan;
  for (size_t i = 0; i < res.path.size(); ++i) {  // indices: the path points' order (valid on the wire)
    plan.indices.push_back(static_cast<std::uint16_t>(i));
    plan.waypoints.push_back(plan_.to_wire(res.path[i]));
  }
  ctx.send_surface(Frame{kPlannerId, kRobotId, seq, plan});
}

}  // namespace aquapath::core
