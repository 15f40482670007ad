#pragma once
/// SVG charts of sweeps and experiments: lines (a metric against a varied key, one series per
/// algorithm, with 95 % CI bars) and box plots (a metric's distribution over layouts).

#include <string>
#include <vector>

namespace aquapath::core {

/// One line: y (and optionally the CI) at each x; a thesis series is drawn dashed.
struct Series {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> lo;  ///< empty, or one per x: the CI's ends
  std::vector<double> hi;
  bool dashed = false;
};

/// A line chart; non-finite points are skipped. `x_labels` (one per distinct x, optional) name
/// categorical x values.
std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<Series>& series);

/// One box: the quartiles, the whiskers at min / max and the mean as a dot.
struct Box {
  std::string name;
  double min = 0.0, q1 = 0.0, median = 0.0, q3 = 0.0, max = 0.0, mean = 0.0;
};

/// A box plot, one box per entry, left to right.
std::string box_plot_svg(const std::string& title, const std::string& y_label, const std::vector<Box>& boxes);

}  // namespace aquapath::core
