#include "idl/wire.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <utility>

namespace aquapath::wire {
namespace {

namespace idl = ::aquapath;

// The IDL constants and core/net/messages.h must agree: a mismatch is a build error, not a field bug.
static_assert(idl::NODE_BROADCAST == core::kBroadcast);
static_assert(idl::NODE_ROBOT == core::kRobotId);
static_assert(idl::NODE_PLANNER == core::kPlannerId);
static_assert(idl::WAYPOINT_FLAG == core::kWaypointFlag);
// The order of the frame types is idl/registry.h's, checked there against core::Payload.

// ---- core → IDL ----

idl::WirePoint to_idl_point(const core::WirePoint& p) {
  idl::WirePoint w;
  w.x_dm(p.x_dm);
  w.z_cm(p.z_cm);
  return w;
}

std::vector<idl::WirePoint> to_idl_points(const std::vector<core::WirePoint>& points) {
  std::vector<idl::WirePoint> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(to_idl_point(p));
  return out;
}

template <class S>
S with_header(const core::Frame& f) {
  S s;
  s.src(f.src);
  s.dst(f.dst);
  s.seq(f.seq);
  return s;
}

idl::DepthUpdate to_sample(const core::Frame& f, const core::DepthUpdate& p) {
  auto s = with_header<idl::DepthUpdate>(f);
  s.iteration(p.iteration);
  s.phase(p.phase);
  s.token_to(p.token_to);
  s.objective_partial(p.objective_partial);
  s.entries().reserve(p.entries.size());
  for (const auto& e : p.entries) {
    idl::DepthEntry w;
    w.node(e.node);
    w.depth_cm(e.depth_cm);
    s.entries().push_back(w);
  }
  return s;
}

idl::PositionReport to_sample(const core::Frame& f, const core::PositionReport& p) {
  auto s = with_header<idl::PositionReport>(f);
  s.relay_to(p.relay_to);
  s.ids(p.ids);
  s.positions(to_idl_points(p.positions));
  return s;
}

idl::NextSensor to_sample(const core::Frame& f, const core::NextSensor& p) {
  auto s = with_header<idl::NextSensor>(f);
  s.next_id(p.next_id);
  s.position(to_idl_point(p.position));
  return s;
}

idl::WaypointHandoff to_sample(const core::Frame& f, const core::WaypointHandoff& p) {
  auto s = with_header<idl::WaypointHandoff>(f);
  s.indices(p.indices);
  s.waypoints(to_idl_points(p.waypoints));
  return s;
}

idl::RobotQuery to_sample(const core::Frame& f, const core::RobotQuery& p) {
  auto s = with_header<idl::RobotQuery>(f);
  s.want(p.want);
  s.position(to_idl_point(p.position));
  return s;
}

idl::Ack to_sample(const core::Frame& f, const core::Ack& p) {
  auto s = with_header<idl::Ack>(f);
  s.acked_seq(p.seq);
  return s;
}

// ---- IDL → core ----

core::WirePoint from_idl_point(const idl::WirePoint& w) { return {w.x_dm(), w.z_cm()}; }

std::vector<core::WirePoint> from_idl_points(const std::vector<idl::WirePoint>& points) {
  std::vector<core::WirePoint> out;
  out.reserve(points.size());
  for (const auto& w : points) out.push_back(from_idl_point(w));
  return out;
}

template <class S>
core::Frame header_of(const S& s) {
  core::Frame f;
  f.src = s.src();
  f.dst = s.dst();
  f.seq = s.seq();
  return f;
}

core::Payload payload_of(const idl::DepthUpdate& s) {
  core::DepthUpdate p;
  p.iteration = s.iteration();
  p.phase = s.phase();
  p.token_to = s.token_to();
  p.objective_partial = s.objective_partial();
  p.entries.reserve(s.entries().size());
  for (const auto& e : s.entries()) p.entries.push_back({e.node(), e.depth_cm()});
  return p;
}

core::Payload payload_of(const idl::PositionReport& s) {
  core::PositionReport p;
  p.relay_to = s.relay_to();
  p.ids = s.ids();
  p.positions = from_idl_points(s.positions());
  return p;
}

core::Payload payload_of(const idl::NextSensor& s) {
  core::NextSensor p;
  p.next_id = s.next_id();
  p.position = from_idl_point(s.position());
  return p;
}

core::Payload payload_of(const idl::WaypointHandoff& s) {
  core::WaypointHandoff p;
  p.indices = s.indices();
  p.waypoints = from_idl_points(s.waypoints());
  return p;
}

core::Payload payload_of(const idl::RobotQuery& s) {
  core::RobotQuery p;
  p.want = s.want();
  p.position = from_idl_point(s.position());
  return p;
}

core::Payload payload_of(const idl::Ack& s) {
  core::Ack p;
  p.seq = s.acked_seq();
  return p;
}

template <class S>
Decoded decode(const S& s, const Limits& limits) {
  core::Frame f = header_of(s);
  f.payload = payload_of(s);
  Decoded d;
  if (auto error = validate(f, limits)) {
    d.error = std::move(*error);
  } else {
    d.frame = std::move(f);
  }
  return d;
}

// ---- validation ----

using Error = std::optional<std::string>;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

std::string id_text(core::NodeId id) {
  switch (id) {
    case core::kBroadcast:
      return "0xFFFF (broadcast)";
    case core::kRobotId:
      return "0xFFFE (robot)";
    case core::kPlannerId:
      return "0xFFFD (planner)";
    default:
      return std::to_string(id);
  }
}

bool is_sensor(core::NodeId id, const Limits& l) {
  return id >= 1 && id <= l.max_sensor_id && id < core::kWaypointFlag;
}

std::string sensor_range(const Limits& l) {
  const unsigned last = l.max_sensor_id < core::kWaypointFlag ? l.max_sensor_id : core::kWaypointFlag - 1u;
  return "a sensor 1.." + std::to_string(last);
}

Error bad_id(const char* field, core::NodeId id, const std::string& accepted) {
  return std::string(field) + " = " + id_text(id) + " is not " + accepted;
}

Error check_point(const core::WirePoint& p, const std::string& field, const Limits& l) {
  if (p.x_dm > core::x_to_wire(l.max_x_m, l.x_quantum_m)) {
    return field + ".x_dm = " + std::to_string(p.x_dm) + " (" + metres(core::x_from_wire(p.x_dm, l.x_quantum_m)) +
           ") exceeds max_x_m " + metres(l.max_x_m);
  }
  if (p.z_cm > core::depth_to_wire(l.max_depth_m)) {
    return field + ".z_cm = " + std::to_string(p.z_cm) + " (" + metres(core::depth_from_wire(p.z_cm)) +
           ") exceeds max_depth_m " + metres(l.max_depth_m);
  }
  return std::nullopt;
}

Error check_bound(const char* field, std::size_t size) {
  if (size > idl::MAX_ENTRIES) {
    return std::string(field) + " has " + std::to_string(size) + " elements, the IDL bound is " +
           std::to_string(idl::MAX_ENTRIES);
  }
  return std::nullopt;
}

Error check_parallel(const char* what, std::size_t a, std::size_t b) {
  if (a != b) return std::string(what) + " lengths differ: " + std::to_string(a) + " vs " + std::to_string(b);
  return std::nullopt;
}

Error check(const core::DepthUpdate& p, const Limits& l) {
  if (p.phase > 7) return "DepthUpdate.phase = " + std::to_string(p.phase) + " is not in 0..7";
  if (p.token_to != 0 && !is_sensor(p.token_to, l)) {
    return bad_id("DepthUpdate.token_to", p.token_to, "0 or " + sensor_range(l));
  }
  if (!std::isfinite(p.objective_partial)) return std::string("DepthUpdate.objective_partial is not finite");
  if (auto e = check_bound("DepthUpdate.entries", p.entries.size())) return e;
  const unsigned max_cm = core::depth_to_wire(l.max_depth_m);
  for (std::size_t i = 0; i < p.entries.size(); ++i) {
    const auto& e = p.entries[i];
    const std::string field = "DepthUpdate.entries[" + std::to_string(i) + "]";
    if (e.node & core::kWaypointFlag) {
      const std::size_t index = e.node & ~core::kWaypointFlag & 0xFFFFu;
      if (index >= l.max_waypoints) {
        return field + ".node names waypoint " + std::to_string(index) + ", beyond max_waypoints " +
               std::to_string(l.max_waypoints);
      }
    } else if (!is_sensor(e.node, l)) {
      return bad_id((field + ".node").c_str(), e.node, sensor_range(l) + " nor a waypoint");
    }
    // A sensor entry of kLostDepthCm is no depth: it names a sensor the sender knows lost.
    if (e.depth_cm > max_cm && !core::names_lost(e)) {
      return field + ".depth_cm = " + std::to_string(e.depth_cm) + " (" + metres(core::depth_from_wire(e.depth_cm)) +
             ") exceeds max_depth_m " + metres(l.max_depth_m);
    }
  }
  return std::nullopt;
}

Error check(const core::PositionReport& p, const Limits& l) {
  if (p.relay_to != core::kPlannerId && !is_sensor(p.relay_to, l)) {
    return bad_id("PositionReport.relay_to", p.relay_to, sensor_range(l) + " or the planner");
  }
  if (auto e = check_parallel("PositionReport ids and positions", p.ids.size(), p.positions.size())) return e;
  if (auto e = check_bound("PositionReport.ids", p.ids.size())) return e;
  for (std::size_t i = 0; i < p.ids.size(); ++i) {
    const std::string field = "PositionReport.ids[" + std::to_string(i) + "]";
    if (!is_sensor(p.ids[i], l)) return bad_id(field.c_str(), p.ids[i], sensor_range(l));
    if (auto e = check_point(p.positions[i], "PositionReport.positions[" + std::to_string(i) + "]", l)) return e;
  }
  return std::nullopt;
}

Error check(const core::NextSensor& p, const Limits& l) {
  if (p.next_id != 0 && !is_sensor(p.next_id, l)) {
    return bad_id("NextSensor.next_id", p.next_id, "0 or " + sensor_range(l));
  }
  return check_point(p.position, "NextSensor.position", l);
}

Error check(const core::WaypointHandoff& p, const Limits& l) {
  if (auto e = check_parallel("WaypointHandoff indices and waypoints", p.indices.size(), p.waypoints.size())) {
    return e;
  }
  if (auto e = check_bound("WaypointHandoff.indices", p.indices.size())) return e;
  for (std::size_t i = 0; i < p.indices.size(); ++i) {
    const std::string field = "WaypointHandoff.indices[" + std::to_string(i) + "]";
    if (p.indices[i] >= l.max_waypoints) {
      return field + " = " + std::to_string(p.indices[i]) + " is beyond max_waypoints " +
             std::to_string(l.max_waypoints);
    }
    if (i > 0 && p.indices[i] <= p.indices[i - 1]) return field + " is not strictly ascending";
    if (auto e = check_point(p.waypoints[i], "WaypointHandoff.waypoints[" + std::to_string(i) + "]", l)) return e;
  }
  return std::nullopt;
}

Error check(const core::RobotQuery& p, const Limits& l) {
  if (p.want > core::kWantWaypointsAfterLoss)
    return "RobotQuery.want = " + std::to_string(p.want) + " is not 0, 1 or 2";
  return check_point(p.position, "RobotQuery.position", l);
}

Error check(const core::Ack&, const Limits&) { return std::nullopt; }

/// An empty IDL sample of frame type `index` (< kTypeCount).
Sample make_sample(std::size_t index) {
  Sample sample;
  with_frame_type(index, [&](const auto& b) { sample.emplace<typename std::decay_t<decltype(b)>::IdlType>(); });
  return sample;
}

}  // namespace

const char* type_name(std::size_t index) {
  // The names fastddsgen gave the types: what DDS registers and other vendors' tools see.
  static const std::array<std::string, kTypeCount> names = [] {
    std::array<std::string, kTypeCount> n;
    std::size_t i = 0;
    for_each_frame_type([&](const auto& b) { n[i++] = typename std::decay_t<decltype(b)>::PubSubType().getName(); });
    return n;
  }();
  return index < kTypeCount ? names[index].c_str() : "unknown";
}

Sample to_idl(const core::Frame& frame) {
  return std::visit([&](const auto& p) -> Sample { return to_sample(frame, p); }, frame.payload);
}

Decoded from_idl(const Sample& sample, const Limits& limits) {
  return std::visit([&](const auto& s) { return decode(s, limits); }, sample);
}

std::optional<std::string> validate(const core::Frame& frame, const Limits& limits) {
  const bool src_ok = frame.src == core::kRobotId || frame.src == core::kPlannerId || is_sensor(frame.src, limits);
  if (!src_ok) return bad_id("src", frame.src, sensor_range(limits) + ", the robot or the planner");
  const bool dst_ok = frame.dst == core::kBroadcast || frame.dst == core::kRobotId || frame.dst == core::kPlannerId ||
                      is_sensor(frame.dst, limits);
  if (!dst_ok) return bad_id("dst", frame.dst, sensor_range(limits) + ", the robot, the planner or broadcast");
  return std::visit([&](const auto& p) { return check(p, limits); }, frame.payload);
}

std::size_t cdr_size(const core::Frame& frame) {
  // The same sum Fast DDS's get_serialized_size_provider() makes: CDR of the sample + encapsulation.
  return std::visit(
      [](const auto& s) { return std::decay_t<decltype(s)>::getCdrSerializedSize(s) + kEncapsulation_bytes; },
      to_idl(frame));
}

std::vector<std::uint8_t> serialize(const core::Frame& frame) {
  const Sample sample = to_idl(frame);
  std::vector<std::uint8_t> bytes(
      std::visit([](const auto& s) { return std::decay_t<decltype(s)>::getCdrSerializedSize(s); }, sample) +
      kEncapsulation_bytes);
  // A buffer of exactly cdr_size(): Fast CDR throws if the size were ever short.
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  std::visit([&](const auto& s) { s.serialize(cdr); }, sample);
  bytes.resize(cdr.getSerializedDataLength());
  return bytes;
}

Decoded deserialize(std::size_t type_index, const std::uint8_t* data, std::size_t size, const Limits& limits) {
  Decoded d;
  if (type_index >= kTypeCount) {
    d.error = "type index " + std::to_string(type_index) + " is not 0.." + std::to_string(kTypeCount - 1);
    return d;
  }
  if (data == nullptr || size < kEncapsulation_bytes) {
    d.error =
        std::string(type_name(type_index)) + ": " + std::to_string(size) + " bytes, shorter than the encapsulation";
    return d;
  }
  Sample sample = make_sample(type_index);
  std::size_t consumed = 0;
  try {
    // Fast CDR only reads through this pointer when deserializing.
    eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(reinterpret_cast<const char*>(data)), size);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    std::visit([&](auto& s) { s.deserialize(cdr); }, sample);
    consumed = cdr.getSerializedDataLength();
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    d.error = std::string(type_name(type_index)) + ": malformed CDR (" + e.what() + ")";
    return d;
  }
  // Up to 3 bytes may pad the payload to a 4-byte boundary; more means a different type or garbage.
  if (size - consumed > 3) {
    d.error = std::string(type_name(type_index)) + ": " + std::to_string(size - consumed) +
              " bytes left over after the sample";
    return d;
  }
  return from_idl(sample, limits);
}

Decoded deserialize(std::size_t type_index, const std::vector<std::uint8_t>& bytes, const Limits& limits) {
  return deserialize(type_index, bytes.data(), bytes.size(), limits);
}

}  // namespace aquapath::wire
