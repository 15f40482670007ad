#include "core/model/layout.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aquapath::core {

std::vector<Point> Layout::nodes() const {
  std::vector<Point> all(sensors);
  all.insert(all.end(), waypoints.begin(), waypoints.end());
  return all;
}

std::vector<size_t> waypoint_owners(const Layout& layout) {
  // Both lists ascend in x: one sweep finds each waypoint's nearest sensor.
  std::vector<size_t> owners(layout.waypoints.size(), 0);
  const auto& s = layout.sensors;
  if (s.empty()) return owners;
  size_t best = 0;
  for (size_t w = 0; w < layout.waypoints.size(); ++w) {
    const double x = layout.waypoints[w].x_m;
    // strict '<' keeps ties with the sensor of smaller x
    while (best + 1 < s.size() && std::abs(s[best + 1].x_m - x) < std::abs(s[best].x_m - x)) ++best;
    owners[w] = best;
  }
  return owners;
}

std::vector<SensorShare> make_shares(const Layout& layout, double x_min_m, double x_max_m) {
  const size_t n = layout.sensors.size();
  std::vector<SensorShare> shares(n);
  const auto owners = waypoint_owners(layout);
  for (size_t w = 0; w < owners.size() && n > 0; ++w) shares[owners[w]].owned.push_back(w);
  for (size_t s = 0; s < n; ++s) {
    shares[s].slab_lo_m = s == 0 ? x_min_m - 1.0 : 0.5 * (layout.sensors[s - 1].x_m + layout.sensors[s].x_m);
    shares[s].slab_hi_m = s + 1 == n ? x_max_m + 1.0 : 0.5 * (layout.sensors[s].x_m + layout.sensors[s + 1].x_m);
  }
  return shares;
}

std::vector<Neighbourhood> make_neighbourhoods(const Layout& layout, int hops, double x_min_m, double x_max_m) {
  if (hops < 1) throw std::invalid_argument("hops must be >= 1");
  const size_t n = layout.sensors.size();
  const size_t m = layout.waypoints.size();
  const auto owners = waypoint_owners(layout);
  const auto h = static_cast<size_t>(hops);

  std::vector<std::vector<size_t>> owned(n);
  for (size_t w = 0; w < m; ++w) owned[owners[w]].push_back(n + w);
  std::vector<Neighbourhood> sensor_view(n);
  for (size_t s = 0; s < n; ++s) {
    const size_t lo = s >= h ? s - h : 0;
    const size_t hi = std::min(n - 1, s + h);
    Neighbourhood& nb = sensor_view[s];
    for (size_t k = lo; k <= hi; ++k) nb.known.push_back(k);
    // owners ascend with w, so the owned lists of lo..hi concatenate in ascending node index
    for (size_t k = lo; k <= hi; ++k) nb.known.insert(nb.known.end(), owned[k].begin(), owned[k].end());
    // At the network's ends the range runs a metre past the column so that its edge columns count.
    nb.x_lo_m = lo == 0 ? x_min_m - 1.0 : layout.sensors[lo].x_m;
    nb.x_hi_m = hi == n - 1 ? x_max_m + 1.0 : layout.sensors[hi].x_m;
  }

  std::vector<Neighbourhood> out(n + m);
  for (size_t k = 0; k < n + m; ++k) {
    const size_t owner = k < n ? k : owners[k - n];
    Neighbourhood nb = n == 0 ? Neighbourhood{} : sensor_view[owner];
    if (n == 0) {  // waypoints only: everyone knows every waypoint
      for (size_t w = 0; w < m; ++w) nb.known.push_back(w);
      nb.x_lo_m = x_min_m - 1.0;
      nb.x_hi_m = x_max_m + 1.0;
    }
    nb.self_position = static_cast<size_t>(std::find(nb.known.begin(), nb.known.end(), k) - nb.known.begin());
    if (k >= n) {
      const size_t w = k - n;
      if (w > 0) nb.chain_prev_next.push_back(w - 1);
      if (w + 1 < m) nb.chain_prev_next.push_back(w + 1);
    }
    out[k] = std::move(nb);
  }
  return out;
}

}  // namespace aquapath::core
