#include "core/net/codec.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace aquapath::core {

int bits_for(std::uint64_t max) {
  int b = 0;
  while (b < 64 && (max >> b) != 0) ++b;
  return std::max(b, 1);
}

namespace {

class BitWriter {
 public:
  void put(std::uint64_t value, int bits) {
    for (int i = bits - 1; i >= 0; --i) {
      if (used_ % 8 == 0) bytes_.push_back(0);
      if ((value >> i) & 1u) bytes_.back() |= static_cast<std::uint8_t>(0x80u >> (used_ % 8));
      ++used_;
    }
  }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t used_ = 0;
};

/// Reads fields; a read past the end sets `bad` and yields 0.
class BitReader {
 public:
  explicit BitReader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  std::uint64_t get(int bits) {
    std::uint64_t v = 0;
    for (int i = 0; i < bits; ++i) {
      if (pos_ >= bytes_.size() * 8) {
        bad = true;
        return 0;
      }
      v = (v << 1) | ((bytes_[pos_ / 8] >> (7 - pos_ % 8)) & 1u);
      ++pos_;
    }
    return v;
  }
  /// Only zero padding is left.
  bool at_end() const {
    if (bytes_.size() * 8 - pos_ >= 8) return false;
    for (std::size_t p = pos_; p < bytes_.size() * 8; ++p) {
      if ((bytes_[p / 8] >> (7 - p % 8)) & 1u) return false;
    }
    return true;
  }
  bool bad = false;

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t pos_ = 0;
};

std::uint64_t saturate(std::uint64_t v, std::uint64_t max) { return std::min(v, max); }

}  // namespace

PackedCodec::PackedCodec(const CodecBounds& b) : bounds_(b) {
  if (b.max_sensor_id < 1 || b.max_sensor_id > 0xFFF0) throw std::invalid_argument("PackedCodec: bad max_sensor_id");
  node_bits_ = bits_for(std::uint64_t{b.max_sensor_id} + 3);
  seq_bits_ = 16;
  iteration_bits_ = bits_for(b.max_iteration);
  waypoint_bits_ = bits_for(b.waypoints > 0 ? b.waypoints - 1 : 0);
  entry_index_bits_ = std::max(bits_for(b.max_sensor_id), waypoint_bits_);
  depth_bits_ = bits_for(b.max_depth_cm);
  x_bits_ = bits_for(b.max_x_dm);
  count_bits_ = bits_for(std::max<std::size_t>(b.max_entries, 1));
}

std::vector<std::uint8_t> PackedCodec::encode(const Frame& f) const {
  BitWriter w;
  const std::uint64_t max_id = bounds_.max_sensor_id;
  auto node = [&](NodeId id) {
    std::uint64_t code = 0;  // an id nobody has: "none"
    if (id <= max_id) code = id;
    if (id == kRobotId) code = max_id + 1;
    if (id == kPlannerId) code = max_id + 2;
    if (id == kBroadcast) code = max_id + 3;
    w.put(code, node_bits_);
  };
  auto count = [&](std::size_t n) {
    const std::size_t c = std::min(n, bounds_.max_entries);
    w.put(c, count_bits_);
    return c;
  };
  auto point = [&](const WirePoint& p) {
    w.put(saturate(p.x_dm, bounds_.max_x_dm), x_bits_);
    w.put(saturate(p.z_cm, bounds_.max_depth_cm), depth_bits_);
  };
  w.put(f.payload.index(), 3);
  node(f.src);
  node(f.dst);
  w.put(f.seq, seq_bits_);
  if (const auto* u = std::get_if<DepthUpdate>(&f.payload)) {
    w.put(u->iteration != 0, 1);
    if (u->iteration != 0) w.put(saturate(u->iteration, bounds_.max_iteration), iteration_bits_);
    w.put(saturate(u->phase, 7), 3);
    w.put(u->token_to != 0, 1);
    if (u->token_to != 0) node(u->token_to);
    if (saturate(u->phase, 7) >= static_cast<std::uint8_t>(TokenPhase::kActive)) {  // the phase as written
      // The parallel schedule carries no sum: objective_partial names a lost sensor (an id) or
      // is 0 (docs/faults.md, "the names of the lost"), so it travels as a node id.
      // A value that is no sensor id is written as name 0, which the decoder refuses (as the
      // agents refuse it under CDR).
      const NodeId name = lost_name(u->objective_partial);
      w.put(u->objective_partial != 0.0f, 1);
      if (u->objective_partial != 0.0f) node(name <= max_id ? name : NodeId{0});
    } else {
      std::uint32_t raw = 0;
      std::memcpy(&raw, &u->objective_partial, sizeof raw);
      w.put(raw != 0, 1);
      if (raw != 0) w.put(raw, 32);
    }
    const std::vector<std::uint16_t> block = own_block(f.src);
    bool own = !block.empty() && u->entries.size() >= block.size();
    for (std::size_t i = 0; own && i < block.size(); ++i) own = u->entries[i].node == block[i];
    w.put(own, 1);
    std::size_t first = 0;
    if (own) {
      for (; first < block.size(); ++first)
        w.put(saturate(u->entries[first].depth_cm, bounds_.max_depth_cm), depth_bits_);
    }
    const std::size_t n = count(u->entries.size() - first);
    for (std::size_t i = first; i < first + n; ++i) {
      const DepthEntry& e = u->entries[i];
      const bool waypoint = (e.node & kWaypointFlag) != 0;
      w.put(waypoint, 1);
      const std::uint64_t index = waypoint ? e.node & ~kWaypointFlag : e.node;
      const std::uint64_t max_index = waypoint ? (bounds_.waypoints > 0 ? bounds_.waypoints - 1 : 0) : max_id;
      if (names_lost(e) || (!waypoint && index == 0)) {
        // A sensor named lost: sensor code 0 (no sensor has id 0), then the id in the same width.
        // An id beyond the sensors, or a depth for sensor 0, is written as name 0: refused.
        w.put(0, entry_index_bits_);
        w.put(names_lost(e) && index <= max_id ? index : 0, entry_index_bits_);
        continue;
      }
      w.put(saturate(index, max_index), entry_index_bits_);
      w.put(saturate(e.depth_cm, bounds_.max_depth_cm), depth_bits_);
    }
  } else if (const auto* r = std::get_if<PositionReport>(&f.payload)) {
    node(r->relay_to);
    const std::size_t ni = count(r->ids.size());
    for (std::size_t i = 0; i < ni; ++i) node(r->ids[i]);
    const std::size_t np = count(r->positions.size());
    for (std::size_t i = 0; i < np; ++i) point(r->positions[i]);
  } else if (const auto* s = std::get_if<NextSensor>(&f.payload)) {
    node(s->next_id);
    point(s->position);
  } else if (const auto* h = std::get_if<WaypointHandoff>(&f.payload)) {
    const std::uint64_t max_w = bounds_.waypoints > 0 ? bounds_.waypoints - 1 : 0;
    const std::vector<std::uint16_t> mine = own_waypoints(f.src);
    const bool own = !mine.empty() && h->indices == mine;
    w.put(own, 1);
    if (!own) {
      const std::size_t ni = count(h->indices.size());
      for (std::size_t i = 0; i < ni; ++i) w.put(saturate(h->indices[i], max_w), waypoint_bits_);
    }
    bool plan_x = h->waypoints.size() == h->indices.size() && h->indices.size() <= bounds_.max_entries;
    for (std::size_t i = 0; plan_x && i < h->indices.size(); ++i) {
      plan_x =
          h->indices[i] < bounds_.waypoint_x_dm.size() && h->waypoints[i].x_dm == bounds_.waypoint_x_dm[h->indices[i]];
    }
    w.put(plan_x, 1);
    if (plan_x) {
      for (const WirePoint& p : h->waypoints) w.put(saturate(p.z_cm, bounds_.max_depth_cm), depth_bits_);
    } else {
      const std::size_t np = count(h->waypoints.size());
      for (std::size_t i = 0; i < np; ++i) point(h->waypoints[i]);
    }
  } else if (const auto* q = std::get_if<RobotQuery>(&f.payload)) {
    // want 0 and 1 in one bit; want 2 (kWantWaypointsAfterLoss) is 1 with a tail bit after the
    // position, so the frames of 0 and 1 are what they always were.
    w.put(q->want != kWantNextSensor, 1);
    point(q->position);
    if (q->want >= kWantWaypointsAfterLoss) w.put(1, 1);
  } else if (const auto* a = std::get_if<Ack>(&f.payload)) {
    w.put(a->seq, seq_bits_);
  }
  return w.take();
}

std::optional<Frame> PackedCodec::decode(const std::vector<std::uint8_t>& bytes, std::string* error) const {
  BitReader r(bytes);
  const std::uint64_t max_id = bounds_.max_sensor_id;
  std::string why;
  auto node = [&]() -> NodeId {
    const std::uint64_t code = r.get(node_bits_);
    if (code <= max_id) return static_cast<NodeId>(code);
    if (code == max_id + 1) return kRobotId;
    if (code == max_id + 2) return kPlannerId;
    if (code == max_id + 3) return kBroadcast;
    why = "node code " + std::to_string(code) + " beyond the broadcast code";
    r.bad = true;
    return 0;
  };
  auto bounded = [&](int bits, std::uint64_t max, const char* field) -> std::uint64_t {
    const std::uint64_t v = r.get(bits);
    if (v > max && !r.bad) {
      why = std::string(field) + " " + std::to_string(v) + " beyond its bound " + std::to_string(max);
      r.bad = true;
    }
    return v;
  };
  auto count = [&]() { return static_cast<std::size_t>(bounded(count_bits_, bounds_.max_entries, "count")); };
  auto point = [&]() {
    WirePoint p;
    p.x_dm = static_cast<std::uint16_t>(bounded(x_bits_, bounds_.max_x_dm, "x"));
    p.z_cm = static_cast<std::uint16_t>(bounded(depth_bits_, bounds_.max_depth_cm, "depth"));
    return p;
  };
  const std::uint64_t max_w = bounds_.waypoints > 0 ? bounds_.waypoints - 1 : 0;
  Frame f;
  const auto type = r.get(3);
  f.src = node();
  f.dst = node();
  f.seq = static_cast<std::uint16_t>(r.get(seq_bits_));
  switch (type) {
    case 0: {
      DepthUpdate u;
      if (r.get(1))
        u.iteration = static_cast<std::uint16_t>(bounded(iteration_bits_, bounds_.max_iteration, "iteration"));
      u.phase = static_cast<std::uint8_t>(r.get(3));
      if (r.get(1)) u.token_to = node();
      if (u.phase >= static_cast<std::uint8_t>(TokenPhase::kActive)) {
        if (r.get(1)) {  // the parallel schedule's name of a lost sensor
          const NodeId id = node();
          if ((id == 0 || id > max_id) && !r.bad) {
            why = "a name that is no sensor id";
            r.bad = true;
          }
          u.objective_partial = static_cast<float>(id);
        }
      } else if (r.get(1)) {
        const auto raw = static_cast<std::uint32_t>(r.get(32));
        std::memcpy(&u.objective_partial, &raw, sizeof raw);
      }
      if (r.get(1)) {
        const std::vector<std::uint16_t> block = own_block(f.src);
        if (block.empty() && !r.bad) {
          why = "an own block from a node that owns nothing";
          r.bad = true;
        }
        for (std::size_t i = 0; i < block.size() && !r.bad; ++i) {
          u.entries.push_back(
              {block[i], static_cast<std::uint16_t>(bounded(depth_bits_, bounds_.max_depth_cm, "depth"))});
        }
      }
      const std::size_t n = count();
      for (std::size_t i = 0; i < n && !r.bad; ++i) {
        DepthEntry e;
        const bool waypoint = r.get(1) != 0;
        const std::uint64_t index = bounded(entry_index_bits_, waypoint ? max_w : max_id, "entry node");
        e.node = static_cast<std::uint16_t>(waypoint ? (kWaypointFlag | index) : index);
        if (!waypoint && index == 0) {  // a sensor named lost (kLostDepthCm): its id follows
          const std::uint64_t named = bounded(entry_index_bits_, max_id, "named sensor");
          if (named == 0 && !r.bad) {
            why = "a name that is no sensor id";
            r.bad = true;
          }
          e.node = static_cast<std::uint16_t>(named);
          e.depth_cm = kLostDepthCm;
        } else {
          e.depth_cm = static_cast<std::uint16_t>(bounded(depth_bits_, bounds_.max_depth_cm, "depth"));
        }
        u.entries.push_back(e);
      }
      f.payload = std::move(u);
      break;
    }
    case 1: {
      PositionReport p;
      p.relay_to = node();
      const std::size_t ni = count();
      for (std::size_t i = 0; i < ni && !r.bad; ++i) p.ids.push_back(node());
      const std::size_t np = count();
      for (std::size_t i = 0; i < np && !r.bad; ++i) p.positions.push_back(point());
      f.payload = std::move(p);
      break;
    }
    case 2: {
      NextSensor s;
      s.next_id = node();
      s.position = point();
      f.payload = s;
      break;
    }
    case 3: {
      WaypointHandoff h;
      if (r.get(1)) {
        h.indices = own_waypoints(f.src);
        if (h.indices.empty() && !r.bad) {
          why = "own waypoints from a node that owns none";
          r.bad = true;
        }
      } else {
        const std::size_t ni = count();
        for (std::size_t i = 0; i < ni && !r.bad; ++i)
          h.indices.push_back(static_cast<std::uint16_t>(bounded(waypoint_bits_, max_w, "waypoint index")));
      }
      if (r.get(1)) {
        for (std::size_t i = 0; i < h.indices.size() && !r.bad; ++i) {
          if (h.indices[i] >= bounds_.waypoint_x_dm.size()) {
            why = "plan x for an unknown waypoint";
            r.bad = true;
            break;
          }
          WirePoint p;
          p.x_dm = bounds_.waypoint_x_dm[h.indices[i]];
          p.z_cm = static_cast<std::uint16_t>(bounded(depth_bits_, bounds_.max_depth_cm, "depth"));
          h.waypoints.push_back(p);
        }
      } else {
        const std::size_t np = count();
        for (std::size_t i = 0; i < np && !r.bad; ++i) h.waypoints.push_back(point());
      }
      f.payload = std::move(h);
      break;
    }
    case 4: {
      RobotQuery q;
      q.want = static_cast<std::uint8_t>(r.get(1));
      q.position = point();
      if (q.want == kWantWaypoints && !r.at_end() && r.get(1)) q.want = kWantWaypointsAfterLoss;
      f.payload = q;
      break;
    }
    case 5:
      f.payload = Ack{static_cast<std::uint16_t>(r.get(seq_bits_))};
      break;
    default:
      why = "frame type " + std::to_string(type);
      r.bad = true;
  }
  if (!r.bad && !r.at_end()) {
    why = "bytes left after the frame";
    r.bad = true;
  }
  // One encoding per frame: bits an encoder would have set otherwise (a flag for a field that is
  // 0, a list spelt out that the plan implies) are refused as well.
  if (!r.bad && encode(f) != bytes) {
    why = "not the encoder's form of its frame";
    r.bad = true;
  }
  if (r.bad) {
    if (error) *error = why.empty() ? "the frame ends early" : why;
    return std::nullopt;
  }
  return f;
}

std::vector<std::uint16_t> PackedCodec::own_waypoints(NodeId src) const {
  if (src == 0 || src > bounds_.max_sensor_id || src >= bounds_.owned.size()) return {};
  return bounds_.owned[src];
}

std::vector<std::uint16_t> PackedCodec::own_block(NodeId src) const {
  // A sensor's own entries as it sends them first: its id, then its waypoints ascending.
  if (src == 0 || src > bounds_.max_sensor_id || src >= bounds_.owned.size()) return {};
  std::vector<std::uint16_t> block{src};
  for (std::uint16_t w : bounds_.owned[src]) block.push_back(static_cast<std::uint16_t>(kWaypointFlag | w));
  return block;
}

std::size_t PackedCodec::size_bytes(const Frame& frame) const { return encode(frame).size(); }

Frame PackedCodec::carry(const Frame& frame) const {
  auto decoded = decode(encode(frame));
  if (!decoded) throw std::logic_error("PackedCodec: cannot decode its own encoding");
  return *decoded;
}

}  // namespace aquapath::core
