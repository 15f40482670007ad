#include "core/model/path_sampling.h"

#include <algorithm>
#include <cmath>

namespace aquapath::core {

std::vector<Point> every_nth_point(const std::vector<Point>& path, int n_sense) {
  std::vector<Point> out;
  if (n_sense <= 0 || path.empty()) return out;
  const size_t step = std::max<size_t>(1, path.size() / static_cast<size_t>(n_sense));
  for (size_t i = step - 1; i < path.size() && out.size() < static_cast<size_t>(n_sense); i += step) {
    out.push_back(path[i]);
  }
  return out;
}

std::vector<Point> points_at_x(const std::vector<Point>& path, const std::vector<double>& xs) {
  std::vector<Point> out;
  if (path.empty()) return out;
  out.reserve(xs.size());
  for (double x : xs) {
    bool found = false;
    for (size_t i = 1; i < path.size() && !found; ++i) {
      const Point& a = path[i - 1];
      const Point& b = path[i];
      const double lo = std::min(a.x_m, b.x_m);
      const double hi = std::max(a.x_m, b.x_m);
      if (x < lo || x > hi) continue;
      const double dx = b.x_m - a.x_m;
      const double t = dx == 0.0 ? 0.0 : (x - a.x_m) / dx;
      out.push_back({x, a.z_m + t * (b.z_m - a.z_m)});
      found = true;
    }
    if (!found) {
      const bool before = std::abs(x - path.front().x_m) <= std::abs(x - path.back().x_m);
      out.push_back({x, before ? path.front().z_m : path.back().z_m});
    }
  }
  return out;
}

std::vector<Point> resample_by_arc_length(const std::vector<Point>& path, double spacing_m) {
  if (!(spacing_m > 0.0) || path.size() < 2) return path;
  std::vector<Point> out{path.front()};
  double carried_m = 0.0;  // arc length since the last emitted point
  for (size_t i = 1; i < path.size(); ++i) {
    const Point& a = path[i - 1];
    const Point& b = path[i];
    const double seg = distance_m(a, b);
    double s = spacing_m - carried_m;
    while (s <= seg) {
      const double t = s / seg;
      out.push_back(lerp(a, b, t));
      s += spacing_m;
    }
    carried_m = seg - (s - spacing_m);
  }
  if (distance_m(out.back(), path.back()) > 1e-9) out.push_back(path.back());
  return out;
}

}  // namespace aquapath::core
