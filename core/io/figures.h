#pragma once
/// SVG figures of a run (DESIGN.md "What a run produces", like the thesis' chapter 5): the water
/// column over a posterior-variance map, and the objective and posterior error per iteration.

#include <string>

#include "core/io/report.h"
#include "core/model/covariance.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// Where layout_svg draws the water column: metres to SVG pixels, the surface (z = 0) on top.
struct ColumnFrame {
  double left_px = 0.0;
  double top_px = 0.0;
  double width_px = 0.0;
  double height_px = 0.0;
  double x_min_m = 0.0;
  double x_max_m = 1.0;
  double depth_m = 1.0;

  /// Pixel column of a horizontal position.
  double x_px(double x_m) const { return left_px + (x_m - x_min_m) / (x_max_m - x_min_m) * width_px; }
  /// Pixel row of a depth; z grows downwards, so y_px(0) < y_px(depth_m).
  double y_px(double z_m) const { return top_px + z_m / depth_m * height_px; }
};

/// The frame layout_svg uses for `column`; throws std::invalid_argument for an empty column.
ColumnFrame column_frame(const WaterColumn& column);

/// SVG of one run: the posterior variance of the final layout (sensors + sensing points) as a
/// colour map under the initial and final sensors, the initial waypoints, the robot path and its
/// sensing points, with axes in metres, a colour bar (0..A), a title and a legend.
std::string layout_svg(const RunRecord& run, const WaterColumn& column, const CovarianceModel& covariance);

/// SVG of the history: objective H^R (top panel) and posterior error (bottom) per iteration;
/// the empty string if the history has fewer than 2 entries.
std::string history_svg(const RunRecord& run);

/// `text` with &, <, >, " and ' replaced by XML entities.
std::string xml_escape(const std::string& text);

}  // namespace aquapath::core
