#include "core/model/covariance.h"

#include <cmath>
#include <stdexcept>

namespace aquapath::core {

CovarianceModel::CovarianceModel(Sigmas base, std::vector<Region> regions, double amplitude)
    : amplitude_(amplitude), regions_(std::move(regions)) {
  if (!(base.sigma_s > 0.0) || !(base.sigma_d > 0.0) || !(amplitude > 0.0)) {
    throw std::invalid_argument("covariance: sigma_s, sigma_d and amplitude must be > 0");
  }
  scales_ = {base};
  for (const Region& r : regions_) {
    if (!(r.sigmas.sigma_s > 0.0) || !(r.sigmas.sigma_d > 0.0)) {
      throw std::invalid_argument("covariance: region sigmas must be > 0");
    }
    scales_.push_back(r.sigmas);
  }
}

int CovarianceModel::region_index(const Point& q) const {
  for (size_t r = 0; r < regions_.size(); ++r) {
    if (regions_[r].contains(q)) return static_cast<int>(r) + 1;
  }
  return 0;
}

double CovarianceModel::cov(const Point& p, const Point& q) const {
  const Sigmas& s = sigmas_at(q);
  const double dx = p.x_m - q.x_m;
  const double dz = p.z_m - q.z_m;
  return amplitude_ * std::exp(gaussian_exponent(dx, dz, s));
}

}  // namespace aquapath::core
