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

ParallelSensorAgent::ParallelSensorAgent(const NetworkPlan& plan, size_t index, std::shared_ptr<const NetworkPlan> own)
    : base_(plan),
      plan_(plan, std::move(own)),
      lost_(plan.sensor_count(), false),
      named_(plan.sensor_count(), false),
      restarted_(plan.sensor_count(), false),
      heard_at_(plan.sensor_count(), 0.0),
      heard_direct_(plan.sensor_count(), false),
      index_(index),
      // The base plan's objective, parameters and layout (they outlive every re-linked plan); the
      // neighbourhoods and shares of plan_ (relink() hands the logic each new plan's).
      logic_(*plan.objective, plan.params, plan.norm, plan.initial, plan_->hoods, plan_->shares, index) {
  direct_.assign(plan.initial.node_count(), false);
  z_from_ = z_to_ = plan.initial.sensors[index].z_m;
  last_sent_ = entries();
}

std::unique_ptr<ParallelSensorAgent> ParallelSensorAgent::restarted(const NetworkPlan& plan, size_t index,
                                                                    double depth_m) {
  // In the chain (neighbourhoods, slabs) but owning no waypoints: its logic moves itself only.
  std::vector<bool> self(plan.sensor_count(), false);
  self.at(index) = true;
  auto own = std::make_shared<const NetworkPlan>(plan.relinked(std::vector<bool>(plan.sensor_count(), false), self));
  std::unique_ptr<ParallelSensorAgent> a(new ParallelSensorAgent(plan, index, std::move(own)));
  a->restarted_ = std::move(self);
  a->heard_.assign(plan.sensor_count(), false);
  a->logic_.set_own_depth(depth_m);
  a->z_from_ = a->z_to_ = depth_m;
  a->join_due_ = true;
  a->last_sent_ = a->entries();
  return a;
}

Motion ParallelSensorAgent::motion() const {
  const double x = plan_->initial.sensors[index_].x_m;
  return {t_cmd_, {x, z_from_}, t_cmd_ + std::abs(z_to_ - z_from_) / plan_->sensor_speed_mps, {x, z_to_}};
}

std::vector<DepthEntry> ParallelSensorAgent::entries() const {
  // A restarted sensor: its own depth (it owns no waypoints, and what it had of theirs is gone).
  if (rejoined()) return plan_->depth_entries(index_, [this](size_t k) { return logic_.depth(k); });
  // The deployment's entries, adopted waypoints or not: the TDMA slot is sized for them.
  return base_.depth_entries(index_, [this](size_t k) { return logic_.depth(k); });
}

Frame ParallelSensorAgent::state_frame() {
  DepthUpdate u;
  // No token: iteration stays 0 (the packed codec spends one bit on it). A Final sensor names in
  // token_to a chain neighbour whose Final it has not heard, which then repeats its own.
  if (logic_.state() == QuietState::kFinal) {
    u.token_to = waiting_for();
  } else if (rejoined()) {
    u.token_to = id();  // a join: "I restarted" (no sensor names itself otherwise)
  } else if (notice_) {
    u.token_to = base_.sensor_id(*notice_);  // "the robot gave up on it; I re-linked past it"
  }
  join_due_ = false;
  u.iteration = epoch_;  // the losses it knows of (the loss wave; 0 without one)
  epoch_sent_ = epoch_;
  // One of the sensors it knows lost, by id (a whole number, exact in a float; 0: none). No sum
  // travels on this schedule, so the field was always 0, and the CDR frame keeps its size.
  u.objective_partial = static_cast<float>(next_name());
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
  const size_t n = plan_->sensor_count();
  for (size_t w : plan_->shares[index_].owned) {
    h.indices.push_back(static_cast<std::uint16_t>(w));
    h.waypoints.push_back(plan_->to_wire({plan_->initial.waypoints[w].x_m, logic_.depth(n + w)}));
  }
  handoff_due_ = false;
  query_seq_.reset();  // answered
  handed_ = true;
  logic_.freeze_waypoints();  // they are where the robot goes now
  return Frame{id(), kRobotId, ++seq_, h};
}

void ParallelSensorAgent::on_start(AgentContext& ctx) {
  plan_.begin_callback();
  round_ = colour_of(index_) - 2;
  if (rejoined()) {
    // Restarted now: its colour's next round, and everyone counts as heard now (none is lost
    // before a full lost_after_s()).
    const double now = ctx.now();
    int r = 2 * std::max(0, static_cast<int>(std::floor(now / plan_->tdma.cycle_s())) - 1) + colour_of(index_);
    while (plan_->tdma.round_start(r) < now) r += 2;
    round_ = r - 2;
    std::fill(heard_at_.begin(), heard_at_.end(), now);
    heard_any_at_ = now;
  }
  ctx.set_timer(kPRoundTimer, plan_->tdma.round_start(round_ + 2) - ctx.now());
}

double ParallelSensorAgent::lost_after_s(const NetworkPlan& plan) {
  const double beats = static_cast<double>(plan.params.lost_after_heartbeats) * (plan.params.heartbeat_rounds + 1);
  return (beats + 1.0) * plan.tdma.cycle_s();
}

void ParallelSensorAgent::set_lost(size_t s, bool lost, SimTime now, bool wave) {
  if (s >= lost_.size() || s == index_ || lost_[s] == lost) return;
  if (lost) {
    lost_[s] = true;
    // Found it lost (its own watch, the robot's notice, a neighbour's name): a loss wave starts
    // here (docs/faults.md): it adapts again from the plan, and its frames say so (epoch_). The
    // count saturates at what the frames carry.
    if (wave && epoch_ < plan_->max_wire_iteration()) ++epoch_;
    marked_.push_back(s);
    lost_at_.emplace_back(base_.sensor_id(s), now);
  } else {
    // It rejoins, and so do the sensors found lost after it: the chain re-linked round it may
    // have cut them off (they are found again if they are gone).
    const auto it = std::find(marked_.begin(), marked_.end(), s);
    for (auto m = it; m != marked_.end(); ++m) {
      lost_[*m] = false;
      heard_at_[*m] = std::max(heard_at_[*m], now);
    }
    marked_.erase(it, marked_.end());
    if (notice_ && !lost_[*notice_]) notice_.reset();  // it is back: nothing to name
  }
  relink(now);
  if (lost && wave) restart_from_plan();
}

void ParallelSensorAgent::restart_from_plan() {
  logic_.restart_from_plan();
  // A hand-off not sent yet waits for its Final again: the robot gets the re-adapted waypoints.
  if (!handed_ && logic_.state() != QuietState::kFinal && handoff_due_) {
    handoff_due_ = false;
    // The robot's query it was due to answer gets an Ack instead: not settled, ask again.
    if (query_seq_) ack_due_ = query_seq_;
  }
}

void ParallelSensorAgent::relink(SimTime now) {
  const auto set = [](const std::vector<bool>& v) { return std::find(v.begin(), v.end(), true) != v.end(); };
  const bool any = set(lost_) || set(restarted_) || !given_.empty();
  if (any) {
    plan_.relink(lost_, restarted_, given_);
  } else {
    plan_.reset();
  }
  // The sensors it found lost and those it heard named: the live layout as far as it knows it.
  std::vector<bool> gone(lost_.size(), false);
  for (size_t s = 0; s < gone.size(); ++s) gone[s] = lost_[s] || named_[s];
  const bool was_first = !logic_.live_prev();
  // The objective's normalization is the live layout's as far as this sensor knows it (the
  // sensors it found lost or heard named), as if the lost sensors had never been deployed
  // (reference mode's missing sensors): every sensor that knows the same losses has the same.
  logic_.set_normalization(base_.norm_without(gone));
  logic_.relink(plan_->hoods, plan_->shares, lost_);
  // A new chain neighbour gets a full lost_after_s() from now before it can be lost in turn.
  if (const auto p = logic_.live_prev()) heard_at_[*p] = std::max(heard_at_[*p], now);
  if (const auto n = logic_.live_next()) heard_at_[*n] = std::max(heard_at_[*n], now);
  // The first live sensor hands the robot its waypoints unasked once Final.
  if (plan_->protocol == Protocol::kAdaptive && !was_first && !logic_.live_prev() && !handed_ &&
      logic_.state() == QuietState::kFinal) {
    handoff_due_ = true;
  }
}

void ParallelSensorAgent::on_name(size_t s, SimTime now) {
  // Not itself, nor one it knows of, nor one it heard itself within lost_after_s() (it is back: the
  // name is older than its return), nor one whose join it heard.
  if (s == index_ || lost_[s] || named_[s] || restarted_[s]) return;
  if (heard_direct_[s] && now - heard_at_[s] <= lost_after_s(*plan_)) return;
  named_[s] = true;
  relink(now);
}

NodeId ParallelSensorAgent::next_name() {
  const size_t n = lost_.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t s = (next_name_ + i) % n;
    if (lost_[s] || named_[s]) {
      next_name_ = s + 1;
      return base_.sensor_id(s);
    }
  }
  return 0;
}

void ParallelSensorAgent::give_waypoints_of(size_t from, size_t to) {
  for (size_t w = 0; w < plan_->owners.size(); ++w) {
    if (plan_->owners[w] == from) given_[w] = to;
  }
}

void ParallelSensorAgent::on_notice(SimTime now) {
  // The robot asks the sensors in order: it gave up on the one before this one, and it has the
  // waypoints of the sensors before that one, from their owners (they stay theirs).
  // The robot's resends say the same until its Ack; they change nothing (and the sensor it named
  // may have answered by then, alive: on_named).
  if (index_ == 0 || told_) return;
  const size_t gone = index_ - 1;
  told_ = true;
  for (size_t w = 0; w < plan_->owners.size(); ++w) {
    if (plan_->owners[w] < gone) given_[w] = plan_->owners[w];
  }
  if (lost_[gone]) return;  // found already: its waypoints are ours or the robot's
  give_waypoints_of(gone, index_);
  notice_ = gone;
  set_lost(gone, true, now);
  // The new neighbour before it may have settled: it waits to hear it (it re-opens on hearing the
  // notice, or it is found lost in turn).
  if (const auto p = logic_.live_prev()) logic_.learn_state(*p, QuietState::kActive);
}

void ParallelSensorAgent::on_named(size_t sender, size_t named, SimTime now) {
  if (named == index_) {
    // The robot went past this sensor, alive: the sender (its chain neighbour, told by the robot)
    // hands its waypoints. Answer, so that the sender takes it back into the chain.
    if (logic_.live_prev() != sender && logic_.live_next() != sender) return;
    give_waypoints_of(index_, sender);
    logic_.freeze_waypoints();
    repeat_final_ = true;
    relink(now);
    return;
  }
  if (lost_[named] || (logic_.live_prev() != named && logic_.live_next() != named)) return;
  give_waypoints_of(named, sender);
  set_lost(named, true, now);
}

bool ParallelSensorAgent::heard_neighbours() const {
  for (const auto nb : {logic_.live_prev(), logic_.live_next()}) {
    if (nb && !heard_.at(*nb)) return false;
  }
  return true;
}

void ParallelSensorAgent::watch_neighbours(AgentContext& ctx) {
  // A neighbour that is not settled sends at least every heartbeat_rounds turns; one we know is
  // Final may fall silent (its depths are settled, nobody waits for its news).
  const double limit = lost_after_s(*plan_);
  // Heard nobody for half of it: it may be the one cut off (a silent window), so wait three times as long.
  const bool heard_nobody = ctx.now() - heard_any_at_ > 0.5 * limit;
  const double wait = heard_nobody ? 3.0 * limit : limit;
  // The channel is the deployment's (re-linking leaves it as it is).
  const ChannelConfig& c = base_.config.channel;
  const double x = plan_->initial.sensors[index_].x_m;
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto nb : {logic_.live_prev(), logic_.live_next()}) {
      if (!nb || logic_.known_state(*nb) == QuietState::kFinal) continue;
      // A neighbour by re-linking that no depth brings in range is gone for us at once: the chain is cut there.
      const bool cut = plan_.relinked() && !c.ideal && std::abs(plan_->initial.sensors[*nb].x_m - x) > c.range_m;
      if (!cut && ctx.now() - heard_at_[*nb] <= wait) continue;
      // After the robot's notice a silent sensor before it died before it handed its waypoints
      // (the robot went past it): this sensor hands them. One out of range (cut) had handed.
      if (told_ && !cut && *nb < index_) give_waypoints_of(*nb, index_);
      // Having heard nobody, it is more likely the one cut off (a silent window): it re-links, but
      // starts no loss wave, or on its return its count would restart the whole network again.
      set_lost(*nb, true, ctx.now(), /*wave=*/!heard_nobody);
      changed = true;
      break;
    }
  }
}

void ParallelSensorAgent::take_round(AgentContext& ctx) {
  round_ += 2;
  if (plan_->parallel()) watch_neighbours(ctx);
  const bool was_final = logic_.state() == QuietState::kFinal;
  // A restarted sensor knows nothing of its neighbours' depths until it hears them.
  if (!rejoined() || heard_neighbours()) logic_.take_turn();
  if (!was_final && logic_.state() == QuietState::kFinal) {
    final_round_ = round_ + 1;  // rounds count from 1, as run_parallel's
    final_at_ = ctx.now();
    if (plan_->protocol == Protocol::kAdaptive && !logic_.live_prev() && !handed_)
      handoff_due_ = true;  // the robot may start
  }
  // The winch goes where the logic is (a loss wave may have reset it before this turn).
  if (logic_.depth(index_) != z_to_) {
    z_from_ = position(ctx.now()).z_m;
    z_to_ = logic_.depth(index_);
    t_cmd_ = ctx.now();
    moving_ = std::abs(z_to_ - z_from_) > 0.0;
    if (moving_) ctx.set_timer(kPMotionTimer, std::abs(z_to_ - z_from_) / plan_->sensor_speed_mps);
  }

  // This round's frame: news first, then the robot's hand-off, then a heartbeat.
  const std::vector<DepthEntry> now_entries = entries();
  const bool changed = logic_.state() != last_state_sent_ || repeat_final_ || epoch_ != epoch_sent_ ||
                       now_entries.size() != last_sent_.size() ||
                       !std::equal(now_entries.begin(), now_entries.end(), last_sent_.begin(),
                                   [](const DepthEntry& a, const DepthEntry& b) { return !differs(a, b); });
  std::optional<std::pair<Frame, Phase>> out;
  if (changed || join_due_) {
    out.emplace(state_frame(), Phase::kSetup);
  } else if (handoff_due_) {
    out.emplace(handoff_frame(), Phase::kTraversal);
    ++silent_turns_;
  } else if (ack_due_) {
    out.emplace(Frame{id(), kRobotId, ++seq_, Ack{*ack_due_}}, Phase::kTraversal);
    ack_due_.reset();
    query_seq_.reset();  // answered
    ++silent_turns_;
  } else if (!settled() && ++silent_turns_ >= plan_->params.heartbeat_rounds) {
    out.emplace(state_frame(), Phase::kSetup);
  }
  if (out) {
    const double wait = plan_->tdma.slot_start(round_, index_) - ctx.now();
    if (wait > 0.0) {
      slot_frame_ = out->first;
      slot_phase_ = out->second;
      ctx.set_timer(kPSlotTimer, wait);
    } else {
      ctx.send(out->first, out->second);
    }
  }
  ctx.set_timer(kPRoundTimer, plan_->tdma.round_start(round_ + 2) - ctx.now());
}

void ParallelSensorAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  plan_.begin_callback();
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
    if (!plan_->sensor_index(f.src) || !parallel_phase(u->phase)) return false;
    if (u->iteration > plan_->max_wire_iteration()) return false;  // the loss count (the loss wave)
    // A name of a lost sensor (a sensor's id) or 0.
    if (u->objective_partial != 0.0f && !plan_->sensor_index(lost_name(u->objective_partial))) return false;
    const auto max_cm = depth_to_wire(plan_->objective->column().depth_m);
    for (const DepthEntry& e : u->entries) {
      if (e.depth_cm > max_cm) return false;
      if (e.node & kWaypointFlag) {
        if ((e.node & ~kWaypointFlag) >= plan_->initial.waypoints.size()) return false;
      } else if (!plan_->sensor_index(e.node)) {
        return false;
      }
    }
    return true;
  }
  if (const auto* q = std::get_if<RobotQuery>(&f.payload))
    return f.src == kRobotId && q->want <= kWantWaypointsAfterLoss;
  return false;  // nothing else is addressed to a sensor on this schedule
}

void ParallelSensorAgent::on_depth_update(const Frame& frame, const DepthUpdate& u, SimTime now) {
  const size_t sender = *plan_->sensor_index(frame.src);
  const size_t n = plan_->sensor_count();
  heard_at_[sender] = now;
  heard_direct_[sender] = true;
  const bool was_named = named_[sender];  // named lost, but here: it is back
  named_[sender] = false;
  if (!heard_.empty()) heard_[sender] = true;  // a restarted sensor: it heard this one
  // A join (a restarted sensor names itself): it is back, owning no waypoints.
  const bool join = u.token_to == frame.src && !restarted_[sender];
  if (join) restarted_[sender] = true;
  if (lost_[sender]) {
    set_lost(sender, false, now);  // it was silent, or it restarted: it rejoins
  } else if (join || was_named) {
    relink(now);
  }
  // A sensor not Final that names another: the robot gave up on that one (docs/faults.md).
  const bool final_sender = u.phase == phase_of(QuietState::kFinal);
  if (!final_sender && u.token_to != 0 && u.token_to != frame.src) {
    if (const auto named = plan_->sensor_index(u.token_to)) on_named(sender, *named, now);
  }
  for (const DepthEntry& e : u.entries) {
    const size_t k = (e.node & kWaypointFlag) ? n + (e.node & ~kWaypointFlag) : *plan_->sensor_index(e.node);
    if (k < n && (lost_[k] || named_[k])) continue;  // relayed news of a sensor we re-linked round
    const bool direct = k == sender || (k >= n && plan_->owners[k - n] == sender);
    if (!direct && direct_[k]) continue;  // first-hand news wins over relayed news
    logic_.learn_depth(k, depth_from_wire(e.depth_cm));
    direct_[k] = direct_[k] || direct;
  }
  const auto state = static_cast<QuietState>(u.phase - static_cast<std::uint8_t>(TokenPhase::kActive));
  logic_.learn_state(sender, state);
  // The loss wave: a sender that knows of more losses than this sensor (it found one, or heard of
  // one) has adapted again from the plan; so does this one, and it passes the count on. A
  // restarted sensor takes the count it first hears as it is: the network re-adapted before it
  // came back, and it starts from where its winch stopped.
  if (u.iteration > epoch_) {
    const bool adopt = rejoined() && !epoch_heard_;
    epoch_ = u.iteration;
    if (!adopt) restart_from_plan();
  }
  epoch_heard_ = true;
  if (const NodeId name = lost_name(u.objective_partial)) on_name(*plan_->sensor_index(name), now);
  // A Final neighbour that has not heard our Final names us: say it again.
  if (u.token_to == id() && logic_.state() == QuietState::kFinal) repeat_final_ = true;
}

void ParallelSensorAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  plan_.begin_callback();
  if (!valid(frame)) {
    ++rejected_;
    return;
  }
  heard_any_at_ = ctx.now();
  if (const auto* u = std::get_if<DepthUpdate>(&frame.payload)) return on_depth_update(frame, *u, ctx.now());
  const auto& q = std::get<RobotQuery>(frame.payload);
  // Waypoints are settled only once Final; before that the robot asks again. The notice of a
  // loss (kWantWaypointsAfterLoss) tells this sensor that the one before it is gone.
  if (frame.dst != id() || q.want == kWantNextSensor || plan_->protocol != Protocol::kAdaptive) return;
  if (q.want == kWantWaypointsAfterLoss) on_notice(ctx.now());
  query_seq_ = frame.seq;
  if (logic_.state() == QuietState::kFinal) {
    handoff_due_ = true;
  } else {
    ack_due_ = frame.seq;  // here, not settled yet: the robot asks again without backing off
  }
}

NodeId ParallelSensorAgent::waiting_for() const {
  for (const auto nb : {logic_.live_prev(), logic_.live_next()}) {
    if (nb && logic_.known_state(*nb) != QuietState::kFinal) return plan_->sensor_id(*nb);
  }
  return 0;
}

bool ParallelSensorAgent::settled() const {
  // Final, and so are its chain neighbours (the live ones) as far as it knows.
  const auto p = logic_.live_prev(), n = logic_.live_next();
  const bool prev = !p || logic_.known_state(*p) == QuietState::kFinal;
  const bool next = !n || logic_.known_state(*n) == QuietState::kFinal;
  return logic_.state() == QuietState::kFinal && prev && next;
}

bool ParallelSensorAgent::done() const {
  return settled() && !slot_frame_ && !handoff_due_ && !ack_due_ && !repeat_final_ && !moving_;
}

}  // namespace aquapath::core
