#include "core/protocols/parallel_sensor_agent.h"

#include <algorithm>
#include <cmath>

namespace aquapath::core {

namespace {
constexpr std::uint32_t kPRoundTimer = 1;
constexpr std::uint32_t kPSlotTimer = 2;
constexpr std::uint32_t kPMotionTimer = 3;

std::uint8_t phase_of(QuietState s) {
  return static_cast<std::uint8_t>(TokenPhase::kActive) + static_cast<std::uint8_t>(s);
}
bool parallel_phase(std::uint8_t p) {
  return p >= static_cast<std::uint8_t>(TokenPhase::kActive) && p <= static_cast<std::uint8_t>(TokenPhase::kFinal);
}
bool differs(const DepthEntry& a, const DepthEntry& b) { return a.node != b.node || a.depth_cm != b.depth_cm; }
}  // namespace

ParallelSensorAgent::ParallelSensorAgent(const NetworkPlan& plan, size_t index)
    : plan_(plan),
      index_(index),
      logic_(*plan.objective, plan.params, plan.norm, plan.initial, plan.hoods, plan.shares, index) {
  direct_.assign(plan.initial.node_count(), false);
  z_from_ = z_to_ = plan.initial.sensors[index].z_m;
  last_sent_ = entries();
}

Motion ParallelSensorAgent::motion() const {
  const double x = plan_.initial.sensors[index_].x_m;
  return {t_cmd_, {x, z_from_}, t_cmd_ + std::abs(z_to_ - z_from_) / plan_.sensor_speed_mps, {x, z_to_}};
}

std::vector<DepthEntry> ParallelSensorAgent::entries() const {
  return plan_.depth_entries(index_, [this](size_t k) { return logic_.depth(k); });
}

Frame ParallelSensorAgent::state_frame() {
  DepthUpdate u;
  // No token: iteration stays 0 (the packed codec spends one bit on it). A Final sensor names in
  // token_to a chain neighbour whose Final it has not heard, which then repeats its own.
  if (logic_.state() == QuietState::kFinal) u.token_to = waiting_for();
  u.phase = phase_of(logic_.state());
  u.entries = entries();
  last_sent_ = u.entries;
  last_state_sent_ = logic_.state();
  silent_turns_ = 0;
  repeat_final_ = false;
  return Frame{id(), kBroadcast, ++seq_, u};
}

Frame ParallelSensorAgent::handoff_frame() {
  WaypointHandoff h;
  const size_t n = plan_.sensor_count();
  for (size_t w : plan_.shares[index_].owned) {
    h.indices.push_back(static_cast<std::uint16_t>(w));
    h.waypoints.push_back(plan_.to_wire({plan_.initial.waypoints[w].x_m, logic_.depth(n + w)}));
  }
  handoff_due_ = false;
  return Frame{id(), kRobotId, ++seq_, h};
}

void ParallelSensorAgent::on_start(AgentContext& ctx) {
  round_ = colour_of(index_) - 2;
  ctx.set_timer(kPRoundTimer, plan_.tdma.round_start(round_ + 2) - ctx.now());
}

void ParallelSensorAgent::take_round(AgentContext& ctx) {
  round_ += 2;
  const bool was_final = logic_.state() == QuietState::kFinal;
  const double z_before = logic_.depth(index_);
  logic_.take_turn();
  if (!was_final && logic_.state() == QuietState::kFinal) {
    final_round_ = round_ + 1;  // rounds count from 1, as run_parallel's
    final_at_ = ctx.now();
    if (plan_.protocol == Protocol::kAdaptive && index_ == 0) handoff_due_ = true;  // the robot may start
  }
  if (logic_.depth(index_) != z_before) {
    z_from_ = position(ctx.now()).z_m;
    z_to_ = logic_.depth(index_);
    t_cmd_ = ctx.now();
    moving_ = std::abs(z_to_ - z_from_) > 0.0;
    if (moving_) ctx.set_timer(kPMotionTimer, std::abs(z_to_ - z_from_) / plan_.sensor_speed_mps);
  }

  // This round's frame: news first, then the robot's hand-off, then a heartbeat.
  const std::vector<DepthEntry> now_entries = entries();
  const bool changed = logic_.state() != last_state_sent_ || repeat_final_ || now_entries.size() != last_sent_.size() ||
                       !std::equal(now_entries.begin(), now_entries.end(), last_sent_.begin(),
                                   [](const DepthEntry& a, const DepthEntry& b) { return !differs(a, b); });
  std::optional<std::pair<Frame, Phase>> out;
  if (changed) {
    out.emplace(state_frame(), Phase::kSetup);
  } else if (handoff_due_) {
    out.emplace(handoff_frame(), Phase::kTraversal);
    ++silent_turns_;
  } else if (ack_due_) {
    out.emplace(Frame{id(), kRobotId, ++seq_, Ack{*ack_due_}}, Phase::kTraversal);
    ack_due_.reset();
    ++silent_turns_;
  } else if (!settled() && ++silent_turns_ >= plan_.params.heartbeat_rounds) {
    out.emplace(state_frame(), Phase::kSetup);
  }
  if (out) {
    const double wait = plan_.tdma.slot_start(round_, index_) - ctx.now();
    if (wait > 0.0) {
      slot_frame_ = out->first;
      slot_phase_ = out->second;
      ctx.set_timer(kPSlotTimer, wait);
    } else {
      ctx.send(out->first, out->second);
    }
  }
  ctx.set_timer(kPRoundTimer, plan_.tdma.round_start(round_ + 2) - ctx.now());
}

void ParallelSensorAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kPRoundTimer) {
    take_round(ctx);
  } else if (timer == kPSlotTimer && slot_frame_) {
    ctx.send(*slot_frame_, slot_phase_);
    slot_frame_.reset();
  } else if (timer == kPMotionTimer) {
    moving_ = false;
  }
}

bool ParallelSensorAgent::valid(const Frame& f) const {
  if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
    if (!plan_.sensor_index(f.src) || !parallel_phase(u->phase)) return false;
    const auto max_cm = depth_to_wire(plan_.objective->column().depth_m);
    for (const DepthEntry& e : u->entries) {
      if (e.depth_cm > max_cm) return false;
      if (e.node & kWaypointFlag) {
        if ((e.node & ~kWaypointFlag) >= plan_.initial.waypoints.size()) return false;
      } else if (!plan_.sensor_index(e.node)) {
        return false;
      }
    }
    return true;
  }
  if (const auto* q = std::get_if<RobotQuery>(&f.payload)) return f.src == kRobotId && q->want <= 1;
  return false;  // nothing else is addressed to a sensor on this schedule
}

void ParallelSensorAgent::on_depth_update(const Frame& frame, const DepthUpdate& u) {
  const size_t sender = *plan_.sensor_index(frame.src);
  const size_t n = plan_.sensor_count();
  for (const DepthEntry& e : u.entries) {
    const size_t k = (e.node & kWaypointFlag) ? n + (e.node & ~kWaypointFlag) : *plan_.sensor_index(e.node);
    const bool direct = k == sender || (k >= n && plan_.owners[k - n] == sender);
    if (!direct && direct_[k]) continue;  // first-hand news wins over relayed news
    logic_.learn_depth(k, depth_from_wire(e.depth_cm));
    direct_[k] = direct_[k] || direct;
  }
  const auto state = static_cast<QuietState>(u.phase - static_cast<std::uint8_t>(TokenPhase::kActive));
  logic_.learn_state(sender, state);
  // A Final neighbour that has not heard our Final names us: say it again.
  if (u.token_to == id() && logic_.state() == QuietState::kFinal) repeat_final_ = true;
}

void ParallelSensorAgent::on_frame(const Frame& frame, AgentContext&) {
  if (!valid(frame)) {
    ++rejected_;
    return;
  }
  if (const auto* u = std::get_if<DepthUpdate>(&frame.payload)) return on_depth_update(frame, *u);
  const auto& q = std::get<RobotQuery>(frame.payload);
  // Waypoints are settled only once Final; before that the robot asks again.
  if (frame.dst != id() || q.want != 1 || plan_.protocol != Protocol::kAdaptive) return;
  if (logic_.state() == QuietState::kFinal) {
    handoff_due_ = true;
  } else {
    ack_due_ = frame.seq;  // here, not settled yet: the robot asks again without backing off
  }
}

NodeId ParallelSensorAgent::waiting_for() const {
  if (index_ > 0 && logic_.known_state(index_ - 1) != QuietState::kFinal) return plan_.sensor_id(index_ - 1);
  if (index_ + 1 < plan_.sensor_count() && logic_.known_state(index_ + 1) != QuietState::kFinal) {
    return plan_.sensor_id(index_ + 1);
  }
  return 0;
}

bool ParallelSensorAgent::settled() const {
  // Final, and so are its chain neighbours as far as it knows.
  const size_t n = plan_.sensor_count();
  const bool prev = index_ == 0 || logic_.known_state(index_ - 1) == QuietState::kFinal;
  const bool next = index_ + 1 == n || logic_.known_state(index_ + 1) == QuietState::kFinal;
  return logic_.state() == QuietState::kFinal && prev && next;
}

bool ParallelSensorAgent::done() const {
  return settled() && !slot_frame_ && !handoff_due_ && !ack_due_ && !repeat_final_ && !moving_;
}

}  // namespace aquapath::core
