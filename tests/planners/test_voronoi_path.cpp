// VORONOI_PATH (Alg. 2, §4.2; errata 7 and 8; §5.7 layouts).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/planners/voronoi_path.h"

namespace aquapath::core {
namespace {

// The thesis standard layout (§5.4): 10 sensors at x = 15 i, a 30 m column x in [0, 165],
// the robot from (0, 10) to (165, 10).
const WaterColumn kColumn{30.0, 1.0, 0.0, 165.0};
const Point kStart{0.0, 10.0};
const Point kEnd{165.0, 10.0};

std::vector<Point> layout(const std::vector<double>& depths_m) {
  std::vector<Point> sensors;
  for (size_t i = 0; i < depths_m.size(); ++i) sensors.push_back({15.0 * (i + 1), depths_m[i]});
  return sensors;
}

std::vector<Point> zigzag(double a_m, double b_m) {
  std::vector<double> depths;
  for (int i = 0; i < 10; ++i) depths.push_back(i % 2 == 0 ? a_m : b_m);
  return layout(depths);
}

std::vector<Point> seeded_layout(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> depth(0.0, 30.0);
  std::vector<double> depths;
  for (int i = 0; i < 10; ++i) depths.push_back(depth(rng));
  return layout(depths);
}

VoronoiOptions start_end() {
  VoronoiOptions o;
  o.start = kStart;
  o.end = kEnd;
  return o;
}

bool on_boundary(const Point& p, const WaterColumn& c, double tol_m) {
  return p.z_m <= tol_m || p.z_m >= c.depth_m - tol_m || p.x_m <= c.x_min_m + tol_m || p.x_m >= c.x_max_m - tol_m;
}

bool inside(const Point& p, const WaterColumn& c, double tol_m) {
  return p.x_m >= c.x_min_m - tol_m && p.x_m <= c.x_max_m + tol_m && p.z_m >= -tol_m && p.z_m <= c.depth_m + tol_m;
}

// Length of the path that runs along the surface or along the bottom, metres.
double length_on_surface_or_bottom_m(const std::vector<Point>& path, const WaterColumn& c) {
  double total = 0.0;
  for (size_t i = 1; i < path.size(); ++i) {
    const bool surface = path[i - 1].z_m == 0.0 && path[i].z_m == 0.0;
    const bool bottom = path[i - 1].z_m == c.depth_m && path[i].z_m == c.depth_m;
    if (surface || bottom) total += distance_m(path[i - 1], path[i]);
  }
  return total;
}

// (1) Interior path vertices are Voronoi vertices: equidistant from their two nearest sensors.
// Tolerance 1e-6 m: vertices are circumcentres in double precision (error ~1e-13 m); 1e-6 m is
// the graph's node-merge distance, the largest a vertex may legitimately move.
TEST(VoronoiPath, InteriorVerticesAreEquidistantFromTwoNearestSensors) {
  const std::vector<std::vector<Point>> layouts = {zigzag(0.0, 30.0), zigzag(5.0, 25.0), seeded_layout(1),
                                                   seeded_layout(2), seeded_layout(3)};
  for (const auto& sensors : layouts) {
    for (const VoronoiOptions& options : {start_end(), VoronoiOptions{}}) {
      const VoronoiPathResult r = voronoi_path(sensors, kColumn, options);
      ASSERT_TRUE(r.ok) << r.message;
      int checked = 0;
      for (size_t i = 1; i + 1 < r.path.size(); ++i) {
        const Point& v = r.path[i];
        if (on_boundary(v, kColumn, 1e-9)) continue;
        std::vector<double> d;
        for (const Point& s : sensors) d.push_back(distance_m(v, s));
        std::sort(d.begin(), d.end());
        EXPECT_NEAR(d[0], d[1], 1e-6) << "vertex (" << v.x_m << ", " << v.z_m << ")";
        ++checked;
      }
      EXPECT_GT(checked, 0) << "no interior Voronoi vertex on the path";
    }
  }
  // The 0/30 zigzag runs through every vertex of Fig 5.8: 8 circumcentres at x = 30 .. 135.
  const VoronoiPathResult r = voronoi_path(zigzag(0.0, 30.0), kColumn, start_end());
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.path.size(), 10u);
}

// (2) Tolerance 1e-9 m: clipped points are clamped to the walls exactly; 1e-9 m is the
// tolerance within which a start or end on a wall is accepted.
TEST(VoronoiPath, PathAndSensingPointsStayInTheColumn) {
  std::vector<std::vector<Point>> layouts = {zigzag(0.0, 30.0), zigzag(5.0, 25.0), zigzag(10.0, 12.0),
                                             layout(std::vector(10, 10.0))};
  for (unsigned seed = 10; seed < 30; ++seed) layouts.push_back(seeded_layout(seed));
  for (const auto& sensors : layouts) {
    for (VoronoiOptions options : {start_end(), VoronoiOptions{}}) {
      options.points_per_edge = 2;
      const VoronoiPathResult r = voronoi_path(sensors, kColumn, options);
      ASSERT_TRUE(r.ok) << r.message;
      for (const Point& p : r.path) EXPECT_TRUE(inside(p, kColumn, 1e-9));
      for (const Point& p : r.sensing_points) EXPECT_TRUE(inside(p, kColumn, 1e-9));
      for (const Segment& e : r.edges) {
        EXPECT_TRUE(inside(e.a, kColumn, 1e-9));
        EXPECT_TRUE(inside(e.b, kColumn, 1e-9));
      }
    }
  }
}

// (3) Erratum 8: collinear sensors have no Delaunay triangulation; the bisectors still give a
// path. Tolerance 1e-9 m on the length: sums of a few exact segment lengths.
TEST(VoronoiPath, CollinearSensorsGiveAPath) {
  const std::vector<Point> sensors = layout(std::vector(10, 10.0));
  const VoronoiPathResult r = voronoi_path(sensors, kColumn, start_end());
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), kStart);
  EXPECT_EQ(r.path.back(), kEnd);
  EXPECT_EQ(r.edges.size(), 9u);  // the vertical bisectors x = 22.5 .. 142.5
  for (const Segment& e : r.edges) EXPECT_NEAR(e.a.x_m, e.b.x_m, 1e-9);
  EXPECT_NEAR(r.length_m, polyline_length_m(r.path), 1e-9);

  // Without start and end (CHOOSE POINTS) and on a slanted line, too.
  EXPECT_TRUE(voronoi_path(sensors, kColumn, {}).ok);
  std::vector<Point> slanted;
  for (int i = 1; i <= 10; ++i) slanted.push_back({15.0 * i, 1.0 + 2.5 * i});
  EXPECT_TRUE(voronoi_path(slanted, kColumn, start_end()).ok);
  EXPECT_TRUE(voronoi_path(slanted, kColumn, {}).ok);
  // Two sensors stacked vertically: one horizontal bisector, reached through the side walls.
  VoronoiOptions across;
  across.start = Point{0.0, 5.0};
  across.end = Point{165.0, 25.0};
  const VoronoiPathResult stacked = voronoi_path({{80.0, 5.0}, {80.0, 25.0}}, kColumn, across);
  ASSERT_TRUE(stacked.ok) << stacked.message;
  EXPECT_EQ(stacked.path.back(), *across.end);
}

// (4) Fig 5.11-5.12: sensors alternately at 10 m and 12 m. Every Voronoi vertex lies outside
// the column, all edges are truncated and the robot runs along the surface or the bottom.
// Walls are compared exactly: clipped points are snapped onto them.
TEST(VoronoiPath, NearlyLevelSensorsRunAlongTheSurfaceOrBottom) {
  const std::vector<Point> sensors = zigzag(10.0, 12.0);
  const VoronoiPathResult r = voronoi_path(sensors, kColumn, start_end());
  ASSERT_TRUE(r.ok) << r.message;
  for (const Segment& e : r.edges) {
    EXPECT_TRUE(on_boundary(e.a, kColumn, 0.0));
    EXPECT_TRUE(on_boundary(e.b, kColumn, 0.0));
  }
  EXPECT_EQ(r.path.front(), kStart);
  EXPECT_EQ(r.path.back(), kEnd);
  // Most of the 165 m transect is on a wall: the joins at either end take < 30 m each.
  EXPECT_GT(length_on_surface_or_bottom_m(r.path, kColumn), 100.0);
}

// (5) Erratum 7: on a complete graph Dijkstra would return the straight start-end line.
// Margin 1 m: the Voronoi zigzags are > 5 m longer than the 165 m straight line.
TEST(VoronoiPath, ZigzagLayoutsGivePathsLongerThanTheStraightLine) {
  for (const auto& sensors : {zigzag(0.0, 30.0), zigzag(5.0, 25.0)}) {
    const VoronoiPathResult r = voronoi_path(sensors, kColumn, start_end());
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_GT(r.length_m, distance_m(kStart, kEnd) + 1.0);
    EXPECT_NEAR(r.length_m, polyline_length_m(r.path), 1e-9);  // sum of the same lengths
  }
}

// (6) A given start and end are returned exactly (bitwise), even off the graph.
TEST(VoronoiPath, PathBeginsAtStartAndEndsAtEnd) {
  VoronoiOptions options;
  options.start = Point{3.25, 17.5};
  options.end = Point{160.0, 29.0};
  options.points_per_edge = 3;
  for (const auto& sensors : {zigzag(5.0, 25.0), seeded_layout(7), zigzag(10.0, 12.0)}) {
    const VoronoiPathResult r = voronoi_path(sensors, kColumn, options);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.path.front(), *options.start);
    EXPECT_EQ(r.path.back(), *options.end);
    EXPECT_EQ(r.sensing_points.front(), *options.start);
    EXPECT_EQ(r.sensing_points.back(), *options.end);
  }
  // Start on a graph node (the circumcentre (30, 11.25) of the 0/30 zigzag) and start == end.
  options.start = Point{30.0, 11.25};
  const VoronoiPathResult on_node = voronoi_path(zigzag(0.0, 30.0), kColumn, options);
  ASSERT_TRUE(on_node.ok) << on_node.message;
  EXPECT_EQ(on_node.path.front(), *options.start);
  options.end = options.start;
  const VoronoiPathResult same = voronoi_path(zigzag(0.0, 30.0), kColumn, options);
  ASSERT_TRUE(same.ok) << same.message;
  EXPECT_EQ(same.path.size(), 1u);
  EXPECT_EQ(same.length_m, 0.0);
}

// (7) Fewer than 2 distinct sensors: no Voronoi edge, a value not an exception.
TEST(VoronoiPath, FewerThanTwoSensorsIsNotOk) {
  for (const std::vector<Point>& sensors : {std::vector<Point>{}, std::vector<Point>{{15.0, 10.0}},
                                            std::vector<Point>{{15.0, 10.0}, {15.0, 10.0}, {15.0, 10.0}}}) {
    const VoronoiPathResult r = voronoi_path(sensors, kColumn, start_end());
    EXPECT_FALSE(r.ok);
    EXPECT_FALSE(r.message.empty());
    EXPECT_TRUE(r.path.empty());
  }
}

// Duplicates are merged: the result equals that of the distinct sensors, bit for bit.
TEST(VoronoiPath, DuplicateSensorsAreMerged) {
  std::vector<Point> sensors = zigzag(5.0, 25.0);
  std::vector<Point> doubled = sensors;
  doubled.insert(doubled.end(), sensors.begin(), sensors.begin() + 4);
  const VoronoiPathResult a = voronoi_path(sensors, kColumn, start_end());
  const VoronoiPathResult b = voronoi_path(doubled, kColumn, start_end());
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i], b.path[i]);
}

// CHOOSE POINTS (Alg. 2 l. 3): the Voronoi nodes with the smallest and the largest x.
TEST(VoronoiPath, ChoosePointsTakesFirstAndLastNodeByX) {
  const VoronoiPathResult r = voronoi_path(zigzag(0.0, 30.0), kColumn, {});
  ASSERT_TRUE(r.ok) << r.message;
  double x_lo = r.edges.front().a.x_m;
  double x_hi = x_lo;
  for (const Segment& e : r.edges) {
    x_lo = std::min({x_lo, e.a.x_m, e.b.x_m});
    x_hi = std::max({x_hi, e.a.x_m, e.b.x_m});
  }
  EXPECT_EQ(r.path.front().x_m, x_lo);
  EXPECT_EQ(r.path.back().x_m, x_hi);
}

// Sensing points: N per segment, or every spacing_m with the vertices kept. Tolerance 1e-9 m
// on gaps: sums of a few double lengths.
TEST(VoronoiPath, IntermediateSensingPoints) {
  VoronoiOptions options = start_end();
  options.points_per_edge = 3;
  const VoronoiPathResult per_edge = voronoi_path(zigzag(0.0, 30.0), kColumn, options);
  ASSERT_TRUE(per_edge.ok) << per_edge.message;
  EXPECT_EQ(per_edge.sensing_points.size(), per_edge.path.size() + 3 * (per_edge.path.size() - 1));

  options.points_per_edge = 0;
  options.spacing_m = 4.0;
  const VoronoiPathResult spaced = voronoi_path(zigzag(0.0, 30.0), kColumn, options);
  ASSERT_TRUE(spaced.ok) << spaced.message;
  for (const Point& v : spaced.path) {
    EXPECT_TRUE(std::find(spaced.sensing_points.begin(), spaced.sensing_points.end(), v) !=
                spaced.sensing_points.end());
  }
  EXPECT_NEAR(polyline_length_m(spaced.sensing_points), spaced.length_m, 1e-9);  // in order
  for (size_t i = 1; i < spaced.sensing_points.size(); ++i) {
    EXPECT_LE(distance_m(spaced.sensing_points[i - 1], spaced.sensing_points[i]), 4.0 + 1e-9);
  }
  EXPECT_GE(spaced.sensing_points.size(), static_cast<size_t>(spaced.length_m / 4.0));
}

// Bad options and a start outside the column are reported, not thrown.
TEST(VoronoiPath, InvalidInputsAreReported) {
  const std::vector<Point> sensors = zigzag(5.0, 25.0);
  VoronoiOptions both = start_end();
  both.points_per_edge = 1;
  both.spacing_m = 2.0;
  EXPECT_FALSE(voronoi_path(sensors, kColumn, both).ok);
  VoronoiOptions negative;
  negative.points_per_edge = -1;
  EXPECT_FALSE(voronoi_path(sensors, kColumn, negative).ok);
  VoronoiOptions outside;
  outside.start = Point{10.0, -1.0};
  const VoronoiPathResult r = voronoi_path(sensors, kColumn, outside);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("start"), std::string::npos);
  EXPECT_FALSE(voronoi_path({{15.0, NAN}, {30.0, 10.0}}, kColumn, {}).ok);
  EXPECT_FALSE(voronoi_path(sensors, WaterColumn{0.0, 1.0, 0.0, 165.0}, {}).ok);
}

// §5.7: by default (boundary_weight_factor 2) the zigzags keep to their Voronoi vertices
// (Fig 5.8, 5.9) and only the truncated 10/12 layout uses the walls; with plain length
// (factor 1) the 0/30 path cuts along the surface through the sensors at z = 0.
// Walls compared exactly: clipped points are snapped onto them.
TEST(VoronoiPath, BoundaryWeightFactorPrefersVoronoiEdges) {
  for (const auto& sensors : {zigzag(0.0, 30.0), zigzag(5.0, 25.0)}) {
    const VoronoiPathResult r = voronoi_path(sensors, kColumn, start_end());
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(length_on_surface_or_bottom_m(r.path, kColumn), 0.0);
  }
  const VoronoiPathResult level = voronoi_path(zigzag(10.0, 12.0), kColumn, start_end());
  ASSERT_TRUE(level.ok) << level.message;
  EXPECT_GT(length_on_surface_or_bottom_m(level.path, kColumn), 0.0);

  VoronoiOptions plain = start_end();
  plain.boundary_weight_factor = 1.0;
  const VoronoiPathResult cut = voronoi_path(zigzag(0.0, 30.0), kColumn, plain);
  ASSERT_TRUE(cut.ok) << cut.message;
  EXPECT_GT(length_on_surface_or_bottom_m(cut.path, kColumn), 100.0);
}

}  // namespace
}  // namespace aquapath::core
