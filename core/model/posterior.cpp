#include "core/model/posterior.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace aquapath::core {

namespace {

/// Covariances whose x distance alone gives an exponent of at most −40 are left out: under
/// e⁻⁴⁰·A ≈ 4.2e-18·A, 1/26 of the unit roundoff at A.
constexpr double kZeroExponent = 40.0;

/// Most grid cells of one block of the local form (its right-hand sides).
constexpr std::size_t kBlockCells = 4096;

/// The mean of the per-cell variances, summed in cell order (both forms: the same sum).
void finish_mean(PosteriorMap& out) {
  double total = 0.0;
  for (double v : out.variance) total += v;
  out.mean = total / static_cast<double>(out.variance.size());
  if (!std::isfinite(out.mean)) throw std::runtime_error("posterior: the mean posterior error is not finite");
}

}  // namespace

PosteriorError::PosteriorError(const WaterColumn& column, const CovarianceModel& covariance, PosteriorMethod method)
    : covariance_(covariance), grid_(column), method_(method) {}

double PosteriorError::doubles_needed_local(double points, double band, double nz) {
  const double window = std::min(points, 3.0 * (band + 1.0));  // 2.25 cut-offs of x: reach on both sides + a block
  const double block = std::max(nz, std::floor(static_cast<double>(kBlockCells) / std::max(nz, 1.0)) * nz);
  return points * (band + 1.0) + window * (window + block) + 4.0 * (band + 1.0) * (band + 1.0) + block;
}

double PosteriorError::cutoff_m() const {
  double sigma_s = 0.0;
  for (int r = 0; r < covariance_.scale_count(); ++r) sigma_s = std::max(sigma_s, covariance_.scales(r).sigma_s);
  // dx²/2σs² ≥ kZeroExponent beyond this, with a margin far above the rounding of the exponent.
  return std::sqrt(2.0 * kZeroExponent) * sigma_s * (1.0 + 1e-9);
}

size_t PosteriorError::band_of(std::vector<double> xs) const {
  std::sort(xs.begin(), xs.end());
  const double cut_m = cutoff_m();
  size_t band = 0;
  for (size_t i = 0, lo = 0; i < xs.size(); ++i) {
    while (xs[i] - xs[lo] > cut_m) ++lo;
    band = std::max(band, i - lo);
  }
  return band;
}

PosteriorMap PosteriorError::map(const std::vector<Point>& points) const {
  if (points.empty()) {
    PosteriorMap out;
    out.variance.assign(grid_.size(), covariance_.amplitude());
    out.mean = covariance_.amplitude();
    return out;
  }
  const double dense = doubles_needed(static_cast<double>(points.size()), static_cast<double>(grid_.size()));
  const bool local =
      method_ == PosteriorMethod::kLocal || (method_ == PosteriorMethod::kAuto && dense > kDenseAutoDoubles);
  return local ? map_local(points) : map_dense(points);
}

PosteriorMap PosteriorError::map_dense(const std::vector<Point>& points) const {
  const double amp = covariance_.amplitude();
  PosteriorMap out;
  out.variance.assign(grid_.size(), amp);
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
  for (Eigen::Index c = 0; c < cells; ++c) {
    out.variance[static_cast<size_t>(c)] = std::clamp(amp - explained(c), 0.0, amp);
  }
  finish_mean(out);
  return out;
}

PosteriorMap PosteriorError::map_local(const std::vector<Point>& unsorted) const {
  const double amp = covariance_.amplitude();
  const double cut_m = cutoff_m();
  PosteriorMap out;
  out.variance.assign(grid_.size(), amp);

  for (const Point& q : unsorted) {
    if (!std::isfinite(q.x_m) || !std::isfinite(q.z_m))
      throw std::runtime_error("posterior: a sensing point is not finite");
  }
  // The points by x (ties in their given order): Σ_PP is then banded.
  std::vector<size_t> order(unsorted.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return unsorted[a].x_m < unsorted[b].x_m; });
  std::vector<Point> p(unsorted.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = unsorted[order[i]];
  const size_t n = p.size();

  // The half bandwidth: the most points before one within the cut-off (beyond: exact zeros).
  std::vector<double> xs_of_points(n);
  for (size_t i = 0; i < n; ++i) xs_of_points[i] = p[i].x_m;
  const size_t band = band_of(std::move(xs_of_points));
  const auto nz = grid_.nz();
  const double need = doubles_needed_local(static_cast<double>(n), static_cast<double>(band), static_cast<double>(nz));
  if (!(need <= kMaxDoubles)) {
    throw std::length_error("posterior: " + std::to_string(n) + " points with " + std::to_string(band) +
                            " within reach of one exceed the budget of 2^29 doubles");
  }
  const size_t width = band + 1;
  // L in band storage: l[i * width + (i - j)] = L(i, j) for i - band ≤ j ≤ i.
  std::vector<double> gram(n * width, 0.0);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i >= band ? i - band : 0; j <= i; ++j)
      gram[i * width + (i - j)] = covariance_.cov_symmetric(p[i], p[j]);
  }
  std::vector<double> l;
  auto factor = [&](double jitter) {
    l = gram;
    for (size_t i = 0; i < n; ++i) {
      const size_t i0 = i >= band ? i - band : 0;
      for (size_t j = i0; j <= i; ++j) {
        double s = l[i * width + (i - j)];
        for (size_t k = std::max(i0, j >= band ? j - band : 0); k < j; ++k)
          s -= l[i * width + (i - k)] * l[j * width + (j - k)];
        if (j < i) {
          l[i * width + (i - j)] = s / l[j * width];
        } else {
          s += jitter;
          if (!(s > 0.0)) return false;  // as Eigen's LLT: a non-positive pivot fails
          l[i * width] = std::sqrt(s);
        }
      }
    }
    return true;
  };
  bool factored = false;
  for (double jitter = 0.0; jitter < amp; jitter = jitter == 0.0 ? 1e-10 * amp : jitter * 10.0) {
    factored = factor(jitter);
    if (factored) break;
  }
  if (!factored) throw std::runtime_error("posterior: the sensing points' covariance cannot be factored");
  auto L = [&](size_t i, size_t j) { return i - j <= band ? l[i * width + (i - j)] : 0.0; };

  // Blocks of grid columns, each with the window of points in reach [first, last].
  struct Block {
    size_t ix0, ix1;     // columns [ix0, ix1)
    size_t first, last;  // points in reach; first > last when none
  };
  const auto& xs = grid_.xs();
  const size_t cols_per_block = std::max<size_t>(1, kBlockCells / std::max<size_t>(nz, 1));
  std::vector<Block> blocks;
  for (size_t ix0 = 0, lo = 0, hi = 0; ix0 < xs.size();) {
    size_t ix1 = ix0 + 1;
    // A block spans at most cut/8 of x, so that its window stays near the minimum (2 cut-offs).
    while (ix1 < xs.size() && ix1 - ix0 < cols_per_block && xs[ix1] - xs[ix0] <= 0.125 * cut_m) ++ix1;
    while (lo < n && p[lo].x_m < xs[ix0] - cut_m) ++lo;
    hi = std::max(hi, lo);
    while (hi < n && p[hi].x_m <= xs[ix1 - 1] + cut_m) ++hi;
    blocks.push_back({ix0, ix1, lo, hi == 0 ? 0 : hi - 1});
    if (hi == lo) blocks.back().first = 1, blocks.back().last = 0;
    ix0 = ix1;
  }

  // The tail factor R_c (band × band): ‖R_c u‖² is Σ_{i>c} y_i² for y the solution of L y = k
  // with k zero after c, u = (y_{c-band+1} … y_c). From the last point backwards:
  // y_{c+1} = ℓᵀu with ℓ_m = −L(c+1, c+1−band+m) / L(c+1, c+1), the next u = (u_1 … u_{band−1}, ℓᵀu),
  // so R_c is the triangular factor of [ℓᵀ; R_{c+1}·shift(ℓ)] (Householder QR).
  const auto b = static_cast<Eigen::Index>(band);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(b, b);
  size_t r_at = n - 1;  // r is R_{r_at}
  Eigen::MatrixXd stacked(b + 1, b);
  Eigen::VectorXd ell(b);
  auto step_back = [&]() {  // R_{r_at} → R_{r_at - 1}
    const size_t i = r_at;  // the row folded in
    for (Eigen::Index m = 0; m < b; ++m) {
      const auto j = static_cast<long long>(i) - static_cast<long long>(band) + m;
      ell(m) = j >= 0 ? -L(i, static_cast<size_t>(j)) / L(i, i) : 0.0;
    }
    stacked.row(0) = ell.transpose();
    for (Eigen::Index m = 0; m < b; ++m) {
      stacked.block(1, m, b, 1) = r.col(b - 1) * ell(m);
      if (m >= 1) stacked.block(1, m, b, 1) += r.col(m - 1);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(stacked);
    r = qr.matrixQR().topRows(b).triangularView<Eigen::Upper>();
    --r_at;
  };

  // Right to left, so that R is carried backwards once.
  Eigen::MatrixXd lw, u;
  std::vector<double> k_buffer;  // Σ_Pq of a block, then y: reused, at most window × block cells
  for (auto blk = blocks.rbegin(); blk != blocks.rend(); ++blk) {
    if (blk->first > blk->last) continue;  // nothing in reach: the prior
    while (b > 0 && r_at > blk->last) step_back();
    const size_t w = blk->last - blk->first + 1;
    const auto we = static_cast<Eigen::Index>(w);
    lw.setZero(we, we);
    for (size_t i = 0; i < w; ++i) {
      const size_t gi = blk->first + i;
      for (size_t j = i >= band ? i - band : 0; j <= i; ++j)
        lw(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = L(gi, blk->first + j);
    }
    const auto cells = static_cast<Eigen::Index>((blk->ix1 - blk->ix0) * nz);
    k_buffer.resize(w * static_cast<size_t>(cells));
    Eigen::Map<Eigen::MatrixXd> k(k_buffer.data(), we, cells);
    for (size_t ix = blk->ix0; ix < blk->ix1; ++ix) {
      for (size_t iz = 0; iz < nz; ++iz) {
        const Point q = grid_.point(ix, iz);
        const auto c = static_cast<Eigen::Index>((ix - blk->ix0) * nz + iz);
        for (size_t i = 0; i < w; ++i) {
          const Point& pi = p[blk->first + i];
          // Beyond the cut-off: left out (as in Σ_PP's band), without its exp.
          k(static_cast<Eigen::Index>(i), c) = std::abs(pi.x_m - q.x_m) > cut_m ? 0.0 : covariance_.cov(pi, q);
        }
      }
    }
    lw.triangularView<Eigen::Lower>().solveInPlace(k);  // y over the window (0 before it)
    Eigen::RowVectorXd explained = k.colwise().squaredNorm();
    if (b > 0 && blk->last + 1 < n) {
      u.setZero(b, cells);
      const Eigen::Index rows = std::min(b, we);
      u.bottomRows(rows) = k.bottomRows(rows);
      explained += (r.triangularView<Eigen::Upper>() * u).colwise().squaredNorm();
    }
    for (Eigen::Index c = 0; c < cells; ++c) {
      out.variance[blk->ix0 * nz + static_cast<size_t>(c)] = std::clamp(amp - explained(c), 0.0, amp);
    }
  }
  finish_mean(out);
  return out;
}

}  // namespace aquapath::core
