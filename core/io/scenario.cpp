#include "core/io/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace aquapath::core {

namespace {

/// A YAML mapping being read: remembers its dotted path and which keys were consumed, so that
/// an unknown key (a typo) is refused instead of silently ignored.
class Section {
 public:
  Section(YAML::Node node, std::string path, std::string source)
      : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(path_.empty() ? "(top level)" : path_, "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(source_ + ": " + key + ": " + what);
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return node_ && node_.IsMap() && node_[k] && !node_[k].IsNull(); }
  YAML::Node raw(const std::string& k) {
    used_.insert(k);
    return has(k) ? node_[k] : YAML::Node();
  }
  Section section(const std::string& k) { return Section(raw(k), key(k), source_); }

  std::string text(const YAML::Node& n) const {
    std::ostringstream out;
    out << n;
    return out.str();
  }

  double number(const std::string& k, double fallback) {
    if (!has(k)) return (used_.insert(k), fallback);
    return as_number(raw(k), key(k));
  }
  double as_number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "'" + text(n) + "' is not a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "'" + text(n) + "' is not a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "'" + text(n) + "' is not a number");
    }
  }
  long long integer(const std::string& k, long long fallback) {
    if (!has(k)) return (used_.insert(k), fallback);
    return as_integer(raw(k), key(k));
  }
  long long as_integer(const YAML::Node& n, const std::string& key) const {
    const double v = as_number(n, key);
    if (v != std::floor(v) || std::abs(v) > 9e15) fail(key, "'" + text(n) + "' is not a whole number");
    return static_cast<long long>(v);
  }
  bool boolean(const std::string& k, bool fallback) {
    if (!has(k)) return (used_.insert(k), fallback);
    const YAML::Node n = raw(k);
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(key(k), "'" + text(n) + "' is not true or false");
  }
  std::string string(const std::string& k, const std::string& fallback) {
    if (!has(k)) return (used_.insert(k), fallback);
    const YAML::Node n = raw(k);
    if (!n.IsScalar()) fail(key(k), "'" + text(n) + "' is not a string");
    return n.as<std::string>();
  }

  /// Refuses any key that was not read.
  void finish() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) fail(key(k), "unknown key (see docs/scenario.md for the accepted keys)");
    }
  }

  const std::string& source() const { return source_; }

 private:
  YAML::Node node_;
  std::string path_;
  std::string source_;
  std::set<std::string> used_;
};

/// A key that is there and not null (a default YAML::Node converts to true: it is a defined null).
bool present(const YAML::Node& n) { return n.IsDefined() && !n.IsNull(); }

std::string show(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void require(bool ok, const Section& s, const std::string& key, double value, const std::string& accepted) {
  if (!ok) s.fail(key, show(value) + " is out of range: " + accepted);
}

Point read_point(Section& parent, const std::string& k, const WaterColumn& column) {
  Section p = parent.section(k);
  if (!parent.has(k)) parent.fail(parent.key(k), "missing");
  Point out{p.number("x_m", 0.0), p.number("z_m", 0.0)};
  require(out.z_m >= 0.0 && out.z_m <= column.depth_m, p, p.key("z_m"), out.z_m,
          "must lie in the water column [0, " + show(column.depth_m) + "] m");
  p.finish();
  return out;
}

}  // namespace

std::string to_string(Algorithm a) {
  switch (a) {
    case Algorithm::kDepth: return "depth";
    case Algorithm::kAdaptive: return "adaptive";
    case Algorithm::kVoronoi: return "voronoi";
    case Algorithm::kTanBug: return "tanbug";
    case Algorithm::kAll: return "all";
  }
  return "?";
}

Algorithm parse_algorithm(const std::string& name, const std::string& key) {
  for (Algorithm a : {Algorithm::kDepth, Algorithm::kAdaptive, Algorithm::kVoronoi, Algorithm::kTanBug, Algorithm::kAll}) {
    if (name == to_string(a)) return a;
  }
  throw ScenarioError(key + ": '" + name + "' is not an algorithm: depth | adaptive | voronoi | tanbug | all");
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) throw ScenarioError(source + ": empty scenario");
  Section top(root, "", source);
  Scenario sc;
  sc.source = source;

  const long long seed = top.integer("seed", 1);
  require(seed >= 0, top, "seed", static_cast<double>(seed), "must be >= 0");
  sc.seed = static_cast<std::uint64_t>(seed);

  // water_column
  Section wc = top.section("water_column");
  sc.column.depth_m = wc.number("depth_m", 30.0);
  require(sc.column.depth_m > 0.0, wc, wc.key("depth_m"), sc.column.depth_m, "must be > 0");
  sc.column.grid_m = wc.number("grid_m", 1.0);
  require(sc.column.grid_m > 0.0 && sc.column.grid_m <= sc.column.depth_m, wc, wc.key("grid_m"), sc.column.grid_m,
          "must be > 0 and <= depth_m");
  const bool has_x_min = wc.has("x_min_m");
  const bool has_x_max = wc.has("x_max_m");
  const double x_min = wc.number("x_min_m", 0.0);
  const double x_max = wc.number("x_max_m", 0.0);
  wc.finish();

  // covariance
  Section cv = top.section("covariance");
  Sigmas base{cv.number("sigma_s", 5.0), cv.number("sigma_d", 4.0)};
  require(base.sigma_s > 0.0, cv, cv.key("sigma_s"), base.sigma_s, "must be > 0");
  require(base.sigma_d > 0.0, cv, cv.key("sigma_d"), base.sigma_d, "must be > 0");
  const double amplitude = cv.number("amplitude", 1.0);
  require(amplitude > 0.0, cv, cv.key("amplitude"), amplitude, "must be > 0");
  std::vector<Region> regions;
  const YAML::Node reg = cv.raw("regions");
  if (present(reg)) {
    if (!reg.IsSequence()) cv.fail(cv.key("regions"), "must be a list of {x_min_m, x_max_m, z_min_m, z_max_m, sigma_s, sigma_d}");
    for (size_t i = 0; i < reg.size(); ++i) {
      Section r(reg[i], cv.key("regions[" + std::to_string(i) + "]"), source);
      Region out;
      out.x_min_m = r.number("x_min_m", 0.0);
      out.x_max_m = r.number("x_max_m", 0.0);
      out.z_min_m = r.number("z_min_m", 0.0);
      out.z_max_m = r.number("z_max_m", sc.column.depth_m);
      out.sigmas = {r.number("sigma_s", base.sigma_s), r.number("sigma_d", base.sigma_d)};
      require(out.x_max_m > out.x_min_m, r, r.key("x_max_m"), out.x_max_m, "must be > x_min_m");
      require(out.z_max_m > out.z_min_m, r, r.key("z_max_m"), out.z_max_m, "must be > z_min_m");
      require(out.sigmas.sigma_s > 0.0, r, r.key("sigma_s"), out.sigmas.sigma_s, "must be > 0");
      require(out.sigmas.sigma_d > 0.0, r, r.key("sigma_d"), out.sigmas.sigma_d, "must be > 0");
      r.finish();
      regions.push_back(out);
    }
    if (regions.size() > 250) cv.fail(cv.key("regions"), "at most 250 regions");
  }
  cv.finish();
  sc.covariance = CovarianceModel(base, regions, amplitude);

  // sensors
  Section ss = top.section("sensors");
  if (!top.has("sensors")) top.fail("sensors", "missing: give spacing_m and depths_m, or positions");
  std::vector<Point> all_sensors;
  const bool by_position = ss.has("positions");
  if (by_position) {
    if (ss.has("depths_m") || ss.has("spacing_m")) ss.fail(ss.key("positions"), "give either positions or spacing_m/depths_m, not both");
    const YAML::Node pos = ss.raw("positions");
    if (!pos.IsSequence() || pos.size() == 0) ss.fail(ss.key("positions"), "must be a non-empty list of {x_m, z_m}");
    for (size_t i = 0; i < pos.size(); ++i) {
      Section p(pos[i], ss.key("positions[" + std::to_string(i) + "]"), source);
      Point pt{p.number("x_m", 0.0), p.number("z_m", 0.0)};
      require(pt.z_m >= 0.0 && pt.z_m <= sc.column.depth_m, p, p.key("z_m"), pt.z_m,
              "must lie in the water column [0, " + show(sc.column.depth_m) + "] m");
      if (i > 0) require(pt.x_m > all_sensors.back().x_m, p, p.key("x_m"), pt.x_m, "positions must be in ascending x");
      p.finish();
      all_sensors.push_back(pt);
    }
    sc.sensor_spacing_m = 0.0;
  } else {
    sc.sensor_spacing_m = ss.number("spacing_m", 15.0);
    require(sc.sensor_spacing_m > 0.0, ss, ss.key("spacing_m"), sc.sensor_spacing_m, "must be > 0");
    const YAML::Node depths = ss.raw("depths_m");
    if (!present(depths) || !depths.IsSequence() || depths.size() == 0) ss.fail(ss.key("depths_m"), "must be a non-empty list, one depth per sensor");
    for (size_t i = 0; i < depths.size(); ++i) {
      const std::string k = ss.key("depths_m[" + std::to_string(i) + "]");
      const double z = ss.as_number(depths[i], k);
      require(z >= 0.0 && z <= sc.column.depth_m, ss, k, z, "must lie in the water column [0, " + show(sc.column.depth_m) + "] m");
      all_sensors.push_back({sc.sensor_spacing_m * static_cast<double>(i + 1), z});
    }
  }
  if (ss.has("count")) {
    const long long count = ss.integer("count", 0);
    if (count != static_cast<long long>(all_sensors.size())) {
      ss.fail(ss.key("count"), std::to_string(count) + " disagrees with the " + std::to_string(all_sensors.size()) +
                                   (by_position ? " positions" : " depths_m") + " given");
    }
  } else {
    ss.integer("count", 0);
  }
  const YAML::Node missing = ss.raw("missing");
  if (present(missing)) {
    if (!missing.IsSequence()) ss.fail(ss.key("missing"), "must be a list of 1-based sensor ids");
    for (size_t i = 0; i < missing.size(); ++i) {
      const std::string k = ss.key("missing[" + std::to_string(i) + "]");
      const long long id = ss.as_integer(missing[i], k);
      require(id >= 1 && id <= static_cast<long long>(all_sensors.size()), ss, k, static_cast<double>(id),
              "must be a sensor id in [1, " + std::to_string(all_sensors.size()) + "]");
      if (std::count(sc.missing.begin(), sc.missing.end(), id)) ss.fail(k, std::to_string(id) + " is listed twice");
      sc.missing.push_back(static_cast<int>(id));
    }
  }
  ss.finish();
  if (sc.missing.size() >= all_sensors.size()) top.fail("sensors.missing", "leaves no sensor in the network");

  // The grid: x = 0 … x_last + spacing - 1 (thesis §5.5), unless given.
  sc.column.x_min_m = has_x_min ? x_min : 0.0;
  const double margin = by_position ? all_sensors.front().x_m - sc.column.x_min_m : sc.sensor_spacing_m;
  sc.column.x_max_m = has_x_max ? x_max : all_sensors.back().x_m + std::max(margin, sc.column.grid_m);
  require(sc.column.x_max_m > sc.column.x_min_m, wc, "water_column.x_max_m", sc.column.x_max_m, "must be > x_min_m");
  for (size_t i = 0; i < all_sensors.size(); ++i) {
    const double x = all_sensors[i].x_m;
    if (x < sc.column.x_min_m || x > sc.column.x_max_m) {
      top.fail("sensors", "sensor " + std::to_string(i + 1) + " at x = " + show(x) + " lies outside water_column x range [" +
                              show(sc.column.x_min_m) + ", " + show(sc.column.x_max_m) + "]");
    }
  }

  // robot_waypoints: V evenly spaced in x between each pair of neighbouring sensors of the full
  // deployment (missing sensors leave their waypoints in place, thesis §5.9.5).
  Section rw = top.section("robot_waypoints");
  const long long per_gap = rw.integer("per_gap", 3);
  require(per_gap >= 0 && per_gap <= 1000, rw, rw.key("per_gap"), static_cast<double>(per_gap), "must be in [0, 1000]");
  sc.waypoints_per_gap = static_cast<int>(per_gap);
  std::vector<Point> waypoints;
  for (size_t i = 0; i + 1 < all_sensors.size(); ++i) {
    for (long long v = 1; v <= per_gap; ++v) {
      const double t = static_cast<double>(v) / static_cast<double>(per_gap + 1);
      waypoints.push_back({all_sensors[i].x_m + t * (all_sensors[i + 1].x_m - all_sensors[i].x_m), 10.0});
    }
  }
  const YAML::Node wdepth = rw.raw("depths_m");
  if (!present(wdepth)) {
    for (Point& w : waypoints) w.z_m = std::min(10.0, sc.column.depth_m);
    sc.waypoint_start_depth_m = std::min(10.0, sc.column.depth_m);
  } else if (wdepth.IsSequence()) {
    if (wdepth.size() != waypoints.size()) {
      rw.fail(rw.key("depths_m"), "has " + std::to_string(wdepth.size()) + " depths for " + std::to_string(waypoints.size()) +
                                      " waypoints (per_gap x gaps); give one number for all or one per waypoint");
    }
    for (size_t i = 0; i < waypoints.size(); ++i) waypoints[i].z_m = rw.as_number(wdepth[i], rw.key("depths_m[" + std::to_string(i) + "]"));
  } else {
    const double z = rw.as_number(wdepth, rw.key("depths_m"));
    for (Point& w : waypoints) w.z_m = z;
    sc.waypoint_start_depth_m = z;
  }
  for (size_t i = 0; i < waypoints.size(); ++i) {
    require(waypoints[i].z_m >= 0.0 && waypoints[i].z_m <= sc.column.depth_m, rw, rw.key("depths_m[" + std::to_string(i) + "]"),
            waypoints[i].z_m, "must lie in the water column [0, " + show(sc.column.depth_m) + "] m");
  }
  rw.finish();

  for (size_t i = 0; i < all_sensors.size(); ++i) {
    const int id = static_cast<int>(i + 1);
    if (std::count(sc.missing.begin(), sc.missing.end(), id)) continue;
    sc.layout.sensors.push_back(all_sensors[i]);
    sc.layout.sensor_ids.push_back(id);
  }
  sc.layout.waypoints = waypoints;
  for (const Point& p : all_sensors) sc.deployment_x_m.push_back(p.x_m);

  sc.algorithm = parse_algorithm(top.string("algorithm", "adaptive"), source + ": algorithm");

  // adaptive
  Section ad = top.section("adaptive");
  AdaptiveParams& a = sc.adaptive;
  a.alpha = ad.number("alpha", 0.1);
  require(a.alpha >= 0.0 && a.alpha <= 1.0, ad, ad.key("alpha"), a.alpha, "must be in [0, 1]");
  a.k = ad.number("k", 2000.0);
  require(a.k > 0.0, ad, ad.key("k"), a.k, "must be > 0");
  const long long hops = ad.integer("hops", 1);
  require(hops >= 1 && hops <= 100000, ad, ad.key("hops"), static_cast<double>(hops), "must be an integer >= 1");
  a.hops = static_cast<int>(hops);
  a.max_step_m = ad.number("max_step_m", 2.0);
  require(a.max_step_m > 0.0, ad, ad.key("max_step_m"), a.max_step_m, "must be > 0");
  const long long min_it = ad.integer("min_iterations", 20);
  require(min_it >= 0 && min_it <= 65535, ad, ad.key("min_iterations"), static_cast<double>(min_it),
          "must be in [0, 65535] (the wire carries a 16-bit iteration)");
  a.min_iterations = static_cast<int>(min_it);
  const long long patience = ad.integer("patience", 5);
  require(patience >= 1 && patience <= 1000000, ad, ad.key("patience"), static_cast<double>(patience), "must be >= 1");
  a.patience = static_cast<int>(patience);
  a.tolerance = ad.number("tolerance", 1e-5);
  require(a.tolerance >= 0.0, ad, ad.key("tolerance"), a.tolerance, "must be >= 0");
  const long long max_it = ad.integer("max_iterations", 300);
  require(max_it >= 1 && max_it <= 65535, ad, ad.key("max_iterations"), static_cast<double>(max_it),
          "must be in [1, 65535] (the wire carries a 16-bit iteration)");
  a.max_iterations = static_cast<int>(max_it);
  const std::string schedule = ad.string("schedule", "sequential");
  if (schedule == "sequential") {
    a.schedule = Schedule::kSequential;
  } else if (schedule == "synchronous") {
    a.schedule = Schedule::kSynchronous;
  } else {
    ad.fail(ad.key("schedule"), "'" + schedule + "' is not a schedule: sequential | synchronous");
  }
  ad.finish();

  // tanbug
  Section tb = top.section("tanbug");
  sc.tanbug.r_s_m = tb.number("r_s_m", 5.0);
  require(sc.tanbug.r_s_m > 0.0, tb, tb.key("r_s_m"), sc.tanbug.r_s_m, "must be > 0");
  sc.tanbug.r_r_m = tb.number("r_r_m", 5.0);
  require(sc.tanbug.r_r_m > 0.0, tb, tb.key("r_r_m"), sc.tanbug.r_r_m, "must be > 0");
  sc.tanbug.interval_m = tb.number("interval_m", 1.0);
  require(sc.tanbug.interval_m > 0.0, tb, tb.key("interval_m"), sc.tanbug.interval_m, "must be > 0");
  const long long n_sense = tb.integer("n_sense", 9);
  require(n_sense >= 1 && n_sense <= 100000, tb, tb.key("n_sense"), static_cast<double>(n_sense), "must be >= 1");
  sc.tanbug.n_sense = static_cast<int>(n_sense);
  tb.finish();

  // voronoi
  Section vo = top.section("voronoi");
  const long long ppe = vo.integer("points_per_edge", 0);
  require(ppe >= 0 && ppe <= 10000, vo, vo.key("points_per_edge"), static_cast<double>(ppe), "must be in [0, 10000]");
  sc.voronoi.points_per_edge = static_cast<int>(ppe);
  sc.voronoi.spacing_m = vo.number("spacing_m", 0.0);
  require(sc.voronoi.spacing_m >= 0.0, vo, vo.key("spacing_m"), sc.voronoi.spacing_m, "must be >= 0 (0: off)");
  vo.finish();

  // robot
  Section rb = top.section("robot");
  sc.robot.speed_mps = rb.number("speed_mps", 1.0);
  require(sc.robot.speed_mps > 0.0, rb, rb.key("speed_mps"), sc.robot.speed_mps, "must be > 0");
  if (rb.has("start")) sc.robot.start = read_point(rb, "start", sc.column); else rb.raw("start");
  if (rb.has("end")) sc.robot.end = read_point(rb, "end", sc.column); else rb.raw("end");
  rb.finish();

  // channel
  if (top.has("channel")) {
    Section ch = top.section("channel");
    ChannelConfig c;
    c.ideal = ch.boolean("ideal", false);
    c.bit_rate_bps = ch.number("bit_rate_bps", 300.0);
    require(c.bit_rate_bps > 0.0, ch, ch.key("bit_rate_bps"), c.bit_rate_bps, "must be > 0");
    const long long overhead = ch.integer("frame_overhead_bytes", 8);
    require(overhead >= 0 && overhead <= 65535, ch, ch.key("frame_overhead_bytes"), static_cast<double>(overhead), "must be in [0, 65535]");
    c.frame_overhead_bytes = static_cast<int>(overhead);
    c.sound_speed_mps = ch.number("sound_speed_mps", 1500.0);
    require(c.sound_speed_mps > 0.0, ch, ch.key("sound_speed_mps"), c.sound_speed_mps, "must be > 0");
    c.range_m = ch.number("range_m", 40.0);
    require(c.range_m > 0.0, ch, ch.key("range_m"), c.range_m, "must be > 0");
    Section loss = ch.section("loss");
    const std::string model = loss.string("model", "none");
    if (model == "none") {
      c.loss = LossModel::kNone;
    } else if (model == "fixed") {
      c.loss = LossModel::kFixed;
    } else if (model == "snr") {
      c.loss = LossModel::kSnr;
    } else {
      loss.fail(loss.key("model"), "'" + model + "' is not a loss model: none | fixed | snr");
    }
    c.loss_probability = loss.number("probability", 0.0);
    require(c.loss_probability >= 0.0 && c.loss_probability <= 1.0, loss, loss.key("probability"), c.loss_probability, "must be in [0, 1]");
    c.carrier_khz = loss.number("carrier_khz", 30.0);
    require(c.carrier_khz > 0.0, loss, loss.key("carrier_khz"), c.carrier_khz, "must be > 0");
    c.source_level_db = loss.number("source_level_db", 170.0);
    c.noise_level_db = loss.number("noise_level_db", 70.0);
    c.snr_threshold_db = loss.number("snr_threshold_db", 10.0);
    loss.finish();
    ch.finish();
    sc.channel = c;
  } else {
    top.raw("channel");
  }
  // comparison: the thesis' §5.10 sweep over V for `--algorithm all`
  Section cmp = top.section("comparison");
  const YAML::Node per = cmp.raw("per_gap");
  if (present(per)) {
    if (!per.IsSequence() || per.size() == 0) cmp.fail(cmp.key("per_gap"), "must be a non-empty list of waypoints-per-gap values");
    for (size_t i = 0; i < per.size(); ++i) {
      const std::string k = cmp.key("per_gap[" + std::to_string(i) + "]");
      const long long v = cmp.as_integer(per[i], k);
      require(v >= 1 && v <= 1000, cmp, k, static_cast<double>(v), "must be in [1, 1000]");
      sc.comparison_per_gap.push_back(static_cast<int>(v));
    }
  }
  cmp.finish();
  top.finish();
  return sc;
}

Scenario with_waypoints_per_gap(const Scenario& scenario, int per_gap) {
  Scenario out = scenario;
  out.waypoints_per_gap = per_gap;
  out.layout.waypoints.clear();
  const auto& xs = scenario.deployment_x_m;
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    for (int v = 1; v <= per_gap; ++v) {
      const double t = static_cast<double>(v) / static_cast<double>(per_gap + 1);
      out.layout.waypoints.push_back({xs[i] + t * (xs[i + 1] - xs[i]), scenario.waypoint_start_depth_m});
    }
  }
  return out;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_scenario(buffer.str(), path);
}

}  // namespace aquapath::core
