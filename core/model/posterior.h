#pragma once
/// The posterior error of a layout (thesis §5.5, eq. 5.1): the mean over the grid of
/// σ²(q|P) = Cov(q, q) − Σ_qP Σ_PP⁻¹ Σ_Pq, with P the sensing points and no added noise.

#include <vector>

#include "core/model/covariance.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// Posterior variance on the grid and its mean.
struct PosteriorMap {
  std::vector<double> variance;  ///< per cell, index ix * nz + iz
  double mean = 0.0;
};

/// Evaluates eq. 5.1 with a Cholesky solve (Eigen LLT, no explicit inverse). Coincident or
/// nearly coincident points make Σ_PP singular: a diagonal jitter, grown from 1e-10·A until the
/// factorization succeeds, keeps the solve finite; variances are clamped to [0, A].
class PosteriorError {
 public:
  /// The most doubles one evaluation may hold: 2^29 (4 GiB) for Σ_PP, Σ_Pq and L⁻¹Σ_Pq, that is
  /// points × (points + 2 × cells); the scenario checks the same budget first.
  static constexpr double kMaxDoubles = 536870912.0;
  /// The doubles an evaluation of `points` points over `cells` grid cells holds.
  static double doubles_needed(double points, double cells) { return points * (points + 2.0 * cells); }

  /// Throws std::invalid_argument for a column Grid refuses.
  PosteriorError(const WaterColumn& column, const CovarianceModel& covariance);

  /// Mean posterior variance over the grid.
  double mean(const std::vector<Point>& points) const { return map(points).mean; }
  /// The per-cell posterior variance and its mean. Throws std::length_error beyond kMaxDoubles and
  /// std::runtime_error when no jitter makes Σ_PP positive definite or the mean is not finite
  /// (never a NaN).
  PosteriorMap map(const std::vector<Point>& points) const;
  const Grid& grid() const { return grid_; }

 private:
  CovarianceModel covariance_;
  Grid grid_;
};

}  // namespace aquapath::core
