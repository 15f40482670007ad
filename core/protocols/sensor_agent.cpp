#include "core/protocols/sensor_agent.h"

#include <algorithm>
#include <cmath>

#include "core/protocols/retry.h"

namespace aquapath::core {

namespace {
constexpr std::uint32_t kTokenTimer = 1;
constexpr std::uint32_t kReportTimer = 2;
constexpr std::uint32_t kMotionTimer = 3;
constexpr std::uint32_t kSelfTimer = 4;
constexpr std::uint32_t kIdleTimer = 5;

std::uint8_t wire(TokenPhase p) { return static_cast<std::uint8_t>(p); }
bool is_stop(TokenPhase p) { return p == TokenPhase::kConverged || p == TokenPhase::kStopped; }
bool is_back(TokenPhase p) { return p == TokenPhase::kWaypointsMove || p == TokenPhase::kWaypointsMoveRelinked; }
/// A restarted sensor's announcement (SensorAgent::restarted): iteration 0, naming itself. No
/// token has iteration 0, and no sensor hands itself the token.
bool is_join(const Frame& f, const DepthUpdate& u) { return u.iteration == 0 && u.token_to == f.src; }
}  // namespace

using detail::backoff;
using detail::newer;

SensorAgent::SensorAgent(const NetworkPlan& plan, size_t index)
    : base_(plan),
      plan_(plan),
      lost_(plan.sensor_count(), false),
      restarted_(plan.sensor_count(), false),
      named_(plan.sensor_count(), false),
      norm_(plan.norm),
      index_(index),
      rule_(plan.params),
      rng_(detail::backoff_seed(plan.config.seed, plan.sensor_id(index))) {
  z_from_ = z_to_ = plan.initial.sensors[index].z_m;
}

std::unique_ptr<SensorAgent> SensorAgent::restarted(const NetworkPlan& plan, size_t index, double depth_m) {
  auto a = std::make_unique<SensorAgent>(plan, index);
  Known& own = a->known_mut(index);
  own.cur = own.prev = depth_m;
  a->z_from_ = a->z_to_ = depth_m;
  a->restarted_[index] = true;
  a->relink();
  return a;
}

Motion SensorAgent::motion() const {
  const double x = plan_->initial.sensors[index_].x_m;
  return {t_cmd_, {x, z_from_}, t_cmd_ + std::abs(z_to_ - z_from_) / plan_->sensor_speed_mps, {x, z_to_}};
}

SensorAgent::Known SensorAgent::known(size_t k) const {
  if (const auto it = table_.find(k); it != table_.end()) return it->second;
  const double z = base_.initial.node(k).z_m;
  return Known{z, z};
}

SensorAgent::Known& SensorAgent::known_mut(size_t k) {
  const auto [it, fresh] = table_.try_emplace(k);
  if (fresh) it->second.cur = it->second.prev = base_.initial.node(k).z_m;
  return it->second;
}

double SensorAgent::view(size_t k) const {
  const Known e = known(k);
  return plan_->params.schedule == Schedule::kSynchronous && e.cur_iter == iteration_ ? e.prev : e.cur;
}

void SensorAgent::set_own(size_t k, double z, SimTime now) {
  Known& e = known_mut(k);
  if (e.cur_iter != iteration_) {
    e.prev = e.cur;
    e.cur_iter = iteration_;
  }
  e.cur = z;
  if (k == index_) {
    z_from_ = position(now).z_m;
    z_to_ = z;
    t_cmd_ = now;
    moving_ = std::abs(z_to_ - z_from_) > 0.0;
  }
}

std::vector<DepthEntry> SensorAgent::entries() const {
  return plan_->depth_entries(index_, [this](size_t k) { return known(k).cur; });
}

bool SensorAgent::valid(const Frame& f) const {
  const bool known_src = f.src == kRobotId || f.src == kPlannerId || plan_->sensor_index(f.src).has_value();
  if (!known_src) return false;
  const auto max_cm = depth_to_wire(plan_->objective->column().depth_m);
  if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
    if (!std::isfinite(u->objective_partial) || u->phase > wire(TokenPhase::kStopped)) return false;
    for (const DepthEntry& e : u->entries) {
      if (e.depth_cm > max_cm && !names_lost(e)) return false;
      if (e.node & kWaypointFlag) {
        if ((e.node & ~kWaypointFlag) >= plan_->initial.waypoints.size()) return false;
      } else if (!plan_->sensor_index(e.node)) {
        return false;
      }
    }
  } else if (const auto* r = std::get_if<PositionReport>(&f.payload)) {
    if (r->ids.size() != r->positions.size() || r->ids.size() > plan_->sensor_count()) return false;
    for (size_t i = 0; i < r->ids.size(); ++i) {
      if (!plan_->sensor_index(r->ids[i]) || r->positions[i].z_cm > max_cm) return false;
    }
  } else if (const auto* q = std::get_if<RobotQuery>(&f.payload)) {
    // Only the robot asks; a notice of a loss (want 2) from anyone else would cut the chain.
    if (f.src != kRobotId || q->want > kWantWaypointsAfterLoss) return false;
  }
  return true;
}

void SensorAgent::learn(const Frame& frame, const DepthUpdate& update) {
  const auto sender = plan_->sensor_index(frame.src);
  if (!sender) return;
  const size_t n = plan_->sensor_count();
  for (const DepthEntry& e : update.entries) {
    if (names_lost(e)) continue;  // a name, no depth (learn_names)
    const size_t k = (e.node & kWaypointFlag) ? n + (e.node & ~kWaypointFlag) : *plan_->sensor_index(e.node);
    const bool mine = k == index_ || (k >= n && plan_->owners[k - n] == index_);
    if (mine) continue;
    // First-hand news (the sender's own nodes) always wins over relayed news.
    const bool direct = k == *sender || (k >= n && plan_->owners[k - n] == *sender);
    Known& entry = known_mut(k);
    if (!direct && entry.direct) continue;
    if (update.iteration > entry.cur_iter) {
      entry.prev = entry.cur;
      entry.cur_iter = update.iteration;
    }
    entry.cur = depth_from_wire(e.depth_cm);
    entry.direct = entry.direct || direct;
  }
}

// ---------------------------------------------------------------------------------------------
// The token: a turn, and what it hands on

void SensorAgent::pass_token(size_t to, TokenPhase phase, float partial, AgentContext& ctx) {
  if (is_back(phase) && reopen_) {
    // A loss found in this sweep travels back with the token to the first sensor, which re-opens
    // its convergence test (close_sweep).
    phase = TokenPhase::kWaypointsMoveRelinked;
    reopen_ = false;
  }
  Frame f;
  f.src = id();
  f.dst = kBroadcast;  // everyone in range learns the depths; `token_to` names who acts next
  f.seq = ++turn_seq_;
  DepthUpdate u;
  u.iteration = static_cast<std::uint16_t>(iteration_);
  u.phase = wire(phase);
  u.token_to = plan_->sensor_id(to);
  u.objective_partial = partial;
  u.entries = entries();
  // The sweep that re-linked and the one that restarts from the plan name the lost, so that every
  // sensor restarts under the live layout's normalization (docs/faults.md, "the names of the lost").
  const bool restart = phase == TokenPhase::kSensorsMove && partial == kRestartFromPlan;
  if (phase == TokenPhase::kWaypointsMoveRelinked || restart) append_names(u.entries);
  f.payload = u;
  ctx.send(f, Phase::kSetup);
  token_ = {f, u.token_to, 0};
  state_ = controller_finished() ? State::kStopping : State::kPassing;
  ctx.set_timer(kTokenTimer, backoff(plan_->timeout_s, token_.retries, rng_));
}

void SensorAgent::broadcast_state(TokenPhase phase, AgentContext& ctx) {
  // What this sensor knows, for its neighbours; nobody is handed the token.
  Frame f;
  f.src = id();
  f.seq = ++turn_seq_;
  DepthUpdate u;
  u.iteration = static_cast<std::uint16_t>(iteration_);
  u.phase = wire(phase);
  u.entries = entries();
  f.payload = u;
  ctx.send(f, Phase::kSetup);
}

void SensorAgent::move_node(size_t k, AgentContext& ctx) {
  // One step of Alg. 1 / Alg. 4 for node k, from what this sensor knows of its neighbourhood.
  const size_t n = plan_->sensor_count();
  const SensingObjective& obj = *plan_->objective;
  const Neighbourhood& nb = plan_->hoods[k];
  std::vector<Point> known, chain;
  for (size_t j : nb.known) known.push_back({plan_->initial.node(j).x_m, view(j)});
  for (size_t w : nb.chain_prev_next) chain.push_back({plan_->initial.waypoints[w].x_m, view(n + w)});
  const double step =
      depth_step(obj, plan_->params, norm_, known, nb.self_position, nb.x_lo_m, nb.x_hi_m, k >= n, chain);
  set_own(k, quantize_depth(obj.column().clamp_depth(view(k) + step)), ctx.now());
}

void SensorAgent::move_self(AgentContext& ctx) {
  move_node(index_, ctx);
  if (moving_) ctx.set_timer(kMotionTimer, std::abs(z_to_ - z_from_) / plan_->sensor_speed_mps);
}

void SensorAgent::take_turn(TokenPhase phase, float partial, AgentContext& ctx) {
  // The token goes out along the sensors (each moves itself) and back (each moves its waypoints
  // and adds its term); the first sensor decides, and a stop goes out again.
  switch (phase) {
    case TokenPhase::kConverged:
    case TokenPhase::kStopped:
      return stop(phase, ctx);
    case TokenPhase::kSensorsMove: {
      const bool restart = partial == kRestartFromPlan;
      if (restart) restart_from_plan(ctx.now());
      move_self(ctx);
      if (const auto next = live_after(index_)) {
        return pass_token(*next, TokenPhase::kSensorsMove, restart ? kRestartFromPlan : 0.0f, ctx);
      }
      return turn_back(0.0f, ctx);  // the last sensor turns the token round
    }
    default:
      return turn_back(partial, ctx);  // kWaypointsMove, kWaypointsMoveRelinked
  }
}

void SensorAgent::turn_back(float partial, AgentContext& ctx) {
  const size_t n = plan_->sensor_count();
  const auto& owned = plan_->shares[index_].owned;
  for (auto w = owned.rbegin(); w != owned.rend(); ++w) {
    if (!frozen(*w)) move_node(n + *w, ctx);  // a waypoint the robot has stays where it went
  }
  // This sensor's term of the sweep objective, from what it knows now.
  std::vector<Point> hood;
  for (size_t j : plan_->hoods[index_].known) hood.push_back({plan_->initial.node(j).x_m, known(j).cur});
  std::vector<std::pair<Point, Point>> pairs;
  for (size_t w : owned) {
    if (w + 1 < plan_->initial.waypoints.size()) {
      pairs.emplace_back(Point{plan_->initial.waypoints[w].x_m, known(n + w).cur},
                         Point{plan_->initial.waypoints[w + 1].x_m, known(n + w + 1).cur});
    }
  }
  const SensorShare& share = plan_->shares[index_];
  partial = accumulate_objective(
      partial, local_objective(*plan_->objective, plan_->params, norm_, hood, share.slab_lo_m, share.slab_hi_m, pairs));
  if (const auto prev = live_before(index_)) return pass_token(*prev, TokenPhase::kWaypointsMove, partial, ctx);
  close_sweep(partial, ctx);
}

void SensorAgent::close_sweep(float partial, AgentContext& ctx) {
  // The first (live) sensor holds the whole sum and decides for the network.
  const auto next = live_after(index_);
  const double objective = finish_objective(partial, plan_->params, norm_);
  objectives_.push_back(objective);
  bool judged = true;
  bool restart_next = false;
  if (reopen_) {
    // The chain was re-linked in this sweep (a loss it found, or one the token brought back):
    // the convergence test starts afresh under the new topology with the next sweep,
    // min_iterations counted from there. This sweep is not judged: its sum mixes the two chains
    // (a sensor that added its term before it learned of the loss summed its old slab, without
    // its share of the lost sensor's), so it can lie below every sweep of the new chain and
    // would make each of them quiet (docs/faults.md, "Re-opening").
    rule_ = ConvergenceRule(plan_->params);
    rule_from_ = iteration_;
    reopen_ = false;
    ++reopened_;
    judged = false;
    // Before the stop, the next sweep restarts from the plan (its outward token says so). After
    // it, the robot has part of the waypoints and the sensors behind it adapt from where they are.
    restart_next = !readapting_;
  }
  const bool converged = judged && rule_.update(iteration_ - rule_from_, objective);
  if (converged || iteration_ >= plan_->params.max_iterations) {
    converged_at_ = ctx.now();
    return stop(converged ? TokenPhase::kConverged : TokenPhase::kStopped, ctx);
  }
  if (next) broadcast_state(TokenPhase::kWaypointsMove, ctx);  // its waypoints' new depths, in this iteration
  ++iteration_;
  if (!next) {
    state_ = State::kNextTurn;  // its next turn runs from on_timer: events stay short and flat
    ctx.set_timer(kSelfTimer, 0.0);
    return;
  }
  // The next sweep's first turn. After a re-opening before the stop the sweep restarts from the
  // plan: its token says so to every other sensor, and names the lost.
  if (restart_next) restart_from_plan(ctx.now());
  move_self(ctx);
  pass_token(*next, TokenPhase::kSensorsMove, restart_next ? kRestartFromPlan : 0.0f, ctx);
}

void SensorAgent::restart_from_plan(SimTime now) {
  // The restart on the token chain (docs/faults.md): back at its planned depth and its waypoints
  // too (those the robot has excepted), the sweep adapts from there, as the network without the
  // lost sensor does from its deployment.
  set_own(index_, plan_->initial.sensors[index_].z_m, now);
  const size_t n = plan_->sensor_count();
  for (size_t w : plan_->shares[index_].owned) {
    if (!frozen(w)) set_own(n + w, plan_->initial.waypoints[w].z_m, now);
  }
  // The sweep starts from the plan: that is every node's previous state (what the synchronous
  // schedule steps from). The sensors after it restart after its step: it takes their nodes at
  // their planned depths, as they will be; those before it have restarted, and their token brought
  // their new depths. (A restart comes before the stop: the robot has no waypoint yet.)
  for (size_t k : plan_->hoods[index_].known) {
    const size_t owner = k < n ? k : plan_->owners[k - n];
    Known& e = known_mut(k);
    e.prev = plan_->initial.node(k).z_m;
    if (owner > index_) e.cur = e.prev;
  }
  ++restarts_;
}

void SensorAgent::stop(TokenPhase phase, AgentContext& ctx) {
  ctx.cancel_timer(kIdleTimer);
  state_ = awaiting_answer() ? State::kStopping : State::kStopped;
  converged_ = phase == TokenPhase::kConverged;
  if (const auto next = live_after(index_)) {
    pass_token(*next, phase, 0.0f, ctx);
  } else if (const auto prev = live_before(index_)) {
    ctx.send(Frame{id(), plan_->sensor_id(*prev), turn_seq_, Ack{turn_seq_}}, Phase::kSetup);
  }
  after_stop(ctx);
}

void SensorAgent::after_stop(AgentContext& ctx) {
  if (plan_->protocol == Protocol::kAdaptive && (!live_before(index_) || owes_handoff_)) handoff(kRobotId, ctx);
  if (plan_->protocol == Protocol::kVoronoi && !live_after(index_)) send_report(ctx);
}

// ---------------------------------------------------------------------------------------------
// Relays: the position report (VORONOI), the waypoint hand-off (ADAPTIVE)

void SensorAgent::send_report(AgentContext& ctx) {
  // Convergecast towards the planner: append our own position and pass it one hop shorewards.
  const Point me{plan_->initial.sensors[index_].x_m, known(index_).cur};
  report_ids_.push_back(id());
  report_points_.push_back(plan_->to_wire(me));
  PositionReport r;
  const auto prev = live_before(index_);
  r.relay_to = prev ? plan_->sensor_id(*prev) : kPlannerId;
  r.ids = report_ids_;
  r.positions = report_points_;
  Frame f{id(), r.relay_to, next_seq_++, r};
  ctx.send(f, Phase::kSetup);
  report_ = Outstanding{f, f.dst, 0};
  ctx.set_timer(kReportTimer, backoff(plan_->timeout_s, report_->retries, rng_));
}

void SensorAgent::handoff(NodeId to, AgentContext& ctx) {
  WaypointHandoff h;
  const size_t n = plan_->sensor_count();
  for (size_t w : robot_waypoints()) {
    h.indices.push_back(static_cast<std::uint16_t>(w));
    h.waypoints.push_back(plan_->to_wire({plan_->initial.waypoints[w].x_m, known(n + w).cur}));
  }
  if (to == kRobotId) {
    // The robot goes there: from now on these waypoints stay where they are (docs/faults.md).
    for (size_t w : robot_waypoints()) {
      if (!frozen(w)) frozen_.push_back(w);
    }
    handed_ = true;
    owes_handoff_ = false;
  }
  // No Ack: a robot that misses it asks again (AdaptiveRobot polls the first sensor, queries the rest).
  ctx.send(Frame{id(), to, next_seq_++, h}, Phase::kTraversal);
}

std::vector<size_t> SensorAgent::robot_waypoints() const {
  std::vector<size_t> out = plan_->shares[index_].owned;
  if (lost_after_stop_.empty()) return out;
  // Sensors lost after the stop (the robot's notice, or the re-adaptation it started) owned
  // waypoints that nobody handed over. Those the re-link gave to sensors behind this one (the robot
  // is past them) go to the robot with this sensor's own: the robot goes back for them.
  std::vector<bool> at_stop = lost_;
  for (size_t s : lost_after_stop_) at_stop[s] = false;
  const NetworkPlan before = base_.relinked(at_stop, restarted_);
  for (size_t w = 0; w < plan_->owners.size(); ++w) {
    const size_t owner = plan_->owners[w];
    if (owner < index_ && !lost_[owner] && lost_[before.owners[w]]) out.push_back(w);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool SensorAgent::frozen(size_t w) const { return std::find(frozen_.begin(), frozen_.end(), w) != frozen_.end(); }

// ---------------------------------------------------------------------------------------------
// Events

void SensorAgent::on_start(AgentContext& ctx) {
  plan_.begin_callback();
  if (rejoined()) {
    // A join: who it is and where it is now; nobody is handed the token (token_to names itself).
    DepthUpdate u;
    u.token_to = id();
    u.entries.push_back({id(), depth_to_wire(known(index_).cur)});
    ctx.send(Frame{id(), kBroadcast, turn_seq_, u}, Phase::kSetup);
    if (!plan_->run_controller) {
      // VORONOI and TANBUG: it relays and answers the robot; the convergecast it missed is not rerun.
      state_ = State::kStopped;
      converged_ = true;
      return;
    }
    arm_watchdog(ctx);
    return;
  }
  if (!plan_->run_controller) {
    state_ = State::kStopped;
    converged_ = true;
    after_stop(ctx);
    return;
  }
  if (index_ == 0) {
    iteration_ = 1;
    take_turn(TokenPhase::kSensorsMove, 0.0f, ctx);
  }
  arm_watchdog(ctx);
}

void SensorAgent::arm_watchdog(AgentContext& ctx) {
  // While the chain works, the token comes round within a sweep; each lost sensor can hold a
  // sweep up for one give-up (give_up_s: its neighbour's resends, after which the token goes past
  // it), so for at most n give-ups. The decider (the first live sensor) that has heard no sensor
  // for n·(give_up_s + timeout) lost the token with a sensor that died holding it: it starts the
  // next sweep. A sensor s that has heard none for (2n + s)·(give_up_s + timeout) has no live
  // decider before it that can reach it: it becomes the decider of what is left of the chain
  // (the term s staggers the sensors of a silent stretch: the first takes over, the others hear it).
  const double give_up_s = plan_->give_up_s();
  const double n = static_cast<double>(plan_->sensor_count());
  const double waits = live_before(index_) ? 2.0 * n + static_cast<double>(index_) : n;
  ctx.set_timer(kIdleTimer, waits * (give_up_s + plan_->timeout_s));
}

void SensorAgent::on_idle_watchdog(AgentContext& ctx) {
  if (state_ != State::kIdle && state_ != State::kWaitingToken) {
    if (state_ != State::kStopped) arm_watchdog(ctx);  // its own retries run; look again later
    return;
  }
  if (!live_before(index_)) {
    // The decider: the token died with a sensor. A fresh sweep, numbered past every token the
    // old one can have carried (each hop adds one), so every sensor takes it as fresh.
    if (state_ != State::kWaitingToken) return;
    turn_seq_ = static_cast<std::uint16_t>(turn_seq_ + 4 * plan_->sensor_count());
    iteration_ = std::min(iteration_ + 1, plan_->params.max_iterations);
    take_turn(TokenPhase::kSensorsMove, 0.0f, ctx);
    arm_watchdog(ctx);
    return;
  }
  for (size_t s = 0; s < index_; ++s) mark_lost(s, ctx.now());
  iteration_ = state_ == State::kIdle ? 1 : std::min(iteration_ + 1, plan_->params.max_iterations);
  turn_seq_ = static_cast<std::uint16_t>(turn_seq_ + 4 * plan_->sensor_count());
  take_turn(TokenPhase::kSensorsMove, 0.0f, ctx);
  arm_watchdog(ctx);
}

std::optional<size_t> SensorAgent::live_after(size_t s) const {
  for (size_t t = s + 1; t < lost_.size(); ++t) {
    if (!lost_[t]) return t;
  }
  return std::nullopt;
}

std::optional<size_t> SensorAgent::live_before(size_t s) const {
  for (size_t t = s; t-- > 0;) {
    if (!lost_[t]) return t;
  }
  return std::nullopt;
}

void SensorAgent::mark_lost(size_t s, SimTime now) {
  if (s >= lost_.size() || s == index_ || lost_[s]) return;
  lost_[s] = true;
  lost_at_.emplace_back(base_.sensor_id(s), now);
  if (readapting_) lost_after_stop_.push_back(s);
  relink();
  // While the network adapts, a loss re-opens the convergence test (close_sweep); after the stop
  // the layout stays as it is (the robot has it).
  if (plan_->run_controller && !controller_finished()) reopen_ = true;
}

void SensorAgent::relink() {
  // The plan and the objective's normalization are the live layout's, the lost sensors left out as
  // if they had never been deployed (the missing-sensor run's): every sensor that knows the same
  // losses has the same ones (reference mode's, run_adaptive). A named sensor's waypoints go to
  // the nearest live sensor, which may be in its neighbourhood. The token goes by lost_ alone
  // (live_after, live_before): a named sensor next to it is found by its own give-up.
  std::vector<bool> gone(lost_.size(), false);
  for (size_t s = 0; s < gone.size(); ++s) gone[s] = lost_[s] || named_[s];
  plan_.relink(gone, restarted_);
  norm_ = base_.norm_without(gone);
}

void SensorAgent::learn_names(const Frame& frame, const DepthUpdate& u) {
  bool fresh = false;
  for (const DepthEntry& e : u.entries) {
    if (!names_lost(e) || e.node == frame.src) continue;
    const auto s = plan_->sensor_index(e.node);
    // Not itself, nor a sensor it found lost or heard rejoin.
    if (!s || *s == index_ || lost_[*s] || named_[*s] || restarted_[*s]) continue;
    named_[*s] = true;
    fresh = true;
  }
  if (fresh) relink();
}

void SensorAgent::append_names(std::vector<DepthEntry>& entries) const {
  for (size_t s = 0; s < lost_.size(); ++s) {
    if (lost_[s] || named_[s]) entries.push_back({base_.sensor_id(s), kLostDepthCm});
  }
}

void SensorAgent::on_join(size_t s, AgentContext& ctx) {
  if (s == index_) return;
  const bool fresh = !restarted_[s] || lost_[s] || named_[s];
  lost_[s] = false;
  named_[s] = false;
  restarted_[s] = true;
  if (fresh) relink();
  // It knows nothing of the run: once the network has stopped, one neighbour hands it the stop
  // (its predecessor, or its successor when it is the first), resent until it answers.
  if (!plan_->run_controller || !controller_finished() || state_ == State::kStopping) return;
  const auto before = live_before(s);
  const bool mine = before ? *before == index_ : live_after(s) == std::optional<size_t>(index_);
  if (mine) pass_token(s, converged_ ? TokenPhase::kConverged : TokenPhase::kStopped, 0.0f, ctx);
}

void SensorAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  plan_.begin_callback();
  if (!valid(frame)) {
    ++rejected_;
    return;
  }
  on_answer(frame, ctx);
  if (plan_->run_controller && plan_->sensor_index(frame.src) && state_ != State::kStopped &&
      state_ != State::kStopping) {
    arm_watchdog(ctx);
  }
  if (const auto* u = std::get_if<DepthUpdate>(&frame.payload)) return on_depth_update(frame, *u, ctx);
  if (frame.dst != id()) return;
  if (const auto* a = std::get_if<Ack>(&frame.payload)) {
    if (report_ && a->seq == report_->frame.seq && frame.src == report_->awaited) {
      report_.reset();
      ctx.cancel_timer(kReportTimer);
    }
    return;
  }
  if (const auto* r = std::get_if<PositionReport>(&frame.payload)) {
    ctx.send(Frame{id(), frame.src, frame.seq, Ack{frame.seq}}, Phase::kSetup);
    const auto key = std::make_pair(frame.src, frame.seq);
    if (std::find(handled_.begin(), handled_.end(), key) != handled_.end()) return;
    handled_.push_back(key);
    report_ids_ = r->ids;
    report_points_ = r->positions;
    send_report(ctx);
    return;
  }
  if (const auto* q = std::get_if<RobotQuery>(&frame.payload)) on_robot_query(frame, *q, ctx);
}

void SensorAgent::on_answer(const Frame& frame, AgentContext& ctx) {
  // An answer from the node we handed the token to is its acknowledgement: its next broadcast,
  // or an Ack of a retransmission (a join is not: the sender restarted without the token).
  if (!awaiting_answer() || frame.src != token_.awaited) return;
  const auto* u = std::get_if<DepthUpdate>(&frame.payload);
  if (u && is_join(frame, *u)) return;
  const auto* a = std::get_if<Ack>(&frame.payload);
  if ((u && newer(frame.seq, token_.frame.seq)) || (a && frame.dst == id() && a->seq == token_.frame.seq)) {
    state_ = state_ == State::kStopping ? State::kStopped : State::kWaitingToken;
    ctx.cancel_timer(kTokenTimer);
  }
}

void SensorAgent::on_depth_update(const Frame& frame, const DepthUpdate& u, AgentContext& ctx) {
  learn(frame, u);
  learn_names(frame, u);
  if (is_join(frame, u)) return on_join(*plan_->sensor_index(frame.src), ctx);
  if (u.token_to != id() || !plan_->run_controller) return;
  if (!expected_token(frame, u, ctx.now())) {
    ++rejected_;
    return;
  }
  if (state_ != State::kIdle && !newer(frame.seq, turn_seq_)) {
    // A retransmission: the sender missed our answer. Acknowledge it to that sender alone (a
    // re-broadcast of our own token would echo down the chain); our own timer covers the rest.
    ctx.send(Frame{id(), frame.src, turn_seq_, Ack{frame.seq}}, Phase::kSetup);
    return;
  }
  turn_seq_ = frame.seq;
  const auto phase = static_cast<TokenPhase>(u.phase);
  if (controller_finished() && !is_stop(phase) && u.iteration > iteration_) {
    // A sweep after the stop: a sensor the robot told of a loss re-opened the adaptation.
    ctx.cancel_timer(kTokenTimer);  // a stop still resent is overtaken by the sweep
    state_ = State::kWaitingToken;
    converged_ = false;
    readapting_ = true;
    iteration_ = u.iteration;  // the first sensor too: it counts on from the sweep's number
  }
  if (phase == TokenPhase::kWaypointsMoveRelinked) reopen_ = true;  // passed on back (pass_token)
  // The first (live) sensor counts the iterations.
  // (a restarted one counts on from the token's).
  if (live_before(index_) || !is_back(phase) || iteration_ == 0) iteration_ = u.iteration;
  take_turn(phase, u.objective_partial, ctx);
  if (state_ == State::kStopped || state_ == State::kStopping) {
    ctx.cancel_timer(kIdleTimer);
  } else {
    arm_watchdog(ctx);
  }
}

void SensorAgent::on_robot_query(const Frame& frame, const RobotQuery& q, AgentContext& ctx) {
  if (q.want == kWantNextSensor) {
    NextSensor next;
    if (const auto t = live_after(index_)) {
      next.next_id = plan_->sensor_id(*t);
      next.position = plan_->to_wire({plan_->initial.sensors[*t].x_m, known(*t).cur});
    }
    ctx.send(Frame{id(), frame.src, frame.seq, next}, Phase::kTraversal);
    return;
  }
  if (q.want == kWantWaypointsAfterLoss && plan_->protocol == Protocol::kAdaptive && plan_->run_controller &&
      (controller_finished() || readapting_)) {
    on_loss_notice(q, ctx);
  }
  if (readapting_ && !controller_finished()) {
    // Re-adapting after the stop: here, not ready (the robot waits); it hands over at the stop.
    ctx.send(Frame{id(), frame.src, frame.seq, Ack{frame.seq}}, Phase::kTraversal);
    owes_handoff_ = true;
  } else if (controller_finished()) {  // waypoints are final only once the network has stopped
    handoff(frame.src, ctx);
  }
}

void SensorAgent::on_loss_notice(const RobotQuery& q, AgentContext& ctx) {
  // The robot asks the sensors in order, so the one it gave up on is the one before this sensor.
  // A sensor that handed its waypoints over already is asked again only after the last sensor was
  // gone, and then every sensor after it was (AdaptiveRobot::skip_to); the robot is past it then.
  // From a robot not past it, the notice is a resend that crossed the hand-off: the plain query.
  std::vector<size_t> gone;
  if (handed_) {
    if (plan_->from_wire(q.position).x_m <= plan_->initial.sensors[index_].x_m) return;
    for (size_t t = index_ + 1; t < lost_.size(); ++t) gone.push_back(t);
  } else if (index_ > 0) {
    gone.push_back(index_ - 1);
  }
  bool fresh = false;
  for (size_t t : gone) {
    if (lost_[t]) continue;                           // known already: the plain query
    if (!readapting_) lost_after_stop_.push_back(t);  // (mark_lost notes it while re-adapting)
    mark_lost(t, ctx.now());
    fresh = true;
  }
  // Re-adapting already, the sweeps go on (this loss re-opens the test again, as any loss found
  // while the network adapts). max_iterations is the run's total: with none left it hands over
  // what it has (the adopted waypoints at the depths it last heard), as before the re-opening.
  if (!fresh || !controller_finished() || iteration_ >= plan_->params.max_iterations) return;
  // A sweep from here: outwards, then back to the first sensor with phase 2, which re-opens its
  // convergence test (close_sweep). Its number is past the stop's and its sequence past every
  // token of the old sweeps, so each stopped sensor takes it as fresh and re-opens too.
  ctx.cancel_timer(kTokenTimer);
  state_ = State::kWaitingToken;
  converged_ = false;
  readapting_ = true;
  reopen_ = true;
  ++iteration_;
  turn_seq_ = static_cast<std::uint16_t>(turn_seq_ + 4 * plan_->sensor_count());
  take_turn(TokenPhase::kSensorsMove, 0.0f, ctx);
  if (!controller_finished()) arm_watchdog(ctx);
}

void SensorAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  plan_.begin_callback();
  if (timer == kMotionTimer) {
    moving_ = false;
  } else if (timer == kSelfTimer && state_ == State::kNextTurn) {
    take_turn(TokenPhase::kSensorsMove, 0.0f, ctx);
  } else if (timer == kIdleTimer) {
    on_idle_watchdog(ctx);
  } else if (timer == kTokenTimer && awaiting_answer()) {
    if (token_.retries + 1 > plan_->give_up_after && plan_->sensor_index(token_.awaited)) return route_around(ctx);
    retry(token_, kTokenTimer, ctx);
  } else if (timer == kReportTimer && report_) {
    if (report_->retries + 1 > plan_->give_up_after && plan_->sensor_index(report_->awaited)) {
      // The convergecast's next hop is gone: relay past it (to the planner from the first).
      mark_lost(*plan_->sensor_index(report_->awaited), ctx.now());
      auto r = std::get<PositionReport>(report_->frame.payload);
      const auto prev = live_before(index_);
      r.relay_to = prev ? plan_->sensor_id(*prev) : kPlannerId;
      const Frame f{id(), r.relay_to, next_seq_++, r};
      ctx.send(f, Phase::kSetup);
      report_ = Outstanding{f, f.dst, 0};
      ctx.set_timer(kReportTimer, backoff(plan_->timeout_s, report_->retries, rng_));
      return;
    }
    retry(*report_, kReportTimer, ctx);
  }
}

void SensorAgent::retry(Outstanding& out, std::uint32_t timer, AgentContext& ctx) {
  if (++out.retries > plan_->max_retries) return give_up(out.awaited);
  ctx.send(out.frame, Phase::kSetup);  // tokens and reports are set-up traffic
  ctx.set_timer(timer, backoff(plan_->timeout_s, out.retries, rng_));
}

void SensorAgent::route_around(AgentContext& ctx) {
  // The receiver of the token is gone: re-link the chain and hand the token to the next live
  // sensor the same way, or take the turn the end of the chain takes.
  const size_t gone = *plan_->sensor_index(token_.awaited);
  mark_lost(gone, ctx.now());
  const auto* u = std::get_if<DepthUpdate>(&token_.frame.payload);
  const auto phase = static_cast<TokenPhase>(u->phase);
  const float partial = u->objective_partial;
  state_ = state_ == State::kStopping ? State::kStopped : State::kWaitingToken;
  if (is_stop(phase)) {
    if (const auto next = live_after(index_)) pass_token(*next, phase, 0.0f, ctx);
    if (state_ == State::kStopped && plan_->protocol == Protocol::kVoronoi && !live_after(index_)) send_report(ctx);
    return;
  }
  if (gone > index_) {
    // Outwards: it already moved itself; the last live sensor turns the token round. The token
    // keeps its kRestartFromPlan (an outward token carries nothing else there).
    if (const auto next = live_after(index_)) return pass_token(*next, phase, partial, ctx);
    return turn_back(0.0f, ctx);
  }
  // Back: its term is in the sum; the first live sensor closes the sweep.
  if (const auto prev = live_before(index_)) return pass_token(*prev, phase, partial, ctx);
  close_sweep(partial, ctx);
}

void SensorAgent::give_up(NodeId who) {
  // Both outstanding frames are dropped; the controller keeps serving the chain.
  unanswered_ = who;
  if (awaiting_answer()) state_ = state_ == State::kStopping ? State::kStopped : State::kWaitingToken;
  report_.reset();
}

bool SensorAgent::expected_token(const Frame& frame, const DepthUpdate& u, SimTime now) {
  // The token comes from a neighbour on the chain: outwards (moves, stops) from the previous
  // sensor, back (waypoints) from the next one; the iteration and the sum are bounded. A token
  // from farther away says the sensors between are gone (the sender routed round them).
  const auto from = plan_->sensor_index(frame.src);
  if (!from || lost_[*from]) return false;
  const auto phase = static_cast<TokenPhase>(u.phase);
  const bool outwards = phase == TokenPhase::kSensorsMove || is_stop(phase);
  // A restarted sensor that is first on the chain takes the stop from its successor (on_join).
  const bool rejoin_stop = rejoined() && state_ == State::kIdle && is_stop(phase);
  const bool ok_sender = rejoin_stop || (outwards ? *from < index_ : *from > index_);
  const bool ok = ok_sender && u.iteration >= 1 && u.iteration <= plan_->params.max_iterations &&
                  std::abs(u.objective_partial) < 1e30f;
  if (!ok) return false;
  const size_t lo = std::min(*from, index_), hi = std::max(*from, index_);
  for (size_t s = lo + 1; s < hi; ++s) mark_lost(s, now);
  return true;
}

bool SensorAgent::done() const { return failed() || (state_ == State::kStopped && !report_ && !moving_); }

}  // namespace aquapath::core
