#include "core/run/network_runner.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "core/io/ledger_json.h"
#include "core/model/path_sampling.h"
#include "core/model/posterior.h"
#include "core/protocols/agents.h"
#include "core/run/roles.h"

namespace aquapath::core {

ProtocolConfig protocol_config(const Scenario& scenario) {
  ProtocolConfig c;
  c.seed = scenario.seed;
  c.adaptive = scenario.adaptive;
  c.tanbug = scenario.tanbug;
  c.voronoi = scenario.voronoi;
  c.robot = scenario.robot;
  c.channel = scenario.channel.value_or(ChannelConfig{});
  c.give_up_after = scenario.give_up_after;
  return c;
}

SensorReport report_of(const SensorAgent& agent, const NetworkPlan& plan) {
  SensorReport r;
  r.id = agent.id();
  const auto s = *plan.sensor_index(agent.id());
  const size_t n = plan.sensor_count();
  r.depths.emplace_back(static_cast<std::uint32_t>(s), agent.known_depth(s));
  for (size_t w : agent.plan().shares[s].owned)  // with the waypoints it adopted from lost sensors
    r.depths.emplace_back(static_cast<std::uint32_t>(n + w), agent.known_depth(n + w));
  r.iterations = agent.iterations();
  r.converged = agent.converged();
  r.converged_at_s = agent.converged_at();
  r.objectives = agent.objectives();
  r.rejected = agent.rejected();
  r.failed = agent.failed();
  r.unanswered = agent.unanswered();
  r.found_lost = agent.lost();
  return r;
}

SensorReport report_of(const ParallelSensorAgent& agent, const NetworkPlan& plan) {
  SensorReport r;
  r.id = agent.id();
  const auto s = *plan.sensor_index(agent.id());
  r.depths.emplace_back(static_cast<std::uint32_t>(s), agent.logic().depth(s));
  for (size_t w : agent.plan().shares[s].owned) {  // with the waypoints it adopted from lost sensors
    const size_t k = plan.sensor_count() + w;
    r.depths.emplace_back(static_cast<std::uint32_t>(k), agent.logic().depth(k));
  }
  r.iterations = agent.final_round();
  r.converged = agent.logic().converged();
  r.converged_at_s = agent.final_at();
  r.rejected = agent.rejected();
  r.found_lost = agent.lost();
  return r;
}

SensorReport report_of(const Agent& sensor, const NetworkPlan& plan) {
  if (const auto* p = dynamic_cast<const ParallelSensorAgent*>(&sensor)) return report_of(*p, plan);
  return report_of(dynamic_cast<const SensorAgent&>(sensor), plan);
}

RobotReport report_of(const RobotAgent& agent) {
  RobotReport r;
  r.travelled = agent.travelled();
  r.done = agent.done();
  r.failed = agent.failed();
  r.message = agent.message();
  r.dive_s = agent.dive_time();
  r.arrived_s = agent.arrived_at();
  r.rejected = agent.rejected();
  return r;
}

PlannerReport report_of(const PlannerAgent& agent) {
  return {agent.planned(), agent.sensing_points(), agent.message()};
}

NetworkPlan make_run_plan(const Scenario& scenario, const SensingObjective& objective, Algorithm algorithm,
                          const std::vector<double>& sense_at_x, const FrameSizer& payload_bytes) {
  const Protocol protocol = protocol_of(algorithm);
  const bool controller = protocol == Protocol::kDepth || protocol == Protocol::kAdaptive;
  NetworkPlan plan =
      NetworkPlan::make(protocol_config(scenario), objective, protocol, scenario.layout, controller, payload_bytes);
  plan.sense_at_x = sense_at_x;
  return plan;
}

NetworkNodes make_nodes(const NetworkPlan& plan) {
  NetworkNodes nodes;
  for (size_t s = 0; s < plan.sensor_count(); ++s) {
    if (plan.parallel()) {
      nodes.sensors.push_back(std::make_unique<ParallelSensorAgent>(plan, s));
    } else {
      nodes.sensors.push_back(std::make_unique<SensorAgent>(plan, s));
    }
  }
  if (needs(plan.protocol, Role::kPlanner)) nodes.planner = std::make_unique<PlannerAgent>(plan);
  if (needs(plan.protocol, Role::kRobot)) nodes.robot = make_robot(plan);
  return nodes;
}

std::unique_ptr<Agent> make_restarted_sensor(const NetworkPlan& plan, size_t index, double depth_m) {
  if (plan.parallel()) return ParallelSensorAgent::restarted(plan, index, depth_m);
  return SensorAgent::restarted(plan, index, depth_m);
}

namespace {

/// A `restart` fault of an in-process run: sensor `id`'s fresh agent in place of the crashed one
/// (kept in `retired` until the simulator is gone), at the depth its winch stopped at.
Agent* restart_sensor(const NetworkPlan& plan, NodeId id, Point at, NetworkNodes& nodes,
                      std::vector<std::unique_ptr<Agent>>& retired) {
  const auto s = plan.sensor_index(id);
  if (!s || *s >= nodes.sensors.size()) return nullptr;
  retired.push_back(std::move(nodes.sensors[*s]));
  nodes.sensors[*s] = make_restarted_sensor(plan, *s, quantize_depth(at.z_m));
  return nodes.sensors[*s].get();
}

}  // namespace

RunRecord run_network_one(const Scenario& scenario, Algorithm algorithm, const std::vector<double>& sense_at_x,
                          const FrameSizer& payload_bytes, const RemoteNodes* remote) {
  const SensingObjective objective(scenario.column, scenario.covariance);
  const NetworkPlan plan = make_run_plan(scenario, objective, algorithm, sense_at_x, payload_bytes);
  SimOptions options;
  if (remote) options.before_event = remote->pace;
  options.faults = scenario.faults;
  options.fault_seed = scenario.seed;
  if (remote && remote->crashed) options.on_crash = remote->crashed;
  const bool windows = remote && remote->lookahead && !remote->pace;
  if (windows) {
    // The lookahead's bounds (LookaheadOptions): only the robot moves in x, and it is unbounded
    // (a new plan or handoff can redirect it mid-leg: its motion is not continuous); only the
    // planner uses the surface link.
    options.lookahead.max_x_speed_mps = [](NodeId id) {
      return id == kRobotId ? std::numeric_limits<double>::infinity() : 0.0;
    };
    options.lookahead.surface_senders = {kPlannerId};
  }
  if (plan.codec) options.on_air = [c = plan.codec](const Frame& f) { return c->carry(f); };
  NetworkNodes nodes;
  std::vector<std::unique_ptr<Agent>> retired;  // crashed agents that a restart replaced
  // Distributed: the same simulator, with proxies in the nodes' place (in the order the local run
  // adds them); a restarted node gets a new proxy.
  std::vector<std::unique_ptr<RemoteAgent>> proxies;
  std::optional<StepWindows> steps;
  if (!remote) {
    options.on_restart = [&](NodeId id, Point at, SimTime) { return restart_sensor(plan, id, at, nodes, retired); };
  } else if (remote->restart) {
    options.on_restart = [&](NodeId id, Point at, SimTime t) -> Agent* {
      RemoteAgent* old = nullptr;
      for (const auto& p : proxies) {
        if (p->id() == id) old = p.get();  // the latest proxy of the node
      }
      if (!old || !plan.sensor_index(id)) return nullptr;
      const std::uint32_t before = old->steps();
      const Motion m = remote->restart(id, quantize_depth(at.z_m), t, before);
      proxies.push_back(std::make_unique<RemoteAgent>(id, m, remote->transport(id), steps ? &*steps : nullptr, before));
      return proxies.back().get();
    };
  }
  NetworkSimulator sim(AcousticChannel(plan.config.channel, scenario.seed), plan.sizer(payload_bytes), options);
  std::vector<SensorReport> sensor_reports;
  std::optional<RobotReport> robot_report;
  std::optional<PlannerReport> planner_report;
  if (!remote) {
    nodes = make_nodes(plan);
    for (auto& a : nodes.sensors) sim.add_agent(a.get());
    if (nodes.planner) sim.add_agent(nodes.planner.get());
    if (nodes.robot) sim.add_agent(nodes.robot.get());
    const SimResult res = sim.run();
    for (const auto& a : nodes.sensors) sensor_reports.push_back(report_of(*a, plan));
    if (nodes.robot) robot_report = report_of(*nodes.robot);
    if (nodes.planner) planner_report = report_of(*nodes.planner);
    return make_network_record(scenario, algorithm, plan, sensor_reports, robot_report, planner_report, res,
                               sim.ledger());
  }
  if (windows) steps.emplace(sim, remote->transport);
  for (NodeId id : node_ids(plan.initial.sensor_ids, algorithm)) {
    proxies.push_back(std::make_unique<RemoteAgent>(id, remote->initial_motion(id), remote->transport(id),
                                                    steps ? &*steps : nullptr));
    sim.add_agent(proxies.back().get());
  }
  const SimResult res = sim.run();
  if (remote->clock && steps) *remote->clock = {steps->windows(), steps->steps()};
  remote->reports(sensor_reports, robot_report, planner_report);
  return make_network_record(scenario, algorithm, plan, sensor_reports, robot_report, planner_report, res,
                             sim.ledger());
}

namespace {

/// Sensor `id` crashed more often than it restarted: it is gone at the end of the run.
bool gone_at_end(const RunRecord& rec, int id) {
  const auto of = [id](const std::pair<int, double>& l) { return l.first == id; };
  return std::count_if(rec.lost_sensors.begin(), rec.lost_sensors.end(), of) >
         std::count_if(rec.restarted_sensors.begin(), rec.restarted_sensors.end(), of);
}

/// Every node's final depth as its owner reports it; a node whose owner did not report keeps its
/// initial depth (`reported` says which did; the run is then marked failed). `decider`: the
/// first reporting sensor's report, which closed the last sweeps and decided (the first sensor's,
/// or its successor's once it was lost).
Layout final_layout_of(const NetworkPlan& plan, const std::vector<SensorReport>& sensors, std::vector<bool>& reported,
                       const SensorReport*& decider) {
  Layout layout = plan.initial;
  reported.assign(plan.sensor_count(), false);
  decider = nullptr;
  size_t first = plan.sensor_count();
  for (const SensorReport& r : sensors) {
    const auto s = plan.sensor_index(r.id);
    if (!s) continue;
    reported[*s] = true;
    // The first sensor that reports decided last: after a loss of the first one, its successor.
    if (*s < first) {
      first = *s;
      decider = &r;
    }
    for (const auto& [k, z] : r.depths) {
      if (k < layout.node_count()) layout.node(k).z_m = z;
    }
  }
  return layout;
}

/// The run's status and its reason: each check below overrides the ones before it.
void judge(const NetworkPlan& plan, const std::vector<SensorReport>& sensors, const std::vector<bool>& reported,
           const std::optional<RobotReport>& robot, const std::optional<PlannerReport>& planner, const SimResult& res,
           RunRecord& rec) {
  for (size_t s = 0; s < reported.size(); ++s) {
    const int id = static_cast<int>(plan.sensor_id(s));
    const bool lost = std::any_of(rec.lost_sensors.begin(), rec.lost_sensors.end(),
                                  [id](const std::pair<int, double>& l) { return l.first == id; });
    if (!reported[s] && !lost) {
      rec.status = "failed";
      rec.message = "sensor " + std::to_string(plan.sensor_id(s)) + " did not report (its process ended)";
    }
  }
  std::string unreachable_by_robot;  // the robot went on without a sensor that never answered it
  for (const SensorReport& r : sensors) {
    if (r.failed) {
      const NodeId who = r.unanswered;
      const std::string name = who == kPlannerId ? "the planner"
                               : who == kRobotId ? "the robot"
                                                 : "sensor " + std::to_string(who);
      rec.status = "failed";
      rec.message = "sensor " + std::to_string(r.id) + " gave up after " + std::to_string(plan.max_retries) +
                    " retries: no answer from " + name + " (out of range or lost)";
    }
  }
  if (robot && robot->failed) {
    rec.status = "failed";
    rec.message = "robot: " + robot->message;
  } else if (robot && !robot->message.empty()) {
    unreachable_by_robot = "robot " + robot->message;
  }
  if (planner && !planner->message.empty()) {
    rec.status = "no_path";
    rec.message = planner->message;
  }
  if (rec.status == "ok" && plan.protocol != Protocol::kDepth && (!robot || !robot->done)) {
    rec.status = "failed";
    rec.message = "the robot did not reach the end (" + std::string(res.reason) + ")";
  }
  if (rec.status == "ok" && !res.all_done) {
    rec.status = "failed";
    rec.message = std::string("the run ended (") + res.reason + ") before every node finished";
  }
  // Sensors the others gave up on though they did not crash: out of range, or silent too long.
  std::string unreachable;
  for (const SensorReport& r : sensors) {
    for (const auto& f : r.found_lost) {
      const int id = static_cast<int>(f.first);
      if (std::any_of(rec.lost_sensors.begin(), rec.lost_sensors.end(),
                      [id](const std::pair<int, double>& l) { return l.first == id; }))
        continue;
      std::ostringstream at;
      at << f.second;
      unreachable += (unreachable.empty() ? "" : ", ") + std::string("sensor ") + std::to_string(r.id) +
                     " re-linked past sensor " + std::to_string(id) + " at " + at.str() + " s";
    }
  }
  if (rec.status == "ok" && !unreachable.empty()) {
    rec.status = "degraded";
    rec.message = unreachable + " (out of range or silent)";
  }
  if ((rec.status == "ok" || rec.status == "degraded") && !unreachable_by_robot.empty()) {
    rec.status = "degraded";
    rec.message += (rec.message.empty() ? "" : "; ") + unreachable_by_robot;
  }
  if ((rec.status == "ok" || rec.status == "degraded") && !rec.lost_sensors.empty()) {
    rec.status = "degraded";
    std::string lost;
    for (size_t i = 0; i < rec.lost_sensors.size(); ++i) {
      const auto& l = rec.lost_sensors[i];
      std::ostringstream at;
      at << l.second;
      lost +=
          (lost.empty() ? "lost " : ", ") + std::string("sensor ") + std::to_string(l.first) + " at " + at.str() + " s";
      if (i < rec.lost_at_iteration.size() && rec.lost_at_iteration[i] > 0)
        lost += " (iteration " + std::to_string(rec.lost_at_iteration[i]) + ")";
    }
    for (const auto& r : rec.restarted_sensors) {
      std::ostringstream at;
      at << r.second;
      lost += ", sensor " + std::to_string(r.first) + " restarted at " + at.str() + " s";
    }
    rec.message = rec.message.empty() ? lost : lost + "; " + rec.message;
  }
}

/// The robot's route, timing and sensing points: ADAPTIVE senses at the final waypoints, VORONOI
/// where the planner said, TANBUG by its own rule or at the §5.10 x positions.
void record_robot(const Scenario& scenario, const NetworkPlan& plan, const Layout& final_layout,
                  const RobotReport& robot, const std::optional<PlannerReport>& planner, RunRecord& rec) {
  rec.robot_path = robot.travelled;
  rec.sim_time_dive_s = robot.dive_s;
  if (robot.done && !robot.failed) rec.sim_time_s = robot.arrived_s;
  switch (plan.protocol) {
    case Protocol::kAdaptive:
      rec.sensing_points = final_layout.waypoints;
      if (!rec.lost_sensors.empty()) {
        // Degraded: where the robot actually went (a lost sensor's waypoints may be skipped).
        rec.sensing_points.assign(rec.robot_path.size() > 2 ? rec.robot_path.begin() + 1 : rec.robot_path.end(),
                                  rec.robot_path.size() > 2 ? rec.robot_path.end() - 1 : rec.robot_path.end());
      }
      break;
    case Protocol::kVoronoi:
      rec.sensing_points = planner ? planner->sensing_points : std::vector<Point>{};
      break;
    default:
      rec.sensing_points = plan.sense_at_x.empty() ? every_nth_point(rec.robot_path, plan.config.tanbug.n_sense)
                                                   : points_at_x(rec.robot_path, plan.sense_at_x);
  }
  rec.path_length_m = polyline_length_m(rec.robot_path);
  rec.sensing_path_length_m = polyline_length_m(rec.sensing_points);
  rec.travel_time_s = rec.path_length_m / scenario.robot.speed_mps;
}

}  // namespace

RunRecord make_network_record(const Scenario& scenario, Algorithm algorithm, const NetworkPlan& plan,
                              const std::vector<SensorReport>& sensors_in, const std::optional<RobotReport>& robot,
                              const std::optional<PlannerReport>& planner, const SimResult& res, const Ledger& ledger) {
  const Protocol protocol = plan.protocol;
  const bool controller = plan.run_controller;
  RunRecord rec;
  rec.algorithm = to_string(algorithm);
  rec.mode = "network";
  // Crashed sensors (faults, killed processes): their reports are not taken (a killed process
  // sends none), so both modes judge the same.
  for (size_t i = 0; i < res.crashed.size(); ++i) {
    const auto& c = res.crashed[i];
    if (!plan.sensor_index(c.first)) continue;
    rec.lost_sensors.emplace_back(static_cast<int>(c.first), c.second);
    rec.lost_at_iteration.push_back(i < res.crashed_iteration.size() ? res.crashed_iteration[i] : 0);
  }
  if (std::count(rec.lost_at_iteration.begin(), rec.lost_at_iteration.end(), 0) ==
      static_cast<long>(rec.lost_at_iteration.size()))
    rec.lost_at_iteration.clear();  // none by iteration: the report is as before
  for (const auto& c : res.restarted) {
    if (plan.sensor_index(c.first)) rec.restarted_sensors.emplace_back(static_cast<int>(c.first), c.second);
  }
  std::vector<SensorReport> live_reports;
  for (const SensorReport& r : sensors_in) {
    if (!gone_at_end(rec, static_cast<int>(r.id))) live_reports.push_back(r);
  }
  const std::vector<SensorReport>& sensors = live_reports;
  rec.waypoints_per_gap = protocol == Protocol::kAdaptive || !plan.sense_at_x.empty() ? scenario.waypoints_per_gap : 0;
  rec.sensor_ids = plan.initial.sensor_ids;
  rec.sensors_initial = plan.initial.sensors;
  rec.waypoints_initial = plan.initial.waypoints;
  std::vector<bool> reported;
  const SensorReport* decider = nullptr;
  const Layout final_layout = final_layout_of(plan, sensors, reported, decider);
  rec.sensors = final_layout.sensors;
  rec.iterations = controller && decider ? decider->iterations : 0;
  rec.converged = controller ? decider && decider->converged : true;
  rec.sim_time_converged_s = controller && decider ? decider->converged_at_s : 0.0;
  if (plan.parallel()) {
    // No decider: the network is quiet when its last sensor is Final.
    rec.schedule = "parallel";
    rec.iterations = 0;
    rec.converged = sensors.size() + rec.lost_sensors.size() == plan.sensor_count();  // the live ones reported
    rec.sim_time_converged_s = 0.0;
    rec.sensor_rounds_to_quiet.assign(plan.sensor_count(), 0);
    for (const SensorReport& r : sensors) {
      const auto s = plan.sensor_index(r.id);
      if (!s) continue;
      rec.sensor_rounds_to_quiet[*s] = r.iterations;
      rec.iterations = std::max(rec.iterations, r.iterations);
      rec.converged = rec.converged && r.converged && r.iterations > 0;
      rec.sim_time_converged_s = std::max(rec.sim_time_converged_s, r.converged_at_s);
    }
    rec.rounds_to_quiet = rec.iterations;
  }
  // Finished when the robot is at the end (or, without one, when the network fell silent).
  rec.sim_time_s = res.end_time_s;
  rec.sim_time_end_s = res.end_time_s;
  rec.ledger = ledger.totals();
  rec.ledger_breakdown = ledger_breakdown(ledger);
  for (const SensorReport& r : sensors) rec.frames_rejected += r.rejected;
  if (robot) rec.frames_rejected += robot->rejected;
  if (decider && !plan.parallel()) {
    for (size_t i = 0; i < decider->objectives.size(); ++i) {
      IterationRecord h;
      h.iteration = static_cast<int>(i + 1);
      h.objective = decider->objectives[i];
      rec.history.push_back(h);
    }
  }
  judge(plan, sensors, reported, robot, planner, res, rec);

  // What the robot sensed, judged as the reference mode judges it.
  const PosteriorError posterior(scenario.column, scenario.covariance);
  const std::vector<Point> initial_points =
      protocol == Protocol::kAdaptive ? plan.initial.nodes() : plan.initial.sensors;
  rec.posterior_initial = posterior.mean(initial_points);
  // A lost sensor senses nothing.
  std::vector<Point> live_sensors;
  for (size_t s = 0; s < final_layout.sensors.size(); ++s) {
    if (!gone_at_end(rec, static_cast<int>(plan.sensor_id(s)))) live_sensors.push_back(final_layout.sensors[s]);
  }
  rec.posterior_final_without_robot = posterior.mean(live_sensors);
  if (robot) record_robot(scenario, plan, final_layout, *robot, planner, rec);
  std::vector<Point> all = live_sensors;
  all.insert(all.end(), rec.sensing_points.begin(), rec.sensing_points.end());
  rec.posterior_final = posterior.mean(all);
  if (protocol == Protocol::kDepth) rec.posterior_final = rec.posterior_final_without_robot;
  if (controller) {
    // The report's objectives are the global H^R, as in reference mode; the history holds the
    // sweep objective the network decided on.
    const SensingObjective& objective = *plan.objective;
    rec.objective_initial = combined_objective(objective, plan.norm, plan.params.alpha, plan.initial);
    rec.objective_final = combined_objective(objective, plan.norm, plan.params.alpha, final_layout);
    if (!rec.converged && rec.message.empty()) rec.message = "stopped at max_iterations without converging";
  }
  return rec;
}

Report run_network(const Scenario& scenario, Algorithm algorithm, const FrameSizer& payload_bytes) {
  Report report =
      run_scenario(scenario, algorithm, [&](Algorithm a, const Scenario& sc, const std::vector<double>& xs) {
        return run_network_one(sc, a, xs, payload_bytes);
      });
  return report;
}

}  // namespace aquapath::core
