#pragma once
/// Plane geometry of the (x, z) slice: x along the sensor line, z depth (0 at the surface, down +).

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace aquapath::core {

/// A position in the vertical slice, metres.
struct Point {
  double x_m = 0.0;
  double z_m = 0.0;
};

inline bool operator==(const Point& a, const Point& b) { return a.x_m == b.x_m && a.z_m == b.z_m; }
inline bool operator!=(const Point& a, const Point& b) { return !(a == b); }

/// Euclidean distance, metres.
inline double distance_m(const Point& a, const Point& b) { return std::hypot(a.x_m - b.x_m, a.z_m - b.z_m); }

/// The point a fraction t of the way from a to b (t = 0: a, t = 1: b).
inline Point lerp(const Point& a, const Point& b, double t) {
  return {a.x_m + t * (b.x_m - a.x_m), a.z_m + t * (b.z_m - a.z_m)};
}

/// "(x, z)" in metres, for messages.
inline std::string to_string(const Point& p) {
  std::ostringstream out;
  out << "(" << p.x_m << ", " << p.z_m << ")";
  return out.str();
}

/// Length of the polyline through `points`, metres.
inline double polyline_length_m(const std::vector<Point>& points) {
  double total = 0.0;
  for (size_t i = 1; i < points.size(); ++i) total += distance_m(points[i - 1], points[i]);
  return total;
}

}  // namespace aquapath::core
