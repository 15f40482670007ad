#include "core/run/runner.h"

#include <algorithm>

#include "core/model/parallel.h"
#include "core/model/path_sampling.h"
#include "core/model/posterior.h"
#include "core/planners/tanbug_path.h"
#include "core/planners/voronoi_path.h"
#include "core/protocols/network_plan.h"

namespace aquapath::core {

std::vector<Point> route_through(const Scenario& scenario, const std::vector<Point>& sensors,
                                 const std::vector<Point>& waypoints) {
  const auto [start, end] = robot_route_ends(scenario.robot, scenario.column, sensors);
  std::vector<Point> route{start};
  route.insert(route.end(), waypoints.begin(), waypoints.end());
  route.push_back(end);
  return route;
}

namespace {

/// The chain re-linked before each iteration at which a crash at_iteration takes a sensor of
/// `initial` (every loss so far), by the network's own re-link (NetworkPlan::relinked).
std::vector<ChainRelink> relinks_of(const Scenario& scenario, const SensingObjective& objective, const Layout& initial,
                                    const AdaptiveParams& params) {
  std::vector<std::pair<int, size_t>> drops;  // (iteration, sensor index)
  for (const NodeFault& f : scenario.faults) {
    if (f.kind != NodeFault::Kind::kCrash || f.at_iteration <= 0) continue;
    const auto it = std::find(initial.sensor_ids.begin(), initial.sensor_ids.end(), static_cast<int>(f.node));
    if (it != initial.sensor_ids.end())
      drops.emplace_back(f.at_iteration, static_cast<size_t>(it - initial.sensor_ids.begin()));
  }
  if (drops.empty()) return {};
  std::sort(drops.begin(), drops.end());
  NetworkPlan chain;  // the deployment's topology, the part relinked() reads
  chain.objective = &objective;
  chain.params = params;
  chain.initial = initial;
  const double x_lo = objective.column().x_min_m, x_hi = objective.column().x_max_m;
  chain.hoods = make_neighbourhoods(initial, params.hops, x_lo, x_hi);
  chain.shares = make_shares(initial, x_lo, x_hi);
  chain.owners = waypoint_owners(initial);
  std::vector<ChainRelink> out;
  std::vector<bool> lost(initial.sensors.size(), false);
  for (const auto& [iteration, s] : drops) {
    lost[s] = true;
    if (!out.empty() && out.back().at_iteration == iteration) out.pop_back();
    const NetworkPlan relinked = chain.relinked(lost);
    out.push_back({iteration, lost, relinked.hoods, relinked.shares});
  }
  return out;
}

RunRecord controller_run(const Scenario& scenario, const Layout& initial, AdaptiveParams params,
                         const std::string& name, const ProgressFn& progress, const RunOptions& options) {
  const SensingObjective objective(scenario.column, scenario.covariance);
  const PosteriorError posterior(scenario.column, scenario.covariance);
  const Normalization norm = make_normalization(objective, initial);
  auto on_iteration = [&](const IterationRecord& r) {
    if (progress) progress(name, r);
  };
  ParallelRounds rounds;
  const AdaptiveResult res =
      params.schedule == Schedule::kParallel
          ? run_parallel(objective, initial, params, norm, on_iteration, options.posterior_history, &rounds)
          : run_adaptive(objective, initial, params, norm, on_iteration, options.posterior_history,
                         relinks_of(scenario, objective, initial, params));
  // A sensor lost at an iteration senses nothing; it stays in the record where it was then.
  const Layout live = without_lost(res.final, res.lost);

  RunRecord rec;
  rec.algorithm = name;
  rec.converged = res.converged;
  rec.iterations = res.iterations;
  rec.sensor_ids = initial.sensor_ids;
  rec.sensors_initial = initial.sensors;
  rec.sensors = res.final.sensors;
  rec.waypoints_initial = initial.waypoints;
  rec.posterior_initial = options.posterior_history ? res.history.front().posterior : posterior.mean(initial.nodes());
  rec.posterior_final = options.posterior_history ? res.history.back().posterior : posterior.mean(live.nodes());
  rec.posterior_final_without_robot = posterior.mean(live.sensors);
  for (const NodeFault& f : scenario.faults) {
    const auto it = std::find(initial.sensor_ids.begin(), initial.sensor_ids.end(), static_cast<int>(f.node));
    if (f.at_iteration <= 0 || it == initial.sensor_ids.end()) continue;
    const auto s = static_cast<size_t>(it - initial.sensor_ids.begin());
    if (s >= res.lost.size() || !res.lost[s]) continue;  // the run stopped before it was lost
    if (std::count(rec.lost_sensors.begin(), rec.lost_sensors.end(), std::pair<int, double>(f.node, 0.0))) continue;
    rec.lost_sensors.emplace_back(static_cast<int>(f.node), 0.0);
    rec.lost_at_iteration.push_back(f.at_iteration);
  }
  rec.objective_initial = res.history.front().objective;
  rec.objective_final = res.history.back().objective;
  rec.history = res.history;
  if (params.schedule == Schedule::kParallel) {
    rec.schedule = "parallel";
    rec.rounds_to_quiet = rounds.rounds;
    rec.sensor_rounds_to_quiet = rounds.sensor_rounds;
    rec.iterations = rounds.rounds;
  }
  rec.waypoints_per_gap = initial.waypoints.empty() ? 0 : scenario.waypoints_per_gap;
  if (!res.final.waypoints.empty()) {
    rec.sensing_points = res.final.waypoints;
    rec.robot_path = route_through(scenario, initial.sensors, res.final.waypoints);  // ends fixed before the dive
    rec.path_length_m = polyline_length_m(rec.robot_path);
    rec.sensing_path_length_m = path_cost(res.final.waypoints);
    rec.travel_time_s = rec.path_length_m / scenario.robot.speed_mps;
  }
  if (!res.converged) rec.message = "stopped at max_iterations without converging";
  return rec;
}

}  // namespace

RunRecord run_depth(const Scenario& scenario, const ProgressFn& progress, const RunOptions& options) {
  // Algorithm 1: sensors only; the same controller with no waypoints and α = 0.
  Layout sensors_only = scenario.layout;
  sensors_only.waypoints.clear();
  AdaptiveParams params = scenario.adaptive;
  params.alpha = 0.0;
  return controller_run(scenario, sensors_only, params, "depth", progress, options);
}

RunRecord run_adaptive_path(const Scenario& scenario, const ProgressFn& progress, const RunOptions& options) {
  return controller_run(scenario, scenario.layout, scenario.adaptive, "adaptive", progress, options);
}

namespace {

/// Fills the posterior, path and time fields of a planner's record (sensors do not move).
void finish_planner_record(const Scenario& scenario, const std::vector<Point>& sensors, const std::vector<int>& ids,
                           const std::vector<Point>& path, std::vector<Point> sensing, RunRecord& rec) {
  const PosteriorError posterior(scenario.column, scenario.covariance);
  rec.sensor_ids = ids;
  rec.sensors_initial = sensors;
  rec.sensors = sensors;
  rec.robot_path = path;
  rec.sensing_points = std::move(sensing);
  rec.path_length_m = polyline_length_m(path);
  rec.sensing_path_length_m = polyline_length_m(rec.sensing_points);
  rec.travel_time_s = rec.path_length_m / scenario.robot.speed_mps;
  rec.posterior_initial = posterior.mean(sensors);
  rec.posterior_final_without_robot = rec.posterior_initial;
  std::vector<Point> all(sensors);
  all.insert(all.end(), rec.sensing_points.begin(), rec.sensing_points.end());
  rec.posterior_final = posterior.mean(all);
  rec.converged = true;
}

/// A planner that found no path: the sensors as they are, the reason in the message.
RunRecord no_path(RunRecord rec, const std::string& why, const std::vector<Point>& sensors,
                  const std::vector<int>& ids) {
  rec.status = "no_path";
  rec.message = why;
  rec.sensor_ids = ids;
  rec.sensors = rec.sensors_initial = sensors;
  return rec;
}

}  // namespace

RunRecord run_voronoi(const Scenario& scenario, const std::vector<Point>& sensors, const std::vector<int>& ids,
                      const std::vector<double>& sense_at_x) {
  RunRecord rec;
  rec.algorithm = "voronoi";
  rec.waypoints_per_gap = sense_at_x.empty() ? 0 : scenario.waypoints_per_gap;
  VoronoiOptions opt = scenario.voronoi;
  opt.start = scenario.robot.start;
  opt.end = scenario.robot.end;
  const VoronoiPathResult res = voronoi_path(sensors, scenario.column, opt);
  if (!res.ok) return no_path(rec, res.message, sensors, ids);
  finish_planner_record(scenario, sensors, ids, res.path,
                        sense_at_x.empty() ? res.sensing_points : points_at_x(res.path, sense_at_x), rec);
  return rec;
}

RunRecord run_tanbug(const Scenario& scenario, const std::vector<Point>& sensors, const std::vector<int>& ids,
                     const std::vector<double>& sense_at_x) {
  RunRecord rec;
  rec.algorithm = "tanbug";
  rec.waypoints_per_gap = sense_at_x.empty() ? 0 : scenario.waypoints_per_gap;
  TanBugParams params = scenario.tanbug;
  std::tie(params.start, params.end) = robot_route_ends(scenario.robot, scenario.column, sensors);
  if (auto bad = validate_tanbug_params(params, scenario.column)) {
    rec.status = "failed";
    rec.message = *bad;
    return rec;
  }
  const TanBugResult res = tanbug_path(sensors, params, scenario.column);
  if (!res.ok) return no_path(rec, res.message, sensors, ids);
  finish_planner_record(
      scenario, sensors, ids, res.path,
      sense_at_x.empty() ? tanbug_sensing_points(res.path, scenario.tanbug.n_sense) : points_at_x(res.path, sense_at_x),
      rec);
  return rec;
}

Report run_scenario(const Scenario& scenario, Algorithm algorithm, const AlgorithmRunner& run) {
  Report report;
  report.scenario = scenario.source;
  if (algorithm != Algorithm::kAll) {
    report.runs.push_back(run(algorithm, scenario, {}));
    return report;
  }
  // §5.10: Algorithm 1 lays the sensors out once; every V plans on that layout.
  const RunRecord depth = run(Algorithm::kDepth, scenario, {});
  report.runs.push_back(depth);
  std::vector<int> sweep = scenario.comparison_per_gap;
  if (sweep.empty()) sweep.push_back(scenario.waypoints_per_gap);
  for (int v : sweep) {
    Scenario laid = scenario.comparison_per_gap.empty() ? scenario : with_waypoints_per_gap(scenario, v);
    laid.layout.sensors = depth.sensors;
    std::vector<double> xs;
    for (const Point& w : laid.layout.waypoints) xs.push_back(w.x_m);
    for (Algorithm a : kComparisonPlanners) report.runs.push_back(run(a, laid, xs));
  }
  return report;
}

namespace {

/// Reference mode has no channel: of the faults, a crash at 0 is the missing sensor of §5.9.5
/// (docs/faults.md), and so is a crash at iteration 1 (it takes part in none); a crash at a later
/// iteration is enacted by the controller runs (relinks_of). Anything else is refused, naming the
/// entry.
bool missing_from_start(const NodeFault& f) {
  return f.kind == NodeFault::Kind::kCrash && f.node != kRobotId &&
         (f.at_iteration > 0 ? f.at_iteration == 1 : f.from_s <= 0.0);
}

Scenario without_crashed(const Scenario& scenario) {
  Scenario sc = scenario;
  Layout live;
  live.waypoints = scenario.layout.waypoints;
  for (size_t i = 0; i < scenario.faults.size(); ++i) {
    const NodeFault& f = scenario.faults[i];
    if (f.kind == NodeFault::Kind::kCrash && f.at_iteration > 0 && scenario.adaptive.schedule == Schedule::kParallel) {
      throw ScenarioError(scenario.source + ": faults[" + std::to_string(i) +
                          "].at_iteration: the parallel schedule has no sweep iterations; use at_s");
    }
    if (!missing_from_start(f) && !(f.kind == NodeFault::Kind::kCrash && f.at_iteration > 1)) {
      throw ScenarioError(scenario.source + ": faults[" + std::to_string(i) +
                          "]: only a sensor crash at_s 0 (a missing sensor) or at_iteration applies in reference "
                          "mode; the other faults act on the channel: run with --mode network");
    }
  }
  for (size_t s = 0; s < scenario.layout.sensors.size(); ++s) {
    const int id = scenario.layout.sensor_ids[s];
    const bool crashed = std::any_of(scenario.faults.begin(), scenario.faults.end(), [id](const NodeFault& f) {
      return static_cast<int>(f.node) == id && missing_from_start(f);
    });
    if (crashed) {
      sc.missing.push_back(id);
      continue;
    }
    live.sensors.push_back(scenario.layout.sensors[s]);
    live.sensor_ids.push_back(id);
  }
  sc.layout = live;
  // What is left: the crashes at a later iteration, of sensors still there.
  sc.faults.clear();
  for (const NodeFault& f : scenario.faults) {
    if (f.at_iteration > 1 && std::count(live.sensor_ids.begin(), live.sensor_ids.end(), static_cast<int>(f.node)))
      sc.faults.push_back(f);
  }
  return sc;
}

}  // namespace

Report run_reference(const Scenario& scenario_in, Algorithm algorithm, const ProgressFn& progress,
                     const RunOptions& options) {
  const Scenario scenario = scenario_in.faults.empty() ? scenario_in : without_crashed(scenario_in);
  std::vector<std::pair<int, double>> lost;  // missing from the start: in every run
  std::vector<int> lost_at_iteration;        // per entry of lost
  for (const NodeFault& f : scenario_in.faults) {
    if (!missing_from_start(f)) continue;
    if (std::count(scenario.missing.begin(), scenario.missing.end(), static_cast<int>(f.node)) &&
        std::none_of(lost.begin(), lost.end(), [&](const auto& l) { return l.first == static_cast<int>(f.node); })) {
      lost.emplace_back(static_cast<int>(f.node), 0.0);
      lost_at_iteration.push_back(f.at_iteration);
    }
  }
  Report report =
      run_scenario(scenario, algorithm, [&](Algorithm a, const Scenario& sc, const std::vector<double>& xs) {
        const auto& l = sc.layout;
        switch (a) {
          case Algorithm::kDepth:
            return run_depth(sc, progress, options);
          case Algorithm::kVoronoi:
            return run_voronoi(sc, l.sensors, l.sensor_ids, xs);
          case Algorithm::kTanBug:
            return run_tanbug(sc, l.sensors, l.sensor_ids, xs);
          default:
            return run_adaptive_path(sc, progress, options);
        }
      });
  for (RunRecord& r : report.runs) {
    // The controller runs listed the sensors they lost at a later iteration.
    r.lost_sensors.insert(r.lost_sensors.begin(), lost.begin(), lost.end());
    r.lost_at_iteration.insert(r.lost_at_iteration.begin(), lost_at_iteration.begin(), lost_at_iteration.end());
    if (!r.lost_sensors.empty() && r.status == "ok") r.status = "degraded";
    std::string m;
    for (size_t i = 0; i < r.lost_at_iteration.size(); ++i) {
      if (r.lost_at_iteration[i] == 0) continue;
      m += (m.empty() ? "lost " : ", ") + std::string("sensor ") + std::to_string(r.lost_sensors[i].first) +
           " at iteration " + std::to_string(r.lost_at_iteration[i]);
    }
    if (!m.empty()) r.message = r.message.empty() ? m : m + "; " + r.message;
    // None by iteration: no field (a crash at 0 reports as before).
    if (std::count(r.lost_at_iteration.begin(), r.lost_at_iteration.end(), 0) ==
        static_cast<long>(r.lost_at_iteration.size()))
      r.lost_at_iteration.clear();
  }
  return report;
}

}  // namespace aquapath::core
