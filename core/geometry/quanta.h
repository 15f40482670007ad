#pragma once
/// The quanta positions and depths travel in (idl/aquapath.idl: x as uint16 counts of the run's x
/// quantum, z as uint16 centimetres). Every node computes on the values a receiver decodes, so that
/// the in-process and the distributed runs agree to the bit.
///
/// The depth quantum is fixed. The x quantum is a property of the run (`channel.x_quantum_m`,
/// 0.1 m by default: decimetres, 0 … 6553.5 m): the scenario states it, the deployment plan
/// (core/protocols/network_plan.h) carries it to every agent, RunOrder.x_quantum_m to every DDS
/// process. There is no global x quantum; each conversion is told the run's.

#include <cmath>
#include <cstdint>

namespace aquapath::core {

/// Wire quanta (IDL comments say the same).
constexpr double kDepthQuantum_m = 0.01;         ///< z as uint16 centimetres: 0 … 655.35 m
constexpr double kDefaultXQuantum_m = 0.1;       ///< x as uint16 decimetres: 0 … 6553.5 m
constexpr std::uint32_t kMaxWireQuanta = 65535;  ///< the largest uint16 count

inline std::uint16_t depth_to_wire(double z_m) {
  const double q = std::round(z_m / kDepthQuantum_m);
  return static_cast<std::uint16_t>(q < 0 ? 0 : (q > 65535 ? 65535 : q));
}
inline double depth_from_wire(std::uint16_t cm) { return cm * kDepthQuantum_m; }
/// x in quanta of `quantum_m`, saturated to 0 … 65535.
inline std::uint16_t x_to_wire(double x_m, double quantum_m) {
  const double q = std::round(x_m / quantum_m);
  return static_cast<std::uint16_t>(q < 0 ? 0 : (q > 65535 ? 65535 : q));
}
inline double x_from_wire(std::uint16_t quanta, double quantum_m) { return quanta * quantum_m; }
/// The largest x the wire carries with `quantum_m` (65535 quanta).
inline double max_wire_x(double quantum_m) { return kMaxWireQuanta * quantum_m; }
/// Whether x_to_wire(x_m, quantum_m) carries `x_m` without saturating (0 ≤ x, rounds to ≤ 65535).
inline bool x_fits_wire(double x_m, double quantum_m) { return std::round(x_m / quantum_m) <= kMaxWireQuanta; }
/// The smallest x quantum, in whole millimetres, with which `x_m` fits the wire.
inline double smallest_x_quantum(double x_m) { return std::ceil(x_m / kMaxWireQuanta * 1000.0) / 1000.0; }
/// A depth as the wire carries it (what every node computes on).
inline double quantize_depth(double z_m) { return depth_from_wire(depth_to_wire(z_m)); }

}  // namespace aquapath::core
