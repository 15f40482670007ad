#include "core/runner.h"

#include "core/posterior.h"

namespace aquapath::core {

std::vector<Point> route_through(const Scenario& scenario, const std::vector<Point>& waypoints) {
  std::vector<Point> route;
  if (scenario.robot.start) route.push_back(*scenario.robot.start);
  route.insert(route.end(), waypoints.begin(), waypoints.end());
  if (scenario.robot.end) route.push_back(*scenario.robot.end);
  return route;
}

namespace {

RunRecord controller_run(const Scenario& scenario, const Layout& initial, AdaptiveParams params, const std::string& name,
                         const ProgressFn& progress) {
  const SensingObjective objective(scenario.column, scenario.covariance);
  const PosteriorError posterior(scenario.column, scenario.covariance);
  const Normalization norm = make_normalization(objective, initial);
  auto on_iteration = [&](const IterationRecord& r) {
    if (progress) progress(name, r);
  };
  const AdaptiveResult res = run_adaptive(objective, initial, params, norm, on_iteration, true);

  RunRecord rec;
  rec.algorithm = name;
  rec.converged = res.converged;
  rec.iterations = res.iterations;
  rec.sensor_ids = initial.sensor_ids;
  rec.sensors_initial = initial.sensors;
  rec.sensors = res.final.sensors;
  rec.waypoints_initial = initial.waypoints;
  rec.posterior_initial = res.history.front().posterior;
  rec.posterior_final = res.history.back().posterior;
  rec.posterior_final_without_robot = posterior.mean(res.final.sensors);
  rec.objective_initial = res.history.front().objective;
  rec.objective_final = res.history.back().objective;
  rec.history = res.history;
  if (!res.final.waypoints.empty()) {
    rec.sensing_points = res.final.waypoints;
    rec.robot_path = route_through(scenario, res.final.waypoints);
    rec.path_length_m = polyline_length_m(rec.robot_path);
    rec.sensing_path_length_m = path_cost(res.final.waypoints);
    rec.travel_time_s = rec.path_length_m / scenario.robot.speed_mps;
  }
  if (!res.converged) rec.message = "stopped at max_iterations without converging";
  return rec;
}

}  // namespace

RunRecord run_depth(const Scenario& scenario, const ProgressFn& progress) {
  // Algorithm 1: sensors only; the same controller with no waypoints and α = 0.
  Layout sensors_only = scenario.layout;
  sensors_only.waypoints.clear();
  AdaptiveParams params = scenario.adaptive;
  params.alpha = 0.0;
  return controller_run(scenario, sensors_only, params, "depth", progress);
}

RunRecord run_adaptive_path(const Scenario& scenario, const ProgressFn& progress) {
  return controller_run(scenario, scenario.layout, scenario.adaptive, "adaptive", progress);
}

Report run_reference(const Scenario& scenario, Algorithm algorithm, const ProgressFn& progress) {
  Report report;
  report.scenario = scenario.source;
  switch (algorithm) {
    case Algorithm::kDepth: report.runs.push_back(run_depth(scenario, progress)); break;
    case Algorithm::kAdaptive: report.runs.push_back(run_adaptive_path(scenario, progress)); break;
    case Algorithm::kAll:
      report.runs.push_back(run_depth(scenario, progress));
      report.runs.push_back(run_adaptive_path(scenario, progress));
      break;
    case Algorithm::kVoronoi:
    case Algorithm::kTanBug: {
      RunRecord r;
      r.algorithm = to_string(algorithm);
      r.status = "failed";
      r.message = "not available in this build";
      report.runs.push_back(r);
      break;
    }
  }
  return report;
}

}  // namespace aquapath::core
