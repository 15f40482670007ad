#include "core/model/objective.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aquapath::core {

namespace {
/// Below this Σf a cell is recomputed in log space (the gradient divides by Σf², which would overflow).
constexpr double kTinySum = 1e-150;
}  // namespace

struct SensingObjective::Factors {
  size_t c0 = 0, nxr = 0, nz = 0, scales = 1;
  std::vector<double> ex;  // [(j * scales + s) * nxr + (ix - c0)] = exp(-dx² / 2σs²)
  std::vector<double> ez;  // [(j * scales + s) * nz + iz]        = exp(-dz² / 2σd²)
  double x(size_t j, size_t s, size_t ix) const { return ex[(j * scales + s) * nxr + (ix - c0)]; }
  double z(size_t j, size_t s, size_t iz) const { return ez[(j * scales + s) * nz + iz]; }
};

SensingObjective::SensingObjective(const WaterColumn& column, const CovarianceModel& covariance)
    : column_(column), covariance_(covariance), grid_(column), has_regions_(!covariance.regions().empty()) {
  cell_region_.resize(grid_.size(), 0);
  if (has_regions_) {
    for (size_t ix = 0; ix < grid_.nx(); ++ix) {
      for (size_t iz = 0; iz < grid_.nz(); ++iz) {
        cell_region_[ix * grid_.nz() + iz] = static_cast<std::uint8_t>(covariance_.region_index(grid_.point(ix, iz)));
      }
    }
  }
}

void SensingObjective::fill_factors(const std::vector<Point>& nodes, size_t c0, size_t c1, Factors& f) const {
  f.c0 = c0;
  f.nxr = c1 - c0;
  f.nz = grid_.nz();
  f.scales = static_cast<size_t>(covariance_.scale_count());
  f.ex.resize(nodes.size() * f.scales * f.nxr);
  f.ez.resize(nodes.size() * f.scales * f.nz);
  const auto& xs = grid_.xs();
  const auto& zs = grid_.zs();
  for (size_t j = 0; j < nodes.size(); ++j) {
    for (size_t s = 0; s < f.scales; ++s) {
      const Sigmas& sg = covariance_.scales(static_cast<int>(s));
      const double ax = 1.0 / (2.0 * sg.sigma_s * sg.sigma_s);
      const double az = 1.0 / (2.0 * sg.sigma_d * sg.sigma_d);
      double* px = &f.ex[(j * f.scales + s) * f.nxr];
      for (size_t ix = c0; ix < c1; ++ix) {
        const double dx = nodes[j].x_m - xs[ix];
        px[ix - c0] = gaussian_factor(dx, ax);
      }
      double* pz = &f.ez[(j * f.scales + s) * f.nz];
      for (size_t iz = 0; iz < f.nz; ++iz) {
        const double dz = nodes[j].z_m - zs[iz];
        pz[iz] = gaussian_factor(dz, az);
      }
    }
  }
}

void SensingObjective::column_sums(const Factors& f, size_t node_count, size_t ix, std::vector<double>& sum) const {
  // Σ_j f(p_j, q) for every cell of grid column ix, in node order (the order fixes the bits).
  const size_t nz = grid_.nz();
  const double amp = covariance_.amplitude();
  std::fill(sum.begin(), sum.end(), 0.0);
  for (size_t j = 0; j < node_count; ++j) {
    if (f.scales == 1) {
      const double a = amp * f.x(j, 0, ix);
      const double* pz = &f.ez[j * nz];
      for (size_t iz = 0; iz < nz; ++iz) sum[iz] += a * pz[iz];
    } else {
      for (size_t iz = 0; iz < nz; ++iz) {
        const size_t s = cell_region_[ix * nz + iz];
        sum[iz] += amp * f.x(j, s, ix) * f.z(j, s, iz);
      }
    }
  }
}

double SensingObjective::cell_log_sum(const std::vector<Point>& nodes, const Point& q, int region) const {
  // log Σ_j f(p_j, q) by log-sum-exp: exact where the linear sum underflows.
  const Sigmas& sg = covariance_.scales(region);
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> e(nodes.size());
  for (size_t j = 0; j < nodes.size(); ++j) {
    const double dx = nodes[j].x_m - q.x_m;
    const double dz = nodes[j].z_m - q.z_m;
    e[j] = gaussian_exponent(dx, dz, sg);
    best = std::max(best, e[j]);
  }
  double acc = 0.0;
  for (double v : e) acc += std::exp(v - best);
  return std::log(covariance_.amplitude()) + best + std::log(acc);
}

double SensingObjective::value(const std::vector<Point>& nodes) const {
  const size_t nz = grid_.nz();
  if (nodes.empty()) return std::exp(kLogGCap) * static_cast<double>(grid_.size()) * grid_.cell_area_m2();
  // Locality keeps this linear in the network size: a column sums the nodes within kCutoff σs
  // of it (farther ones add < e^-40 ≈ 4e-18 of A each). A cell whose windowed sum underflows is
  // redone exactly in log space over every node.
  double sigma_s_max = 0.0;
  for (int s = 0; s < covariance_.scale_count(); ++s)
    sigma_s_max = std::max(sigma_s_max, covariance_.scales(s).sigma_s);
  const double cutoff_m = kCutoffSigmas * sigma_s_max;
  std::vector<size_t> order(nodes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return nodes[a].x_m < nodes[b].x_m; });
  std::vector<Point> window;
  std::vector<double> sum(nz);
  double total = 0.0;
  size_t first = 0;
  Factors f;
  const size_t block = 16;  // columns per window
  for (size_t b0 = 0; b0 < grid_.nx(); b0 += block) {
    const size_t b1 = std::min(grid_.nx(), b0 + block);
    const double lo = grid_.xs()[b0] - cutoff_m;
    const double hi = grid_.xs()[b1 - 1] + cutoff_m;
    while (first < order.size() && nodes[order[first]].x_m < lo) ++first;
    window.clear();
    for (size_t i = first; i < order.size() && nodes[order[i]].x_m <= hi; ++i) window.push_back(nodes[order[i]]);
    if (!window.empty()) fill_factors(window, b0, b1, f);
    for (size_t ix = b0; ix < b1; ++ix) {
      column_sums(f, window.size(), ix, sum);
      for (size_t iz = 0; iz < nz; ++iz) {
        if (sum[iz] > kTinySum) {
          total += 1.0 / sum[iz];
        } else {
          const double log_g = -cell_log_sum(nodes, grid_.point(ix, iz), cell_region_[ix * nz + iz]);
          total += std::exp(std::min(log_g, kLogGCap));
        }
      }
    }
  }
  return total * grid_.cell_area_m2();
}

double SensingObjective::value_in(const std::vector<Point>& nodes, double x_lo_m, double x_hi_m) const {
  const auto [c0, c1] = grid_.columns_in(x_lo_m, x_hi_m);
  if (c0 >= c1) return 0.0;
  const size_t nz = grid_.nz();
  Factors f;
  if (!nodes.empty()) fill_factors(nodes, c0, c1, f);
  std::vector<double> sum(nz, 0.0);
  double total = 0.0;
  for (size_t ix = c0; ix < c1; ++ix) {
    if (!nodes.empty()) column_sums(f, nodes.size(), ix, sum);
    for (size_t iz = 0; iz < nz; ++iz) {
      if (sum[iz] > kTinySum) {
        total += 1.0 / sum[iz];
      } else {
        const double log_g =
            nodes.empty() ? kLogGCap : -cell_log_sum(nodes, grid_.point(ix, iz), cell_region_[ix * nz + iz]);
        total += std::exp(std::min(log_g, kLogGCap));
      }
    }
  }
  return total * grid_.cell_area_m2();
}

double SensingObjective::gradient_z(const std::vector<Point>& nodes, size_t self, double x_lo_m, double x_hi_m) const {
  const auto [c0, c1] = grid_.columns_in(x_lo_m, x_hi_m);
  if (c0 >= c1 || self >= nodes.size()) return 0.0;
  const size_t nz = grid_.nz();
  Factors f;
  fill_factors(nodes, c0, c1, f);
  const double amp = covariance_.amplitude();
  const auto& zs = grid_.zs();
  const double z_self = nodes[self].z_m;
  std::vector<double> sum(nz);
  double grad = 0.0;
  for (size_t ix = c0; ix < c1; ++ix) {
    column_sums(f, nodes.size(), ix, sum);
    for (size_t iz = 0; iz < nz; ++iz) {
      const size_t s = f.scales == 1 ? 0 : cell_region_[ix * nz + iz];
      const double sd = covariance_.scales(static_cast<int>(s)).sigma_d;
      const double f_self = amp * f.x(self, s, ix) * f.z(self, s, iz);
      double g2f;  // g² f(p_self, q)
      if (sum[iz] > kTinySum) {
        g2f = f_self / (sum[iz] * sum[iz]);
      } else {
        const Point q = grid_.point(ix, iz);
        const double log_g = std::min(-cell_log_sum(nodes, q, static_cast<int>(s)), kLogGCap);
        const double dx = nodes[self].x_m - q.x_m;
        const double dz = z_self - q.z_m;
        const Sigmas& sg = covariance_.scales(static_cast<int>(s));
        const double log_f = std::log(amp) + gaussian_exponent(dx, dz, sg);
        g2f = std::exp(std::min(2.0 * log_g + log_f, kLogGCap));
      }
      grad += g2f * (z_self - zs[iz]) / (sd * sd);  // eq. 3.14
    }
  }
  return grad * grid_.cell_area_m2();
}

std::vector<double> SensingObjective::gradient_all(const std::vector<Point>& nodes) const {
  std::vector<double> out(nodes.size());
  const double lo = column_.x_min_m - 1.0;
  const double hi = column_.x_max_m + 1.0;
  for (size_t i = 0; i < nodes.size(); ++i) out[i] = gradient_z(nodes, i, lo, hi);
  return out;
}

double path_cost(const std::vector<Point>& waypoints) { return polyline_length_m(waypoints); }

double path_cost_gradient_z(const Point& self, const std::vector<Point>& neighbours) {
  double grad = 0.0;
  for (const Point& n : neighbours) {
    const double d = distance_m(self, n);
    if (d > 0.0) grad += (self.z_m - n.z_m) / d;  // eq. 4.12
  }
  return grad;
}

double path_cost_gradient_z(const std::vector<Point>& waypoints, size_t i) {
  std::vector<Point> neighbours;
  if (i > 0) neighbours.push_back(waypoints[i - 1]);
  if (i + 1 < waypoints.size()) neighbours.push_back(waypoints[i + 1]);
  return path_cost_gradient_z(waypoints[i], neighbours);
}

}  // namespace aquapath::core
