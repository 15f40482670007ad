// The protocols over the simulated acoustic channel: equality with the reference on an ideal
// channel, completion with and without loss, determinism, multi-hop, and hostile frames.

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/protocols/agents.h"
#include "core/run/network_runner.h"
#include "core/run/runner.h"
#include "idl/wire.h"

namespace aquapath::core {
namespace {

Scenario with_channel(const std::string& channel_yaml, const std::string& extra = "") {
  return parse_scenario(R"(
seed: 7
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
)" + channel_yaml + "\n" + extra,
                        "test");
}

const char* kIdeal = "channel: {ideal: true}";
const char* kModem = "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}";
const char* kLossy =
    "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40, loss: {model: fixed, "
    "probability: 0.1}}";

void expect_same_outcome(const RunRecord& net, const RunRecord& ref) {
  ASSERT_EQ(net.status, "ok") << net.message;
  EXPECT_EQ(net.iterations, ref.iterations);
  EXPECT_EQ(net.converged, ref.converged);
  ASSERT_EQ(net.sensors.size(), ref.sensors.size());
  for (size_t i = 0; i < ref.sensors.size(); ++i) EXPECT_EQ(net.sensors[i].z_m, ref.sensors[i].z_m) << "sensor " << i;
  ASSERT_EQ(net.sensing_points.size(), ref.sensing_points.size());
  for (size_t i = 0; i < ref.sensing_points.size(); ++i) {
    EXPECT_EQ(net.sensing_points[i].x_m, ref.sensing_points[i].x_m) << i;
    EXPECT_EQ(net.sensing_points[i].z_m, ref.sensing_points[i].z_m) << i;
  }
  EXPECT_EQ(net.robot_path.size(), ref.robot_path.size());
  EXPECT_DOUBLE_EQ(net.posterior_final, ref.posterior_final);
}

TEST(Network, IdealChannelSequentialAdaptiveEqualsReferenceExactly) {
  const Scenario s = with_channel(kIdeal);
  const RunRecord net = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord ref = run_adaptive_path(s);
  expect_same_outcome(net, ref);
  EXPECT_GT(net.ledger.bytes_sent, 0);  // the bytes are counted even where the air costs no time
  EXPECT_EQ(net.sim_time_s, net.path_length_m / s.robot.speed_mps);  // only the robot takes time
}

TEST(Network, IdealChannelSynchronousAndDepthEqualReference) {
  const Scenario sync = with_channel(kIdeal, "adaptive: {schedule: synchronous}");
  expect_same_outcome(run_network_one(sync, Algorithm::kAdaptive, {}, wire::cdr_size), run_adaptive_path(sync));
  const Scenario s = with_channel(kIdeal);
  expect_same_outcome(run_network_one(s, Algorithm::kDepth, {}, wire::cdr_size), run_depth(s));
}

TEST(Network, IdealChannelPlannersEqualReference) {
  const Scenario s = with_channel(kIdeal);
  const auto& l = s.layout;
  expect_same_outcome(run_network_one(s, Algorithm::kVoronoi, {}, wire::cdr_size),
                      run_voronoi(s, l.sensors, l.sensor_ids));
  expect_same_outcome(run_network_one(s, Algorithm::kTanBug, {}, wire::cdr_size),
                      run_tanbug(s, l.sensors, l.sensor_ids));
}

TEST(Network, EveryProtocolFinishesWithAndWithoutLoss) {
  for (const char* channel : {kModem, kLossy}) {
    const Report report = run_network(with_channel(channel), Algorithm::kAll, wire::cdr_size);
    ASSERT_EQ(report.runs.size(), 4u);
    for (const RunRecord& r : report.runs) {
      EXPECT_EQ(r.status, "ok") << channel << " " << r.algorithm << ": " << r.message;
      EXPECT_GT(r.ledger.frames_sent, 0) << r.algorithm;
      EXPECT_GT(r.sim_time_s, 0.0) << r.algorithm;
      if (r.algorithm != "depth") {
        EXPECT_NEAR(r.robot_path.back().x_m, 165.0, 1e-9) << r.algorithm << " reaches the end";
        EXPECT_LT(r.posterior_final, r.posterior_final_without_robot) << r.algorithm;
      }
      if (std::string(channel) == kLossy) {
        EXPECT_GT(r.ledger.frames_lost, 0) << r.algorithm;
      }
    }
  }
}

TEST(Network, SameSeedSameReportDifferentSeedDifferentLedger) {
  const Scenario a = with_channel(kLossy);
  const std::string first = to_json(run_network(a, Algorithm::kAdaptive, wire::cdr_size));
  const std::string second = to_json(run_network(a, Algorithm::kAdaptive, wire::cdr_size));
  EXPECT_EQ(first, second);
  Scenario b = a;
  b.seed = 8;
  const RunRecord other = run_network_one(b, Algorithm::kAdaptive, {}, wire::cdr_size);
  const auto j = nlohmann::json::parse(first);
  EXPECT_NE(j["runs"][0]["ledger"]["frames_lost"].get<long long>(), other.ledger.frames_lost);
}

TEST(Network, LedgerCountsAirtimeOfEveryFrame) {
  // Without loss, every frame's time on air is in the simulated time: 300 b/s is slow.
  const RunRecord r = run_network_one(with_channel(kModem), Algorithm::kDepth, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "ok") << r.message;
  const double airtime_s = r.ledger.bytes_sent * 8.0 / 300.0;
  EXPECT_GE(r.sim_time_converged_s, 0.99 * airtime_s);  // one modem talks at a time on the token
  EXPECT_EQ(r.ledger.frames_lost, 0);
  const auto& by_type = r.ledger_breakdown["by_type"];
  EXPECT_TRUE(by_type.contains("DepthUpdate"));
}

TEST(Network, PositionsReachThePlannerOverSeveralHops) {
  // 20 m range: each sensor hears only its neighbours; the shore planner only sensor 1.
  const Scenario s = with_channel("channel: {range_m: 20}");
  const RunRecord r = run_network_one(s, Algorithm::kVoronoi, {}, wire::cdr_size);
  ASSERT_EQ(r.status, "ok") << r.message;
  const auto& reports = r.ledger_breakdown["by_type"]["PositionReport"];
  EXPECT_GE(reports["frames_sent"].get<long long>(), 10);  // one hop per sensor at least
  EXPECT_FALSE(r.robot_path.empty());
}

TEST(Network, DisconnectedNetworkEndsWithAClearStatus) {
  // 10 m range with 15 m spacing: nobody hears anybody; the run must end, not hang or crash.
  // Each sensor re-links past the ones it cannot reach (docs/faults.md) and says so.
  const RunRecord r = run_network_one(with_channel("channel: {range_m: 10}"), Algorithm::kDepth, {}, wire::cdr_size);
  EXPECT_EQ(r.status, "degraded");
  EXPECT_NE(r.message.find("out of range or silent"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("sensor"), std::string::npos) << r.message;
}

/// A foreign node on the medium broadcasting malformed samples.
class HostileAgent : public Agent {
 public:
  NodeId id() const override { return 0x7000; }
  Point position(SimTime) const override { return {70.0, 5.0}; }
  void on_start(AgentContext& ctx) override { ctx.set_timer(1, 0.0); }
  void on_frame(const Frame&, AgentContext&) override {}
  void on_timer(std::uint32_t, AgentContext& ctx) override {
    if (++sent_ > 20) return;
    DepthUpdate bad;
    bad.token_to = 5;
    bad.entries = {{4, 60000}, {999, 100}};  // a depth of 600 m, an unknown id
    ctx.send(Frame{id(), kBroadcast, static_cast<std::uint16_t>(sent_), bad}, Phase::kSetup);
    Frame spoof{id(), kBroadcast, static_cast<std::uint16_t>(sent_), bad};
    ctx.send(spoof, Phase::kSetup);
    ctx.set_timer(1, 3.0);
  }
  bool done() const override { return sent_ > 20; }

 private:
  int sent_ = 0;
};

TEST(Network, MalformedFramesAreRejectedAndCounted) {
  const Scenario s = with_channel(kModem);
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan =
      NetworkPlan::make(protocol_config(s), objective, Protocol::kDepth, s.layout, true, wire::cdr_size);
  NetworkSimulator sim(AcousticChannel(*s.channel, s.seed), wire::cdr_size);
  std::vector<SensorAgent*> sensors;
  for (size_t i = 0; i < plan.sensor_count(); ++i) {
    sensors.push_back(static_cast<SensorAgent*>(&sim.add_agent(std::make_unique<SensorAgent>(plan, i))));
  }
  sim.add_agent(std::make_unique<HostileAgent>());
  const SimResult res = sim.run();
  EXPECT_TRUE(res.all_done) << res.reason;
  int rejected = 0;
  for (const SensorAgent* a : sensors) {
    rejected += a->rejected();
    EXPECT_LE(a->known_depth(3), 30.0);  // no 600 m depth got in
    EXPECT_FALSE(a->failed());
  }
  EXPECT_GT(rejected, 0);
  EXPECT_TRUE(sensors.back()->controller_finished());
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

TEST(Network, NoChannelSectionMeansTheDefaultModem) {
  // Regression: the retry timeout once ignored the defaults and fired before a frame was on air.
  const RunRecord r = run_network_one(with_channel(""), Algorithm::kAdaptive, {}, wire::cdr_size);
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.sim_time_s, r.ledger.bytes_sent * 8.0 / 300.0 * 0.5);  // 300 b/s airtime is in it
}

TEST(Network, AdaptiveFinishesUnderTenPercentLossForEverySeed) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Scenario s = with_channel(kLossy);
    s.seed = seed;
    const RunRecord r = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size);
    EXPECT_EQ(r.status, "ok") << "seed " << seed << ": " << r.message;
    EXPECT_NEAR(r.robot_path.back().x_m, 165.0, 1e-9) << "seed " << seed;
    EXPECT_GT(r.ledger.frames_lost, 0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

TEST(Network, IdealEqualityHoldsWithoutGivenRobotEnds) {
  const Scenario s = parse_scenario(R"(
sensors: {spacing_m: 15, depths_m: [12, 10, 14, 10, 16, 10]}
robot_waypoints: {per_gap: 2}
channel: {ideal: true}
)",
                                    "test");
  const auto& l = s.layout;
  const RunRecord net_a = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord ref_a = run_adaptive_path(s);
  expect_same_outcome(net_a, ref_a);
  EXPECT_EQ(net_a.robot_path.front().x_m, ref_a.robot_path.front().x_m);
  EXPECT_EQ(net_a.robot_path.front().z_m, ref_a.robot_path.front().z_m);
  EXPECT_DOUBLE_EQ(net_a.path_length_m, ref_a.path_length_m);
  const RunRecord net_v = run_network_one(s, Algorithm::kVoronoi, {}, wire::cdr_size);
  const RunRecord ref_v = run_voronoi(s, l.sensors, l.sensor_ids);
  expect_same_outcome(net_v, ref_v);
  EXPECT_NEAR(net_v.path_length_m, ref_v.path_length_m, 0.2);  // the plan crosses the wire in dm / cm
  expect_same_outcome(run_network_one(s, Algorithm::kTanBug, {}, wire::cdr_size),
                      run_tanbug(s, l.sensors, l.sensor_ids));
}

TEST(Network, ASingleSensorNetworkRunsAndStops) {
  const Scenario s = parse_scenario(
      "sensors: {spacing_m: 15, depths_m: [10]}\nrobot_waypoints: {per_gap: 0}\n"
      "adaptive: {max_iterations: 500, min_iterations: 400}\nchannel: {range_m: 40}\n",
      "test");
  const RunRecord r = run_network_one(s, Algorithm::kDepth, {}, wire::cdr_size);
  EXPECT_EQ(r.status, "ok") << r.message;
  EXPECT_GE(r.iterations, 400);
  EXPECT_EQ(r.iterations, run_depth(s).iterations);
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

/// Hosts every node behind its own AgentHost, as the node processes do, and reaches them through
/// the step transport: the lock-step replay the channel emulator uses over DDS.
struct LoopbackNodes {
  explicit LoopbackNodes(const NetworkPlan& plan) : plan(plan), nodes(make_nodes(plan)) {
    auto host = [&](Agent& a) {
      hosts.push_back(std::make_unique<AgentHost>(a));
      transports.push_back(std::make_unique<LoopbackTransport>(*hosts.back()));
      by_id.emplace_back(a.id(), transports.back().get());
      agents.emplace_back(a.id(), &a);
    };
    for (auto& s : nodes.sensors) host(*s);
    if (nodes.planner) host(*nodes.planner);
    if (nodes.robot) host(*nodes.robot);
    remote.transport = [this](NodeId id) -> StepTransport& {
      for (auto& [k, t] : by_id)
        if (k == id) return *t;
      throw std::runtime_error("no node");
    };
    remote.initial_motion = [this](NodeId id) {
      for (auto& [k, a] : agents)
        if (k == id) return a->motion();
      throw std::runtime_error("no node");
    };
    remote.reports = [this](std::vector<SensorReport>& s, std::optional<RobotReport>& r,
                            std::optional<PlannerReport>& p) {
      for (auto& a : nodes.sensors) s.push_back(report_of(*a, this->plan));
      if (nodes.robot) r = report_of(*nodes.robot);
      if (nodes.planner) p = report_of(*nodes.planner);
    };
  }
  const NetworkPlan& plan;
  NetworkNodes nodes;
  std::vector<std::unique_ptr<AgentHost>> hosts;
  std::vector<std::unique_ptr<LoopbackTransport>> transports;
  std::vector<std::pair<NodeId, StepTransport*>> by_id;
  std::vector<std::pair<NodeId, Agent*>> agents;
  RemoteNodes remote;
};

TEST(Remote, LockStepReplayThroughHostsEqualsTheInProcessRun) {
  for (Algorithm a : {Algorithm::kDepth, Algorithm::kVoronoi, Algorithm::kTanBug, Algorithm::kAdaptive}) {
    const Scenario s = with_channel(kLossy);
    const SensingObjective objective(s.column, s.covariance);
    const NetworkPlan plan = make_run_plan(s, objective, a, {}, wire::cdr_size);  // the nodes' own copy of the plan
    LoopbackNodes loop(plan);
    const RunRecord remote = run_network_one(s, a, {}, wire::cdr_size, &loop.remote);
    const RunRecord local = run_network_one(s, a, {}, wire::cdr_size);
    Report ra, rb;
    ra.runs = {remote};
    rb.runs = {local};
    EXPECT_EQ(to_json(ra), to_json(rb)) << to_string(a);
  }
}

/// The lookahead windows (issue 10 item 2): the loopback hosts step as soon as a window releases
/// them, ahead of the simulator, exactly as the node processes do; every algorithm and schedule,
/// with loss, must give the in-process record to the bit, and the windows must hold many steps.
TEST(Remote, LookaheadWindowsEqualTheInProcessRunForEveryAlgorithmAndSchedule) {
  struct Case {
    Algorithm algorithm;
    const char* extra;
  };
  const Case cases[] = {{Algorithm::kDepth, ""},
                        {Algorithm::kVoronoi, ""},
                        {Algorithm::kTanBug, ""},
                        {Algorithm::kAdaptive, ""},
                        {Algorithm::kAdaptive, "adaptive: {schedule: synchronous}"},
                        {Algorithm::kAdaptive, "adaptive: {schedule: parallel}"},
                        {Algorithm::kDepth, "adaptive: {schedule: parallel}"}};
  for (const Case& c : cases) {
    for (const char* channel : {kLossy, kModem}) {
      const Scenario s = with_channel(channel, c.extra);
      const SensingObjective objective(s.column, s.covariance);
      const NetworkPlan plan = make_run_plan(s, objective, c.algorithm, {}, wire::cdr_size);
      LoopbackNodes loop(plan);
      RemoteNodes::ClockStats clock;
      loop.remote.clock = &clock;
      const RunRecord remote = run_network_one(s, c.algorithm, {}, wire::cdr_size, &loop.remote);
      const RunRecord local = run_network_one(s, c.algorithm, {}, wire::cdr_size);
      Report ra, rb;
      ra.runs = {remote};
      rb.runs = {local};
      const std::string what = to_string(c.algorithm) + " " + c.extra + " " + channel;
      ASSERT_EQ(remote.status, "ok") << what << ": " << remote.message;
      EXPECT_EQ(to_json(ra), to_json(rb)) << what;
      // Many nodes step per window: the sensors' protocols 1.8-3.6 on these 10 sensors; VORONOI and
      // TANBUG, where the robot talks to one sensor at a time, little more than their start windows.
      const double occupancy = static_cast<double>(clock.steps) / static_cast<double>(clock.windows);
      const bool robot_driven = c.algorithm == Algorithm::kTanBug || c.algorithm == Algorithm::kVoronoi;
      EXPECT_GT(occupancy, robot_driven ? 1.02 : 1.5) << what;
      std::printf("%-8s %-34s %-5s %5llu steps in %5llu windows: occupancy %.2f\n", to_string(c.algorithm).c_str(),
                  c.extra, channel == kLossy ? "lossy" : "modem", static_cast<unsigned long long>(clock.steps),
                  static_cast<unsigned long long>(clock.windows), occupancy);
    }
  }
}

TEST(Remote, OneStepAtATimeStillEqualsTheInProcessRun) {
  const Scenario s = with_channel(kLossy);
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  LoopbackNodes loop(plan);
  loop.remote.lookahead = false;
  RemoteNodes::ClockStats clock;
  loop.remote.clock = &clock;
  Report ra, rb;
  ra.runs = {run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size, &loop.remote)};
  rb.runs = {run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size)};
  EXPECT_EQ(to_json(ra), to_json(rb));
  EXPECT_EQ(clock.windows, 0u);  // no windows were opened
}

TEST(Remote, MissingReportMarksTheRunFailed) {
  const Scenario s = with_channel(kModem);
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kDepth, {}, wire::cdr_size);
  LoopbackNodes loop(plan);
  loop.remote.reports = [&](std::vector<SensorReport>& out, std::optional<RobotReport>&,
                            std::optional<PlannerReport>&) {
    for (size_t i = 0; i < loop.nodes.sensors.size(); ++i) {
      if (i != 3) out.push_back(report_of(*loop.nodes.sensors[i], plan));  // sensor 4's process died
    }
  };
  const RunRecord r = run_network_one(s, Algorithm::kDepth, {}, wire::cdr_size, &loop.remote);
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.message.find("sensor 4 did not report"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

/// Beyond the default wire's 6553.5 m (issue 10): ten sensors at x = 6 500 … 6 635 m on a small
/// grid, the robot from 6 490 to 6 650 m. The default decimetres refuse the layout; with
/// `channel.x_quantum_m: 0.2` every position crosses the wire in 0.2 m quanta (32 450 … 33 250).
Scenario beyond_decimetres(const std::string& channel) {
  std::string positions;
  for (int i = 0; i < 10; ++i) positions += (i ? ", " : "") + ("{x_m: " + std::to_string(6500 + 15 * i) + ", z_m: 10}");
  return parse_scenario("seed: 7\nwater_column: {x_min_m: 6490, x_max_m: 6655}\nsensors: {positions: [" + positions +
                            "]}\nrobot_waypoints: {per_gap: 3, depths_m: 10}\n"
                            "robot: {start: {x_m: 6490, z_m: 10}, end: {x_m: 6650, z_m: 10}}\n" +
                            channel,
                        "test");
}

TEST(Network, BeyondTheDecimetreWireTheDefaultQuantumIsRefusedACoarserOneRuns) {
  try {
    beyond_decimetres("channel: {ideal: true}");
    ADD_FAILURE() << "a layout beyond 6553.5 m was accepted with decimetres";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("channel.x_quantum_m"), std::string::npos) << e.what();
  }
  // On the ideal channel the protocols give the reference's results, as with decimetres.
  const Scenario s = beyond_decimetres("channel: {ideal: true, x_quantum_m: 0.2}");
  const auto& l = s.layout;
  expect_same_outcome(run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size), run_adaptive_path(s));
  expect_same_outcome(run_network_one(s, Algorithm::kDepth, {}, wire::cdr_size), run_depth(s));
  const RunRecord voronoi = run_network_one(s, Algorithm::kVoronoi, {}, wire::cdr_size);
  expect_same_outcome(voronoi, run_voronoi(s, l.sensors, l.sensor_ids));
  // The planner decoded the sensors' positions beyond 6553.5 m (none saturated at the old bound):
  // its sensing points span the layout, each within half a quantum of the reference's.
  ASSERT_FALSE(voronoi.sensing_points.empty());
  EXPECT_GT(voronoi.sensing_points.back().x_m, 6600.0);
  expect_same_outcome(run_network_one(s, Algorithm::kTanBug, {}, wire::cdr_size),
                      run_tanbug(s, l.sensors, l.sensor_ids));
}

TEST(Remote, LockStepReplayEqualsTheInProcessRunBeyondTheDecimetreWire) {
  // The nodes build their own plan from the scenario, so they quantize x as the simulator does:
  // every algorithm, with loss, over CDR and packed frames.
  for (const char* codec : {"cdr", "packed"}) {
    const Scenario s = beyond_decimetres(
        std::string("channel: {range_m: 40, x_quantum_m: 0.2, loss: {model: fixed, probability: 0.1}, codec: ") +
        codec + "}");
    for (Algorithm a : {Algorithm::kDepth, Algorithm::kVoronoi, Algorithm::kTanBug, Algorithm::kAdaptive}) {
      const SensingObjective objective(s.column, s.covariance);
      const NetworkPlan plan = make_run_plan(s, objective, a, {}, wire::cdr_size);
      EXPECT_EQ(plan.x_quantum_m(), 0.2);
      LoopbackNodes loop(plan);
      const RunRecord remote = run_network_one(s, a, {}, wire::cdr_size, &loop.remote);
      const RunRecord local = run_network_one(s, a, {}, wire::cdr_size);
      ASSERT_EQ(local.status, "ok") << codec << " " << to_string(a) << ": " << local.message;
      if (a != Algorithm::kDepth) {
        EXPECT_NEAR(local.robot_path.back().x_m, 6650.0, 1e-9) << to_string(a);
      }
      Report ra, rb;
      ra.runs = {remote};
      rb.runs = {local};
      EXPECT_EQ(to_json(ra), to_json(rb)) << codec << " " << to_string(a);
    }
  }
}

}  // namespace
}  // namespace aquapath::core
