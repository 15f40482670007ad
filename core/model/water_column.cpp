#include "core/model/water_column.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace aquapath::core {

namespace {
/// The number of grid lines in [lo, hi) with this step; may be non-finite or huge for bad input.
double axis_count(double lo, double hi, double step) {
  // A small epsilon keeps x_max exclusive even when (hi - lo) / step is not exact in binary.
  return std::ceil((hi - lo) / step - 1e-9);
}

/// The axis of `n` lines; n was checked to be a whole number in [1, Grid::kMaxCells].
std::vector<double> axis(double lo, double step, double n_lines) {
  const auto n = static_cast<size_t>(n_lines);
  std::vector<double> values;
  values.reserve(n);
  for (size_t i = 0; i < n; ++i) values.push_back(lo + step * static_cast<double>(i));
  return values;
}
}  // namespace

std::pair<double, double> Grid::axis_counts(const WaterColumn& column) {
  return {axis_count(column.x_min_m, column.x_max_m, column.grid_m), axis_count(0.0, column.depth_m, column.grid_m)};
}

Grid::Grid(const WaterColumn& column) : grid_m_(column.grid_m) {
  const bool finite = std::isfinite(column.grid_m) && std::isfinite(column.depth_m) && std::isfinite(column.x_min_m) &&
                      std::isfinite(column.x_max_m);
  if (!finite || !(column.grid_m > 0.0) || !(column.depth_m > 0.0) || !(column.x_max_m > column.x_min_m)) {
    throw std::invalid_argument("water column: depth, grid and x extent must be finite and positive");
  }
  const auto [nx, nz] = axis_counts(column);
  // Checked before the casts to size_t and before any allocation (nx * nz is finite here: a
  // finite extent over a positive step, and neither can be NaN).
  if (!(nx >= 1.0 && nz >= 1.0)) throw std::invalid_argument("water column: the grid has no cell");
  if (!(nx <= kMaxCells && nz <= kMaxCells && nx * nz <= kMaxCells)) {
    std::ostringstream out;
    out << "water column: " << nx << " x " << nz << " grid cells exceed the budget of " << kMaxCells;
    throw std::invalid_argument(out.str());
  }
  xs_ = axis(column.x_min_m, column.grid_m, nx);
  zs_ = axis(0.0, column.grid_m, nz);
}

std::pair<size_t, size_t> Grid::columns_in(double x_lo_m, double x_hi_m) const {
  const auto first = static_cast<size_t>(std::lower_bound(xs_.begin(), xs_.end(), x_lo_m - 1e-9) - xs_.begin());
  const auto last = static_cast<size_t>(std::lower_bound(xs_.begin(), xs_.end(), x_hi_m - 1e-9) - xs_.begin());
  return {first, std::max(first, last)};
}

}  // namespace aquapath::core
