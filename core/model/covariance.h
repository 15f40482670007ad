#pragma once
/// The Gaussian covariance model of the water column (thesis eq. 3.11) with regions of interest
/// that carry their own length scales (§5.9.6).

#include <cmath>
#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

/// Horizontal and vertical length scales of the Gaussian, metres.
struct Sigmas {
  double sigma_s = 5.0;  ///< surface-distance scale σs
  double sigma_d = 4.0;  ///< depth scale σd
};

/// The exponent of eq. 3.11, −(dx² / 2σs² + dz² / 2σd²): the one Gaussian kernel of the model.
inline double gaussian_exponent(double dx, double dz, const Sigmas& s) {
  return -(dx * dx / (2.0 * s.sigma_s * s.sigma_s) + dz * dz / (2.0 * s.sigma_d * s.sigma_d));
}

/// One separable factor of the same kernel, exp(−d² / 2σ²), from the precomputed 1 / 2σ²; the
/// objective multiplies an x factor by a z factor per cell.
inline double gaussian_factor(double d, double inv_two_sigma2) { return std::exp(-d * d * inv_two_sigma2); }

/// A rectangle of the slice with its own σs, σd (thesis §5.9.6); bounds inclusive.
struct Region {
  double x_min_m = 0.0;
  double x_max_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  Sigmas sigmas;
  bool contains(const Point& q) const {
    return q.x_m >= x_min_m && q.x_m <= x_max_m && q.z_m >= z_min_m && q.z_m <= z_max_m;
  }
};

/// f(p, q) = A exp(-(dx² / 2σs² + dz² / 2σd²)) where σs, σd are those of the region that holds
/// the point of interest q (the first listed region that contains it, else the base scales).
class CovarianceModel {
 public:
  CovarianceModel() = default;
  CovarianceModel(Sigmas base, std::vector<Region> regions, double amplitude = 1.0);

  /// Index of the region holding q: 0 = base water, r + 1 = regions()[r].
  int region_index(const Point& q) const;
  /// The scales that apply to the point of interest q.
  const Sigmas& sigmas_at(const Point& q) const { return scales_[static_cast<size_t>(region_index(q))]; }
  /// The scales of a region index from region_index().
  const Sigmas& scales(int region) const { return scales_[static_cast<size_t>(region)]; }
  /// Number of distinct scale sets (1 + number of regions).
  int scale_count() const { return static_cast<int>(scales_.size()); }

  /// Cov(p, q), eq. 3.11, with q's scales.
  double cov(const Point& p, const Point& q) const;
  /// A symmetric covariance for the Gram matrix of the posterior: the mean of cov(p, q) and cov(q, p).
  double cov_symmetric(const Point& p, const Point& q) const { return 0.5 * (cov(p, q) + cov(q, p)); }

  double amplitude() const { return amplitude_; }
  const std::vector<Region>& regions() const { return regions_; }

 private:
  double amplitude_ = 1.0;
  std::vector<Region> regions_;
  std::vector<Sigmas> scales_{Sigmas{}};  // [0] base, [r + 1] region r
};

}  // namespace aquapath::core
