#include "core/protocols/network_plan.h"

#include <algorithm>
#include <cmath>

namespace aquapath::core {

namespace {
/// The frames a run sends that size its timing: every sensor's DepthUpdate (its own, its
/// waypoints' and the relayed entries, in the order it sends them) and WaypointHandoff, and the
/// PositionReport that reaches the planner with every sensor in it.
struct SizingFrames {
  std::vector<Frame> updates, handoffs;
  Frame report;
};

SizingFrames sizing_frames(const NetworkPlan& p) {
  const size_t n = p.initial.sensors.size();
  SizingFrames out;
  for (size_t s = 0; s < n; ++s) {
    DepthUpdate update;
    update.entries = p.depth_entries(s, [](size_t) { return 0.0; });
    // The token's running sum (the packed codec carries it only when non-zero; the parallel
    // schedule has none) and a token.
    if (!p.parallel()) {
      update.objective_partial = 1.0f;
      update.iteration = 1;
      update.token_to = p.sensor_id(s);
    }
    out.updates.push_back(Frame{p.sensor_id(s), kBroadcast, 0, update});
    WaypointHandoff handoff;
    for (size_t w : p.shares[s].owned) {
      handoff.indices.push_back(static_cast<std::uint16_t>(w));
      handoff.waypoints.push_back({});
    }
    out.handoffs.push_back(Frame{p.sensor_id(s), kRobotId, 0, handoff});
  }
  PositionReport report;
  report.ids.resize(n);
  report.positions.resize(n);
  out.report = Frame{0, kPlannerId, 0, report};
  return out;
}

size_t largest(const std::vector<Frame>& frames, const FrameSizer& bytes) {
  size_t most = 0;
  for (const Frame& f : frames) most = std::max(most, bytes(f));
  return most;
}

CodecBounds codec_bounds(const NetworkPlan& p, const SensingObjective& objective) {
  CodecBounds b;
  for (int id : p.initial.sensor_ids) b.max_sensor_id = std::max<NodeId>(b.max_sensor_id, static_cast<NodeId>(id));
  b.waypoints = p.initial.waypoints.size();
  b.owned.resize(std::size_t{b.max_sensor_id} + 1);
  for (size_t s = 0; s < p.initial.sensors.size(); ++s) {
    for (size_t w : p.shares[s].owned) b.owned[p.sensor_id(s)].push_back(static_cast<std::uint16_t>(w));
  }
  const double q = p.x_quantum_m();
  for (const Point& w : p.initial.waypoints) b.waypoint_x_dm.push_back(x_to_wire(w.x_m, q));
  b.max_entries = std::max<std::size_t>(1, p.initial.node_count());
  b.max_depth_cm = depth_to_wire(objective.column().depth_m);
  double x_max = objective.column().x_max_m;
  for (const auto& end : {p.config.robot.start, p.config.robot.end}) {
    if (end) x_max = std::max(x_max, end->x_m);
  }
  b.max_x_dm = x_to_wire(x_max, q);
  b.max_iteration = p.max_wire_iteration();
  return b;
}

TdmaSchedule make_tdma(const NetworkPlan& p, std::size_t largest_bytes, std::size_t robot_bytes) {
  // Greedy in ascending x, per colour: the lowest slot no sensor of the colour within 2·range has.
  const ChannelConfig& c = p.config.channel;
  const size_t n = p.initial.sensors.size();
  TdmaSchedule t;
  t.slot.assign(n, 0);
  for (size_t s = 0; s < n; ++s) {
    std::vector<bool> taken;
    for (size_t o = s % 2; o < s; o += 2) {
      const double dx = std::abs(p.initial.sensors[s].x_m - p.initial.sensors[o].x_m);
      if (c.ideal || dx <= 2.0 * c.range_m) {
        if (taken.size() <= t.slot[o]) taken.resize(t.slot[o] + 1, false);
        taken[t.slot[o]] = true;
      }
    }
    while (t.slot[s] < taken.size() && taken[t.slot[s]]) ++t.slot[s];
    t.slots = std::max(t.slots, t.slot[s] + 1);
  }
  const double airtime = airtime_s(c, largest_bytes + static_cast<size_t>(c.frame_overhead_bytes));
  t.slot_s = airtime + delay_s(c, c.range_m) + p.params.slot_guard_s;
  if (p.protocol == Protocol::kAdaptive) {
    t.robot_slot_s = airtime_s(c, robot_bytes + static_cast<size_t>(c.frame_overhead_bytes)) + delay_s(c, c.range_m) +
                     p.params.slot_guard_s;
  }
  return t;
}

}  // namespace

double TdmaSchedule::next_robot_slot(double t) const {
  int c = std::max(0, static_cast<int>(std::floor(t / cycle_s())) - 1);
  while (robot_slot_start(c) < t) ++c;
  return robot_slot_start(c);
}

FrameSizer NetworkPlan::sizer(const FrameSizer& cdr_bytes) const {
  if (!codec) return cdr_bytes;
  return [c = codec](const Frame& f) { return c->size_bytes(f); };
}

NetworkPlan NetworkPlan::make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                              const Layout& initial, bool run_controller, const FrameSizer& payload_bytes) {
  NetworkPlan p;
  p.protocol = protocol;
  p.run_controller = run_controller;
  p.config = config;
  p.give_up_after = std::min(config.give_up_after, p.max_retries);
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
  if (p.config.channel.codec == Codec::kPacked)
    p.codec = std::make_shared<const PackedCodec>(codec_bounds(p, objective));
  const FrameSizer bytes = p.sizer(payload_bytes);
  const SizingFrames frames = sizing_frames(p);
  const size_t in_slot = std::max(largest(frames.updates, bytes), largest(frames.handoffs, bytes));
  const size_t largest = std::max(in_slot, bytes(frames.report));
  // A slot carries one DepthUpdate or one hand-off (no position report runs with the controller).
  if (p.parallel()) {
    // The robot's slot: its query, the notice of a loss (want 2: a tail bit under packed) included.
    const NodeId to = p.initial.sensor_ids.empty() ? NodeId{0} : p.sensor_id(0);
    const Frame query{kRobotId, to, 0, RobotQuery{kWantWaypoints, {}}};
    const Frame notice{kRobotId, to, 0, RobotQuery{kWantWaypointsAfterLoss, {}}};
    p.tdma = make_tdma(p, in_slot, std::max(bytes(query), bytes(notice)));
  }
  if (!p.config.channel.ideal) {
    // Long enough for the largest frame there and its answer back, over the range, plus a guard.
    const ChannelConfig& c = p.config.channel;
    const double airtime = airtime_s(c, largest + static_cast<size_t>(c.frame_overhead_bytes));
    p.timeout_s = 2.0 * airtime + 2.0 * delay_s(c, c.range_m) + 0.5;
  }
  // On the parallel schedule an answer waits for the answerer's round: a cycle at most.
  if (p.parallel()) p.timeout_s = std::max(p.timeout_s, p.tdma.cycle_s() + p.tdma.slot_s);
  return p;
}

double NetworkPlan::give_up_s() const {
  double s = 0.0;
  for (int r = 0; r <= give_up_after; ++r) s += 2.0 * timeout_s * (1 << std::min(r, 4));
  return s;
}

std::vector<DepthEntry> NetworkPlan::depth_entries(size_t s, const std::function<double(size_t)>& depth_of) const {
  std::vector<DepthEntry> out;
  const size_t n = sensor_count();
  const auto relay = static_cast<size_t>(std::max(0, params.hops - 1));
  auto add_sensor = [&](size_t t) {
    out.push_back({sensor_id(t), depth_to_wire(depth_of(t))});
    for (size_t w : shares[t].owned) {
      out.push_back({static_cast<std::uint16_t>(kWaypointFlag | w), depth_to_wire(depth_of(n + w))});
    }
  };
  add_sensor(s);
  for (size_t t = s >= relay ? s - relay : 0; t <= std::min(n - 1, s + relay); ++t) {
    if (t != s) add_sensor(t);
  }
  return out;
}

std::uint16_t NetworkPlan::max_wire_iteration() const {
  // The parallel schedule's frames carry the sender's turns, at most max_iterations + the Final wave.
  const long long turns = static_cast<long long>(params.max_iterations) +
                          (params.schedule == Schedule::kParallel ? static_cast<long long>(sensor_count()) + 1 : 0);
  return static_cast<std::uint16_t>(std::min<long long>(turns, 65535));
}

Normalization NetworkPlan::norm_without(const std::vector<bool>& gone) const {
  if (std::find(gone.begin(), gone.end(), true) == gone.end()) return norm;
  return make_normalization(*objective, without_lost(initial, gone));
}

NetworkPlan NetworkPlan::relinked(const std::vector<bool>& lost, const std::vector<bool>& restarted) const {
  NetworkPlan p = *this;
  const size_t n = sensor_count();
  Layout live;
  std::vector<size_t> full;  // live index -> index in this plan
  for (size_t s = 0; s < n; ++s) {
    if (s < lost.size() && lost[s]) continue;
    live.sensors.push_back(initial.sensors[s]);
    live.sensor_ids.push_back(initial.sensor_ids[s]);
    full.push_back(s);
  }
  live.waypoints = initial.waypoints;
  for (size_t s = 0; s < n; ++s) {
    if (s < lost.size() && lost[s]) p.shares[s] = {initial.sensors[s].x_m, initial.sensors[s].x_m, {}};
  }
  if (live.sensors.empty()) return p;
  const size_t nl = live.sensors.size();
  const double x_lo = objective->column().x_min_m, x_hi = objective->column().x_max_m;
  const auto to_full = [&](size_t k) { return k < nl ? full[k] : n + (k - nl); };
  const auto map_hood = [&](Neighbourhood h) {
    for (size_t& k : h.known) k = to_full(k);
    return h;
  };
  const std::vector<Neighbourhood> hoods = make_neighbourhoods(live, params.hops, x_lo, x_hi);
  const std::vector<SensorShare> shares = make_shares(live, x_lo, x_hi);
  const std::vector<size_t> owners = waypoint_owners(live);
  for (size_t l = 0; l < nl; ++l) {
    p.hoods[full[l]] = map_hood(hoods[l]);
    p.shares[full[l]] = shares[l];
  }
  for (size_t w = 0; w < initial.waypoints.size(); ++w) {
    p.hoods[n + w] = map_hood(hoods[nl + w]);
    p.owners[w] = full[owners[w]];
  }
  // Restarted sensors hand their waypoints to the nearest sensor that owns some (neither lost nor
  // restarted); when there is none they keep them.
  Layout owning;
  std::vector<size_t> owning_full;
  for (size_t l = 0; l < nl; ++l) {
    if (full[l] < restarted.size() && restarted[full[l]]) continue;
    owning.sensors.push_back(live.sensors[l]);
    owning_full.push_back(full[l]);
  }
  if (owning.sensors.size() == nl || owning.sensors.empty()) return p;
  owning.waypoints = initial.waypoints;
  const std::vector<size_t> adopters = waypoint_owners(owning);
  for (size_t s = 0; s < n; ++s) p.shares[s].owned.clear();
  for (size_t w = 0; w < initial.waypoints.size(); ++w) {
    p.owners[w] = owning_full[adopters[w]];
    p.shares[p.owners[w]].owned.push_back(w);
  }
  return p;
}

NetworkPlan NetworkPlan::with_owners(const std::map<size_t, size_t>& given, const std::vector<bool>& lost) const {
  NetworkPlan p = *this;
  for (const auto& [w, s] : given) {
    if (w >= p.owners.size() || s >= p.shares.size()) continue;
    auto& from = p.shares[p.owners[w]].owned;
    from.erase(std::remove(from.begin(), from.end(), w), from.end());
    p.owners[w] = s;
    if (s < lost.size() && lost[s]) continue;
    auto& to = p.shares[s].owned;
    to.insert(std::upper_bound(to.begin(), to.end(), w), w);
  }
  return p;
}

std::optional<size_t> NetworkPlan::sensor_index(NodeId id) const {
  const auto& ids = initial.sensor_ids;
  const auto it = std::lower_bound(ids.begin(), ids.end(), static_cast<int>(id));
  if (it == ids.end() || *it != static_cast<int>(id)) return std::nullopt;
  return static_cast<size_t>(it - ids.begin());
}

}  // namespace aquapath::core
