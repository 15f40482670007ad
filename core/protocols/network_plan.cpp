#include "core/protocols/network_plan.h"

#include <algorithm>

namespace aquapath::core {

namespace {
/// The largest frame of each type a run sends, for its retry timeout: every sensor's DepthUpdate
/// (its own, its waypoints' and the relayed entries), the largest WaypointHandoff, and the
/// PositionReport that reaches the planner with every sensor in it.
std::vector<Frame> largest_frames(const NetworkPlan& p) {
  const size_t n = p.initial.sensors.size();
  const auto relay = static_cast<size_t>(std::max(0, p.params.hops - 1));
  size_t entries = 0, owned = 0;
  for (size_t s = 0; s < n; ++s) {
    size_t e = 0;
    for (size_t t = s >= relay ? s - relay : 0; t <= std::min(n - 1, s + relay); ++t) e += 1 + p.shares[t].owned.size();
    entries = std::max(entries, e);
    owned = std::max(owned, p.shares[s].owned.size());
  }
  DepthUpdate update;
  update.entries.resize(entries);
  WaypointHandoff handoff;
  handoff.indices.resize(owned);
  handoff.waypoints.resize(owned);
  PositionReport report;
  report.ids.resize(n);
  report.positions.resize(n);
  return {Frame{0, kBroadcast, 0, update}, Frame{0, kRobotId, 0, handoff}, Frame{0, kPlannerId, 0, report}};
}
}  // namespace

NetworkPlan NetworkPlan::make(const ProtocolConfig& config, const SensingObjective& objective, Protocol protocol,
                              const Layout& initial, bool run_controller, const FrameSizer& payload_bytes) {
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
    size_t largest = 0;
    for (const Frame& f : largest_frames(p)) largest = std::max(largest, payload_bytes(f));
    const ChannelConfig& c = p.config.channel;
    const double airtime = airtime_s(c, largest + static_cast<size_t>(c.frame_overhead_bytes));
    p.timeout_s = 2.0 * airtime + 2.0 * delay_s(c, c.range_m) + 0.5;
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
