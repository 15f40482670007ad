#pragma once
/// The core frames (core/net/messages.h) as IDL samples (idl/aquapath.idl): conversion both ways,
/// validation of what a receiver decodes, the CDR size the acoustic channel charges, and CDR bytes
/// for tests and transports. One IDL sample is one acoustic frame.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/net/messages.h"
#include "idl/registry.h"  // the frame types: Sample, kTypeCount

namespace aquapath::wire {

/// Bytes of the CDR encapsulation header in front of every serialized sample.
constexpr std::size_t kEncapsulation_bytes = 4;

/// What a received frame must respect. The defaults accept every value the wire can represent;
/// a process narrows them to its scenario (sensor count, water depth, number of waypoints).
struct Limits {
  double max_depth_m = 655.35;  ///< deepest z of any position or depth entry
  double max_x_m = 6553.5;      ///< largest x of any position
  /// The run's x quantum (`channel.x_quantum_m`): what WirePoint::x_dm counts. The default limits
  /// accept every x the wire can carry with the default quantum.
  double x_quantum_m = core::kDefaultXQuantum_m;
  /// Sensor ids are 1 … max_sensor_id; below kWaypointFlag, so that a DepthEntry can tell them apart.
  core::NodeId max_sensor_id = core::kWaypointFlag - 1;
  std::size_t max_waypoints = core::kWaypointFlag;  ///< waypoint indices are 0 … max_waypoints-1
};

/// A decoded frame, or why it was rejected.
struct Decoded {
  std::optional<core::Frame> frame;
  std::string error;  ///< empty when `frame` holds a value
  explicit operator bool() const { return frame.has_value(); }
};

/// The DDS type name of message type `index` ("aquapath::DepthUpdate", …).
const char* type_name(std::size_t index);

/// The IDL sample of a frame (the frame header goes into every sample).
Sample to_idl(const core::Frame& frame);

/// The frame of an IDL sample (of any frame type: it converts to Sample), validated against `limits`.
Decoded from_idl(const Sample& sample, const Limits& limits = {});

/// Why a frame is malformed (unknown or reserved ids, parallel sequences of different lengths,
/// sequences beyond the IDL bound, values beyond `limits`, a non-finite objective), or nullopt.
std::optional<std::string> validate(const core::Frame& frame, const Limits& limits = {});

/// The CDR size of the frame's IDL sample, encapsulation header included: what the channel
/// charges before its per-frame overhead. Equals serialize(frame).size().
std::size_t cdr_size(const core::Frame& frame);

/// The frame as a serialized DDS payload: encapsulation header, then the CDR of its IDL sample.
std::vector<std::uint8_t> serialize(const core::Frame& frame);

/// The frame of a serialized payload of message type `type_index` (core::Payload's index), validated
/// against `limits`; truncated, over-long or malformed bytes are rejected with a reason.
Decoded deserialize(std::size_t type_index, const std::uint8_t* data, std::size_t size, const Limits& limits = {});
Decoded deserialize(std::size_t type_index, const std::vector<std::uint8_t>& bytes, const Limits& limits = {});

}  // namespace aquapath::wire
