#include "core/model/posterior.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace aquapath::core {

PosteriorError::PosteriorError(const WaterColumn& column, const CovarianceModel& covariance)
    : covariance_(covariance), grid_(column) {}

PosteriorMap PosteriorError::map(const std::vector<Point>& points) const {
  const double amp = covariance_.amplitude();
  PosteriorMap out;
  out.variance.assign(grid_.size(), amp);
  if (points.empty()) {
    out.mean = amp;
    return out;
  }
  if (!(doubles_needed(static_cast<double>(points.size()), static_cast<double>(grid_.size())) <= kMaxDoubles)) {
    throw std::length_error("posterior: " + std::to_string(points.size()) + " points over " +
                            std::to_string(grid_.size()) + " grid cells exceed the budget of 2^29 doubles");
  }
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd gram(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double c = covariance_.cov_symmetric(points[static_cast<size_t>(i)], points[static_cast<size_t>(j)]);
      gram(i, j) = c;
      gram(j, i) = c;
    }
  }
  Eigen::LLT<Eigen::MatrixXd> llt;
  bool factored = false;
  for (double jitter = 0.0; jitter < amp; jitter = jitter == 0.0 ? 1e-10 * amp : jitter * 10.0) {
    llt.compute(gram + jitter * Eigen::MatrixXd::Identity(n, n));
    factored = llt.info() == Eigen::Success;
    if (factored) break;
  }
  if (!factored) throw std::runtime_error("posterior: the sensing points' covariance cannot be factored");
  // Σ_Pq for every grid point as columns; one triangular solve for all of them.
  const auto cells = static_cast<Eigen::Index>(grid_.size());
  Eigen::MatrixXd cross(n, cells);
  for (size_t ix = 0; ix < grid_.nx(); ++ix) {
    for (size_t iz = 0; iz < grid_.nz(); ++iz) {
      const Point q = grid_.point(ix, iz);
      const auto c = static_cast<Eigen::Index>(ix * grid_.nz() + iz);
      for (Eigen::Index i = 0; i < n; ++i) cross(i, c) = covariance_.cov(points[static_cast<size_t>(i)], q);
    }
  }
  const Eigen::MatrixXd half = llt.matrixL().solve(cross);  // L⁻¹ Σ_Pq
  const Eigen::RowVectorXd explained = half.colwise().squaredNorm();
  double total = 0.0;
  for (Eigen::Index c = 0; c < cells; ++c) {
    const double v = std::clamp(amp - explained(c), 0.0, amp);
    out.variance[static_cast<size_t>(c)] = v;
    total += v;
  }
  out.mean = total / static_cast<double>(cells);
  if (!std::isfinite(out.mean)) throw std::runtime_error("posterior: the mean posterior error is not finite");
  return out;
}

}  // namespace aquapath::core
