// The discrete-event network simulator over the acoustic channel. Simulated time makes the timing
// exact: expected times are computed with the same floating-point operations, in the same order,
// as netsim.h states ((start + airtime) + delay), and compared with EXPECT_EQ.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/net/netsim.h"

namespace aquapath::core {
namespace {

constexpr std::size_t kPayloadBytes = 30;
// 30 payload + 8 overhead bytes at 300 b/s.
const double kAirtime_s = 38 * 8 / 300.0;

/// A node at a fixed position whose behaviour the test scripts; it records what it receives.
class ScriptAgent : public Agent {
 public:
  struct Received {
    SimTime time_s;
    Frame frame;
  };

  ScriptAgent(NodeId id, Point position) : id_(id), position_(position) {}

  NodeId id() const override { return id_; }
  Point position(SimTime) const override { return position_; }
  void on_start(AgentContext& ctx) override {
    if (start) start(ctx);
  }
  void on_frame(const Frame& frame, AgentContext& ctx) override {
    received.push_back({ctx.now(), frame});
    if (trace)
      trace->push_back(std::to_string(id_) + " frame " + std::to_string(frame.src) + "/" + std::to_string(frame.seq) +
                       " @" + std::to_string(ctx.now()));
    if (frame_hook) frame_hook(frame, ctx);
  }
  void on_timer(std::uint32_t id, AgentContext& ctx) override {
    fired.push_back({ctx.now(), id});
    if (trace)
      trace->push_back(std::to_string(id_) + " timer " + std::to_string(id) + " @" + std::to_string(ctx.now()));
    if (timer_hook) timer_hook(id, ctx);
  }
  bool done() const override { return is_done; }

  std::function<void(AgentContext&)> start;
  std::function<void(const Frame&, AgentContext&)> frame_hook;
  std::function<void(std::uint32_t, AgentContext&)> timer_hook;
  std::vector<Received> received;
  std::vector<std::pair<SimTime, std::uint32_t>> fired;
  std::vector<std::string>* trace = nullptr;
  bool is_done = true;

 private:
  NodeId id_;
  Point position_;
};

Frame ack(NodeId dst, std::uint16_t seq) {
  Frame f;
  f.dst = dst;
  f.seq = seq;
  f.payload = Ack{seq};
  return f;
}

NetworkSimulator make_sim(const ChannelConfig& config, std::uint64_t seed = 1, SimOptions options = {}) {
  return NetworkSimulator(
      AcousticChannel(config, seed), [](const Frame&) { return kPayloadBytes; }, options);
}

TEST(NetSim, ArrivalIsSendTimePlusAirtimePlusDelay) {
  // ns-3 uan style: 30 + 8 bytes at 300 b/s over 30 m at 1500 m/s.
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), b(2, {30, 10});
  a.start = [](AgentContext& ctx) { ctx.send(ack(2, 7), Phase::kSetup); };
  sim.add_agent(&a);
  sim.add_agent(&b);
  const SimResult r = sim.run();
  ASSERT_EQ(b.received.size(), 1u);
  EXPECT_EQ(b.received[0].time_s, 38 * 8 / 300.0 + 30 / 1500.0);
  EXPECT_NEAR(b.received[0].time_s, 1.0133333333333334 + 0.02, 1e-12);
  EXPECT_EQ(b.received[0].frame.src, 1);  // stamped by the modem
  EXPECT_EQ(b.received[0].frame.seq, 7);
  EXPECT_TRUE(a.received.empty());
  const LedgerTotals t = sim.ledger().totals();
  EXPECT_EQ(t.bytes_sent, 38);
  EXPECT_EQ(t.frames_sent, 1);
  EXPECT_EQ(t.frames_delivered, 1);
  EXPECT_EQ(t.frames_lost + t.frames_collided, 0);
  EXPECT_EQ(r.reason, kEndAllDone);
  EXPECT_EQ(r.end_time_s, b.received[0].time_s);
}

TEST(NetSim, ArrivalAfterALaterSend) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), b(2, {0, 40});  // 30 m straight down
  a.is_done = false;
  a.start = [](AgentContext& ctx) { ctx.set_timer(1, 5.25); };
  a.timer_hook = [&a](std::uint32_t, AgentContext& ctx) {
    ctx.send(ack(2, 1), Phase::kTraversal);
    a.is_done = true;
  };
  sim.add_agent(&a);
  sim.add_agent(&b);
  sim.run();
  ASSERT_EQ(b.received.size(), 1u);
  EXPECT_EQ(b.received[0].time_s, (5.25 + kAirtime_s) + 30 / 1500.0);
}

TEST(NetSim, OneModemQueuesFramesBackToBack) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), b(2, {30, 10});
  a.is_done = false;
  a.start = [](AgentContext& ctx) {
    ctx.send(ack(2, 1), Phase::kSetup);
    ctx.send(ack(2, 2), Phase::kSetup);  // waits for the first
    ctx.set_timer(1, 0.5);               // the third is sent while the second waits
  };
  a.timer_hook = [&a](std::uint32_t, AgentContext& ctx) {
    ctx.send(ack(2, 3), Phase::kSetup);
    a.is_done = true;
  };
  sim.add_agent(&a);
  sim.add_agent(&b);
  sim.run();
  ASSERT_EQ(b.received.size(), 3u);
  const double delay_s = 30 / 1500.0;
  const double start2_s = 0.0 + kAirtime_s;
  const double start3_s = start2_s + kAirtime_s;
  EXPECT_EQ(b.received[0].time_s, kAirtime_s + delay_s);
  EXPECT_EQ(b.received[1].time_s, (start2_s + kAirtime_s) + delay_s);
  EXPECT_EQ(b.received[2].time_s, (start3_s + kAirtime_s) + delay_s);
  EXPECT_EQ(b.received[1].frame.seq, 2);
  EXPECT_EQ(b.received[2].frame.seq, 3);
  EXPECT_EQ(sim.ledger().totals().frames_collided, 0);  // back to back touches, never overlaps
  EXPECT_EQ(sim.ledger().totals().frames_delivered, 3);
}

/// Senders A (x = 0) and B (x = 60) both reach R (x = 30) but not each other; B sends `offset_s`
/// after A. Returns R's receptions; `ledger` gets the totals.
std::vector<ScriptAgent::Received> two_senders(double offset_s, LedgerTotals* ledger) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), r(2, {30, 10}), b(3, {60, 10});
  a.start = [](AgentContext& ctx) { ctx.send(ack(2, 1), Phase::kSetup); };
  b.is_done = false;
  b.start = [offset_s](AgentContext& ctx) { ctx.set_timer(1, offset_s); };
  b.timer_hook = [&b](std::uint32_t, AgentContext& ctx) {
    ctx.send(ack(2, 2), Phase::kSetup);
    b.is_done = true;
  };
  sim.add_agent(&a);
  sim.add_agent(&r);
  sim.add_agent(&b);
  sim.run();
  *ledger = sim.ledger().totals();
  return r.received;
}

TEST(NetSim, OverlappingReceptionsBothCollide) {
  LedgerTotals t;
  EXPECT_TRUE(two_senders(0.0, &t).empty());  // simultaneous
  EXPECT_EQ(t.frames_collided, 2);
  EXPECT_EQ(t.frames_delivered, 0);
  EXPECT_TRUE(two_senders(1.0, &t).empty());  // B starts 1.0 s into A's 1.013 s frame
  EXPECT_EQ(t.frames_collided, 2);
  EXPECT_EQ(t.frames_sent, 2);
}

TEST(NetSim, ReceptionsThatDoNotOverlapBothArrive) {
  LedgerTotals t;
  EXPECT_EQ(two_senders(1.5, &t).size(), 2u);
  EXPECT_EQ(t.frames_delivered, 2);
  EXPECT_EQ(t.frames_collided, 0);
  // Touching: B starts exactly when A's frame ends (same distance, so R hears them end to end).
  EXPECT_EQ(two_senders(kAirtime_s, &t).size(), 2u);
  EXPECT_EQ(t.frames_collided, 0);
}

TEST(NetSim, FramesForOthersStillCollide) {
  // A → R and B → C at once; R hears B's frame (not addressed to it), which spoils A's.
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), r(2, {30, 10}), b(3, {60, 10}), c(4, {90, 10});
  a.start = [](AgentContext& ctx) { ctx.send(ack(2, 1), Phase::kSetup); };
  b.start = [](AgentContext& ctx) { ctx.send(ack(4, 2), Phase::kSetup); };
  for (ScriptAgent* x : {&a, &r, &b, &c}) sim.add_agent(x);
  sim.run();
  EXPECT_TRUE(r.received.empty());
  ASSERT_EQ(c.received.size(), 1u);
  const LedgerTotals t = sim.ledger().totals();
  EXPECT_EQ(t.frames_collided, 1);  // only R's intended reception counts
  EXPECT_EQ(t.frames_delivered, 1);
  EXPECT_EQ(sim.ledger().node_totals(2).frames_collided, 1);
}

TEST(NetSim, OutOfRangeIsNeverDelivered) {
  NetworkSimulator sim = make_sim(ChannelConfig{});  // range 40 m
  ScriptAgent a(1, {0, 10}), far(2, {50, 10}), edge(3, {0, 50});
  a.start = [](AgentContext& ctx) {
    ctx.send(ack(2, 1), Phase::kSetup);           // addressed, out of range: lost
    ctx.send(ack(kBroadcast, 2), Phase::kSetup);  // broadcast: far hears nothing, edge (40 m) does
  };
  for (ScriptAgent* x : {&a, &far, &edge}) sim.add_agent(x);
  sim.run();
  EXPECT_TRUE(far.received.empty());
  ASSERT_EQ(edge.received.size(), 1u);
  EXPECT_EQ(edge.received[0].frame.seq, 2);
  EXPECT_EQ(sim.ledger().node_totals(2).frames_lost, 1);
  EXPECT_EQ(sim.ledger().totals().frames_lost, 1);  // the broadcast is not a loss at `far`
  EXPECT_EQ(sim.ledger().totals().frames_delivered, 1);
  EXPECT_EQ(sim.ledger().totals().frames_sent, 2);
}

TEST(NetSim, HalfDuplexLosesWhatArrivesWhileTransmitting) {
  // A → R at t = 0; R → A at t = 0.5, while A's frame is still arriving at R ([0.02, 1.033]) and
  // A is still transmitting ([0, 1.013]): both frames are lost to half duplex.
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), r(2, {30, 10});
  a.start = [](AgentContext& ctx) { ctx.send(ack(2, 1), Phase::kSetup); };
  r.is_done = false;
  r.start = [](AgentContext& ctx) { ctx.set_timer(1, 0.5); };
  r.timer_hook = [&r](std::uint32_t, AgentContext& ctx) {
    ctx.send(ack(1, 2), Phase::kSetup);
    r.is_done = true;
  };
  sim.add_agent(&a);
  sim.add_agent(&r);
  sim.run();
  EXPECT_TRUE(a.received.empty());
  EXPECT_TRUE(r.received.empty());
  EXPECT_EQ(sim.ledger().totals().frames_collided, 2);
  EXPECT_EQ(sim.ledger().node_totals(1).frames_collided, 1);
  EXPECT_EQ(sim.ledger().node_totals(2).frames_collided, 1);
}

TEST(NetSim, ReplyAfterReceptionIsNotHalfDuplex) {
  // A ping-pong: the reply starts when the frame has been received, so nothing is lost.
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), r(2, {30, 10});
  a.start = [](AgentContext& ctx) { ctx.send(ack(2, 1), Phase::kSetup); };
  r.frame_hook = [](const Frame& f, AgentContext& ctx) { ctx.send(ack(f.src, 2), Phase::kSetup); };
  sim.add_agent(&a);
  sim.add_agent(&r);
  sim.run();
  ASSERT_EQ(a.received.size(), 1u);
  const double first_s = kAirtime_s + 0.02;
  EXPECT_EQ(a.received[0].time_s, (first_s + kAirtime_s) + 0.02);
}

TEST(NetSim, FixedLossWithinBinomialBounds) {
  // 2000 frames, p = 0.3: mean 600, σ = sqrt(2000·0.3·0.7) ≈ 20.5; accept mean ± 4σ.
  ChannelConfig c;
  c.loss = LossModel::kFixed;
  c.loss_probability = 0.3;
  NetworkSimulator sim = make_sim(c, 2024);
  ScriptAgent a(1, {0, 10}), b(2, {30, 10});
  const int n = 2000;
  a.start = [n](AgentContext& ctx) {
    for (int i = 0; i < n; ++i) ctx.send(ack(2, static_cast<std::uint16_t>(i)), Phase::kSetup);
  };
  sim.add_agent(&a);
  sim.add_agent(&b);
  sim.run();
  const LedgerTotals t = sim.ledger().totals();
  const double sigma = std::sqrt(n * 0.3 * 0.7);
  EXPECT_NEAR(static_cast<double>(t.frames_lost), n * 0.3, 4 * sigma);
  EXPECT_EQ(t.frames_lost + t.frames_delivered, n);
  EXPECT_EQ(t.frames_collided, 0);
  EXPECT_EQ(static_cast<long long>(b.received.size()), t.frames_delivered);
  EXPECT_EQ(t.frames_sent, n);
  EXPECT_EQ(t.bytes_sent, 38LL * n);
}

TEST(NetSim, SnrLossGrowsWithDistance) {
  // 50 % loss at 1 km (source level chosen so); receivers at 100 m, 1 km and 5 km.
  ChannelConfig c;
  c.loss = LossModel::kSnr;
  c.range_m = 1e5;
  c.source_level_db = c.noise_level_db + c.snr_threshold_db + 60.0 + thorp_absorption_db_per_km(c.carrier_khz);
  NetworkSimulator sim = make_sim(c, 5);
  ScriptAgent a(1, {0, 10}), near(2, {100, 10}), mid(3, {1000, 10}), far(4, {5000, 10});
  const int n = 400;
  a.start = [n](AgentContext& ctx) {
    for (int i = 0; i < n; ++i) ctx.send(ack(kBroadcast, static_cast<std::uint16_t>(i)), Phase::kSetup);
  };
  for (ScriptAgent* x : {&a, &near, &mid, &far}) sim.add_agent(x);
  sim.run();
  EXPECT_EQ(near.received.size(), static_cast<std::size_t>(n));  // p ≈ 1e-11
  EXPECT_TRUE(far.received.empty());                             // p rounds to 1
  // mid: Binomial(400, 0.5), σ = 10; accept ±4σ.
  EXPECT_NEAR(static_cast<double>(mid.received.size()), n * 0.5, 40.0);
  EXPECT_EQ(sim.ledger().node_totals(4).frames_lost, n);
}

TEST(NetSim, IdealChannelIsInstantUnlimitedAndLossless) {
  ChannelConfig c;
  c.ideal = true;
  c.loss = LossModel::kFixed;
  c.loss_probability = 1.0;  // ignored
  NetworkSimulator sim = make_sim(c);
  ScriptAgent a(1, {0, 10}), b(2, {1e5, 10}), d(3, {-1e5, 20});
  a.start = [](AgentContext& ctx) {
    ctx.send(ack(2, 1), Phase::kSetup);
    ctx.send(ack(2, 2), Phase::kSetup);
  };
  d.start = [](AgentContext& ctx) { ctx.send(ack(2, 3), Phase::kSetup); };  // would collide with airtime
  for (ScriptAgent* x : {&a, &b, &d}) sim.add_agent(x);
  const SimResult r = sim.run();
  ASSERT_EQ(b.received.size(), 3u);
  for (const auto& rx : b.received) EXPECT_EQ(rx.time_s, 0.0);
  EXPECT_EQ(sim.ledger().totals().frames_delivered, 3);
  EXPECT_EQ(sim.ledger().totals().frames_lost + sim.ledger().totals().frames_collided, 0);
  EXPECT_EQ(sim.ledger().totals().bytes_sent, 3 * 38);  // overhead still counts as bytes on air
  EXPECT_EQ(r.end_time_s, 0.0);
}

struct Outcome {
  std::vector<std::string> trace;
  Ledger ledger;
  SimResult result;
};

/// Three nodes in range broadcasting on staggered periodic timers over a lossy channel.
Outcome periodic_network(std::uint64_t seed) {
  ChannelConfig c;
  c.loss = LossModel::kFixed;
  c.loss_probability = 0.3;
  NetworkSimulator sim = make_sim(c, seed);
  Outcome out;
  std::vector<std::unique_ptr<ScriptAgent>> agents;
  for (NodeId id = 1; id <= 3; ++id) {
    auto agent = std::make_unique<ScriptAgent>(id, Point{15.0 * id, 10.0 + id});
    ScriptAgent* self = agent.get();
    self->trace = &out.trace;
    self->is_done = false;
    self->start = [id](AgentContext& ctx) { ctx.set_timer(1, 1.3 * id); };
    self->timer_hook = [self, id](std::uint32_t, AgentContext& ctx) {
      const std::uint16_t seq = static_cast<std::uint16_t>(self->fired.size());
      ctx.send(ack(kBroadcast, seq), seq % 2 ? Phase::kSetup : Phase::kTraversal);
      if (seq < 60) {
        ctx.set_timer(1, 4.0 + 0.1 * id);
      } else {
        self->is_done = true;
      }
    };
    agents.push_back(std::move(agent));
  }
  for (auto& a : agents) sim.add_agent(a.get());
  out.result = sim.run();
  out.ledger = sim.ledger();
  return out;
}

TEST(NetSim, SameSeedSameRunDifferentSeedDifferentLosses) {
  const Outcome first = periodic_network(11);
  const Outcome second = periodic_network(11);
  EXPECT_EQ(first.trace, second.trace);
  EXPECT_EQ(first.ledger.cells(), second.ledger.cells());
  EXPECT_EQ(first.result.end_time_s, second.result.end_time_s);
  EXPECT_EQ(first.result.events_processed, second.result.events_processed);
  EXPECT_EQ(first.result.reason, kEndAllDone);
  EXPECT_GT(first.ledger.totals().frames_lost, 0);
  EXPECT_GT(first.ledger.totals().frames_collided, 0);  // the stagger drifts into overlaps

  const Outcome other = periodic_network(12);
  EXPECT_NE(first.trace, other.trace);
  EXPECT_NE(first.ledger.cells(), other.ledger.cells());
  // Losses differ; what was sent does not.
  EXPECT_EQ(first.ledger.totals().frames_sent, other.ledger.totals().frames_sent);
}

TEST(NetSim, LedgerOfANetworkRunSumsToTotals) {
  const Outcome o = periodic_network(3);
  const Ledger& l = o.ledger;
  const LedgerTotals t = l.totals();
  LedgerTotals by_node, by_phase;
  for (NodeId n = 1; n <= 3; ++n) by_node += l.node_totals(n);
  by_phase += l.phase_totals(Phase::kSetup);
  by_phase += l.phase_totals(Phase::kTraversal);
  EXPECT_EQ(by_node, t);
  EXPECT_EQ(by_phase, t);
  // All three within range of each other: every broadcast is two intended receptions.
  EXPECT_EQ(t.frames_delivered + t.frames_lost + t.frames_collided, 2 * t.frames_sent);
  EXPECT_GT(l.phase_totals(Phase::kSetup).frames_sent, 0);
  EXPECT_GT(l.phase_totals(Phase::kTraversal).frames_sent, 0);
}

TEST(NetSim, TimersFireInOrderReplaceAndCancel) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10});
  a.is_done = false;
  a.start = [](AgentContext& ctx) {
    ctx.set_timer(10, 5.0);
    ctx.set_timer(20, 1.0);
    ctx.set_timer(30, 1.0);  // same time as 20, set later: fires after it
    ctx.set_timer(40, 2.0);
    ctx.set_timer(10, 3.0);  // replaces the 5 s timer
    ctx.cancel_timer(40);
    ctx.cancel_timer(99);  // nothing to cancel: harmless
  };
  a.timer_hook = [&a](std::uint32_t id, AgentContext& ctx) {
    if (id == 10) ctx.set_timer(50, 0.0);  // zero delay: same time, after what is already queued
    if (id == 50) a.is_done = true;
  };
  sim.add_agent(&a);
  const SimResult r = sim.run();
  const std::vector<std::pair<SimTime, std::uint32_t>> expected{{1.0, 20}, {1.0, 30}, {3.0, 10}, {3.0, 50}};
  EXPECT_EQ(a.fired, expected);
  EXPECT_EQ(r.events_processed, 4u);  // the replaced and the cancelled timer do not count
  EXPECT_EQ(r.reason, kEndAllDone);
  EXPECT_EQ(r.end_time_s, 3.0);
}

TEST(NetSim, TiesAtEqualTimeFollowInsertionOrder) {
  ChannelConfig c;
  c.ideal = true;  // frames arrive at t = 0, tying with the timers
  NetworkSimulator sim = make_sim(c);
  std::vector<std::string> trace;
  ScriptAgent a(1, {0, 0}), b(2, {10, 0});
  a.trace = b.trace = &trace;
  a.start = [](AgentContext& ctx) {
    ctx.set_timer(1, 0.0);
    ctx.send(ack(2, 9), Phase::kSetup);
  };
  b.start = [](AgentContext& ctx) { ctx.set_timer(2, 0.0); };
  a.is_done = b.is_done = false;
  a.timer_hook = [&a](std::uint32_t, AgentContext&) { a.is_done = true; };
  b.timer_hook = [&b](std::uint32_t, AgentContext&) { b.is_done = true; };
  sim.add_agent(&a);
  sim.add_agent(&b);
  sim.run();
  const std::vector<std::string> expected{"1 timer 1 @0.000000", "2 frame 1/9 @0.000000", "2 timer 2 @0.000000"};
  EXPECT_EQ(trace, expected);
}

TEST(NetSim, SurfaceLinkIsInstantAndOffTheLedger) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent planner(kPlannerId, {0, 0}), robot(kRobotId, {1e4, 10});  // far out of acoustic range
  planner.is_done = false;
  planner.start = [](AgentContext& ctx) { ctx.set_timer(1, 2.5); };
  planner.timer_hook = [&planner](std::uint32_t, AgentContext& ctx) {
    ctx.send_surface(ack(kRobotId, 4));
    ctx.send_surface(ack(123, 5));  // nobody there: dropped
    planner.is_done = true;
  };
  sim.add_agent(&planner);
  sim.add_agent(&robot);
  sim.run();
  ASSERT_EQ(robot.received.size(), 1u);
  EXPECT_EQ(robot.received[0].time_s, 2.5);
  EXPECT_EQ(robot.received[0].frame.src, kPlannerId);
  EXPECT_EQ(sim.ledger().totals().frames_sent, 0);
  EXPECT_EQ(sim.ledger().totals().frames_delivered, 0);
}

TEST(NetSim, RunEndsWhenAllDoneOnlyAfterFramesLand) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), b(2, {30, 10});  // both done from the start
  a.start = [](AgentContext& ctx) {
    ctx.send(ack(2, 1), Phase::kSetup);
    ctx.set_timer(1, 100.0);  // pending timers do not keep a finished run alive
  };
  sim.add_agent(&a);
  sim.add_agent(&b);
  const SimResult r = sim.run();
  EXPECT_EQ(b.received.size(), 1u);
  EXPECT_TRUE(a.fired.empty());
  EXPECT_EQ(r.reason, kEndAllDone);
  EXPECT_TRUE(r.all_done);
  EXPECT_EQ(r.end_time_s, 0.02 + kAirtime_s);
}

TEST(NetSim, RunEndsWhenTheQueueIsEmptyOrAtMaxSimTime) {
  {
    NetworkSimulator sim = make_sim(ChannelConfig{});
    ScriptAgent a(1, {0, 10});
    a.is_done = false;  // never done, nothing to do
    sim.add_agent(&a);
    const SimResult r = sim.run();
    EXPECT_EQ(r.reason, kEndQueueEmpty);
    EXPECT_FALSE(r.all_done);
    EXPECT_EQ(r.end_time_s, 0.0);
  }
  {
    SimOptions options;
    options.max_sim_time_s = 100.0;
    NetworkSimulator sim = make_sim(ChannelConfig{}, 1, options);
    ScriptAgent a(1, {0, 10});
    a.is_done = false;
    a.start = [](AgentContext& ctx) { ctx.set_timer(1, 10.0); };
    a.timer_hook = [](std::uint32_t, AgentContext& ctx) { ctx.set_timer(1, 10.0); };  // forever
    sim.add_agent(&a);
    const SimResult r = sim.run();
    EXPECT_EQ(r.reason, kEndMaxSimTime);
    EXPECT_EQ(r.end_time_s, 100.0);
    EXPECT_EQ(a.fired.size(), 10u);  // 10, 20, ..., 100 (an event at the limit still runs)
  }
}

TEST(NetSim, OwnsAgentsAndRefusesBadInput) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  auto owned = std::make_unique<ScriptAgent>(1, Point{0, 10});
  owned->start = [](AgentContext& ctx) { ctx.send(ack(2, 1), Phase::kSetup); };
  sim.add_agent(std::move(owned));
  auto other = std::make_unique<ScriptAgent>(2, Point{30, 10});
  auto& b = static_cast<ScriptAgent&>(sim.add_agent(std::move(other)));
  EXPECT_THROW(sim.add_agent(std::make_unique<ScriptAgent>(2, Point{})), std::invalid_argument);
  EXPECT_THROW(sim.add_agent(static_cast<Agent*>(nullptr)), std::invalid_argument);
  sim.run();
  EXPECT_EQ(b.received.size(), 1u);
  EXPECT_THROW(sim.run(), std::logic_error);
  EXPECT_THROW(NetworkSimulator(AcousticChannel(ChannelConfig{}, 1), FrameSizer{}), std::invalid_argument);

  NetworkSimulator timers = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 0});
  a.start = [](AgentContext& ctx) { ctx.set_timer(1, -1.0); };
  timers.add_agent(&a);
  EXPECT_THROW(timers.run(), std::invalid_argument);
}

// Issue 10: receivers come from an x-bucket index (buckets range_m wide) instead of a scan of every
// node. Whatever the buckets, exactly the nodes within range receive, in node order.
TEST(NetSim, RangeIndexFindsExactlyTheNodesInRangeAcrossBuckets) {
  NetworkSimulator sim = make_sim(ChannelConfig{});  // range 40 m: buckets [40 k, 40 (k + 1))
  // A sender on a bucket boundary far from the origin (and one at negative x), receivers at
  // exactly the range (horizontally and diagonally: 24² + 32² = 40²), just beyond it, and far
  // away; the addressee out of range counts a loss though the index never visits it.
  ScriptAgent a(1, {4000, 10}), left(2, {3960, 10}), right(3, {4040, 10}), diag(4, {4024, 42});
  ScriptAgent beyond(5, {4040.001, 10}), far(6, {9000, 10}), neg(7, {-40, 10}), neg_edge(8, {-80, 10});
  std::vector<std::string> order;
  for (ScriptAgent* x : {&left, &right, &diag, &beyond, &far, &neg_edge}) x->trace = &order;
  a.start = [](AgentContext& ctx) {
    ctx.send(ack(kBroadcast, 1), Phase::kSetup);
    ctx.send(ack(6, 2), Phase::kSetup);  // far: out of range
  };
  neg.start = [](AgentContext& ctx) { ctx.send(ack(kBroadcast, 3), Phase::kSetup); };
  for (ScriptAgent* x : {&a, &left, &right, &diag, &beyond, &far, &neg, &neg_edge}) sim.add_agent(x);
  sim.run();
  EXPECT_EQ(left.received.size(), 1u);
  EXPECT_EQ(right.received.size(), 1u);
  EXPECT_EQ(diag.received.size(), 1u);
  EXPECT_TRUE(beyond.received.empty());
  EXPECT_TRUE(far.received.empty());
  ASSERT_EQ(neg_edge.received.size(), 1u);
  EXPECT_EQ(neg_edge.received[0].frame.seq, 3);
  EXPECT_EQ(sim.ledger().node_totals(6).frames_lost, 1);
  // left and right are 40 m away (same arrival): delivered in node order, as the full scan did.
  ASSERT_GE(order.size(), 2u);
  EXPECT_EQ(order[0].substr(0, 2), "2 ");
  EXPECT_EQ(order[1].substr(0, 2), "3 ");
}

/// A node that moves along x: it follows `motion`, replaced in its own timer callback.
class MovingAgent : public ScriptAgent {
 public:
  MovingAgent(NodeId id, Motion m) : ScriptAgent(id, m.p0), motion_(m) {}
  Point position(SimTime t) const override { return motion_.at(t); }
  Motion motion() const override { return motion_; }
  Motion next;  ///< the motion it takes when timer 9 fires

  void on_timer(std::uint32_t id, AgentContext& ctx) override {
    if (id == 9) motion_ = next;
    ScriptAgent::on_timer(id, ctx);
  }

 private:
  Motion motion_;
};

TEST(NetSim, MovingNodesAreFoundAlongTheirMotionAndAfterItChanges) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  // The robot drives from x = 0 to x = 400 over [0, 100] s (10 buckets), then, at t = 120, is
  // sent from 400 to 2000 over [120, 220].
  MovingAgent robot(kRobotId, Motion{0.0, {0, 10}, 100.0, {400, 10}});
  robot.next = Motion{120.0, {400, 10}, 220.0, {2000, 10}};
  robot.start = [](AgentContext& ctx) { ctx.set_timer(9, 120.0); };
  ScriptAgent s(1, {300, 10}), t(2, {1900, 10});
  // s sends at t = 10 (robot at 40: out of range) and t = 75 (robot at 300); t at 130 (robot at
  // 560: out) and at 215 (robot at 1920: in range). Each is done after its last frame, the robot
  // when it has the last one (or the run ends with the queue).
  robot.is_done = s.is_done = t.is_done = false;
  robot.frame_hook = [&robot](const Frame& f, AgentContext&) { robot.is_done = f.seq == 4; };
  s.start = [](AgentContext& ctx) {
    ctx.set_timer(1, 10.0);
    ctx.set_timer(2, 75.0);
  };
  s.timer_hook = [&s](std::uint32_t id, AgentContext& ctx) {
    ctx.send(ack(kRobotId, static_cast<std::uint16_t>(id)), Phase::kTraversal);
    s.is_done = id == 2;
  };
  t.start = [](AgentContext& ctx) {
    ctx.set_timer(3, 130.0);
    ctx.set_timer(4, 215.0);
  };
  t.timer_hook = [&t](std::uint32_t id, AgentContext& ctx) {
    ctx.send(ack(kRobotId, static_cast<std::uint16_t>(id)), Phase::kTraversal);
    t.is_done = id == 4;
  };
  for (ScriptAgent* x : {static_cast<ScriptAgent*>(&robot), &s, &t}) sim.add_agent(x);
  sim.run();
  ASSERT_EQ(robot.received.size(), 2u);
  EXPECT_EQ(robot.received[0].frame.seq, 2);
  EXPECT_EQ(robot.received[1].frame.seq, 4);
  EXPECT_EQ(sim.ledger().node_totals(kRobotId).frames_lost, 2);
}

}  // namespace
}  // namespace aquapath::core

namespace aquapath::core {
namespace {

ChannelConfig modem_config() {
  ChannelConfig c;
  c.bit_rate_bps = 300;
  c.frame_overhead_bytes = 8;
  c.sound_speed_mps = 1500;
  c.range_m = 100;
  return c;
}

/// Node 1 sends a frame to node 2 every 10 s from t = 0 to 90; node 2 counts what arrives.
struct Beacon {
  explicit Beacon(SimOptions options) : sim(make_sim(modem_config(), 1, std::move(options))) {
    a.start = [](AgentContext& ctx) { ctx.set_timer(1, 0.0); };
    a.timer_hook = [this](std::uint32_t, AgentContext& ctx) {
      ctx.send(ack(2, static_cast<std::uint16_t>(++sent)), Phase::kSetup);
      if (sent < 10) ctx.set_timer(1, 10.0);
      a.is_done = sent == 10;
    };
    a.is_done = false;
    sim.add_agent(&a);
    sim.add_agent(&b);
  }
  ScriptAgent a{1, {0.0, 10.0}};
  ScriptAgent b{2, {30.0, 10.0}};
  NetworkSimulator sim;
  int sent = 0;
};

TEST(NetSimFaults, ACrashStopsTheNodesTimersAndRadio) {
  SimOptions o;
  o.faults = {{NodeFault::Kind::kCrash, 1, 35.0, 35.0, 0.0}};
  std::vector<std::pair<NodeId, SimTime>> seen;
  o.on_crash = [&](NodeId id, SimTime t) { seen.emplace_back(id, t); };
  Beacon run(o);
  const SimResult r = run.sim.run();
  EXPECT_EQ(run.sent, 4);  // t = 0, 10, 20, 30; the timer of t = 40 died with it
  EXPECT_EQ(run.b.received.size(), 4u);
  ASSERT_EQ(r.crashed.size(), 1u);
  EXPECT_EQ(r.crashed[0], std::make_pair(NodeId{1}, 35.0));
  EXPECT_EQ(seen, r.crashed);
}

TEST(NetSimFaults, ASilentRadioSendsAndHearsNothingInItsWindowOnly) {
  SimOptions o;
  o.faults = {{NodeFault::Kind::kSilent, 2, 25.0, 55.0, 0.0}};
  Beacon run(o);
  run.sim.run();
  EXPECT_EQ(run.sent, 10);
  // Receptions ending in [25, 55) are lost: the frames of t = 30, 40, 50 (air time ≈ 1 s).
  EXPECT_EQ(run.b.received.size(), 7u);
  EXPECT_EQ(run.sim.ledger().totals().frames_lost, 3u);
}

TEST(NetSimFaults, ALossBurstIsDrawnFromItsOwnStreamInItsWindow) {
  SimOptions o;
  o.faults = {{NodeFault::Kind::kLossBurst, 0, 15.0, 75.0, 1.0}};
  Beacon certain(o);
  certain.sim.run();
  EXPECT_EQ(certain.b.received.size(), 4u);  // t = 0, 10, 80, 90 get through
  o.faults[0].probability = 0.5;
  Beacon half(o), again(o);
  half.sim.run();
  again.sim.run();
  EXPECT_EQ(half.b.received.size(), again.b.received.size());  // the same stream, the same draws
  EXPECT_GE(half.b.received.size(), 4u);
}

TEST(NetSimFaults, ARestartPutsAFreshAgentWhereTheCrashedOneStopped) {
  // Node 2 crashes at 25 s and restarts at 55 s: the frames of t = 30, 40, 50 are lost, those of
  // t = 60 … 90 reach the fresh agent, which started at 55 s where the old one was.
  SimOptions o;
  o.faults = {{NodeFault::Kind::kCrash, 2, 25.0, 25.0, 0.0}, {NodeFault::Kind::kRestart, 2, 55.0, 55.0, 0.0}};
  ScriptAgent fresh{2, {30.0, 10.0}};
  std::vector<SimTime> started;
  fresh.start = [&](AgentContext& ctx) { started.push_back(ctx.now()); };
  Point given{-1.0, -1.0};
  o.on_restart = [&](NodeId id, Point at, SimTime) -> Agent* {
    given = at;
    return id == 2 ? &fresh : nullptr;
  };
  Beacon run(o);
  const SimResult r = run.sim.run();
  EXPECT_EQ(run.b.received.size(), 3u);
  ASSERT_EQ(fresh.received.size(), 4u);
  EXPECT_EQ(fresh.received[0].frame.seq, 7);
  EXPECT_EQ(started, std::vector<SimTime>{55.0});
  EXPECT_EQ(given.x_m, 30.0);
  EXPECT_EQ(given.z_m, 10.0);
  EXPECT_EQ(run.sim.ledger().totals().frames_lost, 3u);
  ASSERT_EQ(r.restarted.size(), 1u);
  EXPECT_EQ(r.restarted[0], std::make_pair(NodeId{2}, 55.0));
  EXPECT_TRUE(r.all_done);
}

/// The lookahead (issue 10 item 2): during A's timer callback at t = 1, which later callbacks are
/// settled? S (x = 30) broadcast at t = 0; B (x = 10) ends its reception at air + 20 m / c; D
/// (x = 200, alone) has timers at 1.05 and, beyond the horizon 1 + air(8 bytes), at 1.3.
struct LookaheadCase {
  explicit LookaheadCase(double a_x_m, bool surface = false)
      : a(1, {a_x_m, 10}), b(2, {10, 10}), s(3, {30, 10}), d(4, {200, 10}) {
    SimOptions options;
    options.lookahead.max_x_speed_mps = [](NodeId) { return 0.0; };
    sim.emplace(make_sim(ChannelConfig{}, 1, options));
    for (ScriptAgent* n : {&a, &b, &s, &d}) {
      n->is_done = n == &s;  // S has nothing to do after its broadcast; the others after their callbacks
      sim->add_agent(n);
    }
    b.frame_hook = [this](const Frame&, AgentContext&) { b.is_done = true; };
    a.start = [](AgentContext& ctx) { ctx.set_timer(1, 1.0); };
    a.timer_hook = [this, surface](std::uint32_t, AgentContext& ctx) {
      settled = sim->settle();
      a.is_done = true;
      if (surface) ctx.send_surface(ack(4, 9));  // to D, whose timer was released
    };
    s.start = [](AgentContext& ctx) { ctx.send(ack(kBroadcast, 1), Phase::kSetup); };
    d.start = [](AgentContext& ctx) {
      ctx.set_timer(1, 1.05);
      ctx.set_timer(2, 1.3);
    };
    d.timer_hook = [this](std::uint32_t id, AgentContext&) { d.is_done = id == 2; };
  }
  ScriptAgent a, b, s, d;
  std::optional<NetworkSimulator> sim;
  std::vector<SettledCallback> settled;
};

TEST(NetSimLookahead, AReceptionANearbySenderCouldStillCollideWithIsNotReleased) {
  LookaheadCase c(0.0);  // A is 10 m from B: a frame A sends at 1 reaches B at 1.0067 < 1.0267
  c.sim->run();
  ASSERT_EQ(c.settled.size(), 1u);
  EXPECT_EQ(c.settled[0].node, 4);
  EXPECT_EQ(c.settled[0].kind, SettledCallback::Kind::kTimer);
  EXPECT_EQ(c.settled[0].time_s, 1.05);
  EXPECT_EQ(c.settled[0].timer_id, 1u);
  EXPECT_EQ(c.b.received.size(), 1u);  // and it still came, unreleased
}

TEST(NetSimLookahead, AReceptionNoSenderCanReachInTimeIsReleasedInOrder) {
  LookaheadCase c(-100.0);  // A is out of everyone's range
  c.sim->run();
  ASSERT_EQ(c.settled.size(), 2u);
  EXPECT_EQ(c.settled[0].node, 2);
  EXPECT_EQ(c.settled[0].kind, SettledCallback::Kind::kFrame);
  EXPECT_EQ(c.settled[0].time_s, kAirtime_s + 20 / 1500.0);
  EXPECT_EQ(c.settled[0].frame.src, 3);
  EXPECT_EQ(c.settled[1].node, 4);
  EXPECT_EQ(c.settled[1].time_s, 1.05);
  ASSERT_EQ(c.b.received.size(), 1u);
  EXPECT_EQ(c.b.received[0].time_s, c.settled[0].time_s);  // it came exactly as released
}

TEST(NetSimLookahead, ASurfaceFrameFromAnUndeclaredSenderToAReleasedNodeThrows) {
  LookaheadCase c(0.0, true);
  EXPECT_THROW(c.sim->run(), std::logic_error);
}

TEST(NetSimLookahead, ANodeMovingFasterThanItsBoundThrows) {
  SimOptions options;
  options.lookahead.max_x_speed_mps = [](NodeId) { return 0.0; };
  NetworkSimulator sim = make_sim(ChannelConfig{}, 1, options);
  MovingAgent r(kRobotId, Motion{0.0, {0, 10}, 0.0, {0, 10}});
  r.next = Motion{1.0, {0, 10}, 2.0, {1, 10}};  // 1 m/s in x, bound 0
  r.start = [](AgentContext& ctx) { ctx.set_timer(9, 1.0); };
  r.is_done = false;
  sim.add_agent(&r);
  EXPECT_THROW(sim.run(), std::logic_error);
}

TEST(NetSimLookahead, WithoutLookaheadNothingIsSettled) {
  NetworkSimulator sim = make_sim(ChannelConfig{});
  ScriptAgent a(1, {0, 10}), d(4, {200, 10});
  std::vector<SettledCallback> settled{SettledCallback{}};
  a.start = [&](AgentContext& ctx) { ctx.set_timer(1, 1.0); };
  a.timer_hook = [&](std::uint32_t, AgentContext&) { settled = sim.settle(); };
  d.start = [](AgentContext& ctx) { ctx.set_timer(1, 1.05); };
  sim.add_agent(&a);
  sim.add_agent(&d);
  a.is_done = d.is_done = false;
  sim.run();
  EXPECT_TRUE(settled.empty());
}

// A watchdog re-armed on every callback (the sensors' give-up timers are) leaves no stale event
// in the queue: scale-200's ADAPTIVE peaked at 195 476 queued events with them, 220 without.
TEST(NetSim, ARearmedOrCancelledTimerLeavesNoEventBehind) {
  auto sim = make_sim(ChannelConfig{});
  auto& a = static_cast<ScriptAgent&>(sim.add_agent(std::make_unique<ScriptAgent>(1, Point{0.0, 10.0})));
  int ticks = 0;
  std::size_t most = 0;
  a.is_done = false;
  a.start = [](AgentContext& ctx) {
    ctx.set_timer(1, 1.0);     // the tick
    ctx.set_timer(2, 1000.0);  // the watchdog
    ctx.set_timer(3, 2000.0);  // cancelled below
  };
  a.timer_hook = [&](std::uint32_t id, AgentContext& ctx) {
    ASSERT_EQ(id, 1u) << "the watchdogs were re-armed or cancelled before their time";
    most = std::max(most, sim.queued_events());
    if (++ticks == 1) ctx.cancel_timer(3);
    if (ticks == 10000) {
      a.is_done = true;
      return;
    }
    ctx.set_timer(2, 1000.0);  // re-armed: its previous event is gone
    ctx.set_timer(1, 1.0);
  };
  const SimResult r = sim.run();
  EXPECT_EQ(ticks, 10000);
  EXPECT_LE(most, 3u) << "stale timer events kept in the queue";
  EXPECT_EQ(r.end_time_s, 10000.0);
}

// Forgotten timers end a run as their stale events did when they were popped last: a run that
// runs out of events ends at the latest of them, or at max_sim_time_s if that comes first.
TEST(NetSim, TheClockStillRunsToTheLatestForgottenTimer) {
  for (const double max_s : {1e9, 100.0}) {
    SimOptions options;
    options.max_sim_time_s = max_s;
    auto sim = make_sim(ChannelConfig{}, 1, options);
    auto& a = static_cast<ScriptAgent&>(sim.add_agent(std::make_unique<ScriptAgent>(1, Point{0.0, 10.0})));
    a.is_done = false;  // never done: the run ends when the queue is empty
    a.start = [](AgentContext& ctx) {
      ctx.set_timer(1, 1.0);
      ctx.set_timer(2, 500.0);
    };
    a.timer_hook = [](std::uint32_t, AgentContext& ctx) { ctx.cancel_timer(2); };
    const SimResult r = sim.run();
    EXPECT_EQ(a.fired.size(), 1u);
    EXPECT_EQ(r.end_time_s, std::min(500.0, max_s)) << "max_sim_time_s " << max_s;
    EXPECT_EQ(r.reason, max_s < 500.0 ? kEndMaxSimTime : kEndQueueEmpty) << "max_sim_time_s " << max_s;
  }
}

}  // namespace
}  // namespace aquapath::core
