#pragma once
/// The sensing objective H (eq. 3.5 / 4.1), the path cost P (eq. 4.3), their gradients
/// (eq. 3.14 / 4.8, 4.12) and the normalized combination H^R (eq. 4.20-4.26).

#include <cstdint>
#include <vector>

#include "core/model/covariance.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// H = ∫_Q g(q) dq with g = (Σ_j f(p_j, q))⁻¹, integrated on the grid, and its gradient.
///
/// Numerically robust (erratum 11): Σf is accumulated in linear space; where it underflows
/// (cells no node can reach, tiny σ) the cell is redone in log space (log-sum-exp) and log g is
/// capped at kLogGCap, so H and every gradient stay finite for any layout inside the column.
class SensingObjective {
 public:
  /// Largest log g a cell may contribute (g ≤ e^500 ≈ 1.4e217; 10^6 cells still sum finitely).
  static constexpr double kLogGCap = 500.0;
  /// value() sums, for each column, the nodes within this many σs (e^(-kCutoff²/2) < 4e-18).
  static constexpr double kCutoffSigmas = 9.0;

  SensingObjective(const WaterColumn& column, const CovarianceModel& covariance);

  const Grid& grid() const { return grid_; }
  const CovarianceModel& covariance() const { return covariance_; }
  const WaterColumn& column() const { return column_; }

  /// H over the whole grid for `nodes` (sensors and robot waypoints alike), eq. 4.1.
  double value(const std::vector<Point>& nodes) const;

  /// H over the grid columns with x in [x_lo_m, x_hi_m), summing the covariances of `nodes`.
  double value_in(const std::vector<Point>& nodes, double x_lo_m, double x_hi_m) const;

  /// ∂H/∂z of nodes[self], eq. 3.14 / 4.8: ∫ g² f(p_self, q) (z_self − z_q) / σd(q)² dq, where g
  /// sums the covariances of `nodes` only and the integral runs over the grid columns with
  /// x in [x_lo_m, x_hi_m). With all nodes and the whole grid it is the exact gradient of value().
  double gradient_z(const std::vector<Point>& nodes, size_t self, double x_lo_m, double x_hi_m) const;

  /// The exact gradient of value() for every node (whole grid, every node known).
  std::vector<double> gradient_all(const std::vector<Point>& nodes) const;

 private:
  struct Factors;  // per-node separable exponentials over a column range
  void fill_factors(const std::vector<Point>& nodes, size_t c0, size_t c1, Factors& out) const;
  void column_sums(const Factors& f, size_t node_count, size_t ix, std::vector<double>& sum) const;
  double cell_log_sum(const std::vector<Point>& nodes, const Point& q, int region) const;

  WaterColumn column_;
  CovarianceModel covariance_;
  Grid grid_;
  std::vector<std::uint8_t> cell_region_;  // region index per cell, ix * nz + iz
  bool has_regions_;
};

/// P, eq. 4.3: the length of the chain of robot waypoints, metres.
double path_cost(const std::vector<Point>& waypoints);

/// ∂P/∂z of the waypoint at `self`, eq. 4.12 (erratum 5: a sum of ratios over its chain
/// neighbours, in the order given). Coincident neighbours contribute 0 (the subgradient of |·| at
/// 0), never NaN. The controller calls this with the neighbours it knows.
double path_cost_gradient_z(const Point& self, const std::vector<Point>& neighbours);
/// The same for waypoint i of a whole chain (its previous, then its next waypoint).
double path_cost_gradient_z(const std::vector<Point>& waypoints, size_t i);

/// The references of the normalization, eq. 4.20-4.21 (erratum 10: computed for the scenario).
struct Normalization {
  double h_min = 0.0;
  double h_max = 1.0;
  double p_min = 0.0;
  double p_max = 1.0;
  double h_scale() const { return 1.0 / (h_max - h_min); }
  double p_scale() const { return p_max > p_min ? 1.0 / (p_max - p_min) : 0.0; }
};

}  // namespace aquapath::core
