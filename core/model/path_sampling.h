#pragma once
/// Where a robot following a polyline senses: every n-th path point, or at given x positions.

#include <vector>

#include "core/geometry/geometry.h"

namespace aquapath::core {

/// Every floor(N_path / n_sense)-th point of `path` (thesis §5.8.3: the robot senses at nine
/// locations): n_sense points at most, never an out-of-range index. Empty for n_sense <= 0.
std::vector<Point> every_nth_point(const std::vector<Point>& path, int n_sense);

/// For each x in `xs`, the point where the polyline first reaches that x (linear interpolation
/// along the segment that crosses it; a vertical segment gives its first end). An x outside the
/// path's x-extent is taken at the nearest path end.
std::vector<Point> points_at_x(const std::vector<Point>& path, const std::vector<double>& xs);

/// Points spaced `spacing_m` apart along the polyline (arc length), from its first point; the
/// last point is always included. spacing_m <= 0 returns the path's own vertices.
std::vector<Point> resample_by_arc_length(const std::vector<Point>& path, double spacing_m);

}  // namespace aquapath::core
