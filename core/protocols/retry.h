#pragma once
/// What the agents share beyond the plan: the seeded retry back-off, sequence order, range.
/// Internal to core/protocols.

#include <algorithm>
#include <cstdint>

#include "core/net/channel.h"
#include "core/net/messages.h"

namespace aquapath::core::detail {

/// SplitMix64: a small seeded generator for the retry back-off, the same on every platform.
inline double next_uniform(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// Exponential back-off with a random share: timeout · 2^min(retry, 4) · (1 + u), u in [0, 1).
inline double backoff(double timeout_s, int retry, std::uint64_t& rng) {
  return timeout_s * static_cast<double>(1 << std::min(std::max(retry, 0), 4)) * (1.0 + next_uniform(rng));
}

/// The back-off stream of node `id`: each node draws from its own, so runs are reproducible.
inline std::uint64_t backoff_seed(std::uint64_t seed, NodeId id) { return seed * 0x100000001B3ull + id; }

/// q is newer than p in 16-bit sequence space (RFC 1982).
inline bool newer(std::uint16_t q, std::uint16_t p) { return static_cast<std::int16_t>(q - p) > 0; }

/// b hears a frame from a (the channel's range rule).
inline bool in_range(const ChannelConfig& c, const Point& a, const Point& b) {
  return core::in_range(c, distance_m(a, b));
}

}  // namespace aquapath::core::detail
