#include "core/network_runner.h"

#include "core/agents.h"
#include "core/path_sampling.h"
#include "core/posterior.h"

namespace aquapath::core {

namespace {
Protocol protocol_of(Algorithm a) {
  switch (a) {
    case Algorithm::kDepth: return Protocol::kDepth;
    case Algorithm::kVoronoi: return Protocol::kVoronoi;
    case Algorithm::kTanBug: return Protocol::kTanBug;
    default: return Protocol::kAdaptive;
  }
}
}  // namespace

RunRecord run_network_one(const Scenario& scenario, Algorithm algorithm, const std::vector<double>& sense_at_x,
                          const FrameSizer& payload_bytes) {
  const Protocol protocol = protocol_of(algorithm);
  const SensingObjective objective(scenario.column, scenario.covariance);
  const bool controller = protocol == Protocol::kDepth || protocol == Protocol::kAdaptive;
  NetworkPlan plan = NetworkPlan::make(scenario, objective, protocol, scenario.layout, controller);
  plan.sense_at_x = sense_at_x;
  const ChannelConfig channel_config = scenario.channel.value_or(ChannelConfig{});
  NetworkSimulator sim(AcousticChannel(channel_config, scenario.seed), payload_bytes);

  std::vector<SensorAgent*> sensors;
  for (size_t s = 0; s < plan.sensor_count(); ++s) {
    sensors.push_back(static_cast<SensorAgent*>(&sim.add_agent(std::make_unique<SensorAgent>(plan, s))));
  }
  PlannerAgent* planner = nullptr;
  RobotAgent* robot = nullptr;
  if (protocol == Protocol::kVoronoi) planner = static_cast<PlannerAgent*>(&sim.add_agent(std::make_unique<PlannerAgent>(plan)));
  if (protocol != Protocol::kDepth) robot = static_cast<RobotAgent*>(&sim.add_agent(std::make_unique<RobotAgent>(plan)));
  const SimResult res = sim.run();

  RunRecord rec;
  rec.algorithm = to_string(algorithm);
  rec.mode = "network";
  rec.waypoints_per_gap = protocol == Protocol::kAdaptive || !sense_at_x.empty() ? scenario.waypoints_per_gap : 0;
  const size_t n = plan.sensor_count();
  rec.sensor_ids = plan.initial.sensor_ids;
  rec.sensors_initial = plan.initial.sensors;
  rec.waypoints_initial = plan.initial.waypoints;
  Layout final_layout = plan.initial;
  for (size_t s = 0; s < n; ++s) final_layout.sensors[s].z_m = sensors[s]->known_depth(s);
  for (size_t w = 0; w < final_layout.waypoints.size(); ++w) {
    final_layout.waypoints[w].z_m = sensors[plan.owners[w]]->known_depth(n + w);
  }
  rec.sensors = final_layout.sensors;
  const SensorAgent& decider = *sensors.front();  // the first sensor closes each sweep and decides
  rec.iterations = controller ? decider.iterations() : 0;
  rec.converged = controller ? decider.converged() : true;
  rec.sim_time_converged_s = controller ? decider.converged_at() : 0.0;
  // Finished when the robot is at the end (or, without one, when the network fell silent); a
  // sensor still retrying an unacknowledged hand-off after that does not count.
  rec.sim_time_s = res.end_time_s;
  rec.sim_time_end_s = res.end_time_s;
  rec.ledger = sim.ledger().totals();
  rec.ledger_breakdown = sim.ledger().breakdown();
  for (const SensorAgent* a : sensors) rec.frames_rejected += a->rejected();
  if (robot) rec.frames_rejected += robot->rejected();
  for (size_t i = 0; i < decider.objectives().size(); ++i) {
    IterationRecord r;
    r.iteration = static_cast<int>(i + 1);
    r.objective = decider.objectives()[i];
    rec.history.push_back(r);
  }

  // Outcome and its reason.
  for (size_t s = 0; s < n; ++s) {
    if (sensors[s]->failed()) {
      rec.status = "failed";
      const NodeId who = sensors[s]->unanswered();
      const std::string name = who == kPlannerId ? "the planner" : who == kRobotId ? "the robot" : "sensor " + std::to_string(who);
      rec.message = "sensor " + std::to_string(plan.sensor_id(s)) + " gave up after " + std::to_string(plan.max_retries) +
                    " retries: no answer from " + name + " (out of range or lost)";
    }
  }
  if (robot && robot->failed()) {
    rec.status = "failed";
    rec.message = "robot: " + robot->message();
  }
  if (planner && !planner->message().empty()) {
    rec.status = "no_path";
    rec.message = planner->message();
  }
  if (rec.status == "ok" && robot && !robot->done()) {
    rec.status = "failed";
    rec.message = "the robot did not reach the end (" + std::string(res.reason) + ")";
  }
  if (rec.status == "ok" && !res.all_done) {
    rec.status = "failed";
    rec.message = std::string("the run ended (") + res.reason + ") before every node finished";
  }

  // What the robot sensed, judged as the reference mode judges it.
  const PosteriorError posterior(scenario.column, scenario.covariance);
  const std::vector<Point> initial_points = protocol == Protocol::kAdaptive ? plan.initial.nodes() : plan.initial.sensors;
  rec.posterior_initial = posterior.mean(initial_points);
  rec.posterior_final_without_robot = posterior.mean(final_layout.sensors);
  if (robot) {
    rec.robot_path = robot->travelled();
    rec.sim_time_dive_s = robot->dive_time();
    if (robot->done() && !robot->failed()) rec.sim_time_s = robot->arrived_at();
    switch (protocol) {
      case Protocol::kAdaptive: rec.sensing_points = final_layout.waypoints; break;
      case Protocol::kVoronoi: rec.sensing_points = planner ? planner->sensing_points() : std::vector<Point>{}; break;
      default:
        rec.sensing_points = sense_at_x.empty() ? every_nth_point(rec.robot_path, scenario.tanbug.n_sense)
                                                : points_at_x(rec.robot_path, sense_at_x);
    }
    rec.path_length_m = polyline_length_m(rec.robot_path);
    rec.sensing_path_length_m = polyline_length_m(rec.sensing_points);
    rec.travel_time_s = rec.path_length_m / scenario.robot.speed_mps;
  }
  std::vector<Point> all = final_layout.sensors;
  all.insert(all.end(), rec.sensing_points.begin(), rec.sensing_points.end());
  rec.posterior_final = posterior.mean(all);
  if (protocol == Protocol::kDepth) rec.posterior_final = rec.posterior_final_without_robot;
  if (controller) {
    // The report's objectives are the global H^R, as in reference mode; the history holds the
    // sweep objective the network decided on.
    rec.objective_initial = combined_objective(objective, plan.norm, plan.params.alpha, plan.initial);
    rec.objective_final = combined_objective(objective, plan.norm, plan.params.alpha, final_layout);
    if (!rec.converged && rec.message.empty()) rec.message = "stopped at max_iterations without converging";
  }
  return rec;
}

Report run_network(const Scenario& scenario, Algorithm algorithm, const FrameSizer& payload_bytes) {
  Report report = run_scenario(scenario, algorithm, [&](Algorithm a, const Scenario& sc, const std::vector<double>& xs) {
    return run_network_one(sc, a, xs, payload_bytes);
  });
  return report;
}

}  // namespace aquapath::core
