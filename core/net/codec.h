#pragma once
/// The compact on-air codec (`channel.codec: packed`), in the spirit of DCCL: every field of a
/// frame is a bounded integer written in as few bits as its bounds need, the bounds coming from
/// the scenario every node knows (the sensor ids, the number of waypoints, the water depth, the
/// column's length, the iteration cap). A real encoder and decoder: the simulator and the channel
/// emulator charge a frame's air time by its packed size and deliver what decode(encode(frame))
/// gives, so receivers see exactly what a modem would have carried.
///
/// Layout (most significant bit first, no padding between fields; the frame is padded with zeros
/// to whole bytes):
///   header      type (3 bits: Payload's index), src, dst (node codes), seq (16 bits)
///   DepthUpdate has_iteration (1) [iteration], phase (3), has_token_to (1) [token_to (node
///               code)], has_partial (1) [partial: 32-bit float, its IEEE bits], own_block (1)
///               [the depths of the sender and its waypoints, in the entries' first places, in
///               the order every node knows from the deployment plan], count, count × (is_waypoint
///               (1), sensor id or waypoint index, depth) for the rest
///   PositionReport  relay_to, count, count × (id), count × (x, z)
///   NextSensor  next_id, x, z
///   WaypointHandoff own_indices (1) [else count, count × (index)]: the sender's waypoints;
///               plan_x (1): every x is the plan's for its index, then one z per index [else
///               count, count × (x, z)]
///   RobotQuery  want (1: 0 next sensor, 1 waypoints), x, z, [after_loss (1), only for want 2,
///               kWantWaypointsAfterLoss: then the want bit is 1 and this tail bit 1]
///   Ack         seq (16)
/// A node code is a sensor id (0 … max id; 0 is "none"), max id + 1 the robot, + 2 the planner,
/// + 3 broadcast. Depths are centimetres over [0, depth_m], x decimetres over [0, x_max_m]. A value
/// outside its field's bounds (only a misbehaving node sends one) saturates at the bound, and a
/// list longer than its bound is cut at it; the receivers' validation then judges the frame.
/// The encoding is canonical: decode accepts exactly the bytes encode writes for some frame.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/net/messages.h"

namespace aquapath::core {

/// The bounds of every field, from the scenario.
struct CodecBounds {
  NodeId max_sensor_id = 1;     ///< the largest sensor id
  std::size_t waypoints = 0;    ///< waypoint indices are below this
  std::size_t max_entries = 1;  ///< DepthUpdate entries, PositionReport and hand-off lengths
  std::uint16_t max_depth_cm = 3000;
  std::uint16_t max_x_dm = 65535;  ///< in x quanta (WirePoint::x_dm): the codec needs no metres
  std::uint16_t max_iteration = 65535;
  /// Per sensor id: the waypoints it owns, ascending (a DepthUpdate's own block).
  std::vector<std::vector<std::uint16_t>> owned;
  /// Per waypoint index: its x on the wire (x quanta), from the deployment plan.
  std::vector<std::uint16_t> waypoint_x_dm;
};

/// Bits needed for the values 0 … max.
int bits_for(std::uint64_t max);

/// Encodes and decodes frames within `bounds`.
class PackedCodec {
 public:
  explicit PackedCodec(const CodecBounds& bounds);
  /// The frame's bits, padded to whole bytes.
  std::vector<std::uint8_t> encode(const Frame& frame) const;
  /// The frame back, or nullopt (with `error` set when given) for bytes no encoder wrote.
  std::optional<Frame> decode(const std::vector<std::uint8_t>& bytes, std::string* error = nullptr) const;
  /// Bytes of the encoded frame (without the modem's overhead), without encoding it.
  std::size_t size_bytes(const Frame& frame) const;
  /// What a receiver decodes: decode(encode(frame)).
  Frame carry(const Frame& frame) const;
  const CodecBounds& bounds() const { return bounds_; }

 private:
  std::vector<std::uint16_t> own_block(NodeId src) const;
  std::vector<std::uint16_t> own_waypoints(NodeId src) const;
  CodecBounds bounds_;
  int node_bits_, seq_bits_, iteration_bits_, entry_index_bits_, depth_bits_, x_bits_, count_bits_, waypoint_bits_;
};

}  // namespace aquapath::core
