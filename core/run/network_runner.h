#pragma once
/// `--mode network`: the agents' protocols over the simulated acoustic channel. The nodes run in
/// this process, or elsewhere behind RemoteAgent proxies (core/net/remote.h): the report is built
/// the same way from what each node reports at the end.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/net/netsim.h"
#include "core/net/remote.h"
#include "core/protocols/agents.h"
#include "core/run/runner.h"

namespace aquapath::core {

/// What a sensor reports at the end of a run.
struct SensorReport {
  NodeId id = 0;
  std::vector<std::pair<std::uint32_t, double>> depths;  ///< (node index, depth) of its own nodes
  int iterations = 0;
  bool converged = false;
  SimTime converged_at_s = 0.0;
  std::vector<double> objectives;  ///< the first sensor's sweep objectives
  long long rejected = 0;
  bool failed = false;
  NodeId unanswered = 0;
  /// Sensors it found lost (and re-linked the chain around), with when (a node process's
  /// SensorResult carries them as lost_ids / lost_at_s).
  std::vector<std::pair<NodeId, SimTime>> found_lost;
};

/// What the robot reports at the end of a run.
struct RobotReport {
  std::vector<Point> travelled;
  bool done = false;
  bool failed = false;
  std::string message;
  SimTime dive_s = 0.0;
  SimTime arrived_s = 0.0;
  long long rejected = 0;
};

/// What the planner reports at the end of a run.
struct PlannerReport {
  bool planned = false;
  std::vector<Point> sensing_points;
  std::string message;
};

SensorReport report_of(const SensorAgent& agent, const NetworkPlan& plan);
/// A parallel sensor's report: iterations = the round in which it became Final.
SensorReport report_of(const ParallelSensorAgent& agent, const NetworkPlan& plan);
/// Either kind of sensor's report (make_nodes' sensors).
SensorReport report_of(const Agent& sensor, const NetworkPlan& plan);
RobotReport report_of(const RobotAgent& agent);
PlannerReport report_of(const PlannerAgent& agent);

/// The nodes' configuration from a scenario (the channel: SCENARIO.md's defaults when it has none).
ProtocolConfig protocol_config(const Scenario& scenario);

/// The plan of one network run: protocol, controller on or off, §5.10 sensing positions;
/// `payload_bytes` as for run_network (it sizes the retry timeout).
NetworkPlan make_run_plan(const Scenario& scenario, const SensingObjective& objective, Algorithm algorithm,
                          const std::vector<double>& sense_at_x, const FrameSizer& payload_bytes);

/// The agents of a run, created from its plan (node processes create the one they host).
struct NetworkNodes {
  std::vector<std::unique_ptr<Agent>> sensors;  ///< SensorAgent, or ParallelSensorAgent (plan.parallel())
  std::unique_ptr<PlannerAgent> planner;        ///< VORONOI only
  std::unique_ptr<RobotAgent> robot;            ///< all but depth
};
NetworkNodes make_nodes(const NetworkPlan& plan);
/// Sensor `index`'s agent after a restart (docs/faults.md, "restart"), on the plan's schedule:
/// SensorAgent::restarted or ParallelSensorAgent::restarted, at `depth_m` (its winch's, quantized).
std::unique_ptr<Agent> make_restarted_sensor(const NetworkPlan& plan, size_t index, double depth_m);

/// The report of a run from its nodes' reports.
RunRecord make_network_record(const Scenario& scenario, Algorithm algorithm, const NetworkPlan& plan,
                              const std::vector<SensorReport>& sensors, const std::optional<RobotReport>& robot,
                              const std::optional<PlannerReport>& planner, const SimResult& result,
                              const Ledger& ledger);

/// How a run reaches its nodes: nullptr runs them in this process; otherwise the transport of
/// each node id, and a function that fetches the nodes' final reports after the run.
struct RemoteNodes {
  std::function<StepTransport&(NodeId)> transport;
  std::function<Motion(NodeId)> initial_motion;
  std::function<void(std::vector<SensorReport>&, std::optional<RobotReport>&, std::optional<PlannerReport>&)> reports;
  /// Optional: called before each event with its simulated time (real-time pacing).
  std::function<void(SimTime)> pace;
  /// Optional: a node crashed at a simulated time (a `faults` crash, or its process is gone):
  /// the emulator kills its process and collects no report from it.
  std::function<void(NodeId, SimTime)> crashed;
  /// Optional: a crashed sensor restarts (a `restart` fault) at a simulated time, at depth_m (its
  /// winch's, quantized), after its proxy took `steps_before` steps: the emulator has its process
  /// started again, hosting SensorAgent::restarted (or the parallel one); returns the new agent's
  /// motion. Without it a restart leaves the sensor crashed.
  std::function<Motion(NodeId, double depth_m, SimTime, std::uint32_t steps_before)> restart;
  /// Step the nodes in lookahead windows (StepWindows; not with `pace`, which paces one event at
  /// a time); false: one step at a time.
  bool lookahead = true;
  /// Optional: filled with the windows' counts after the run.
  struct ClockStats {
    std::uint64_t windows = 0;  ///< windows opened (one per wait for the nodes)
    std::uint64_t steps = 0;    ///< steps sent (the on_start calls included)
  }* clock = nullptr;
};

/// Runs `algorithm` as protocols over the scenario's channel (SCENARIO.md's defaults when it has
/// none). `payload_bytes` sizes a frame's IDL sample (idl/wire.h's cdr_size in the tools).
Report run_network(const Scenario& scenario, Algorithm algorithm, const FrameSizer& payload_bytes);

/// One algorithm from the scenario's layout (see AlgorithmRunner); `remote` as above.
RunRecord run_network_one(const Scenario& scenario, Algorithm algorithm, const std::vector<double>& sense_at_x,
                          const FrameSizer& payload_bytes, const RemoteNodes* remote = nullptr);

}  // namespace aquapath::core
