#include "core/protocols/retry.h"
#include "core/protocols/robots.h"

namespace aquapath::core {

void TanBugRobot::start(AgentContext& ctx) {
  TanBugParams p = plan_.config.tanbug;
  p.start = start_;
  p.end = end_;
  if (auto bad = validate_tanbug_params(p, plan_.objective->column())) return fail(*bad);
  tanbug_ = std::make_unique<TanBugPlanner>(p, plan_.objective->column());
  // The one thing the robot knows before the dive: where the first sensor is.
  tanbug_->set_next_sensor(plan_.initial.sensors.front());
  ask_ = 0;
  std::vector<Point> leg;
  const auto status = tanbug_->advance(leg);
  if (status == TanBugPlanner::Status::Failed) return fail(tanbug_->message());
  for (const Point& q : leg) {
    if (q != from_) queue_.push_back(q);
  }
  dive_time_ = ctx.now();
  go(ctx);
}

void TanBugRobot::at_queue_end(AgentContext& ctx) {
  if (tanbug_ && ask_) {
    query(kWantNextSensor, ctx);
  } else {
    arrive(ctx);
  }
}

void TanBugRobot::on_next_sensor(const Frame& frame, const NextSensor& next, AgentContext& ctx) {
  if (!tanbug_ || !waiting_reply_ || !ask_ || frame.src != plan_.sensor_id(*ask_)) return;
  const auto idx = next.next_id == 0 ? std::optional<size_t>() : plan_.sensor_index(next.next_id);
  const double z_m = depth_from_wire(next.position.z_cm);
  if ((next.next_id != 0 && !idx) || z_m > plan_.objective->column().depth_m) {
    ++rejected_;  // keep waiting: the query timer asks again
    return;
  }
  waiting_reply_ = false;
  ctx.cancel_timer(kQueryTimer);
  if (!idx) {
    tanbug_->set_next_sensor(std::nullopt);
    ask_.reset();
  } else {
    tanbug_->set_next_sensor(Point{plan_.initial.sensors[*idx].x_m, z_m});
    ask_ = *idx;
  }
  next_leg(ctx);
}

void TanBugRobot::on_query_exhausted(AgentContext& ctx) {
  // The sensor it asks is gone: no one names the next, so the robot takes it from the deployment
  // plan (the next sensor's anchored x at its planned depth) and goes on.
  const size_t gone = *ask_;
  note_lost(plan_.sensor_id(gone), ctx.now());
  waiting_reply_ = false;
  ctx.cancel_timer(kQueryTimer);
  if (gone + 1 < plan_.sensor_count()) {
    tanbug_->set_next_sensor(plan_.initial.sensors[gone + 1]);
    ask_ = gone + 1;
  } else {
    tanbug_->set_next_sensor(std::nullopt);
    ask_.reset();
  }
  next_leg(ctx);
}

void TanBugRobot::next_leg(AgentContext& ctx) {
  std::vector<Point> leg;
  const auto status = tanbug_->advance(leg);
  if (status == TanBugPlanner::Status::Failed) return fail(tanbug_->message());
  for (const Point& q : leg) queue_.push_back(q);
  if (status == TanBugPlanner::Status::ReachedEnd) ask_.reset();
  go(ctx);
}

void TanBugRobot::on_protocol_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kQueryTimer && waiting_reply_) retry_query(kWantNextSensor, ctx);
}

}  // namespace aquapath::core
