// The wire library: core frames ↔ IDL samples ↔ CDR bytes, the CDR size the channel charges, and
// the rejection of malformed samples.
//
// CDR sizes (encapsulation included, before the channel's per-frame overhead) for the typical
// 10-sensor, V = 3 case, as printed by WireTable.TypicalSizes:
//   DepthUpdate      own depth + 3 waypoints (hops = 1)     40 B
//   PositionReport   one sensor's report                      28 B
//   PositionReport   all 10 sensors, arriving at the planner  80 B
//   NextSensor                                                16 B
//   WaypointHandoff  3 waypoints                              40 B
//   RobotQuery                                                16 B
//   Ack                                                       12 B

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "aquapathPubSubTypes.h"
#include "idl/registry.h"
#include "idl/wire.h"

namespace aquapath::wire {
namespace {

using core::Frame;
using core::WirePoint;

// Every field, floats in hex so that equal text means equal bits.
std::string describe(const Frame& f) {
  std::ostringstream os;
  os << "src=" << f.src << " dst=" << f.dst << " seq=" << f.seq << " " << core::payload_name(f.payload) << "{";
  const auto pt = [&](const WirePoint& p) { os << "(" << p.x_dm << "," << p.z_cm << ")"; };
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, core::DepthUpdate>) {
          char obj[64];
          std::snprintf(obj, sizeof obj, "%a", static_cast<double>(p.objective_partial));
          os << "it=" << p.iteration << " phase=" << int(p.phase) << " token=" << p.token_to << " obj=" << obj;
          for (const auto& e : p.entries) os << " [" << e.node << ":" << e.depth_cm << "]";
        } else if constexpr (std::is_same_v<P, core::PositionReport>) {
          os << "relay=" << p.relay_to << " ids";
          for (auto id : p.ids) os << " " << id;
          os << " pos";
          for (const auto& q : p.positions) pt(q);
        } else if constexpr (std::is_same_v<P, core::NextSensor>) {
          os << "next=" << p.next_id << " ";
          pt(p.position);
        } else if constexpr (std::is_same_v<P, core::WaypointHandoff>) {
          os << "idx";
          for (auto i : p.indices) os << " " << i;
          os << " wp";
          for (const auto& q : p.waypoints) pt(q);
        } else if constexpr (std::is_same_v<P, core::RobotQuery>) {
          os << "want=" << int(p.want) << " ";
          pt(p.position);
        } else {
          os << "acked=" << p.seq;
        }
      },
      f.payload);
  os << "}";
  return os.str();
}

Frame frame(core::NodeId src, core::NodeId dst, std::uint16_t seq, core::Payload payload) {
  Frame f;
  f.src = src;
  f.dst = dst;
  f.seq = seq;
  f.payload = std::move(payload);
  return f;
}

WirePoint at(double x_m, double z_m) { return core::to_wire({x_m, z_m}, core::kDefaultXQuantum_m); }

// The typical case: 10 sensors 15 m apart, 30 m deep, V = 3 waypoints between neighbours.
Limits scenario_limits() {
  Limits l;
  l.max_depth_m = 30.0;
  l.max_x_m = 165.0;
  l.max_sensor_id = 10;
  l.max_waypoints = 27;
  return l;
}

core::DepthUpdate depth_update(std::size_t entries) {
  core::DepthUpdate p;
  p.iteration = 17;
  p.phase = 1;
  p.token_to = 4;
  p.objective_partial = 0.6931472f;
  for (std::size_t i = 0; i < entries; ++i) {
    const auto node = static_cast<std::uint16_t>(i == 0 ? 3 : core::kWaypointFlag | (6 + i - 1));
    p.entries.push_back({node, core::depth_to_wire(10.0 + 0.37 * static_cast<double>(i))});
  }
  return p;
}

core::PositionReport position_report(std::size_t sensors) {
  core::PositionReport p;
  p.relay_to = core::kPlannerId;
  for (std::size_t i = 1; i <= sensors; ++i) {
    p.ids.push_back(static_cast<std::uint16_t>(i));
    p.positions.push_back(at(15.0 * static_cast<double>(i), 9.87 + static_cast<double>(i)));
  }
  return p;
}

core::WaypointHandoff handoff(std::size_t waypoints) {
  core::WaypointHandoff p;
  for (std::size_t i = 0; i < waypoints; ++i) {
    p.indices.push_back(static_cast<std::uint16_t>(6 + i));
    p.waypoints.push_back(at(48.75 + 3.75 * static_cast<double>(i), 12.34));
  }
  return p;
}

// Frames of every payload type, as a 10-sensor scenario sends them (empty sequences included).
std::vector<Frame> samples() {
  core::PositionReport empty_report;
  empty_report.relay_to = 4;
  return {
      frame(3, core::kBroadcast, 1, depth_update(4)),
      frame(3, core::kBroadcast, 2, depth_update(0)),
      frame(1, core::kPlannerId, 5, position_report(1)),
      frame(9, 10, 6, position_report(10)),
      frame(5, 4, 7, empty_report),
      frame(4, core::kRobotId, 8, core::NextSensor{5, at(75.0, 11.11)}),
      frame(10, core::kRobotId, 9, core::NextSensor{0, {}}),
      frame(3, core::kRobotId, 10, handoff(3)),
      frame(3, core::kRobotId, 11, core::WaypointHandoff{}),
      frame(core::kRobotId, 3, 12, core::RobotQuery{1, at(45.0, 10.0)}),
      frame(core::kRobotId, 3, 14, core::Ack{11}),
      frame(3, core::kRobotId, 0, core::Ack{0}),
  };
}

// The typical frames plus extreme values, valid under the default (permissive) limits.
std::vector<Frame> all_samples() {
  auto all = samples();
  core::DepthUpdate converged;
  converged.phase = 2;
  converged.objective_partial = -std::numeric_limits<float>::max();
  converged.entries = {{0x7FFF, 0xFFFF}, {0xFFFF, 0}};
  all.push_back(frame(0x7FFF, core::kBroadcast, 0xFFFF, converged));
  all.push_back(frame(core::kRobotId, core::kPlannerId, 13, core::RobotQuery{0, {0xFFFF, 0xFFFF}}));
  all.push_back(frame(core::kPlannerId, core::kRobotId, 1, core::NextSensor{0x7FFF, {0xFFFF, 0xFFFF}}));
  return all;
}

// ---- round trips ----

TEST(WireRoundTrip, ToIdlThenFromIdlGivesTheFrameBack) {
  for (const Frame& f : all_samples()) {
    const Sample s = to_idl(f);
    EXPECT_EQ(s.index(), f.payload.index()) << describe(f);
    const Decoded d = from_idl(s);
    ASSERT_TRUE(d) << describe(f) << ": " << d.error;
    EXPECT_EQ(describe(*d.frame), describe(f));
  }
}

TEST(WireRoundTrip, SerializeThenDeserializeGivesTheFrameBack) {
  for (const Frame& f : all_samples()) {
    const auto bytes = serialize(f);
    const Decoded d = deserialize(f.payload.index(), bytes);
    ASSERT_TRUE(d) << describe(f) << ": " << d.error;
    EXPECT_EQ(describe(*d.frame), describe(f));
  }
}

TEST(WireRoundTrip, TypicalFramesPassTheScenarioLimits) {
  for (const Frame& f : samples()) {
    EXPECT_EQ(validate(f, scenario_limits()), std::nullopt) << describe(f);
  }
}

// Fast DDS must see exactly our bytes and sizes: the ledger and the real DataWriter agree.
template <class PubSub>
void expect_same_as_fast_dds(const Frame& f) {
  auto sample = std::get<typename PubSub::type>(to_idl(f));
  PubSub type;
  EXPECT_STREQ(type.getName(), type_name(f.payload.index()));
  const std::uint32_t provider = type.getSerializedSizeProvider(&sample)();
  EXPECT_EQ(provider, cdr_size(f)) << describe(f);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&sample, &payload));
  const auto ours = serialize(f);
  ASSERT_EQ(payload.length, ours.size()) << describe(f);
  EXPECT_TRUE(std::equal(ours.begin(), ours.end(), payload.data)) << describe(f);
}

TEST(WireSize, CdrSizeIsTheSerializedLengthAndWhatFastDdsSends) {
  for (const Frame& f : all_samples()) {
    EXPECT_EQ(cdr_size(f), serialize(f).size()) << describe(f);
    EXPECT_TRUE(with_frame_type(f.payload.index(), [&](const auto& b) {
      expect_same_as_fast_dds<typename std::decay_t<decltype(b)>::PubSubType>(f);
    }));
  }
}

TEST(WireSize, EachDepthEntryAddsFourBytes) {
  const std::size_t empty = cdr_size(frame(3, core::kBroadcast, 1, depth_update(0)));
  // 4 encapsulation + 6 header + iteration 2 + phase 1 + pad 1 + token 2 + pad 2 + float 4 + length 4
  EXPECT_EQ(empty, 24u);
  for (std::size_t n = 1; n <= 255; ++n) {
    const Frame f = frame(3, core::kBroadcast, 1, depth_update(n));
    EXPECT_EQ(cdr_size(f), empty + 4 * n) << n << " entries";
    EXPECT_EQ(serialize(f).size(), empty + 4 * n) << n << " entries";
  }
}

TEST(WireSize, EachReportedSensorAddsAboutSixBytes) {
  // ids are uint16 (2 B), positions 4 B each; the positions' length word realigns to 4 bytes.
  const std::size_t empty = cdr_size(frame(1, core::kPlannerId, 1, position_report(0)));
  for (std::size_t n = 1; n <= 40; ++n) {
    const std::size_t size = cdr_size(frame(1, core::kPlannerId, 1, position_report(n)));
    EXPECT_GE(size, empty + 6 * n);
    EXPECT_LE(size, empty + 6 * n + 2);
  }
}

TEST(WireSize, AnAckIsTwelveBytes) {
  // encapsulation 4 + header 6 (src, dst, seq) + acked_seq 2; all uint16, so no padding.
  const Frame ack = frame(core::kRobotId, 3, 14, core::Ack{11});
  EXPECT_EQ(cdr_size(ack), 12u);
  std::printf("Ack: %zu bytes of CDR, %.0f ms at 300 b/s before the frame overhead\n", cdr_size(ack),
              1000.0 * 8.0 * static_cast<double>(cdr_size(ack)) / 300.0);
}

TEST(WireTable, TypicalSizes) {
  struct Row {
    const char* what;
    Frame f;
    std::size_t expected;
  };
  const Row rows[] = {
      {"DepthUpdate: own depth + 3 waypoints", frame(3, core::kBroadcast, 1, depth_update(4)), 40},
      {"PositionReport: one sensor", frame(1, 2, 2, position_report(1)), 28},
      {"PositionReport: all 10 at the planner", frame(9, core::kPlannerId, 3, position_report(10)), 80},
      {"NextSensor", frame(4, core::kRobotId, 4, core::NextSensor{5, at(75.0, 11.11)}), 16},
      {"WaypointHandoff: 3 waypoints", frame(3, core::kRobotId, 5, handoff(3)), 40},
      {"RobotQuery", frame(core::kRobotId, 3, 6, core::RobotQuery{1, at(45.0, 10.0)}), 16},
      {"Ack", frame(core::kRobotId, 3, 7, core::Ack{5}), 12},
  };
  std::printf("%-40s %6s %12s\n", "message (10 sensors, V = 3)", "CDR B", "ms @300b/s");
  for (const Row& r : rows) {
    const std::size_t size = cdr_size(r.f);
    std::printf("%-40s %6zu %12.0f\n", r.what, size, 1000.0 * 8.0 * static_cast<double>(size) / 300.0);
    EXPECT_EQ(size, r.expected) << r.what;
    EXPECT_EQ(validate(r.f, scenario_limits()), std::nullopt) << r.what;
  }
}

TEST(WireTypes, NamesFollowThePayloadOrder) {
  EXPECT_STREQ(type_name(0), "aquapath::DepthUpdate");
  EXPECT_STREQ(type_name(5), "aquapath::Ack");
  EXPECT_STREQ(type_name(kTypeCount), "unknown");
}

// ---- the registry (idl/registry.h) ----

TEST(Registry, EachLineBindsOneTypeUnderOneName) {
  // The core name, the IDL type's DDS name and the topic all name the same type.
  std::size_t i = 0;
  for_each_frame_type([&](const auto& b) {
    using B = std::decay_t<decltype(b)>;
    const std::string name = core::kPayloadNames[i];
    EXPECT_EQ(type_name(i), "aquapath::" + name);
    EXPECT_STREQ(typename B::PubSubType().getName(), type_name(i));
    EXPECT_EQ(b.topic, "aquapath/" + name);
    EXPECT_EQ(kIndexOf<typename B::IdlType>, i);
    EXPECT_EQ(binding_of<typename B::IdlType>().topic, b.topic);
    ++i;
  });
  EXPECT_EQ(i, kTypeCount);
  EXPECT_EQ(kTypeCount, std::variant_size_v<core::Payload>);
}

TEST(Registry, TopicsAreDistinct) {
  std::vector<std::string> topics;
  for_each_frame_type([&](const auto& b) { topics.emplace_back(b.topic); });
  std::sort(topics.begin(), topics.end());
  EXPECT_EQ(std::adjacent_find(topics.begin(), topics.end()), topics.end());
}

TEST(Registry, WithFrameTypeCallsExactlyTheIndexedOne) {
  for (std::size_t index = 0; index < kTypeCount; ++index) {
    int calls = 0;
    std::size_t seen = kTypeCount;
    EXPECT_TRUE(with_frame_type(index, [&](const auto& b) {
      ++calls;
      seen = kIndexOf<typename std::decay_t<decltype(b)>::IdlType>;
    }));
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(seen, index);
  }
  EXPECT_FALSE(with_frame_type(kTypeCount, [](const auto&) { ADD_FAILURE() << "called for no type"; }));
}

TEST(Registry, SamplesFollowThePayloadOrder) {
  for (const Frame& f : all_samples()) {
    const Sample s = to_idl(f);
    EXPECT_EQ(s.index(), f.payload.index());
    EXPECT_STREQ(type_name(s.index()), ("aquapath::" + std::string(core::payload_name(f.payload))).c_str());
  }
}

// ---- validation ----

// The error names the offending field.
void expect_rejected(const Frame& f, const std::string& field) {
  const auto error = validate(f, scenario_limits());
  ASSERT_TRUE(error.has_value()) << describe(f);
  EXPECT_NE(error->find(field), std::string::npos) << *error;
  // The same frame is refused when it arrives as bytes.
  const Decoded d = deserialize(f.payload.index(), serialize(f), scenario_limits());
  EXPECT_FALSE(d);
  EXPECT_EQ(d.error, *error);
}

TEST(WireValidate, RejectsMismatchedParallelSequences) {
  auto report = position_report(3);
  report.positions.pop_back();
  expect_rejected(frame(1, core::kPlannerId, 1, report), "ids and positions");
  auto hand = handoff(3);
  hand.indices.push_back(9);
  expect_rejected(frame(3, core::kRobotId, 1, hand), "indices and waypoints");
}

TEST(WireValidate, RejectsAnIdlSampleWithMismatchedSequences) {
  ::aquapath::PositionReport s;
  s.src(1);
  s.dst(core::kPlannerId);
  s.relay_to(core::kPlannerId);
  s.ids({1, 2});
  s.positions().resize(1);
  const Decoded d = from_idl(s, scenario_limits());
  EXPECT_FALSE(d);
  EXPECT_NE(d.error.find("lengths differ: 2 vs 1"), std::string::npos) << d.error;
}

TEST(WireValidate, RejectsDepthsAndPositionsOutOfRange) {
  auto deep = depth_update(2);
  deep.entries[1].depth_cm = core::depth_to_wire(30.01);
  expect_rejected(frame(3, core::kBroadcast, 1, deep), "entries[1].depth_cm");
  auto at_max = depth_update(2);
  at_max.entries[1].depth_cm = core::depth_to_wire(30.0);
  EXPECT_EQ(validate(frame(3, core::kBroadcast, 1, at_max), scenario_limits()), std::nullopt);
  // kLostDepthCm on a sensor entry is no depth but a name (a sensor the sender knows lost); on a
  // waypoint it is a depth beyond the column.
  auto named = depth_update(2);
  named.entries.push_back({7, core::kLostDepthCm});
  EXPECT_EQ(validate(frame(3, core::kBroadcast, 1, named), scenario_limits()), std::nullopt);
  named.entries.back().node = core::kWaypointFlag | 7;
  expect_rejected(frame(3, core::kBroadcast, 1, named), "entries[2].depth_cm");

  expect_rejected(frame(4, core::kRobotId, 1, core::NextSensor{5, at(75.0, 31.0)}), "NextSensor.position.z_cm");
  expect_rejected(frame(core::kRobotId, 3, 1, core::RobotQuery{0, at(170.0, 5.0)}), "RobotQuery.position.x_dm");
  auto report = position_report(3);
  report.positions[2].z_cm = 0xFFFF;
  expect_rejected(frame(1, core::kPlannerId, 1, report), "positions[2].z_cm");
}

TEST(WireValidate, PositionsAreCheckedInTheRunsXQuantum) {
  // channel.x_quantum_m = 0.25: x_dm counts quarter metres; a 15 000 m layout is 60 000 of them.
  Limits l = scenario_limits();
  l.max_x_m = 15000.0;
  l.x_quantum_m = 0.25;
  const auto query = [](std::uint16_t x) {
    return frame(core::kRobotId, 3, 1, core::RobotQuery{0, WirePoint{x, 500}});
  };
  EXPECT_EQ(validate(query(60000), l), std::nullopt);
  const auto error = validate(query(60001), l);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("RobotQuery.position.x_dm = 60001 (15000.25 m) exceeds max_x_m 15000.00 m"), std::string::npos)
      << *error;
  EXPECT_EQ(deserialize(query(60001).payload.index(), serialize(query(60001)), l).error, *error);
  // The bytes do not depend on the quantum: a WirePoint is two uint16 either way.
  EXPECT_EQ(cdr_size(query(60000)), cdr_size(query(600)));
}

TEST(WireValidate, RejectsIdsBeyondTheScenario) {
  expect_rejected(frame(11, core::kBroadcast, 1, depth_update(1)), "src");
  expect_rejected(frame(0, core::kBroadcast, 1, depth_update(1)), "src");
  expect_rejected(frame(core::kBroadcast, 3, 1, core::Ack{1}), "src");
  expect_rejected(frame(3, 12, 1, core::Ack{1}), "dst");
  auto token = depth_update(1);
  token.token_to = 11;
  expect_rejected(frame(3, core::kBroadcast, 1, token), "token_to");
  auto entry = depth_update(2);
  entry.entries[0].node = 11;
  expect_rejected(frame(3, core::kBroadcast, 1, entry), "entries[0].node");
  auto waypoint = depth_update(2);
  waypoint.entries[1].node = core::kWaypointFlag | 27;  // 27 waypoints: indices 0..26
  expect_rejected(frame(3, core::kBroadcast, 1, waypoint), "waypoint 27");
  auto report = position_report(10);
  report.ids[4] = 42;
  expect_rejected(frame(1, core::kPlannerId, 1, report), "ids[4]");
  auto relay = position_report(1);
  relay.relay_to = core::kRobotId;
  expect_rejected(frame(1, 2, 1, relay), "relay_to");
  expect_rejected(frame(4, core::kRobotId, 1, core::NextSensor{11, at(75.0, 1.0)}), "next_id");
  auto hand = handoff(2);
  hand.indices[1] = 27;
  expect_rejected(frame(3, core::kRobotId, 1, hand), "indices[1]");
}

TEST(WireValidate, RejectsOtherMalformedValues) {
  auto nan = depth_update(1);
  nan.objective_partial = std::numeric_limits<float>::quiet_NaN();
  expect_rejected(frame(3, core::kBroadcast, 1, nan), "objective_partial");
  auto inf = depth_update(1);
  inf.objective_partial = std::numeric_limits<float>::infinity();
  expect_rejected(frame(3, core::kBroadcast, 1, inf), "objective_partial");
  auto phase = depth_update(1);
  phase.phase = 8;  // 0..4 are the token phases, 5..7 the parallel states
  expect_rejected(frame(3, core::kBroadcast, 1, phase), "phase");
  expect_rejected(frame(core::kRobotId, 3, 1, core::RobotQuery{3, at(45.0, 1.0)}), "want");
  auto unsorted = handoff(3);
  std::swap(unsorted.indices[0], unsorted.indices[1]);
  expect_rejected(frame(3, core::kRobotId, 1, unsorted), "not strictly ascending");
  auto duplicate = handoff(2);
  duplicate.indices[1] = duplicate.indices[0];
  expect_rejected(frame(3, core::kRobotId, 1, duplicate), "not strictly ascending");
  // The IDL bound (255) holds even with permissive limits.
  auto big = depth_update(0);
  big.entries.assign(256, {3, 100});
  const auto error = validate(frame(3, core::kBroadcast, 1, big));
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("IDL bound"), std::string::npos) << *error;
  big.entries.resize(255);
  EXPECT_EQ(validate(frame(3, core::kBroadcast, 1, big)), std::nullopt);
}

// ---- hostile bytes ----

TEST(WireDeserialize, RejectsEveryTruncation) {
  for (const Frame& f : all_samples()) {
    const auto bytes = serialize(f);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
      const Decoded d = deserialize(f.payload.index(), cut);
      EXPECT_FALSE(d) << describe(f) << " cut to " << n << " of " << bytes.size();
    }
  }
}

TEST(WireDeserialize, RejectsWrongTypeTrailingBytesAndHugeLengths) {
  const Frame f = frame(3, core::kBroadcast, 1, depth_update(4));
  auto bytes = serialize(f);
  EXPECT_FALSE(deserialize(kTypeCount, bytes));
  EXPECT_FALSE(deserialize(0, nullptr, 0));
  // An Ack's bytes read as an Ack only; as a NextSensor they are too short.
  const auto ack = serialize(frame(core::kRobotId, 3, 1, core::Ack{1}));
  EXPECT_FALSE(deserialize(2, ack));
  // A DepthUpdate read as an Ack leaves most of its bytes over.
  const Decoded as_ack = deserialize(5, bytes);
  EXPECT_FALSE(as_ack);
  EXPECT_NE(as_ack.error.find("left over"), std::string::npos) << as_ack.error;
  // Up to 3 padding bytes are tolerated, 4 are not.
  auto padded = bytes;
  padded.insert(padded.end(), 3, 0);
  EXPECT_TRUE(deserialize(0, padded));
  padded.push_back(0);
  EXPECT_FALSE(deserialize(0, padded));
  // A length word of 0xFFFFFFFF must fail on the bytes at hand, not allocate 4 G entries.
  auto huge = bytes;
  const std::size_t length_at = 4 + 16;  // encapsulation + fixed part of DepthUpdate
  for (std::size_t i = 0; i < 4; ++i) huge[length_at + i] = 0xFF;
  const Decoded d = deserialize(0, huge);
  EXPECT_FALSE(d);
  EXPECT_NE(d.error.find("malformed CDR"), std::string::npos) << d.error;
}

TEST(WireDeserialize, AcceptsBigEndianSenders) {
  const Frame f = frame(9, 10, 6, position_report(10));
  auto sample = std::get<::aquapath::PositionReport>(to_idl(f));
  std::vector<char> buffer(cdr_size(f));
  eprosima::fastcdr::FastBuffer fb(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::BIG_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  sample.serialize(cdr);
  ASSERT_EQ(cdr.getSerializedDataLength(), cdr_size(f));
  const std::vector<std::uint8_t> bytes(buffer.begin(), buffer.end());
  EXPECT_EQ(bytes[1], 0x00);  // CDR_BE: the encapsulation says big-endian
  const Decoded d = deserialize(1, bytes);
  ASSERT_TRUE(d) << d.error;
  EXPECT_EQ(describe(*d.frame), describe(f));
}

}  // namespace
}  // namespace aquapath::wire
