// The parallel schedule over the simulated channel: bit-identical to the reference on an ideal
// channel (both codecs), zero collisions by construction on a lossless modem, completion with
// loss, a slot plan that does not grow with the network, the packed codec on the air, and
// hostile frames refused without a change of state.

#include <gtest/gtest.h>

#include "core/protocols/agents.h"
#include "core/run/network_runner.h"
#include "core/run/runner.h"
#include "idl/wire.h"

namespace aquapath::core {
namespace {

Scenario parallel_scenario(const std::string& channel_yaml, int sensors = 10, const std::string& extra = "") {
  std::string depths;
  for (int i = 0; i < sensors; ++i) depths += (i ? ", " : "") + std::string("10");
  return parse_scenario("seed: 7\nsensors: {spacing_m: 15, depths_m: [" + depths +
                            "]}\nrobot_waypoints: {per_gap: 3, depths_m: 10}\n"
                            "robot: {start: {x_m: 0, z_m: 10}, end: {x_m: " +
                            std::to_string(15 * (sensors + 1)) + ", z_m: 10}}\nadaptive: {schedule: parallel" + extra +
                            "}\n" + channel_yaml + "\n",
                        "test");
}

const char* kIdeal = "channel: {ideal: true}";
const char* kIdealPacked = "channel: {ideal: true, codec: packed}";
const char* kModem = "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40}";
const char* kPacked =
    "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40, codec: packed}";

void expect_same_layout(const RunRecord& net, const RunRecord& ref) {
  ASSERT_EQ(net.status, "ok") << net.message;
  EXPECT_EQ(net.schedule, "parallel");
  EXPECT_EQ(net.iterations, ref.iterations);
  EXPECT_EQ(net.rounds_to_quiet, ref.rounds_to_quiet);
  EXPECT_EQ(net.sensor_rounds_to_quiet, ref.sensor_rounds_to_quiet);
  EXPECT_EQ(net.converged, ref.converged);
  ASSERT_EQ(net.sensors.size(), ref.sensors.size());
  for (size_t i = 0; i < ref.sensors.size(); ++i) EXPECT_EQ(net.sensors[i].z_m, ref.sensors[i].z_m) << "sensor " << i;
  ASSERT_EQ(net.sensing_points.size(), ref.sensing_points.size());
  for (size_t i = 0; i < ref.sensing_points.size(); ++i)
    EXPECT_EQ(net.sensing_points[i].z_m, ref.sensing_points[i].z_m);
  EXPECT_EQ(net.posterior_final, ref.posterior_final);
}

TEST(ParallelNetwork, IdealChannelEqualsReferenceExactlyWithBothCodecs) {
  for (const char* channel : {kIdeal, kIdealPacked}) {
    const Scenario s = parallel_scenario(channel);
    SCOPED_TRACE(channel);
    expect_same_layout(run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size), run_adaptive_path(s));
    expect_same_layout(run_network_one(s, Algorithm::kDepth, {}, wire::cdr_size), run_depth(s));
  }
}

TEST(ParallelNetwork, NoCollisionsOnALosslessModemByConstruction) {
  for (const char* channel : {kModem, kPacked}) {
    for (Algorithm a : {Algorithm::kDepth, Algorithm::kAdaptive}) {
      const RunRecord r = run_network_one(parallel_scenario(channel), a, {}, wire::cdr_size);
      SCOPED_TRACE(std::string(channel) + " " + to_string(a));
      ASSERT_EQ(r.status, "ok") << r.message;
      EXPECT_GT(r.ledger.frames_delivered, 0);
      EXPECT_EQ(r.ledger.frames_collided, 0);
      EXPECT_TRUE(r.converged);
    }
  }
}

TEST(ParallelNetwork, SlotsDependOnRangeAndSpacingNotOnTheNetworkSize) {
  for (int n : {10, 50, 200}) {
    const Scenario s = parallel_scenario(kPacked, n);
    const SensingObjective objective(s.column, s.covariance);
    const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kDepth, {}, wire::cdr_size);
    // 15 m apart, a colour every 30 m, 2·40 m of exclusion: three slots whatever N.
    EXPECT_EQ(plan.tdma.slots, 3u) << n;
    for (size_t a = 0; a < plan.sensor_count(); ++a) {
      for (size_t b = a + 1; b < plan.sensor_count(); ++b) {
        if (a % 2 == b % 2 && plan.tdma.slot[a] == plan.tdma.slot[b]) {
          EXPECT_GT(std::abs(plan.initial.sensors[a].x_m - plan.initial.sensors[b].x_m), 2.0 * 40.0) << a << " " << b;
        }
      }
    }
    // A slot holds the largest frame's air time, the propagation over the range and the guard.
    EXPECT_GT(plan.tdma.slot_s, 40.0 / 1500.0 + s.adaptive.slot_guard_s);
  }
}

TEST(ParallelNetwork, FinishesWithTenPercentLoss) {
  for (int seed = 1; seed <= 5; ++seed) {
    Scenario s = parallel_scenario(
        "channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40, codec: packed, "
        "loss: {model: fixed, probability: 0.1}}");
    s.seed = static_cast<std::uint64_t>(seed);
    const RunRecord r = run_network_one(s, Algorithm::kAdaptive, {}, wire::cdr_size);
    EXPECT_EQ(r.status, "ok") << "seed " << seed << ": " << r.message;
    EXPECT_GT(r.ledger.frames_lost, 0) << seed;
    // The lossless run's posterior is 0.673; lost news makes a few sensors settle elsewhere.
    EXPECT_LT(r.posterior_final, 0.69) << seed;
  }
}

TEST(ParallelNetwork, PackedCodecCarriesFewerBytesAndTheSameKindOfResult) {
  const RunRecord cdr = run_network_one(parallel_scenario(kModem), Algorithm::kAdaptive, {}, wire::cdr_size);
  const RunRecord packed = run_network_one(parallel_scenario(kPacked), Algorithm::kAdaptive, {}, wire::cdr_size);
  ASSERT_EQ(packed.status, "ok") << packed.message;
  EXPECT_LT(packed.ledger.bytes_sent * 2, cdr.ledger.bytes_sent);
  EXPECT_LT(packed.sim_time_s, cdr.sim_time_s);
  EXPECT_NEAR(packed.posterior_final, cdr.posterior_final, 0.005);
}

TEST(ParallelNetwork, HostileFramesAreCountedAndChangeNothing) {
  const Scenario s = parallel_scenario(kModem);
  const SensingObjective objective(s.column, s.covariance);
  const NetworkPlan plan = make_run_plan(s, objective, Algorithm::kAdaptive, {}, wire::cdr_size);
  ParallelSensorAgent agent(plan, 4);
  struct NullContext : AgentContext {
    SimTime now() const override { return 0.0; }
    void send(const Frame&, Phase) override { ++sent; }
    void set_timer(std::uint32_t, SimTime) override {}
    void cancel_timer(std::uint32_t) override {}
    void send_surface(const Frame&) override {}
    int sent = 0;
  } ctx;
  auto depths = [&] {
    std::vector<double> d;
    for (size_t k = 0; k < plan.initial.node_count(); ++k) d.push_back(agent.logic().depth(k));
    return d;
  };
  const std::vector<double> before = depths();
  DepthUpdate token;  // a sequential token on a parallel network
  token.phase = 0;
  token.entries = {{4, 2500}};
  DepthUpdate deep;  // deeper than the water
  deep.phase = 5;
  deep.entries = {{4, 9999}};
  DepthUpdate ghost;  // a sensor that does not exist
  ghost.phase = 5;
  ghost.entries = {{77, 100}};
  const Frame frames[] = {{4, kBroadcast, 1, token},           {4, kBroadcast, 2, deep},
                          {4, kBroadcast, 3, ghost},           {99, kBroadcast, 4, deep},
                          {kRobotId, 5, 5, RobotQuery{7, {}}}, {4, 5, 6, Ack{1}},
                          {4, kRobotId, 7, WaypointHandoff{}}};
  for (const Frame& f : frames) agent.on_frame(f, ctx);
  EXPECT_EQ(agent.rejected(), 7);
  EXPECT_EQ(depths(), before);
  EXPECT_EQ(ctx.sent, 0);
  EXPECT_EQ(agent.logic().known_state(3), QuietState::kActive);
}

}  // namespace
}  // namespace aquapath::core
