#include "core/protocols/agents.h"

#include <algorithm>
#include <cmath>

#include "core/model/path_sampling.h"
#include "core/planners/voronoi_path.h"

namespace aquapath::core {

namespace {
constexpr std::uint32_t kTokenTimer = 1;
constexpr std::uint32_t kPendingTimer = 2;
constexpr std::uint32_t kMotionTimer = 3;
constexpr std::uint32_t kSelfTimer = 4;
constexpr std::uint32_t kArriveTimer = 10;
constexpr std::uint32_t kQueryTimer = 11;
constexpr std::uint32_t kPollTimer = 12;

constexpr std::uint8_t kPhaseSensors = 0;
constexpr std::uint8_t kPhaseWaypoints = 1;
constexpr std::uint8_t kPhaseConverged = 3;
constexpr std::uint8_t kPhaseStopped = 4;  // max_iterations reached

/// SplitMix64: a small seeded generator for the retry back-off, the same on every platform.
double next_uniform(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// q is newer than p in 16-bit sequence space (RFC 1982).
bool newer(std::uint16_t q, std::uint16_t p) { return static_cast<std::int16_t>(q - p) > 0; }

WirePoint to_wire(const Point& p) { return {x_to_wire(p.x_m), depth_to_wire(p.z_m)}; }
Point from_wire(const WirePoint& w) { return {x_from_wire(w.x_dm), depth_from_wire(w.z_cm)}; }

bool in_range(const ChannelConfig& c, const Point& a, const Point& b) {
  return c.ideal || distance_m(a, b) <= c.range_m;
}

/// Exponential back-off with a random share: timeout · 2^min(retry, 4) · (1 + u), u in [0, 1).
double backoff(double timeout_s, int retry, std::uint64_t& rng) {
  return timeout_s * static_cast<double>(1 << std::min(std::max(retry, 0), 4)) * (1.0 + next_uniform(rng));
}

}  // namespace

NetworkPlan NetworkPlan::make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                              const Layout& initial, bool run_controller) {
  NetworkPlan p;
  p.protocol = protocol;
  p.run_controller = run_controller;
  p.config = config;
  p.objective = &objective;
  p.params = config.adaptive;
  p.initial = initial;
  if (protocol == Protocol::kDepth) {
    p.params.alpha = 0.0;
    p.initial.waypoints.clear();
  }
  for (size_t k = 0; k < p.initial.node_count(); ++k) {
    p.initial.node(k).z_m = quantize_depth(objective.column().clamp_depth(p.initial.node(k).z_m));
  }
  p.norm = make_normalization(objective, p.initial);
  p.hoods = make_neighbourhoods(p.initial, p.params.hops, objective.column().x_min_m, objective.column().x_max_m);
  p.shares = make_shares(p.initial, objective.column().x_min_m, objective.column().x_max_m);
  p.owners = waypoint_owners(p.initial);
  p.planner_position = {objective.column().x_min_m, 0.0};
  if (!p.config.channel.ideal) {
    // Long enough for the largest frame there and its answer back, over the range, plus a guard.
    const size_t n = p.initial.sensors.size();
    const auto relay = static_cast<size_t>(std::max(0, p.params.hops - 1));
    size_t entries = 0, owned = 0;
    for (size_t s = 0; s < n; ++s) {
      size_t e = 0;
      for (size_t t = s >= relay ? s - relay : 0; t <= std::min(n - 1, s + relay); ++t) e += 1 + p.shares[t].owned.size();
      entries = std::max(entries, e);
      owned = std::max(owned, p.shares[s].owned.size());
    }
    const double largest_bytes = static_cast<double>(std::max({24 + 4 * entries, 24 + 6 * owned, 24 + 6 * n}));
    const double airtime = (largest_bytes + p.config.channel.frame_overhead_bytes) * 8.0 / p.config.channel.bit_rate_bps;
    p.timeout_s = 2.0 * airtime + 2.0 * p.config.channel.range_m / p.config.channel.sound_speed_mps + 0.5;
  }
  return p;
}

std::optional<size_t> NetworkPlan::sensor_index(NodeId id) const {
  const auto& ids = initial.sensor_ids;
  const auto it = std::lower_bound(ids.begin(), ids.end(), static_cast<int>(id));
  if (it == ids.end() || *it != static_cast<int>(id)) return std::nullopt;
  return static_cast<size_t>(it - ids.begin());
}

// ---------------------------------------------------------------------------------------------
// SensorAgent

SensorAgent::SensorAgent(const NetworkPlan& plan, size_t index)
    : plan_(plan), index_(index), rule_(plan.params), rng_(plan.config.seed * 0x100000001B3ull + plan.sensor_id(index)) {
  table_.resize(plan.initial.node_count());
  for (size_t k = 0; k < table_.size(); ++k) table_[k].cur = table_[k].prev = plan.initial.node(k).z_m;
  direct_nodes_.assign(table_.size(), false);
  z_from_ = z_to_ = plan.initial.sensors[index].z_m;
}

Motion SensorAgent::motion() const {
  const double x = plan_.initial.sensors[index_].x_m;
  return {t_cmd_, {x, z_from_}, t_cmd_ + std::abs(z_to_ - z_from_) / plan_.sensor_speed_mps, {x, z_to_}};
}

double SensorAgent::view(size_t k) const {
  const Known& e = table_[k];
  return plan_.params.schedule == Schedule::kSynchronous && e.cur_iter == iteration_ ? e.prev : e.cur;
}

void SensorAgent::set_own(size_t k, double z, SimTime now) {
  Known& e = table_[k];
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
  // Its own depth and its waypoints', then what it relays for the sensors up to hops - 1 away.
  std::vector<DepthEntry> out;
  const size_t n = plan_.sensor_count();
  const auto relay = static_cast<size_t>(std::max(0, plan_.params.hops - 1));
  const size_t lo = index_ >= relay ? index_ - relay : 0;
  const size_t hi = std::min(n - 1, index_ + relay);
  auto add_sensor = [&](size_t s) {
    out.push_back({plan_.sensor_id(s), depth_to_wire(table_[s].cur)});
    for (size_t w : plan_.shares[s].owned) {
      out.push_back({static_cast<std::uint16_t>(kWaypointFlag | w), depth_to_wire(table_[n + w].cur)});
    }
  };
  add_sensor(index_);
  for (size_t s = lo; s <= hi; ++s) {
    if (s != index_) add_sensor(s);
  }
  return out;
}

bool SensorAgent::valid(const Frame& f) const {
  const bool known_src = f.src == kRobotId || f.src == kPlannerId || plan_.sensor_index(f.src).has_value();
  if (!known_src) return false;
  const auto max_cm = depth_to_wire(plan_.objective->column().depth_m);
  if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
    if (!std::isfinite(u->objective_partial) || u->phase > kPhaseStopped) return false;
    for (const DepthEntry& e : u->entries) {
      if (e.depth_cm > max_cm) return false;
      if (e.node & kWaypointFlag) {
        if ((e.node & ~kWaypointFlag) >= plan_.initial.waypoints.size()) return false;
      } else if (!plan_.sensor_index(e.node)) {
        return false;
      }
    }
  } else if (const auto* r = std::get_if<PositionReport>(&f.payload)) {
    if (r->ids.size() != r->positions.size() || r->ids.size() > plan_.sensor_count()) return false;
    for (size_t i = 0; i < r->ids.size(); ++i) {
      if (!plan_.sensor_index(r->ids[i]) || r->positions[i].z_cm > max_cm) return false;
    }
  } else if (const auto* q = std::get_if<RobotQuery>(&f.payload)) {
    if (q->want > 1) return false;
  }
  return true;
}

void SensorAgent::learn(const Frame& frame, const DepthUpdate& update) {
  const auto sender = plan_.sensor_index(frame.src);
  if (!sender) return;
  const size_t n = plan_.sensor_count();
  for (const DepthEntry& e : update.entries) {
    const size_t k = (e.node & kWaypointFlag) ? n + (e.node & ~kWaypointFlag) : *plan_.sensor_index(e.node);
    const bool mine = k == index_ || (k >= n && plan_.owners[k - n] == index_);
    if (mine) continue;
    // First-hand news (the sender's own nodes) always wins over relayed news.
    const bool direct = k == *sender || (k >= n && plan_.owners[k - n] == *sender);
    Known& known = table_[k];
    if (!direct && known.direct) continue;
    if (update.iteration > known.cur_iter) {
      known.prev = known.cur;
      known.cur_iter = update.iteration;
    }
    known.cur = depth_from_wire(e.depth_cm);
    known.direct = known.direct || direct;
  }
}

void SensorAgent::send_token(NodeId to, std::uint8_t phase, float partial, AgentContext& ctx) {
  Frame f;
  f.src = id();
  f.dst = kBroadcast;  // everyone in range learns the depths; `token_to` names who acts next
  f.seq = ++turn_seq_;
  have_turn_seq_ = true;
  DepthUpdate u;
  u.iteration = static_cast<std::uint16_t>(iteration_);
  u.phase = phase;
  u.token_to = to;
  u.objective_partial = partial;
  u.entries = entries();
  f.payload = u;
  ctx.send(f, Phase::kSetup);
  last_token_ = f;
  awaiting_from_ = to;
  token_retries_ = 0;
  ctx.set_timer(kTokenTimer, backoff(plan_.timeout_s, token_retries_, rng_));
}

void SensorAgent::broadcast_state(std::uint8_t phase, AgentContext& ctx) {
  // What this sensor knows, for its neighbours; nobody is handed the token.
  Frame f;
  f.src = id();
  f.seq = ++turn_seq_;
  DepthUpdate u;
  u.iteration = static_cast<std::uint16_t>(iteration_);
  u.phase = phase;
  u.entries = entries();
  f.payload = u;
  ctx.send(f, Phase::kSetup);
}

void SensorAgent::take_turn(std::uint8_t phase, float partial, AgentContext& ctx) {
  // The token goes out along the sensors (phase 0: each moves itself) and back (phase 1: each
  // moves its waypoints and adds its term); the first sensor decides, and a stop goes out again.
  const size_t n = plan_.sensor_count();
  const SensingObjective& obj = *plan_.objective;
  if (phase == kPhaseConverged || phase == kPhaseStopped) {
    stopped_ = true;
    converged_ = phase == kPhaseConverged;
    if (index_ + 1 < n) {
      send_token(plan_.sensor_id(index_ + 1), phase, 0.0f, ctx);
    } else if (index_ > 0) {
      ctx.send(Frame{id(), plan_.sensor_id(index_ - 1), turn_seq_, Ack{turn_seq_}}, Phase::kSetup);
    }
    after_stop(ctx);
    return;
  }
  std::vector<Point> known, chain;
  auto move = [&](size_t k) {
    const Neighbourhood& nb = plan_.hoods[k];
    known.clear();
    for (size_t j : nb.known) known.push_back({plan_.initial.node(j).x_m, view(j)});
    chain.clear();
    for (size_t w : nb.chain_prev_next) chain.push_back({plan_.initial.waypoints[w].x_m, view(n + w)});
    const double step = depth_step(obj, plan_.params, plan_.norm, known, nb.self_position, nb.x_lo_m, nb.x_hi_m,
                                   k >= n, chain);
    set_own(k, quantize_depth(obj.column().clamp_depth(view(k) + step)), ctx.now());
  };
  if (phase == kPhaseSensors) {
    move(index_);
    if (moving_) ctx.set_timer(kMotionTimer, std::abs(z_to_ - z_from_) / plan_.sensor_speed_mps);
    if (index_ + 1 < n) {
      send_token(plan_.sensor_id(index_ + 1), kPhaseSensors, 0.0f, ctx);
      return;
    }
    partial = 0.0f;  // the last sensor turns the token round
  }
  const auto& owned = plan_.shares[index_].owned;
  for (auto w = owned.rbegin(); w != owned.rend(); ++w) move(n + *w);
  // This sensor's term of the sweep objective, from what it knows now.
  known.clear();
  for (size_t j : plan_.hoods[index_].known) known.push_back({plan_.initial.node(j).x_m, table_[j].cur});
  std::vector<std::pair<Point, Point>> pairs;
  for (size_t w : owned) {
    if (w + 1 < plan_.initial.waypoints.size()) {
      pairs.emplace_back(Point{plan_.initial.waypoints[w].x_m, table_[n + w].cur},
                         Point{plan_.initial.waypoints[w + 1].x_m, table_[n + w + 1].cur});
    }
  }
  const SensorShare& share = plan_.shares[index_];
  partial = accumulate_objective(
      partial, local_objective(obj, plan_.params, plan_.norm, known, share.slab_lo_m, share.slab_hi_m, pairs));
  if (index_ > 0) {
    send_token(plan_.sensor_id(index_ - 1), kPhaseWaypoints, partial, ctx);
    return;
  }
  // The first sensor holds the whole sum and decides for the network.
  const double objective = finish_objective(partial, plan_.params, plan_.norm);
  objectives_.push_back(objective);
  const bool converged = rule_.update(iteration_, objective);
  if (converged || iteration_ >= plan_.params.max_iterations) {
    converged_at_ = ctx.now();
    if (n > 1) {
      stopped_ = true;
      converged_ = converged;
      send_token(plan_.sensor_id(1), converged ? kPhaseConverged : kPhaseStopped, 0.0f, ctx);
      after_stop(ctx);
    } else {
      take_turn(converged ? kPhaseConverged : kPhaseStopped, 0.0f, ctx);
    }
    return;
  }
  if (n > 1) broadcast_state(kPhaseWaypoints, ctx);  // its waypoints' new depths, in this iteration
  ++iteration_;
  if (n > 1) {
    take_turn(kPhaseSensors, 0.0f, ctx);  // sends the token on: one level deep
  } else {
    next_turn_ = true;  // a network of one: the next iteration runs from on_timer, not recursion
    ctx.set_timer(kSelfTimer, 0.0);
  }
}

void SensorAgent::after_stop(AgentContext& ctx) {
  if (plan_.protocol == Protocol::kAdaptive && index_ == 0) handoff(kRobotId, ctx);
  if (plan_.protocol == Protocol::kVoronoi && index_ + 1 == plan_.sensor_count()) send_report(ctx);
}

void SensorAgent::send_report(AgentContext& ctx) {
  // Convergecast towards the planner: append our own position and pass it one hop shorewards.
  const Point me{plan_.initial.sensors[index_].x_m, table_[index_].cur};
  report_ids_.push_back(id());
  report_points_.push_back(to_wire(me));
  PositionReport r;
  r.relay_to = index_ == 0 ? kPlannerId : plan_.sensor_id(index_ - 1);
  r.ids = report_ids_;
  r.positions = report_points_;
  Frame f{id(), r.relay_to, next_seq_++, r};
  ctx.send(f, Phase::kSetup);
  pending_ = f;
  pending_retries_ = 0;
  ctx.set_timer(kPendingTimer, backoff(plan_.timeout_s, pending_retries_, rng_));
}

void SensorAgent::handoff(NodeId to, AgentContext& ctx) {
  WaypointHandoff h;
  const size_t n = plan_.sensor_count();
  for (size_t w : plan_.shares[index_].owned) {
    h.indices.push_back(static_cast<std::uint16_t>(w));
    h.waypoints.push_back(to_wire({plan_.initial.waypoints[w].x_m, table_[n + w].cur}));
  }
  // No Ack: a robot that misses it asks again (RobotAgent polls the first sensor, queries the rest).
  ctx.send(Frame{id(), to, next_seq_++, h}, Phase::kTraversal);
}

void SensorAgent::on_start(AgentContext& ctx) {
  if (!plan_.run_controller) {
    stopped_ = converged_ = true;
    after_stop(ctx);
    return;
  }
  if (index_ == 0) {
    iteration_ = 1;
    take_turn(kPhaseSensors, 0.0f, ctx);
  }
}

void SensorAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  if (!valid(frame)) {
    ++rejected_;
    return;
  }
  // An answer from the node we handed the token to is its acknowledgement.
  if (awaiting_from_ != 0 && frame.src == awaiting_from_) {
    const auto* u = std::get_if<DepthUpdate>(&frame.payload);
    const auto* a = std::get_if<Ack>(&frame.payload);
    if ((u && newer(frame.seq, last_token_->seq)) || (a && frame.dst == id() && a->seq == last_token_->seq)) {
      awaiting_from_ = 0;
      ctx.cancel_timer(kTokenTimer);
    }
  }
  if (const auto* u = std::get_if<DepthUpdate>(&frame.payload)) {
    learn(frame, *u);
    if (u->token_to != id() || !plan_.run_controller) return;
    if (!expected_token(frame, *u)) {
      ++rejected_;
      return;
    }
    if (have_turn_seq_ && !newer(frame.seq, turn_seq_)) {
      // A retransmission: the sender missed our answer. Acknowledge it to that sender alone (a
      // re-broadcast of our own token would echo down the chain); our own timer covers the rest.
      ctx.send(Frame{id(), frame.src, turn_seq_, Ack{frame.seq}}, Phase::kSetup);
      return;
    }
    turn_seq_ = frame.seq;
    have_turn_seq_ = true;
    if (index_ != 0 || u->phase != kPhaseWaypoints) iteration_ = u->iteration;  // the first sensor counts
    take_turn(u->phase, u->objective_partial, ctx);
    return;
  }
  if (frame.dst != id()) return;
  if (const auto* a = std::get_if<Ack>(&frame.payload)) {
    if (pending_ && a->seq == pending_->seq && frame.src == pending_->dst) {
      pending_.reset();
      ctx.cancel_timer(kPendingTimer);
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
  if (const auto* q = std::get_if<RobotQuery>(&frame.payload)) {
    if (q->want == 0) {
      NextSensor next;
      if (index_ + 1 < plan_.sensor_count()) {
        next.next_id = plan_.sensor_id(index_ + 1);
        next.position = to_wire({plan_.initial.sensors[index_ + 1].x_m, table_[index_ + 1].cur});
      }
      ctx.send(Frame{id(), frame.src, frame.seq, next}, Phase::kTraversal);
    } else if (stopped_) {  // waypoints are final only once the network has stopped
      handoff(frame.src, ctx);
    }
  }
}

void SensorAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kMotionTimer) {
    moving_ = false;
    return;
  }
  if (timer == kSelfTimer && next_turn_) {
    next_turn_ = false;
    take_turn(kPhaseSensors, 0.0f, ctx);
    return;
  }
  const bool token = timer == kTokenTimer && awaiting_from_ != 0 && last_token_;
  const bool pending = timer == kPendingTimer && pending_;
  if (!token && !pending) return;
  int& retries = token ? token_retries_ : pending_retries_;
  if (++retries > plan_.max_retries) {
    failed_ = true;
    unanswered_ = token ? awaiting_from_ : pending_->dst;
    awaiting_from_ = 0;
    pending_.reset();
    return;
  }
  ctx.send(token ? *last_token_ : *pending_, std::holds_alternative<WaypointHandoff>(token ? last_token_->payload : pending_->payload)
                                                 ? Phase::kTraversal
                                                 : Phase::kSetup);
  ctx.set_timer(timer, backoff(plan_.timeout_s, retries, rng_));
}

bool SensorAgent::expected_token(const Frame& frame, const DepthUpdate& u) const {
  // The token comes from a neighbour on the chain: outwards (moves, stops) from the previous
  // sensor, back (waypoints) from the next one; the iteration and the sum are bounded.
  const auto from = plan_.sensor_index(frame.src);
  if (!from) return false;
  const bool outwards = u.phase == kPhaseSensors || u.phase == kPhaseConverged || u.phase == kPhaseStopped;
  const bool ok_sender = outwards ? index_ > 0 && *from == index_ - 1 : *from == index_ + 1;
  return ok_sender && u.iteration >= 1 && u.iteration <= plan_.params.max_iterations &&
         std::abs(u.objective_partial) < 1e30f;
}

bool SensorAgent::done() const {
  if (failed_) return true;
  return stopped_ && awaiting_from_ == 0 && !pending_ && !moving_;
}

// ---------------------------------------------------------------------------------------------
// RobotAgent

RobotAgent::RobotAgent(const NetworkPlan& plan) : plan_(plan), rng_(plan.config.seed * 0x100000001B3ull + kRobotId) {
  std::tie(start_, end_) = robot_route_ends(plan.config.robot, plan.objective->column(), plan.initial.sensors);
  from_ = start_;
  travelled_.push_back(start_);
  handed_.assign(plan.sensor_count(), false);
}

Motion RobotAgent::motion() const {
  if (!moving_ || queue_.empty()) return {t_from_, from_, t_from_, from_};
  return {t_from_, from_, t_to_, queue_.front()};
}

void RobotAgent::on_start(AgentContext& ctx) {
  started_ = true;
  if (plan_.protocol == Protocol::kTanBug) {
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
  if (plan_.protocol == Protocol::kAdaptive) ctx.set_timer(kPollTimer, 10.0 * plan_.timeout_s);
}

void RobotAgent::go(AgentContext& ctx) {
  if (moving_ || arrived_ || failed_) return;
  if (!queue_.empty()) {
    const double d = distance_m(from_, queue_.front());
    t_from_ = ctx.now();
    t_to_ = t_from_ + d / plan_.config.robot.speed_mps;
    moving_ = true;
    ctx.set_timer(kArriveTimer, t_to_ - t_from_);
    return;
  }
  switch (plan_.protocol) {
    case Protocol::kVoronoi: arrived_ = true; break;
    case Protocol::kTanBug:
      if (tanbug_ && ask_) query(ctx);
      else arrived_ = true;
      break;
    case Protocol::kAdaptive:
      if (ask_) query(ctx);
      else if (from_ == end_) arrived_ = true;
      break;
    case Protocol::kDepth: arrived_ = true; break;
  }
  if (arrived_) arrived_at_ = ctx.now();
}

void RobotAgent::query(AgentContext& ctx) {
  if (waiting_reply_ || !ask_) return;
  RobotQuery q;
  q.want = plan_.protocol == Protocol::kTanBug ? 0 : 1;
  q.position = to_wire(from_);
  ctx.send(Frame{kRobotId, plan_.sensor_id(*ask_), seq_++, q}, Phase::kTraversal);
  waiting_reply_ = true;
  retries_ = 0;
  ctx.set_timer(kQueryTimer, backoff(plan_.timeout_s, retries_, rng_));
}

void RobotAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  if (frame.dst != kRobotId) return;
  if (const auto* h = std::get_if<WaypointHandoff>(&frame.payload)) {
    if (h->indices.size() != h->waypoints.size() && frame.src != kPlannerId) {
      ++rejected_;
      return;
    }
    if (frame.src == kPlannerId) {  // the plan, over the surface link, before the dive
      if (plan_.protocol != Protocol::kVoronoi) {
        ++rejected_;
        return;
      }
      if (started_ && queue_.empty() && travelled_.size() == 1) {
        if (!plan_.config.robot.start && !h->waypoints.empty()) {
          // No start given: the plan's first vertex is where the robot dives (CHOOSE POINTS).
          from_ = from_wire(h->waypoints.front());
          travelled_ = {from_};
        }
        for (const WirePoint& w : h->waypoints) {
          const Point q = from_wire(w);
          if (q != from_) queue_.push_back(q);
        }
        dive_time_ = ctx.now();
        go(ctx);
      }
      return;
    }
    const auto s = plan_.sensor_index(frame.src);
    if (!s) {
      ++rejected_;
      return;
    }
    if (handed_[*s] || plan_.protocol != Protocol::kAdaptive) return;
    if (ask_ ? *s != *ask_ : *s != 0) return;  // not the sensor we are waiting for
    handed_[*s] = true;
    if (std::none_of(handed_.begin(), handed_.begin() + static_cast<std::ptrdiff_t>(*s), [](bool b) { return !b; })) {
      if (travelled_.size() == 1 && queue_.empty()) dive_time_ = ctx.now();
    }
    // x is the deployment plan's (the waypoints never move sideways); z is what the sensor sent.
    for (size_t i = 0; i < h->indices.size(); ++i) {
      if (h->indices[i] >= plan_.initial.waypoints.size()) {
        ++rejected_;
        continue;
      }
      queue_.push_back({plan_.initial.waypoints[h->indices[i]].x_m, depth_from_wire(h->waypoints[i].z_cm)});
    }
    ask_ = *s + 1 < plan_.sensor_count() ? std::optional<size_t>(*s + 1) : std::nullopt;
    if (!ask_) queue_.push_back(end_);
    waiting_reply_ = false;
    ctx.cancel_timer(kQueryTimer);
    // Ask the next sensor right away if it can hear us; otherwise on the way.
    if (ask_ && in_range(plan_.config.channel, position(ctx.now()), plan_.initial.sensors[*ask_])) query(ctx);
    go(ctx);
    return;
  }
  if (const auto* next = std::get_if<NextSensor>(&frame.payload)) {
    if (!tanbug_ || !waiting_reply_ || !ask_ || frame.src != plan_.sensor_id(*ask_)) return;
    const auto idx = next->next_id == 0 ? std::optional<size_t>() : plan_.sensor_index(next->next_id);
    const double z_m = depth_from_wire(next->position.z_cm);
    if ((next->next_id != 0 && !idx) || z_m > plan_.objective->column().depth_m) {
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
    std::vector<Point> leg;
    const auto status = tanbug_->advance(leg);
    if (status == TanBugPlanner::Status::Failed) return fail(tanbug_->message());
    for (const Point& q : leg) queue_.push_back(q);
    if (status == TanBugPlanner::Status::ReachedEnd) ask_.reset();
    go(ctx);
  }
}

void RobotAgent::on_timer(std::uint32_t timer, AgentContext& ctx) {
  if (timer == kArriveTimer && moving_) {
    from_ = queue_.front();
    queue_.erase(queue_.begin());
    travelled_.push_back(from_);
    moving_ = false;
    if (plan_.protocol == Protocol::kAdaptive && ask_ && !waiting_reply_ &&
        in_range(plan_.config.channel, from_, plan_.initial.sensors[*ask_])) {
      query(ctx);
    }
    go(ctx);
    return;
  }
  if (timer == kPollTimer && !handed_[0] && !failed_) {
    // Waiting at the start for the first sensor's hand-off: ask now and then (it answers once the
    // network has converged), in case the unsolicited one was lost.
    ctx.send(Frame{kRobotId, plan_.sensor_id(0), seq_++, RobotQuery{1, to_wire(from_)}}, Phase::kTraversal);
    ctx.set_timer(kPollTimer, 10.0 * plan_.timeout_s);
    return;
  }
  if (timer == kQueryTimer && waiting_reply_) {
    if (++retries_ > plan_.max_retries) return fail("no answer from sensor " + std::to_string(plan_.sensor_id(*ask_)));
    waiting_reply_ = false;
    const int kept = retries_;
    query(ctx);
    retries_ = kept;
    ctx.set_timer(kQueryTimer, backoff(plan_.timeout_s, retries_, rng_));
  }
}

// ---------------------------------------------------------------------------------------------
// PlannerAgent

void PlannerAgent::on_frame(const Frame& frame, AgentContext& ctx) {
  if (frame.dst != kPlannerId) return;
  const auto* r = std::get_if<PositionReport>(&frame.payload);
  if (!r || !plan_.sensor_index(frame.src)) return;
  ctx.send(Frame{kPlannerId, frame.src, frame.seq, Ack{frame.seq}}, Phase::kSetup);
  if (planned_ || r->ids.size() != r->positions.size()) return;
  const size_t n = plan_.sensor_count();
  if (positions_.empty()) {
    positions_.resize(n);
    have_.assign(n, false);
  }
  for (size_t i = 0; i < r->ids.size(); ++i) {
    if (depth_from_wire(r->positions[i].z_cm) > plan_.objective->column().depth_m) continue;
    if (const auto s = plan_.sensor_index(r->ids[i])) {
      positions_[*s] = from_wire(r->positions[i]);
      have_[*s] = true;
    }
  }
  if (std::count(have_.begin(), have_.end(), true) != static_cast<std::ptrdiff_t>(n)) return;
  VoronoiOptions opt = plan_.config.voronoi;
  opt.start = plan_.config.robot.start;
  opt.end = plan_.config.robot.end;
  const VoronoiPathResult res = voronoi_path(positions_, plan_.objective->column(), opt);
  planned_ = true;
  if (!res.ok) {
    message_ = res.message;
    return;
  }
  sensing_ = plan_.sense_at_x.empty() ? res.sensing_points : points_at_x(res.path, plan_.sense_at_x);
  WaypointHandoff plan;
  for (size_t i = 0; i < res.path.size(); ++i) {  // indices: the path points' order (valid on the wire)
    plan.indices.push_back(static_cast<std::uint16_t>(i));
    plan.waypoints.push_back(to_wire(res.path[i]));
  }
  ctx.send_surface(Frame{kPlannerId, kRobotId, frame.seq, plan});
}

}  // namespace aquapath::core
