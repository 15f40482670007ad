#pragma once
/// Runs a scenario's algorithms directly on the model (`--mode reference`) and fills the report.

#include <functional>
#include <string>

#include "core/report.h"
#include "core/scenario.h"

namespace aquapath::core {

/// Progress of a long run: the algorithm and one iteration's state.
using ProgressFn = std::function<void(const std::string& algorithm, const IterationRecord&)>;

/// Runs `algorithm` (kAll: depth, voronoi, tanbug, adaptive) in reference mode.
Report run_reference(const Scenario& scenario, Algorithm algorithm, const ProgressFn& progress = {});

/// One algorithm in reference mode.
RunRecord run_depth(const Scenario& scenario, const ProgressFn& progress = {});
RunRecord run_adaptive_path(const Scenario& scenario, const ProgressFn& progress = {});

/// The robot's route through the waypoints: start, the waypoints in x order, end.
std::vector<Point> route_through(const Scenario& scenario, const std::vector<Point>& waypoints);

}  // namespace aquapath::core
