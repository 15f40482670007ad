#include <algorithm>
#include <cmath>

#include "core/protocols/retry.h"
#include "core/protocols/robots.h"

namespace aquapath::core {

AdaptiveRobot::AdaptiveRobot(const NetworkPlan& plan) : RobotAgent(plan) {
  handed_.assign(plan.sensor_count(), false);
  have_.assign(plan.initial.waypoints.size(), false);
}

std::uint8_t AdaptiveRobot::want() const { return after_loss_ ? kWantWaypointsAfterLoss : kWantWaypoints; }

void AdaptiveRobot::start(AgentContext& ctx) { ctx.set_timer(kPollTimer, 10.0 * plan_.timeout_s); }

void AdaptiveRobot::at_queue_end(AgentContext& ctx) {
  if (ask_) {
    query(want(), ctx);
  } else if (from_ == end_) {
    arrive(ctx);
  }
}

bool AdaptiveRobot::hears(const Point& at, size_t s) const {
  // The sequential protocol judges by the sensor's planned position (its initial depth). On the
  // parallel schedule the robot asks only where it hears the sensor at any depth: a query sent
  // out of range is lost and waits for the back-off, which a moving network of hundreds of
  // sensors turned into minutes per sensor (measured: 400 sensors, 16 885 s for a 6 035 m path).
  const Point planned = plan_.initial.sensors[s];
  if (!plan_.parallel()) return detail::in_range(plan_.config.channel, at, planned);
  const double depth = plan_.objective->column().depth_m;
  const double worst_dz = std::max(std::abs(at.z_m), std::abs(depth - at.z_m));
  return detail::in_range(plan_.config.channel, at, Point{planned.x_m, at.z_m + worst_dz}) &&
         detail::in_range(plan_.config.channel, at, Point{planned.x_m, at.z_m - worst_dz});
}

void AdaptiveRobot::on_handoff(size_t s, const WaypointHandoff& h, AgentContext& ctx) {
  // The sensor asked again after the last one was gone (skip_to) hands over a second time.
  const bool again = asked_back_ && ask_ == std::optional<size_t>(s);
  if (handed_[s] && !again) return;
  // Not the sensor we are waiting for; a later one says the sensors between are gone (it hands
  // over unasked only when it is the first live sensor).
  const size_t expected = ask_ ? *ask_ : any_handed_ ? plan_.sensor_count() : poll_;
  if (s < expected || (s > expected && ask_)) return;
  for (size_t t = expected; t < s; ++t) note_lost(plan_.sensor_id(t), ctx.now());
  const bool first = !any_handed_;
  handed_[s] = true;
  any_handed_ = true;
  if (first && queue_.empty() && (travelled_.size() == 1 || s > 0)) dive_time_ = ctx.now();
  // x is the deployment plan's (the waypoints never move sideways); z is what the sensor sent.
  for (size_t i = 0; i < h.indices.size(); ++i) {
    if (h.indices[i] >= plan_.initial.waypoints.size()) {
      ++rejected_;
      continue;
    }
    if (again && have_[h.indices[i]]) continue;  // handed over the first time
    have_[h.indices[i]] = true;
    queue_.push_back({plan_.initial.waypoints[h.indices[i]].x_m, depth_from_wire(h.waypoints[i].z_cm)});
  }
  ask_ = !again && s + 1 < plan_.sensor_count() ? std::optional<size_t>(s + 1) : std::nullopt;
  if (!ask_) queue_.push_back(end_);
  last_handed_ = s;
  after_loss_ = false;
  acks_ = 0;
  waiting_reply_ = false;
  ctx.cancel_timer(kQueryTimer);
  // Ask the next sensor right away if it can hear us; otherwise on the way.
  if (ask_ && hears(position(ctx.now()), *ask_)) {
    query(want(), ctx);
  }
  go(ctx);
}

void AdaptiveRobot::on_reached_point(AgentContext& ctx) {
  if (ask_ && !waiting_reply_ && hears(from_, *ask_)) {
    query(want(), ctx);
  }
}

void AdaptiveRobot::on_ack(size_t s, const Ack&, AgentContext& ctx) {
  // The sensor it asks is there but not ready yet (not Final on the parallel schedule; re-adapting
  // after the robot's notice on the token chain): no give-up. It has heard the notice, if any.
  if (!waiting_reply_ || !ask_ || s != *ask_) return;
  after_loss_ = false;
  retries_ = 0;
  unheard_queries_ = 0;
  if (plan_.parallel()) return ctx.set_timer(kQueryTimer, plan_.timeout_s);
  // On the token chain only a sensor that re-adapts after a loss the robot told it of answers an
  // Ack. That takes sweeps of the chain, and it hands over unasked at the stop: ask now and then
  // (1 to 16 timeouts), each query a frame on the channel the chain works on.
  acks_ = std::min(acks_ + 1, 4);
  ctx.set_timer(kQueryTimer, plan_.timeout_s * static_cast<double>(1 << acks_));
}

void AdaptiveRobot::on_protocol_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kPollTimer && !any_handed_ && !failed()) {
    // Waiting at the start for the first sensor's hand-off: ask now and then (it answers once the
    // network has converged), in case the unsolicited one was lost. While the chain works the
    // robot hears a sensor at least every n + 1 give-ups (see SensorAgent::arm_watchdog); silent
    // longer, the one it polls is gone, and the robot heads on towards the next one.
    const double give_up_s = plan_.give_up_s();
    const double silent_s = static_cast<double>(plan_.sensor_count() + 1) * (give_up_s + plan_.timeout_s);
    if (ctx.now() - poll_heard_s_ > silent_s && poll_ + 1 < plan_.sensor_count() && state_ == State::kStill &&
        queue_.empty()) {
      note_lost(plan_.sensor_id(poll_), ctx.now());
      queue_.push_back({plan_.initial.sensors[poll_].x_m, from_.z_m});
      ++poll_;
      poll_heard_s_ = ctx.now();
      go(ctx);
    }
    transmit(Frame{kRobotId, plan_.sensor_id(poll_), seq_++, RobotQuery{kWantWaypoints, plan_.to_wire(from_)}},
             Phase::kTraversal, ctx);
    ctx.set_timer(kPollTimer, 10.0 * plan_.timeout_s);
  } else if (timer == kQueryTimer && waiting_reply_) {
    retry_query(want(), ctx);
  }
}

void AdaptiveRobot::on_heard(size_t s, AgentContext& ctx) {
  poll_heard_s_ = ctx.now();
  // On the parallel schedule the sensor it asks is there while the robot hears its broadcasts
  // (an Active sensor puts its news before the robot's Ack): give up only on a silent one.
  if (plan_.parallel() && waiting_reply_ && ask_ && s == *ask_) unheard_queries_ = 0;
  // On the token chain a sensor that acknowledged re-adapts after a loss: while the robot hears it
  // (its tokens), it is there, and a query lost in that traffic is no sign that it is gone.
  if (!plan_.parallel() && acks_ > 0 && waiting_reply_ && ask_ && s == *ask_) retries_ = 0;
}

void AdaptiveRobot::on_query_exhausted(AgentContext& ctx) {
  // The sensor it asks is gone: its waypoints are lost with it, unless a neighbour adopted them
  // (then they come in the neighbour's hand-off). Go on past it.
  const size_t gone = *ask_;
  note_lost(plan_.sensor_id(gone), ctx.now());
  waiting_reply_ = false;
  ctx.cancel_timer(kQueryTimer);
  if (asked_back_) {
    // The sensor it asked again after the last one is gone too: on to the end.
    ask_ = std::nullopt;
    after_loss_ = false;
    queue_.push_back(end_);
    return go(ctx);
  }
  skip_to(gone + 1, ctx);
}

void AdaptiveRobot::skip_to(size_t s, AgentContext& ctx) {
  const size_t gone = s - 1;
  queue_.push_back({plan_.initial.sensors[gone].x_m, from_.z_m});
  // The sensor it asks next is told of the loss (docs/faults.md, "After the stop"). After the last
  // sensor, on the token chain, it tells the last one that handed over, which then knows that
  // every sensor after it is gone: when that one can hear it from there, and the robot lacks
  // waypoints (when it has them all, the network knew of the losses and gave them to others).
  after_loss_ = true;
  acks_ = 0;
  const bool lacks = std::find(have_.begin(), have_.end(), false) != have_.end();
  if (s < plan_.sensor_count()) {
    ask_ = s;
  } else if (!plan_.parallel() && last_handed_ && lacks && hears(queue_.back(), *last_handed_)) {
    ask_ = last_handed_;
    asked_back_ = true;
  } else {
    ask_ = std::nullopt;
    after_loss_ = false;
    queue_.push_back(end_);
  }
  go(ctx);
}

}  // namespace aquapath::core
