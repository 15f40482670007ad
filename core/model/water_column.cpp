#include "core/model/water_column.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aquapath::core {

namespace {
std::vector<double> axis(double lo, double hi, double step) {
  std::vector<double> values;
  // A small epsilon keeps x_max exclusive even when (hi - lo) / step is not exact in binary.
  const auto n = static_cast<size_t>(std::ceil((hi - lo) / step - 1e-9));
  values.reserve(n);
  for (size_t i = 0; i < n; ++i) values.push_back(lo + step * static_cast<double>(i));
  return values;
}
}  // namespace

Grid::Grid(const WaterColumn& column) : grid_m_(column.grid_m) {
  if (!(column.grid_m > 0.0) || !(column.depth_m > 0.0) || !(column.x_max_m > column.x_min_m)) {
    throw std::invalid_argument("water column: depth, grid and x extent must be positive");
  }
  xs_ = axis(column.x_min_m, column.x_max_m, column.grid_m);
  zs_ = axis(0.0, column.depth_m, column.grid_m);
}

std::pair<size_t, size_t> Grid::columns_in(double x_lo_m, double x_hi_m) const {
  const auto first = static_cast<size_t>(std::lower_bound(xs_.begin(), xs_.end(), x_lo_m - 1e-9) - xs_.begin());
  const auto last = static_cast<size_t>(std::lower_bound(xs_.begin(), xs_.end(), x_hi_m - 1e-9) - xs_.begin());
  return {first, std::max(first, last)};
}

}  // namespace aquapath::core
