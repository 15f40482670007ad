#pragma once
/// VORONOI_PATH: the global robot path along the Voronoi edges of the sensors (Alg. 2, §4.2).
///
/// The graph is the Voronoi diagram of the sensors clipped to the water column, edges weighted by
/// their length (erratum 7: not the complete graph of Alg. 2 line 13), plus the column boundary
/// between consecutive clipped points, so that the robot can still cross when every Voronoi vertex
/// lies outside the column and it has to run along the surface or the bottom (§5.7, Fig 5.11-5.12).
/// Collinear sensors have no Delaunay triangulation; their parallel bisectors are used (erratum 8).

#include <optional>
#include <string>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/geometry/interval.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// A straight piece between two points, metres.
struct Segment {
  Point a;
  Point b;
};

/// Inputs of VORONOI_PATH beyond the sensors (Alg. 2 "Require").
struct VoronoiOptions {
  /// Robot start; none: CHOOSE POINTS, the Voronoi graph node with the smallest x (Alg. 2 l. 3).
  std::optional<Point> start;
  /// Robot destination; none: the Voronoi graph node with the largest x.
  std::optional<Point> end;
  /// Intermediate sensing points inserted evenly inside each path segment (§4.2.1); 0 = none.
  int points_per_edge = 0;
  /// Or: sensing points every spacing_m of arc length along the path; 0 = none. Not with the above.
  double spacing_m = 0.0;
  /// Weight of a column-boundary segment = factor x its length. 1 = plain length: then the 0/30
  /// and 5/25 zigzags (Fig 5.8, 5.9) cut along the surface over the sensors; 2 keeps them on
  /// their Voronoi vertices and uses the walls where edges are truncated (§5.7, Fig 5.11).
  double boundary_weight_factor = 2.0;
};

/// What validate(VoronoiOptions) accepts, field by field; the scenario key table documents these.
namespace voronoi_limits {
inline constexpr Interval kPointsPerEdge = Interval::closed(0.0, 10000.0);  ///< points_per_edge
inline constexpr Interval kSpacing_m = Interval::at_least(0.0);             ///< spacing_m
inline constexpr Interval kBoundaryWeightFactor = Interval::above(0.0);     ///< boundary_weight_factor
}  // namespace voronoi_limits

/// The first field of `options` that cannot be used (name, value, what is accepted), or nullopt;
/// points_per_edge and spacing_m both set is refused as `spacing_m`.
std::optional<FieldError> validate(const VoronoiOptions& options);

/// What VORONOI_PATH returns; ok = false (with a message) when there is no path, never a throw.
struct VoronoiPathResult {
  /// True when `path` runs from the start to the end.
  bool ok = false;
  /// Why there is no path (empty when ok).
  std::string message;
  /// Path vertices from start to end (Alg. 2 PATH CONSTRUCT), all inside the column.
  std::vector<Point> path;
  /// Where the robot senses: the path vertices plus the intermediate points, in path order.
  std::vector<Point> sensing_points;
  /// The Voronoi edges clipped to the column (no boundary or start/end joins), for figures.
  std::vector<Segment> edges;
  /// Length of `path`, metres.
  double length_m = 0.0;
};

/// VORONOI_PATH (Alg. 2, §4.2): Dijkstra over the clipped Voronoi graph of `sensors` in the
/// (x, z) plane. Duplicate sensors are merged; fewer than 2 distinct sensors give ok = false.
/// A given start or end must lie inside the column; it is joined by straight segments to every
/// graph node in the closed Voronoi cell of its nearest sensor (the cell is convex, so each
/// join stays in the cell and the column).
VoronoiPathResult voronoi_path(const std::vector<Point>& sensors, const WaterColumn& column,
                               const VoronoiOptions& options = {});

}  // namespace aquapath::core
