#pragma once
/// Summary statistics of a sample: mean with its 95 % confidence interval, and the quartiles
/// the distribution plots draw.

#include <vector>

namespace aquapath::core {

/// The two-sided 95 % quantile of Student's t with `df` degrees of freedom (df >= 1): exact
/// table values to df = 30, then the Cornish-Fisher expansion (error below 1e-4).
double t_quantile_975(int df);

/// A sample's summary; the CI is mean ± t(0.975, n-1) · sd / sqrt(n) (sd with n-1), and is the
/// mean itself for n < 2. Quartiles interpolate linearly between order statistics (type 7).
struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;
  double ci_lo = 0.0;
  double ci_hi = 0.0;
  double min = 0.0;
  double q1 = 0.0;
  double median = 0.0;
  double q3 = 0.0;
  double max = 0.0;
};

/// Summary of the finite values of `values` (non-finite ones are left out; n counts the rest).
Summary summarize(const std::vector<double>& values);

/// Spearman's rank correlation of two equally long samples (average ranks for ties); 0 when a
/// sample is constant or shorter than 2.
double spearman(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace aquapath::core
