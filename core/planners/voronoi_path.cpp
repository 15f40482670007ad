#include "core/planners/voronoi_path.h"

// CGAL is heavy (~12 s, ~700 MB a translation unit): this is the only file that includes it.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <tuple>
#include <utility>

#include "core/model/path_sampling.h"

namespace aquapath::core {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMergeTol_m = 1e-6;      // graph nodes closer than this are one node
constexpr double kSnapTol_m = 1e-9;       // a clipped coordinate this close to a wall is on it
constexpr double kDuplicateTol_m = 1e-9;  // sensors closer than this are one sensor

/// A piece of the bisector of two sensors: m + s * u for s in [s_lo, s_hi] (u a unit vector).
struct BisectorPiece {
  Point m;
  Point u;
  double s_lo = -kInf;
  double s_hi = kInf;
};

BisectorPiece bisector_of(const Point& p, const Point& q) {
  const double dx = q.x_m - p.x_m;
  const double dz = q.z_m - p.z_m;
  const double len = std::hypot(dx, dz);
  // Anchoring at the midpoint keeps the clipped points accurate even when the Voronoi vertices
  // of nearly collinear sensors lie kilometres away.
  return {{0.5 * (p.x_m + q.x_m), 0.5 * (p.z_m + q.z_m)}, {-dz / len, dx / len}, -kInf, kInf};
}

double project(const BisectorPiece& b, double x_m, double z_m) {
  return (x_m - b.m.x_m) * b.u.x_m + (z_m - b.m.z_m) * b.u.z_m;
}

Point to_point(const Kernel::Point_2& p) { return {p.x(), p.y()}; }

/// Voronoi edges of >= 2 distinct sensors as bisector pieces (segments, rays and, for collinear
/// sensors, whole lines).
std::vector<BisectorPiece> voronoi_pieces(const std::vector<Point>& sensors) {
  std::vector<Kernel::Point_2> pts;
  pts.reserve(sensors.size());
  for (const Point& s : sensors) pts.emplace_back(s.x_m, s.z_m);
  Delaunay dt;
  dt.insert(pts.begin(), pts.end());

  std::vector<BisectorPiece> pieces;
  if (dt.dimension() < 2) {
    // Erratum 8 (§5.7): collinear sensors have no triangulation; the Voronoi diagram is the
    // set of parallel bisectors of neighbouring sensors along the line, each a whole line
    // (in sensor order, as below).
    std::vector<std::array<double, 4>> keys;
    for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
      Point p = to_point(e->first->vertex(Delaunay::cw(e->second))->point());
      Point q = to_point(e->first->vertex(Delaunay::ccw(e->second))->point());
      if (std::tie(q.x_m, q.z_m) < std::tie(p.x_m, p.z_m)) std::swap(p, q);
      keys.push_back({p.x_m, p.z_m, q.x_m, q.z_m});
    }
    std::sort(keys.begin(), keys.end());
    for (const auto& k : keys) pieces.push_back(bisector_of({k[0], k[1]}, {k[2], k[3]}));
    return pieces;
  }

  // CGAL visits the edges in the order of its faces' addresses, and reports each from the face
  // with the lower address: that order and orientation depend on the heap. Put each edge's
  // sensors in (x, z) order and the edges in the order of their sensors, so the result (and its
  // rounding) depends only on the sensors, in any process and on any thread.
  std::vector<std::pair<Delaunay::Edge, std::array<double, 4>>> edges;
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    Point p = to_point(e->first->vertex(Delaunay::cw(e->second))->point());
    Point q = to_point(e->first->vertex(Delaunay::ccw(e->second))->point());
    if (std::tie(q.x_m, q.z_m) < std::tie(p.x_m, p.z_m)) std::swap(p, q);
    edges.push_back({*e, {p.x_m, p.z_m, q.x_m, q.z_m}});
  }
  std::sort(edges.begin(), edges.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  for (const auto& [edge, key] : edges) {
    const Point p{key[0], key[1]};
    const Point q{key[2], key[3]};
    const auto* e = &edge;
    BisectorPiece b = bisector_of(p, q);
    const CGAL::Object dual = dt.dual(*e);  // the edge's two faces: the same whichever reports it
    if (const auto* seg = CGAL::object_cast<Kernel::Segment_2>(&dual)) {
      const double s0 = project(b, seg->source().x(), seg->source().y());
      const double s1 = project(b, seg->target().x(), seg->target().y());
      b.s_lo = std::min(s0, s1);
      b.s_hi = std::max(s0, s1);
    } else if (const auto* ray = CGAL::object_cast<Kernel::Ray_2>(&dual)) {
      const double s0 = project(b, ray->source().x(), ray->source().y());
      const Kernel::Vector_2 d = ray->to_vector();
      if (d.x() * b.u.x_m + d.y() * b.u.z_m >= 0.0) {
        b.s_lo = s0;
      } else {
        b.s_hi = s0;
      }
    }  // a Line_2 (not produced in dimension 2) keeps the whole bisector
    pieces.push_back(b);
  }
  return pieces;
}

/// Liang-Barsky: the part of `b` inside the column, or nothing.
std::optional<Segment> clip(const BisectorPiece& b, const WaterColumn& column) {
  double lo = b.s_lo;
  double hi = b.s_hi;
  // Constraint: den * s <= num.
  const auto keep = [&](double den, double num) {
    if (den == 0.0) return num >= 0.0;
    const double s = num / den;
    if (den < 0.0) {
      lo = std::max(lo, s);
    } else {
      hi = std::min(hi, s);
    }
    return lo <= hi;
  };
  if (!keep(-b.u.x_m, b.m.x_m - column.x_min_m) || !keep(b.u.x_m, column.x_max_m - b.m.x_m) ||
      !keep(-b.u.z_m, b.m.z_m) || !keep(b.u.z_m, column.depth_m - b.m.z_m)) {
    return std::nullopt;
  }
  const auto snap = [&](double s) {
    Point p{b.m.x_m + s * b.u.x_m, b.m.z_m + s * b.u.z_m};
    p.x_m = std::clamp(p.x_m, column.x_min_m, column.x_max_m);
    p.z_m = std::clamp(p.z_m, 0.0, column.depth_m);
    if (p.x_m - column.x_min_m < kSnapTol_m) p.x_m = column.x_min_m;
    if (column.x_max_m - p.x_m < kSnapTol_m) p.x_m = column.x_max_m;
    if (p.z_m < kSnapTol_m) p.z_m = 0.0;
    if (column.depth_m - p.z_m < kSnapTol_m) p.z_m = column.depth_m;
    return p;
  };
  const Segment out{snap(lo), snap(hi)};
  if (distance_m(out.a, out.b) < kMergeTol_m) return std::nullopt;  // touches a corner only
  return out;
}

/// Undirected weighted graph over points; points closer than kMergeTol_m are one node.
class Graph {
 public:
  size_t add_node(const Point& p) {
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (distance_m(nodes_[i], p) < kMergeTol_m) return i;
    }
    nodes_.push_back(p);
    adjacency_.emplace_back();
    return nodes_.size() - 1;
  }
  void add_edge(size_t a, size_t b, double weight) {
    if (a == b) return;
    adjacency_[a].push_back({b, weight});
    adjacency_[b].push_back({a, weight});
  }
  const std::vector<Point>& nodes() const { return nodes_; }

  /// Dijkstra from `source`; the node sequence source..target, empty if unreachable.
  std::vector<size_t> shortest_path(size_t source, size_t target) const {
    std::vector<double> dist(nodes_.size(), kInf);
    std::vector<size_t> pred(nodes_.size(), nodes_.size());
    using Item = std::pair<double, size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    dist[source] = 0.0;
    open.push({0.0, source});
    while (!open.empty()) {
      const auto [d, i] = open.top();
      open.pop();
      if (d > dist[i]) continue;
      if (i == target) break;
      for (const auto& [j, w] : adjacency_[i]) {
        if (d + w < dist[j]) {
          dist[j] = d + w;
          pred[j] = i;
          open.push({dist[j], j});
        }
      }
    }
    if (dist[target] == kInf) return {};
    std::vector<size_t> path{target};  // Alg. 2 PATH CONSTRUCT: walk pred back from the end
    while (path.back() != source) path.push_back(pred[path.back()]);
    std::reverse(path.begin(), path.end());
    return path;
  }

 private:
  std::vector<Point> nodes_;
  std::vector<std::vector<std::pair<size_t, double>>> adjacency_;
};

bool finite(const Point& p) { return std::isfinite(p.x_m) && std::isfinite(p.z_m); }

bool inside(const Point& p, const WaterColumn& c) {
  return p.x_m >= c.x_min_m - kSnapTol_m && p.x_m <= c.x_max_m + kSnapTol_m && p.z_m >= -kSnapTol_m &&
         p.z_m <= c.depth_m + kSnapTol_m;
}

double nearest_sensor_m(const Point& p, const std::vector<Point>& sensors) {
  double best = kInf;
  for (const Point& s : sensors) best = std::min(best, distance_m(p, s));
  return best;
}

/// Join `node` (a start or an end) by straight segments to every other node in the closed
/// Voronoi cell of its nearest sensor: the cell and the column are convex, so each join stays
/// inside both and crosses no Voronoi edge. If that finds nothing, the 3 nearest nodes.
void join(Graph& graph, size_t node, size_t other_terminal, const std::vector<Point>& sensors) {
  const std::vector<Point>& nodes = graph.nodes();
  const Point p = nodes[node];
  const double d_own = nearest_sensor_m(p, sensors);
  std::vector<Point> own;  // every sensor tied for nearest (p on a Voronoi edge)
  for (const Point& s : sensors) {
    if (distance_m(p, s) <= d_own + kMergeTol_m) own.push_back(s);
  }
  std::vector<std::pair<double, size_t>> by_distance;
  size_t joined = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (i == node || i == other_terminal) continue;
    const double d_i = nearest_sensor_m(nodes[i], sensors);
    bool in_cell = false;
    for (const Point& s : own) in_cell = in_cell || distance_m(nodes[i], s) <= d_i + kMergeTol_m;
    const double len = distance_m(p, nodes[i]);
    if (in_cell) {
      graph.add_edge(node, i, len);
      ++joined;
    }
    by_distance.push_back({len, i});
  }
  if (joined > 0) return;
  std::sort(by_distance.begin(), by_distance.end());
  for (size_t k = 0; k < std::min<size_t>(3, by_distance.size()); ++k) {
    graph.add_edge(node, by_distance[k].second, by_distance[k].first);
  }
}

VoronoiPathResult failure(std::string message) {
  VoronoiPathResult r;
  r.message = std::move(message);
  return r;
}

/// Path vertices plus intermediate sensing points, in path order (§4.2.1).
std::vector<Point> sensing_points_of(const std::vector<Point>& path, const VoronoiOptions& opt) {
  std::vector<Point> out;
  if (opt.points_per_edge > 0) {
    const int n = opt.points_per_edge;
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      const Point& a = path[i];
      const Point& b = path[i + 1];
      out.push_back(a);
      for (int k = 1; k <= n; ++k) {
        const double t = static_cast<double>(k) / (n + 1);
        out.push_back(lerp(a, b, t));
      }
    }
    out.push_back(path.back());
    return out;
  }
  if (!(opt.spacing_m > 0.0) || path.size() < 2) return path;

  // Merge the vertices and the resampled points by arc length: resampled point k lies at
  // k * spacing_m, the last one at the end of the path.
  const std::vector<Point> resampled = resample_by_arc_length(path, opt.spacing_m);
  std::vector<double> vertex_arc_m{0.0};
  for (size_t i = 1; i < path.size(); ++i) {
    vertex_arc_m.push_back(vertex_arc_m.back() + distance_m(path[i - 1], path[i]));
  }
  const auto resampled_arc_m = [&](size_t k) {
    return k + 1 == resampled.size() ? vertex_arc_m.back() : static_cast<double>(k) * opt.spacing_m;
  };
  const auto emit = [&](const Point& p) {
    if (out.empty() || distance_m(out.back(), p) > kSnapTol_m) out.push_back(p);
  };
  size_t i = 0;
  size_t k = 0;
  while (i < path.size() || k < resampled.size()) {
    if (k == resampled.size() || (i < path.size() && vertex_arc_m[i] <= resampled_arc_m(k))) {
      emit(path[i++]);
    } else {
      emit(resampled[k++]);
    }
  }
  return out;
}

}  // namespace

std::optional<FieldError> validate(const VoronoiOptions& o) {
  namespace lim = voronoi_limits;
  for (auto error : {check_field("points_per_edge", o.points_per_edge, lim::kPointsPerEdge),
                     check_field("spacing_m", o.spacing_m, lim::kSpacing_m),
                     check_field("boundary_weight_factor", o.boundary_weight_factor, lim::kBoundaryWeightFactor)}) {
    if (error) return error;
  }
  if (o.points_per_edge > 0 && o.spacing_m > 0.0) {
    return FieldError{"spacing_m", o.spacing_m, "0 when points_per_edge is set (set at most one)"};
  }
  return std::nullopt;
}

VoronoiPathResult voronoi_path(const std::vector<Point>& sensors, const WaterColumn& column,
                               const VoronoiOptions& options) {
  // Expected outcomes, not exceptions: the planner reports them and carries on.
  if (!(column.depth_m > 0.0) || !(column.x_max_m > column.x_min_m) || !std::isfinite(column.depth_m) ||
      !std::isfinite(column.x_min_m) || !std::isfinite(column.x_max_m)) {
    return failure("water column: need 0 < depth_m and x_min_m < x_max_m, all finite");
  }
  if (auto bad = validate(options)) {
    std::ostringstream what;
    what << bad->field << " = " << bad->value << ": must be " << bad->accepted;
    return failure(what.str());
  }

  for (const auto& [name, p] : {std::pair{"start", options.start}, std::pair{"end", options.end}}) {
    if (p && (!finite(*p) || !inside(*p, column))) {
      return failure(std::string(name) + " = " + to_string(*p) + ": must lie inside the column");
    }
  }

  std::vector<Point> unique;
  for (const Point& s : sensors) {
    if (!finite(s)) return failure("sensor at " + to_string(s) + ": not finite");
    const bool seen =
        std::any_of(unique.begin(), unique.end(), [&](const Point& u) { return distance_m(u, s) < kDuplicateTol_m; });
    if (!seen) unique.push_back(s);
  }
  if (unique.size() < 2) {
    return failure("VORONOI_PATH needs at least 2 distinct sensors, got " + std::to_string(unique.size()));
  }

  // ADJACENCY MATRIX (Alg. 2 l. 9-17, erratum 7): the clipped Voronoi edges, weighted by length.
  VoronoiPathResult result;
  Graph graph;
  std::vector<bool> voronoi_node;  // CHOOSE POINTS picks among these, not the column corners
  for (const BisectorPiece& piece : voronoi_pieces(unique)) {
    const std::optional<Segment> seg = clip(piece, column);
    if (!seg) continue;
    result.edges.push_back(*seg);
    const size_t a = graph.add_node(seg->a);
    const size_t b = graph.add_node(seg->b);
    voronoi_node.resize(graph.nodes().size(), false);
    voronoi_node[a] = voronoi_node[b] = true;
    graph.add_edge(a, b, distance_m(graph.nodes()[a], graph.nodes()[b]));
  }
  if (result.edges.empty()) return failure("no Voronoi edge of the sensors crosses the column");

  // §5.7: where edges are truncated the robot runs along the surface or the bottom. Chain the
  // clipped points on each wall of the column (the surface and bottom, the sides and corners
  // too, so the graph is always connected), each piece weighted by factor x length: a wall piece
  // lies inside one cell, off the Voronoi edges, so by default it costs more than an edge.
  const double x0 = column.x_min_m;
  const double x1 = column.x_max_m;
  const double zb = column.depth_m;
  for (const Point& corner : {Point{x0, 0.0}, Point{x1, 0.0}, Point{x1, zb}, Point{x0, zb}}) {
    graph.add_node(corner);
  }
  voronoi_node.resize(graph.nodes().size(), false);
  const auto chain = [&](const std::function<bool(const Point&)>& on_wall,
                         const std::function<double(const Point&)>& along) {
    std::vector<std::pair<double, size_t>> on;
    for (size_t i = 0; i < graph.nodes().size(); ++i) {
      if (on_wall(graph.nodes()[i])) on.push_back({along(graph.nodes()[i]), i});
    }
    std::sort(on.begin(), on.end());
    for (size_t k = 1; k < on.size(); ++k) {
      const size_t a = on[k - 1].second;
      const size_t b = on[k].second;
      graph.add_edge(a, b, options.boundary_weight_factor * distance_m(graph.nodes()[a], graph.nodes()[b]));
    }
  };
  const auto x_of = [](const Point& p) { return p.x_m; };
  const auto z_of = [](const Point& p) { return p.z_m; };
  chain([&](const Point& p) { return p.z_m <= kMergeTol_m; }, x_of);
  chain([&](const Point& p) { return p.z_m >= zb - kMergeTol_m; }, x_of);
  chain([&](const Point& p) { return p.x_m <= x0 + kMergeTol_m; }, z_of);
  chain([&](const Point& p) { return p.x_m >= x1 - kMergeTol_m; }, z_of);

  // CHOOSE POINTS (Alg. 2 l. 3): first and last Voronoi node by x (ties: by z).
  size_t first = graph.nodes().size();
  size_t last = graph.nodes().size();
  const auto before = [&](size_t a, size_t b) {
    const Point& p = graph.nodes()[a];
    const Point& q = graph.nodes()[b];
    return p.x_m < q.x_m || (p.x_m == q.x_m && p.z_m < q.z_m);
  };
  for (size_t i = 0; i < graph.nodes().size(); ++i) {
    if (!voronoi_node[i]) continue;
    if (first == graph.nodes().size() || before(i, first)) first = i;
    if (last == graph.nodes().size() || before(last, i)) last = i;
  }

  const size_t n_before_terminals = graph.nodes().size();
  const size_t source = options.start ? graph.add_node(*options.start) : first;
  const size_t target = options.end ? graph.add_node(*options.end) : last;
  // Two new terminals are not joined to each other: the robot is meant to follow the edges.
  const bool new_source = options.start && source >= n_before_terminals;
  const bool new_target = options.end && target >= n_before_terminals && target != source;
  const size_t none = graph.nodes().size();
  if (new_source) join(graph, source, new_target ? target : none, unique);
  if (new_target) join(graph, target, new_source ? source : none, unique);

  // DIJKSTRA and PATH CONSTRUCT (Alg. 2 l. 4-5, 19-30).
  std::vector<Point> path;
  if (source == target) {
    path.push_back(graph.nodes()[source]);
  } else {
    const std::vector<size_t> ids = graph.shortest_path(source, target);
    if (ids.empty()) return failure("the end is not reachable from the start");
    for (size_t id : ids) path.push_back(graph.nodes()[id]);
  }
  // A given start or end is returned exactly, even when it merged with a node within 1e-6 m.
  if (options.start) path.front() = *options.start;
  if (options.end) path.back() = *options.end;
  if (source == target && options.end && path.front() != path.back()) path.push_back(*options.end);

  result.ok = true;
  result.length_m = polyline_length_m(path);
  result.sensing_points = sensing_points_of(path, options);
  result.path = std::move(path);
  return result;
}

}  // namespace aquapath::core
