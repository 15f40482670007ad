#pragma once
/// Runs a scenario's algorithms directly on the model (`--mode reference`) and fills the report.

#include <functional>
#include <string>

#include "core/io/report.h"
#include "core/io/scenario.h"

namespace aquapath::core {

/// Progress of a long run: the algorithm and one iteration's state.
using ProgressFn = std::function<void(const std::string& algorithm, const IterationRecord&)>;

/// How much a reference run records beyond its outcome.
struct RunOptions {
  /// The posterior error of every iteration in the history (a posterior solve each: the figures
  /// plot it); off, only the initial and final ones are computed (sweeps).
  bool posterior_history = true;
};

/// Runs `algorithm` (kAll: depth, voronoi, tanbug, adaptive) in reference mode.
Report run_reference(const Scenario& scenario, Algorithm algorithm, const ProgressFn& progress = {},
                     const RunOptions& options = {});

/// One algorithm in reference mode, on the scenario's initial layout.
RunRecord run_depth(const Scenario& scenario, const ProgressFn& progress = {}, const RunOptions& options = {});
RunRecord run_adaptive_path(const Scenario& scenario, const ProgressFn& progress = {}, const RunOptions& options = {});
/// VORONOI_PATH / TANBUG_PATH for `sensors`; when `sense_at_x` is not empty the robot senses at
/// those x positions along its path (§5.10), otherwise by the algorithm's own rule.
RunRecord run_voronoi(const Scenario& scenario, const std::vector<Point>& sensors, const std::vector<int>& ids,
                      const std::vector<double>& sense_at_x = {});
RunRecord run_tanbug(const Scenario& scenario, const std::vector<Point>& sensors, const std::vector<int>& ids,
                     const std::vector<double>& sense_at_x = {});

/// One algorithm from the scenario's layout (the starting sensors already in it), as a mode
/// executes it — reference on the model, or network over the channel; `sense_at_x`: see above.
using AlgorithmRunner = std::function<RunRecord(Algorithm, const Scenario&, const std::vector<double>& sense_at_x)>;

/// The algorithms the §5.10 comparison runs for each V, in order, after Algorithm 1 laid the sensors out.
inline constexpr Algorithm kComparisonPlanners[] = {Algorithm::kVoronoi, Algorithm::kTanBug, Algorithm::kAdaptive};

/// Runs `algorithm`; kAll is the thesis' comparison protocol (§5.10): Algorithm 1 lays the
/// sensors out from the scenario's depths; VORONOI and TANBUG plan on that layout and sense at
/// the x of the robot waypoints; ADAPTIVE starts from that layout with the waypoints — for each
/// V of `comparison.per_gap`, or the scenario's own V.
Report run_scenario(const Scenario& scenario, Algorithm algorithm, const AlgorithmRunner& run);

/// The robot's route through the waypoints: start, the waypoints in x order, end (the
/// scenario's ends, or robot_route_ends' defaults).
std::vector<Point> route_through(const Scenario& scenario, const std::vector<Point>& sensors,
                                 const std::vector<Point>& waypoints);

}  // namespace aquapath::core
