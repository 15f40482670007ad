/// Benchmarks of the numerical core. Run: build/bench/aquapath-bench (not run by the tests).

#include <benchmark/benchmark.h>

#include "core/model/adaptive.h"
#include "core/model/posterior.h"
#include "core/run/network_runner.h"
#include "idl/wire.h"

namespace {
using namespace aquapath::core;

/// The thesis layout: n sensors 15 m apart at 10 m, V waypoints per gap at 10 m.
Layout thesis_layout(int n, int v) {
  Layout l;
  for (int i = 1; i <= n; ++i) {
    l.sensors.push_back({15.0 * i, 10.0});
    l.sensor_ids.push_back(i);
  }
  for (int i = 1; i < n; ++i) {
    for (int k = 1; k <= v; ++k) l.waypoints.push_back({15.0 * i + 15.0 * k / (v + 1), 10.0});
  }
  return l;
}

/// One ADAPTIVE iteration (every node moves once, hops = 1, sequential).
void BM_AdaptiveIteration(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  WaterColumn column;
  column.x_max_m = 15.0 * (n + 1);
  const CovarianceModel cov(Sigmas{5.0, 4.0}, {});
  const SensingObjective objective(column, cov);
  const Layout layout = thesis_layout(n, 3);
  Normalization norm;
  norm.h_max = 4.3e7 * n / 10.0;  // fixed: the benchmark measures the iteration, not the references
  norm.p_max = 800.0 * n / 10.0;
  norm.p_min = 127.5 * n / 10.0;
  AdaptiveParams params;
  AdaptiveController controller(objective, layout, params, norm);
  for (auto _ : state) benchmark::DoNotOptimize(controller.iterate().largest_move_m);
  state.counters["nodes"] = static_cast<double>(layout.node_count());
  state.SetComplexityN(n);
}
BENCHMARK(BM_AdaptiveIteration)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Complexity();

/// The posterior error of the 37 points of 10 sensors with V = 3 on the 165 x 30 grid.
void BM_Posterior37(benchmark::State& state) {
  WaterColumn column;
  const CovarianceModel cov(Sigmas{5.0, 4.0}, {});
  const PosteriorError posterior(column, cov);
  const auto nodes = thesis_layout(10, 3).nodes();
  for (auto _ : state) benchmark::DoNotOptimize(posterior.mean(nodes));
}
/// H over the whole grid (the objective the report and the convergence rule read).
void BM_Objective(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  WaterColumn column;
  column.x_max_m = 15.0 * (n + 1);
  const SensingObjective objective(column, CovarianceModel(Sigmas{5.0, 4.0}, {}));
  const auto nodes = thesis_layout(n, 3).nodes();
  for (auto _ : state) benchmark::DoNotOptimize(objective.value(nodes));
  state.SetComplexityN(n);
}
BENCHMARK(BM_Objective)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->Complexity();

/// A whole ADAPTIVE run over the 300 b/s channel (10 sensors, V = 3, range 40 m): every frame,
/// retry and motion event of the protocol, to convergence and the robot's traversal.
void BM_NetworkAdaptiveRun(benchmark::State& state) {
  const Scenario sc = parse_scenario(R"(
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
channel: {bit_rate_bps: 300, range_m: 40}
)",
                                     "bench");
  for (auto _ : state)
    benchmark::DoNotOptimize(run_network_one(sc, Algorithm::kAdaptive, {}, aquapath::wire::cdr_size).ledger);
}
BENCHMARK(BM_NetworkAdaptiveRun)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_Posterior37)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
