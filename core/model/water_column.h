#pragma once
/// The water column and the evaluation / integration grid (thesis §5.4, §5.5).

#include <cstddef>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

/// The slice of water the nodes live in: x in [x_min_m, x_max_m), z in [0, depth_m].
struct WaterColumn {
  double depth_m = 30.0;
  double grid_m = 1.0;
  double x_min_m = 0.0;
  double x_max_m = 165.0;

  /// Clamp a depth to the column: nodes can neither leave the water nor dig into the bottom.
  double clamp_depth(double z_m) const { return z_m < 0.0 ? 0.0 : (z_m > depth_m ? depth_m : z_m); }
};

/// The thesis grid: x = x_min, x_min + g, ... < x_max and z = 0, g, ... < depth
/// (10 sensors 15 m apart: 165 x 30 points). Cells are stored column-major: index = ix * nz + iz.
class Grid {
 public:
  /// The most cells a grid may have (10 million: 80 MB per per-cell vector); the scenario checks
  /// the same budget first, so that a bad scenario is refused with its key named.
  static constexpr double kMaxCells = 1e7;

  /// Throws std::invalid_argument when the column is not finite and positive or its grid would
  /// have no cell or more than kMaxCells, before anything is allocated.
  explicit Grid(const WaterColumn& column);

  /// The number of x and z grid lines the column gives, as doubles (finite only for a finite
  /// column; no allocation): what the constructor would build.
  static std::pair<double, double> axis_counts(const WaterColumn& column);

  size_t nx() const { return xs_.size(); }
  size_t nz() const { return zs_.size(); }
  size_t size() const { return xs_.size() * zs_.size(); }
  const std::vector<double>& xs() const { return xs_; }
  const std::vector<double>& zs() const { return zs_; }
  Point point(size_t ix, size_t iz) const { return {xs_[ix], zs_[iz]}; }
  double cell_area_m2() const { return grid_m_ * grid_m_; }
  /// Index range [first, last) of the grid columns with x in [x_lo, x_hi).
  std::pair<size_t, size_t> columns_in(double x_lo_m, double x_hi_m) const;

 private:
  double grid_m_;
  std::vector<double> xs_;
  std::vector<double> zs_;
};

}  // namespace aquapath::core
