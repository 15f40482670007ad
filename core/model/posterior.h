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

/// How PosteriorError evaluates eq. 5.1 (both give the same values up to rounding order).
enum class PosteriorMethod {
  kAuto,   ///< dense while it needs at most kDenseAutoDoubles, local beyond
  kDense,  ///< the dense points × cells form (the reference)
  kLocal,  ///< banded, blockwise over the grid: memory and time linear in the grid's columns
};

/// Evaluates eq. 5.1 with a Cholesky solve (no explicit inverse). Coincident or nearly coincident
/// points make Σ_PP singular: a diagonal jitter, grown from 1e-10·A until the factorization
/// succeeds, keeps the solve finite; variances are clamped to [0, A].
///
/// The local form exploits that the covariance falls below double precision a few σ away: a
/// covariance whose x distance alone gives it an exponent below −40 is under e⁻⁴⁰·A ≈ 4.2e-18·A,
/// 1/26 of the unit roundoff at A, and is left out (8.94 σs, the largest σs of the model). With
/// the points sorted by x, Σ_PP is then banded and Σ_Pq of a grid column is zero outside the
/// points within that cut-off. It factors the band, solves L y = Σ_Pq for each block of grid
/// columns only over the points in reach (y is 0 before them), and adds the energy of y's tail
/// after them as ‖R u‖², u the last band's worth of y and R a band-sized factor carried from the
/// last point backwards (the Cholesky rows beyond the block, folded by QR). What it leaves out
/// weighs less than the rounding the dense form itself carries: on the thesis layouts the two
/// agree to 1e-13 per cell and to the last bit or two of the mean (tests/model/test_posterior.cpp).
class PosteriorError {
 public:
  /// The most doubles one evaluation may hold: 2^29 (4 GiB); for the dense form that is Σ_PP,
  /// Σ_Pq and L⁻¹Σ_Pq, points × (points + 2 × cells); the scenario checks the same budget first.
  static constexpr double kMaxDoubles = 536870912.0;
  /// kAuto evaluates in dense form up to 2^20 doubles (8 MiB: the thesis' 10-sensor layouts),
  /// locally beyond.
  static constexpr double kDenseAutoDoubles = 1048576.0;
  /// The doubles a dense evaluation of `points` points over `cells` grid cells holds.
  static double doubles_needed(double points, double cells) { return points * (points + 2.0 * cells); }
  /// The doubles a local evaluation holds at most, with `band` the most points within the
  /// cut-off of one point on one side and `nz` the grid's rows: the band of L, a block's window of
  /// up to 2·band + points in a block's columns, and its right-hand sides.
  static double doubles_needed_local(double points, double band, double nz);

  /// Throws std::invalid_argument for a column Grid refuses.
  PosteriorError(const WaterColumn& column, const CovarianceModel& covariance,
                 PosteriorMethod method = PosteriorMethod::kAuto);

  /// Mean posterior variance over the grid.
  double mean(const std::vector<Point>& points) const { return map(points).mean; }
  /// The per-cell posterior variance and its mean. Throws std::length_error beyond kMaxDoubles and
  /// std::runtime_error when no jitter makes Σ_PP positive definite or the mean is not finite
  /// (never a NaN).
  PosteriorMap map(const std::vector<Point>& points) const;
  const Grid& grid() const { return grid_; }
  /// The x distance beyond which the local form leaves covariances out (below e⁻⁴⁰·A).
  double cutoff_m() const;
  /// The local form's half bandwidth for points at these x (any order): the most points within
  /// cutoff_m() before one of them.
  size_t band_of(std::vector<double> xs) const;

 private:
  PosteriorMap map_dense(const std::vector<Point>& points) const;
  PosteriorMap map_local(const std::vector<Point>& points) const;

  CovarianceModel covariance_;
  Grid grid_;
  PosteriorMethod method_;
};

}  // namespace aquapath::core
