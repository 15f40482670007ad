/// Benchmarks of the numerical core. Run: build/bench/aquapath-bench (not run by the tests).

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "core/model/adaptive.h"
#include "core/model/posterior.h"
#include "core/net/netsim.h"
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

// --- Scale (issue 10): families over the number of sensors N, with their BigO fit. ---

/// The scale family (bench/scale_scenario.sh, deploy/scenarios/scale-*.yaml): N sensors 15 m
/// apart at 10 m, V = 1, the 300 b/s modem with 40 m range. Beyond 435 sensors the robot's end is
/// past the decimetre wire's 6553.5 m, so x travels in the finest of the script's coarser quanta
/// that carries it (channel.x_quantum_m; 0.25 m for 1 000 sensors).
Scenario scale_scenario(int n) {
  std::string depths = "10";
  for (int i = 1; i < n; ++i) depths += ", 10";
  std::string quantum;
  const double end_m = 15.0 * (n + 1);
  if (end_m > 6553.5) {
    for (const char* q : {"0.2", "0.25", "0.5", "1", "2", "2.5", "5", "10"}) {
      if (end_m / std::stod(q) <= 65535.0) {
        quantum = std::string(", x_quantum_m: ") + q;
        break;
      }
    }
  }
  return parse_scenario(
      "seed: 1\nwater_column: {depth_m: 30, grid_m: 1}\ncovariance: {sigma_s: 5, sigma_d: 4}\n"
      "sensors: {spacing_m: 15, depths_m: [" +
          depths +
          "]}\nrobot_waypoints: {per_gap: 1, depths_m: 10}\n"
          "adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, "
          "max_iterations: 300}\n"
          "robot: {start: {x_m: 0, z_m: 10}, end: {x_m: " +
          std::to_string(15 * (n + 1)) +
          ", z_m: 10}}\n"
          "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40" +
          quantum + "}\n",
      "scale-" + std::to_string(n));
}

/// A whole `--mode network` run of one algorithm on the scale family (the report's run record:
/// the protocol to its end, then the posterior errors).
void scale_network_run(benchmark::State& state, Algorithm algorithm, Schedule schedule = Schedule::kSequential) {
  const int n = static_cast<int>(state.range(0));
  Scenario sc = scale_scenario(n);
  sc.adaptive.schedule = schedule;
  for (auto _ : state) {
    const RunRecord rec = run_network_one(sc, algorithm, {}, aquapath::wire::cdr_size);
    benchmark::DoNotOptimize(rec.ledger);
    state.counters["frames"] = static_cast<double>(rec.ledger.frames_sent);
  }
  state.SetComplexityN(n);
}
/// Alg. 1 (`algorithm: depth`): 20 iterations, so its events grow as N.
void BM_ScaleDepthNetwork(benchmark::State& state) { scale_network_run(state, Algorithm::kDepth); }
BENCHMARK(BM_ScaleDepthNetwork)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(400)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();
/// ADAPTIVE on the parallel schedule (spatial-reuse TDMA rounds, local termination).
void BM_ScaleAdaptiveParallelNetwork(benchmark::State& state) {
  scale_network_run(state, Algorithm::kAdaptive, Schedule::kParallel);
}
BENCHMARK(BM_ScaleAdaptiveParallelNetwork)
    ->Arg(20)
    ->Arg(100)
    ->Arg(400)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();
/// ADAPTIVE: Alg. 4, then the robot's traversal.
void BM_ScaleAdaptiveNetwork(benchmark::State& state) { scale_network_run(state, Algorithm::kAdaptive); }
BENCHMARK(BM_ScaleAdaptiveNetwork)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(400)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

/// The simulator alone, past the wire's limit: N fixed nodes 15 m apart each broadcast 20
/// frames, one per 10 s slot (a node's slot offset by its index, so neighbours overlap and
/// collide); range 40 m. Events grow as N; with the range index so does the wall time.
class BeaconAgent : public Agent {
 public:
  BeaconAgent(NodeId id, Point position) : id_(id), position_(position) {}
  NodeId id() const override { return id_; }
  Point position(SimTime) const override { return position_; }
  void on_start(AgentContext& ctx) override { ctx.set_timer(1, 0.37 * (id_ % 27)); }
  void on_frame(const Frame&, AgentContext&) override { ++heard_; }
  void on_timer(std::uint32_t, AgentContext& ctx) override {
    Frame f;
    f.dst = kBroadcast;
    f.seq = static_cast<std::uint16_t>(sent_);
    f.payload = Ack{f.seq};
    ctx.send(f, Phase::kSetup);
    if (++sent_ < 20) ctx.set_timer(1, 10.0);
  }
  bool done() const override { return sent_ >= 20; }

 private:
  NodeId id_;
  Point position_;
  int sent_ = 0;
  int heard_ = 0;
};

void BM_NetSimBeacons(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ChannelConfig channel;
  for (auto _ : state) {
    NetworkSimulator sim(AcousticChannel(channel, 1), [](const Frame&) { return std::size_t{12}; });
    std::vector<std::unique_ptr<BeaconAgent>> agents;
    for (int i = 0; i < n; ++i) {
      agents.push_back(std::make_unique<BeaconAgent>(static_cast<NodeId>(i + 1), Point{15.0 * (i + 1), 10.0}));
      sim.add_agent(agents.back().get());
    }
    const SimResult res = sim.run();
    benchmark::DoNotOptimize(res.events_processed);
    state.counters["events"] = static_cast<double>(res.events_processed);
  }
  state.SetComplexityN(n);
}
BENCHMARK(BM_NetSimBeacons)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Complexity();

/// The posterior error (eq. 5.1) of N sensors with V = 3 on the thesis grid (1 m), in the form
/// kAuto picks (local beyond 2^24 doubles: from ~60 sensors on). No wire limit here.
void BM_PosteriorScale(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  WaterColumn column;
  column.x_max_m = 15.0 * (n + 1);
  const PosteriorError posterior(column, CovarianceModel(Sigmas{5.0, 4.0}, {}));
  const auto nodes = thesis_layout(n, 3).nodes();
  for (auto _ : state) benchmark::DoNotOptimize(posterior.mean(nodes));
  state.counters["points"] = static_cast<double>(nodes.size());
  state.SetComplexityN(n);
}
BENCHMARK(BM_PosteriorScale)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Complexity();

}  // namespace

BENCHMARK_MAIN();
