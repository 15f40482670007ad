// The packed on-air codec: every frame type round-trips exactly within its bounds, sizes are the
// bits the layout in codec.h promises, out-of-bound values saturate, and bytes no encoder wrote
// are refused.

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/net/codec.h"

namespace aquapath::core {
namespace {

// Ten sensors (ids 1..10), 30 waypoints, three per sensor, 30 m deep, x up to 165 m.
CodecBounds bounds() {
  CodecBounds b;
  b.max_sensor_id = 10;
  b.waypoints = 30;
  b.max_entries = 40;
  b.max_depth_cm = 3000;
  b.max_x_dm = 1650;
  b.max_iteration = 311;
  b.owned.resize(11);
  for (std::uint16_t s = 1; s <= 10; ++s) {
    for (std::uint16_t k = 0; k < 3; ++k) b.owned[s].push_back(static_cast<std::uint16_t>(3 * (s - 1) + k));
  }
  for (std::uint16_t w = 0; w < 30; ++w) b.waypoint_x_dm.push_back(static_cast<std::uint16_t>(188 + 50 * w));
  return b;
}

bool same(const Frame& a, const Frame& b) {
  if (a.src != b.src || a.dst != b.dst || a.seq != b.seq || a.payload.index() != b.payload.index()) return false;
  auto eq = [](const WirePoint& p, const WirePoint& q) { return p.x_dm == q.x_dm && p.z_cm == q.z_cm; };
  if (const auto* u = std::get_if<DepthUpdate>(&a.payload)) {
    const auto& v = std::get<DepthUpdate>(b.payload);
    if (u->iteration != v.iteration || u->phase != v.phase || u->token_to != v.token_to ||
        std::memcmp(&u->objective_partial, &v.objective_partial, 4) != 0 || u->entries.size() != v.entries.size())
      return false;
    for (size_t i = 0; i < u->entries.size(); ++i) {
      if (u->entries[i].node != v.entries[i].node || u->entries[i].depth_cm != v.entries[i].depth_cm) return false;
    }
    return true;
  }
  if (const auto* r = std::get_if<PositionReport>(&a.payload)) {
    const auto& q = std::get<PositionReport>(b.payload);
    if (r->relay_to != q.relay_to || r->ids != q.ids || r->positions.size() != q.positions.size()) return false;
    for (size_t i = 0; i < r->positions.size(); ++i) {
      if (!eq(r->positions[i], q.positions[i])) return false;
    }
    return true;
  }
  if (const auto* n = std::get_if<NextSensor>(&a.payload)) {
    const auto& m = std::get<NextSensor>(b.payload);
    return n->next_id == m.next_id && eq(n->position, m.position);
  }
  if (const auto* h = std::get_if<WaypointHandoff>(&a.payload)) {
    const auto& g = std::get<WaypointHandoff>(b.payload);
    if (h->indices != g.indices || h->waypoints.size() != g.waypoints.size()) return false;
    for (size_t i = 0; i < h->waypoints.size(); ++i) {
      if (!eq(h->waypoints[i], g.waypoints[i])) return false;
    }
    return true;
  }
  if (const auto* q = std::get_if<RobotQuery>(&a.payload)) {
    const auto& p = std::get<RobotQuery>(b.payload);
    return q->want == p.want && eq(q->position, p.position);
  }
  return std::get<Ack>(a.payload).seq == std::get<Ack>(b.payload).seq;
}

/// Random frames of every type with every field inside its bounds.
class Generator {
 public:
  explicit Generator(unsigned seed) : rng_(seed), bounds_(bounds()) {}
  std::uint64_t in(std::uint64_t lo, std::uint64_t hi) {
    return std::uniform_int_distribution<std::uint64_t>(lo, hi)(rng_);
  }
  NodeId node() {
    const auto k = in(0, 13);
    return k <= 10 ? static_cast<NodeId>(k) : k == 11 ? kRobotId : k == 12 ? kPlannerId : kBroadcast;
  }
  WirePoint point() { return {static_cast<std::uint16_t>(in(0, 1650)), static_cast<std::uint16_t>(in(0, 3000))}; }
  Frame frame(size_t type) {
    Frame f{static_cast<NodeId>(in(1, 10)), node(), static_cast<std::uint16_t>(in(0, 65535)), Ack{}};
    switch (type) {
      case 0: {
        DepthUpdate u;
        u.iteration = static_cast<std::uint16_t>(in(0, 311));
        u.phase = static_cast<std::uint8_t>(in(0, 7));
        u.token_to = static_cast<NodeId>(in(0, 10));
        // A token's sum; on the parallel schedule (phases 5-7) the name of a lost sensor, or 0.
        if (u.phase >= 5) {
          u.objective_partial = in(0, 1) ? 0.0f : static_cast<float>(in(1, 10));
        } else {
          u.objective_partial = in(0, 1) ? 0.0f : static_cast<float>(in(0, 1000000)) * 1e-3f - 17.0f;
        }
        if (in(0, 1)) {  // the sender's own block first, as the sensors send it
          u.entries.push_back({f.src, static_cast<std::uint16_t>(in(0, 3000))});
          for (std::uint16_t w : bounds_.owned[f.src])
            u.entries.push_back(
                {static_cast<std::uint16_t>(kWaypointFlag | w), static_cast<std::uint16_t>(in(0, 3000))});
        }
        for (auto n = in(0, 8); n > 0; --n) {
          const bool wp = in(0, 1);
          const auto node = static_cast<std::uint16_t>(wp ? (kWaypointFlag | in(0, 29)) : in(1, 10));
          // A sensor entry is now and then a name of a lost sensor (kLostDepthCm).
          const bool name = !wp && in(0, 3) == 0;
          u.entries.push_back({node, name ? kLostDepthCm : static_cast<std::uint16_t>(in(0, 3000))});
        }
        f.payload = u;
        break;
      }
      case 1: {
        PositionReport r;
        r.relay_to = node();
        for (auto n = in(0, 10); n > 0; --n) {
          r.ids.push_back(static_cast<std::uint16_t>(in(1, 10)));
          r.positions.push_back(point());
        }
        f.payload = r;
        break;
      }
      case 2:
        f.payload = NextSensor{static_cast<NodeId>(in(0, 10)), point()};
        break;
      case 3: {
        WaypointHandoff h;
        if (in(0, 1)) {  // the sender's own waypoints at the plan's x, as the sensors send them
          for (std::uint16_t w : bounds_.owned[f.src]) {
            h.indices.push_back(w);
            h.waypoints.push_back({bounds_.waypoint_x_dm[w], static_cast<std::uint16_t>(in(0, 3000))});
          }
        } else {
          for (auto n = in(0, 5); n > 0; --n) {
            h.indices.push_back(static_cast<std::uint16_t>(in(0, 29)));
            h.waypoints.push_back(point());
          }
        }
        f.payload = h;
        break;
      }
      case 4:
        f.payload = RobotQuery{static_cast<std::uint8_t>(in(0, 2)), point()};
        break;
      default:
        f.payload = Ack{static_cast<std::uint16_t>(in(0, 65535))};
    }
    return f;
  }

 private:
  std::mt19937 rng_;
  CodecBounds bounds_;
};

TEST(PackedCodec, EveryFrameTypeRoundTripsExactly) {
  const PackedCodec codec(bounds());
  Generator gen(5);
  for (int i = 0; i < 3000; ++i) {
    const Frame f = gen.frame(static_cast<size_t>(i) % 6);
    const std::vector<std::uint8_t> bytes = codec.encode(f);
    std::string error;
    const auto back = codec.decode(bytes, &error);
    ASSERT_TRUE(back.has_value()) << "type " << f.payload.index() << ": " << error;
    EXPECT_TRUE(same(f, *back)) << "frame " << i << " type " << f.payload.index();
    EXPECT_EQ(codec.size_bytes(f), bytes.size());
    EXPECT_TRUE(same(codec.carry(f), f));
  }
}

TEST(PackedCodec, SizesAreTheBitsOfTheLayout) {
  const PackedCodec codec(bounds());
  // Header: type 3 + src 4 + dst 4 (codes 0..13) + seq 16 = 27 bits.
  EXPECT_EQ(codec.size_bytes(Frame{3, 5, 9, Ack{9}}), 6u);  // 27 + 16 = 43 bits
  // A parallel sensor's broadcast: flags 1+3+1+1, own block 1 + 4 depths of 12, count 6 = 61.
  DepthUpdate u;
  u.phase = 5;
  u.entries = {{4, 1000}, {kWaypointFlag | 9, 1}, {kWaypointFlag | 10, 2}, {kWaypointFlag | 11, 3}};
  EXPECT_EQ(codec.size_bytes(Frame{4, kBroadcast, 1, u}), 11u);  // 27 + 61 = 88 bits
  // The same entries from another sender: each one costs 1 + 5 + 12 bits.
  EXPECT_EQ(codec.size_bytes(Frame{5, kBroadcast, 1, u}), 14u);  // 27 + 6 + 1 + 6 + 72 = 112 bits
  // Its hand-off: own indices 1, plan x 1, three depths = 38 bits.
  WaypointHandoff h{{9, 10, 11}, {{638, 5}, {688, 6}, {738, 7}}};
  EXPECT_EQ(codec.size_bytes(Frame{4, kRobotId, 2, h}), 9u);  // 27 + 38 = 65 bits
  EXPECT_EQ(bits_for(0), 1);
  EXPECT_EQ(bits_for(1), 1);
  EXPECT_EQ(bits_for(13), 4);
  EXPECT_EQ(bits_for(3000), 12);
}

// A sensor named lost (DepthEntry depth kLostDepthCm, docs/faults.md "the names of the lost")
// travels as sensor code 0 (no sensor has id 0) followed by its id in the same width: 1 + 5 + 5
// bits here. No field is wider, so frames without a name keep their size for every column depth.
// A waypoint entry with the mark saturates as any depth beyond the column does; a name beyond
// the sensors is written as name 0, which the decoder refuses.
TEST(PackedCodec, ALostSensorsNameIsSensorCodeZeroThenItsId) {
  const PackedCodec codec(bounds());
  DepthUpdate u;
  u.phase = 1;
  u.token_to = 3;
  u.entries = {{4, 1000}, {kWaypointFlag | 9, 1}, {kWaypointFlag | 10, 2}, {kWaypointFlag | 11, 3}};
  const Frame plain{4, kBroadcast, 1, u};
  u.entries.push_back({7, kLostDepthCm});
  u.entries.push_back({kWaypointFlag | 12, kLostDepthCm});
  const Frame named{4, kBroadcast, 1, u};
  const Frame got = codec.carry(named);
  const auto& v = std::get<DepthUpdate>(got.payload);
  ASSERT_EQ(v.entries.size(), 6u);
  EXPECT_EQ(v.entries[4].node, 7);
  EXPECT_EQ(v.entries[4].depth_cm, kLostDepthCm);
  EXPECT_EQ(v.entries[5].depth_cm, 3000);  // no name: the deepest depth
  // The name costs 11 bits and the waypoint entry 18 (the count field is there in both).
  EXPECT_GE(codec.size_bytes(named) * 8, codec.size_bytes(plain) * 8 + 29 - 7);
  EXPECT_LE(codec.size_bytes(named) * 8, codec.size_bytes(plain) * 8 + 29 + 7);
  // The depth field is 12 bits for 30 m and for 40.95 m (4095 cm) alike: a column whose deepest
  // centimetre is 2^k - 1 keeps its frames' sizes.
  CodecBounds deep = bounds();
  deep.max_depth_cm = 4095;
  EXPECT_EQ(PackedCodec(deep).size_bytes(plain), codec.size_bytes(plain));
  // A name beyond the sensors: refused, not saturated to the last sensor.
  u.entries.back() = {77, kLostDepthCm};
  std::string error;
  EXPECT_FALSE(codec.decode(codec.encode(Frame{4, kBroadcast, 1, u}), &error).has_value());
  EXPECT_NE(error.find("no sensor id"), std::string::npos) << error;
}

// On the parallel schedule (phases 5-7) objective_partial carries no sum but the name of a lost
// sensor (docs/faults.md): it travels as a node id, 1 + 4 bits here instead of 1 + 32, so that a
// frame with a name still fits the TDMA slot sized without one. A value that is no sensor id, and
// a name code beyond the sensors, are refused.
TEST(PackedCodec, AParallelFramesNameIsANodeId) {
  const PackedCodec codec(bounds());
  DepthUpdate u;
  u.phase = 6;
  u.entries = {{4, 1000}, {kWaypointFlag | 9, 1}, {kWaypointFlag | 10, 2}, {kWaypointFlag | 11, 3}};
  const Frame plain{4, kBroadcast, 1, u};
  u.objective_partial = 7.0f;
  const Frame named{4, kBroadcast, 1, u};
  EXPECT_TRUE(same(codec.carry(named), named));
  EXPECT_EQ(codec.size_bytes(plain), 11u);  // 88 bits (SizesAreTheBitsOfTheLayout)
  EXPECT_EQ(codec.size_bytes(named), 12u);  // 92 bits
  // A value that is no sensor id is written as name 0: the decoder refuses it, as the sensors
  // refuse it under CDR.
  for (const float none : {2.5f, 11.0f, -3.0f}) {
    u.objective_partial = none;
    std::string error;
    EXPECT_FALSE(codec.decode(codec.encode(Frame{4, kBroadcast, 1, u}), &error).has_value()) << none;
  }
  // Bit 32 is the name's flag (header 27, iteration flag 1, phase 3, token_to flag 1), bits
  // 33-36 its node code, MSB first: 7 is 0111. Code 0 or the robot's (11) is no sensor: refused.
  u.objective_partial = 7.0f;
  const std::vector<std::uint8_t> bytes = codec.encode(Frame{4, kBroadcast, 1, u});
  ASSERT_EQ(bytes[4] & 0xF8, 0x80 | (7 << 3));
  for (const int code : {0, 11}) {
    std::vector<std::uint8_t> bad = bytes;
    bad[4] = static_cast<std::uint8_t>((bad[4] & 0x87) | (code << 3));
    std::string error;
    EXPECT_FALSE(codec.decode(bad, &error).has_value()) << code;
    EXPECT_NE(error.find("no sensor id"), std::string::npos) << error;
  }
}

TEST(PackedCodec, OutOfBoundValuesSaturate) {
  const PackedCodec codec(bounds());
  DepthUpdate u;
  u.iteration = 60000;                                    // bound 311
  u.phase = 200;                                          // 3 bits
  u.entries = {{77, 65000}, {kWaypointFlag | 99, 5}};     // sensor 77 and waypoint 99 do not exist
  const Frame got = codec.carry(Frame{2, 0xFFFC, 1, u});  // 0xFFFC: nobody's id
  const auto& v = std::get<DepthUpdate>(got.payload);
  EXPECT_EQ(got.dst, 0);  // "none": delivered to nobody rather than to somebody else
  EXPECT_EQ(v.iteration, 311);
  EXPECT_EQ(v.phase, 7);
  ASSERT_EQ(v.entries.size(), 2u);
  EXPECT_EQ(v.entries[0].node, 10);
  EXPECT_EQ(v.entries[0].depth_cm, 3000);
  EXPECT_EQ(v.entries[1].node, kWaypointFlag | 29);
  // A list longer than its bound is cut at it.
  PositionReport r;
  r.ids.assign(60, 1);
  r.positions.assign(60, WirePoint{});
  const Frame carried = codec.carry(Frame{1, 2, 3, r});
  const auto& cut = std::get<PositionReport>(carried.payload);
  EXPECT_EQ(cut.ids.size(), 40u);
  EXPECT_EQ(cut.positions.size(), 40u);
}

// want 2 (the robot gave up on the sensor it asked before) is want 1 with a tail bit after the
// position: the queries of want 0 and 1 keep the bits they always had, so a fault-free run's
// frames are unchanged to the byte.
TEST(PackedCodec, WantAfterLossIsATailBitAndLeavesTheOtherQueriesAsTheyWere) {
  const PackedCodec codec(bounds());
  // Header 27 bits, want 1, x 11 (bound 1650), z 12: 51 bits in 7 bytes; the tail bit is bit 51.
  const Frame asked{kRobotId, 3, 9, RobotQuery{kWantWaypoints, {100, 200}}};
  const std::vector<std::uint8_t> plain = codec.encode(asked);
  ASSERT_EQ(plain.size(), 7u);
  EXPECT_EQ(codec.size_bytes(Frame{kRobotId, 3, 9, RobotQuery{kWantNextSensor, {100, 200}}}), 7u);
  const Frame told{kRobotId, 3, 9, RobotQuery{kWantWaypointsAfterLoss, {100, 200}}};
  const std::vector<std::uint8_t> bytes = codec.encode(told);
  ASSERT_EQ(bytes.size(), 7u);
  std::vector<std::uint8_t> expected = plain;
  expected[6] |= 0x10;  // bit 51: the tail bit, then zero padding
  EXPECT_EQ(bytes, expected);
  const auto back = codec.decode(bytes);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(std::get<RobotQuery>(back->payload).want, kWantWaypointsAfterLoss);
  EXPECT_EQ(std::get<RobotQuery>(codec.carry(asked).payload).want, kWantWaypoints);
  // Larger values saturate at 2; a tail bit after want 0 is no encoder's.
  EXPECT_EQ(std::get<RobotQuery>(codec.carry(Frame{kRobotId, 3, 9, RobotQuery{7, {1, 2}}}).payload).want,
            kWantWaypointsAfterLoss);
  std::vector<std::uint8_t> tail_after_0 = bytes;
  tail_after_0[3] &= static_cast<std::uint8_t>(~0x10u);  // bit 27: the want bit
  EXPECT_FALSE(codec.decode(tail_after_0));
}

TEST(PackedCodec, RefusesBytesNoEncoderWrote) {
  const PackedCodec codec(bounds());
  std::string error;
  EXPECT_FALSE(codec.decode({}, &error));
  EXPECT_FALSE(error.empty());
  // A truncated frame, one with bytes left over, and an unknown frame type (7).
  std::vector<std::uint8_t> bytes = codec.encode(Frame{3, 5, 9, RobotQuery{1, {100, 200}}});
  EXPECT_TRUE(codec.decode(bytes));
  std::vector<std::uint8_t> shorter(bytes.begin(), bytes.end() - 1);
  EXPECT_FALSE(codec.decode(shorter, &error));
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0xFF);
  EXPECT_FALSE(codec.decode(longer, &error));
  EXPECT_NE(error.find("left"), std::string::npos) << error;
  std::vector<std::uint8_t> type7 = bytes;
  type7[0] |= 0xE0;
  EXPECT_FALSE(codec.decode(type7, &error));
  // Random bytes never crash the decoder; what it accepts re-encodes to the same bytes.
  std::mt19937 rng(3);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> junk(1 + rng() % 24);
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    if (const auto f = codec.decode(junk)) {
      ++accepted;
      EXPECT_EQ(codec.encode(*f), junk);
    }
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace aquapath::core
