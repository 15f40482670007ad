#pragma once
/// The quanta positions and depths travel in (idl/aquapath.idl: x as uint16 decimetres, z as
/// uint16 centimetres). Every node computes on the values a receiver decodes, and so does the
/// reference mode, so that the two agree to the bit.

#include <cmath>
#include <cstdint>

namespace aquapath::core {

/// Wire quanta (IDL comments say the same).
constexpr double kDepthQuantum_m = 0.01;  ///< z as uint16 centimetres: 0 … 655.35 m
constexpr double kXQuantum_m = 0.1;       ///< x as uint16 decimetres: 0 … 6553.5 m

inline std::uint16_t depth_to_wire(double z_m) {
  const double q = std::round(z_m / kDepthQuantum_m);
  return static_cast<std::uint16_t>(q < 0 ? 0 : (q > 65535 ? 65535 : q));
}
inline double depth_from_wire(std::uint16_t cm) { return cm * kDepthQuantum_m; }
inline std::uint16_t x_to_wire(double x_m) {
  const double q = std::round(x_m / kXQuantum_m);
  return static_cast<std::uint16_t>(q < 0 ? 0 : (q > 65535 ? 65535 : q));
}
inline double x_from_wire(std::uint16_t dm) { return dm * kXQuantum_m; }
/// A depth as the wire carries it (what every node computes on).
inline double quantize_depth(double z_m) { return depth_from_wire(depth_to_wire(z_m)); }

}  // namespace aquapath::core
