#include "core/protocols/robot_agent.h"

#include <sstream>
#include <tuple>

#include "core/protocols/retry.h"
#include "core/protocols/robots.h"

namespace aquapath::core {

namespace {
constexpr std::uint32_t kArriveTimer = 10;
constexpr std::uint32_t kRobotSlotTimer = 13;
}  // namespace

RobotAgent::RobotAgent(const NetworkPlan& plan) : plan_(plan), rng_(detail::backoff_seed(plan.config.seed, kRobotId)) {
  std::tie(start_, end_) = robot_route_ends(plan.config.robot, plan.objective->column(), plan.initial.sensors);
  from_ = start_;
  travelled_.push_back(start_);
}

const std::string& RobotAgent::message() const { return failure_ ? *failure_ : notes_; }

void RobotAgent::note_lost(NodeId id, SimTime at) {
  lost_at_.emplace_back(id, at);
  std::ostringstream t;
  t << at;
  notes_ += (notes_.empty() ? "went on without " : ", ") + std::string("sensor ") + std::to_string(id) + " (at " +
            t.str() + " s)";
}

Motion RobotAgent::motion() const {
  if (state_ != State::kMoving || queue_.empty()) return {t_from_, from_, t_from_, from_};
  return {t_from_, from_, t_to_, queue_.front()};
}

void RobotAgent::on_start(AgentContext& ctx) {
  state_ = State::kStill;
  start(ctx);
}

void RobotAgent::go(AgentContext& ctx) {
  if (state_ == State::kMoving || state_ == State::kArrived || failed()) return;
  if (queue_.empty()) return at_queue_end(ctx);
  const double d = distance_m(from_, queue_.front());
  t_from_ = ctx.now();
  t_to_ = t_from_ + d / plan_.config.robot.speed_mps;
  state_ = State::kMoving;
  ctx.set_timer(kArriveTimer, t_to_ - t_from_);
}

void RobotAgent::arrive(AgentContext& ctx) {
  state_ = State::kArrived;
  arrived_at_ = ctx.now();
}

void RobotAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  if (const auto s = plan_.sensor_index(frame.src)) on_heard(*s, ctx);
  if (frame.dst != kRobotId) return;
  if (const auto* h = std::get_if<WaypointHandoff>(&frame.payload)) {
    if (frame.src == kPlannerId) return on_plan(*h, ctx);  // its indices are the path's order
    const auto s = plan_.sensor_index(frame.src);
    if (h->indices.size() != h->waypoints.size() || !s) {
      ++rejected_;
      return;
    }
    return on_handoff(*s, *h, ctx);
  }
  if (const auto* next = std::get_if<NextSensor>(&frame.payload)) on_next_sensor(frame, *next, ctx);
  if (const auto* a = std::get_if<Ack>(&frame.payload)) {
    if (const auto s = plan_.sensor_index(frame.src)) on_ack(*s, *a, ctx);
  }
}

void RobotAgent::transmit(const Frame& frame, Phase phase, AgentContext& ctx) {
  if (!plan_.parallel()) return ctx.send(frame, phase);
  outbox_.emplace_back(frame, phase);
  if (outbox_.size() == 1) arm_slot(ctx);
}

void RobotAgent::arm_slot(AgentContext& ctx) {
  ctx.set_timer(kRobotSlotTimer, plan_.tdma.next_robot_slot(ctx.now()) - ctx.now());
}

void RobotAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kRobotSlotTimer) {
    if (outbox_.empty()) return;
    ctx.send(outbox_.front().first, outbox_.front().second);
    outbox_.erase(outbox_.begin());
    if (!outbox_.empty()) {
      // The next slot: this one has begun.
      ctx.set_timer(kRobotSlotTimer, plan_.tdma.next_robot_slot(ctx.now() + plan_.tdma.robot_slot_s) - ctx.now());
    }
    return;
  }
  if (timer != kArriveTimer) return on_protocol_timer(timer, ctx);
  if (state_ != State::kMoving) return;
  from_ = queue_.front();
  queue_.erase(queue_.begin());
  travelled_.push_back(from_);
  state_ = State::kStill;
  on_reached_point(ctx);
  go(ctx);
}

void RobotAgent::send_query(std::uint8_t want, AgentContext& ctx) {
  RobotQuery q;
  q.want = want;
  q.position = plan_.to_wire(from_);
  transmit(Frame{kRobotId, plan_.sensor_id(*ask_), seq_++, q}, Phase::kTraversal, ctx);
  waiting_reply_ = true;
}

void RobotAgent::arm_query_timer(int retry, AgentContext& ctx) {
  ctx.set_timer(kQueryTimer, detail::backoff(plan_.timeout_s, retry, rng_));
}

void RobotAgent::query(std::uint8_t want, AgentContext& ctx) {
  if (waiting_reply_ || !ask_) return;
  send_query(want, ctx);
  retries_ = 0;
  unheard_queries_ = 0;
  arm_query_timer(retries_, ctx);
}

void RobotAgent::retry_query(std::uint8_t want, AgentContext& ctx) {
  // ask_ is set while a query is outstanding: the answers reset waiting_reply_ before ask_.
  // On the parallel schedule a live sensor in reach answers every query in its next slot (an Ack
  // until it is Final) or is heard broadcasting: lost_after_heartbeats queries with neither say
  // it is gone (docs/faults.md). The back-off still counts every resend. It asks sensors only, so
  // give_up_after bounds the resends.
  ++unheard_queries_;
  if (++retries_ > plan_.give_up_after || (plan_.parallel() && unheard_queries_ > plan_.params.lost_after_heartbeats)) {
    return on_query_exhausted(ctx);
  }
  send_query(want, ctx);
  // The resend arms the timer as a fresh query does (retry 0), then at once for this retry. The
  // first arm is overridden but kept: it draws from the back-off stream, and every later retry
  // time of this robot depends on that stream.
  arm_query_timer(0, ctx);
  arm_query_timer(retries_, ctx);
}

void RobotAgent::on_query_exhausted(AgentContext&) {
  fail("no answer from sensor " + std::to_string(plan_.sensor_id(*ask_)));
}

std::unique_ptr<RobotAgent> make_robot(const NetworkPlan& plan) {
  switch (plan.protocol) {
    case Protocol::kVoronoi:
      return std::make_unique<VoronoiRobot>(plan);
    case Protocol::kTanBug:
      return std::make_unique<TanBugRobot>(plan);
    case Protocol::kAdaptive:
      return std::make_unique<AdaptiveRobot>(plan);
    case Protocol::kDepth:
      break;
  }
  return nullptr;
}

}  // namespace aquapath::core
