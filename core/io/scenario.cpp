#include "core/io/scenario.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "core/model/posterior.h"

namespace aquapath::core {

namespace {

std::string show(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// A default as documentation writes it: 1e-05 → 1e-5.
std::string show_default(double v) {
  std::string s = show(v);
  const size_t e = s.find("e-0");
  if (e != std::string::npos) s.erase(e + 2, 1);
  return s;
}

/// Writes a parsed value (a number, 0/1 for a bool, a choice's index) into the scenario.
using Assign = std::function<void(Scenario&, double)>;

template <class T>
T convert(double v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v != 0.0;
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<T>(static_cast<int>(v));  // a choice's index, in the enum's order
  } else {
    return static_cast<T>(v);
  }
}

template <class T>
Assign into(T Scenario::*field) {
  return [field](Scenario& s, double v) { s.*field = convert<T>(v); };
}
template <class S, class T>
Assign into(S Scenario::*section, T S::*field) {
  return [section, field](Scenario& s, double v) { (s.*section).*field = convert<T>(v); };
}
template <class S, class T>
Assign into(std::optional<S> Scenario::*section, T S::*field) {  // only when the section is there
  return [section, field](Scenario& s, double v) {
    if (s.*section) (*(s.*section)).*field = convert<T>(v);
  };
}

/// A key's description and, for a key that maps onto one field, where its value goes; the other
/// keys are read by the cross-key steps of parse_scenario.
struct Entry {
  ScenarioKey key;
  Assign assign;

  Entry& range(Interval r) {
    key.range = r;
    return *this;
  }
  Entry& unit(std::string u) {
    key.unit = std::move(u);
    return *this;
  }
  Entry& fallback(double v) {
    key.fallback = v;
    return *this;
  }
  Entry& shown_default(std::string t) {
    key.default_text = std::move(t);
    return *this;
  }
  Entry& accepting(std::string t) {
    key.accepted_text = std::move(t);
    return *this;
  }
  Entry& choices(std::vector<std::string> names) { return key.choices = std::move(names), *this; }
  Entry& doc(std::string d) {
    key.doc = std::move(d);
    return *this;
  }
  Entry& to(Assign a) {
    assign = std::move(a);
    return *this;
  }
};

Entry key(std::string path, KeyType type) {
  Entry e;
  e.key.path = std::move(path);
  e.key.type = type;
  return e;
}

constexpr Algorithm kAlgorithms[] = {Algorithm::kDepth, Algorithm::kAdaptive, Algorithm::kVoronoi, Algorithm::kTanBug,
                                     Algorithm::kAll};

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (Algorithm a : kAlgorithms) names.push_back(to_string(a));
  return names;
}

/// The table: every key of SCENARIO.md and the ones aquapath adds.
const std::vector<Entry>& entries() {
  using K = KeyType;
  using I = Interval;
  using S = Scenario;
  namespace ad = adaptive_limits;
  namespace tb = tanbug_limits;
  namespace vo = voronoi_limits;
  namespace ch = channel_limits;
  const std::string in_column = "[0, water_column.depth_m]";
  namespace lim = scenario_limits;
  // Coordinates the nodes send fit the wire (x in [0, 65535 x quanta]: 6553.5 m with the default
  // channel.x_quantum_m, checked across keys in check_wire_x); the grid and the regions may reach
  // one wire span beyond either end. Scales and levels are bounded so that every square and
  // exponential stays a finite, normal double.
  const Interval wire_x = I::closed(0.0, lim::kMaxWireX_m);
  const std::string on_wire = "; at most 65535 x quanta (6553.5 with the default channel.x_quantum_m)";
  const Interval span_x = I::closed(-lim::kMaxWireX_m, 2.0 * lim::kMaxWireX_m);
  const Interval span_z = I::closed(-lim::kWireZ_m, 2.0 * lim::kWireZ_m);
  const Interval sigma = I::closed(0.01, 1e5);
  const Interval level_db = I::closed(-1000.0, 1000.0);
  const Interval length_m = Interval{0.0, lim::kMaxX_m, true, false};  // (0, 6553.5]
  static const std::vector<Entry> table = {
      key("seed", K::kInteger)
          .range(I::closed(0, lim::kMaxWhole))
          .fallback(1)
          .to(into(&S::seed))
          .doc("seed of every random generator (channel loss in network mode)"),
      key("water_column.depth_m", K::kNumber)
          .range(Interval{0.0, lim::kMaxDepth_m, true, false})
          .unit("m")
          .fallback(30)
          .to(into(&S::column, &WaterColumn::depth_m))
          .doc("z from 0 (surface) to depth_m (bottom)"),
      key("water_column.grid_m", K::kNumber)
          .range(I::closed(0.01, lim::kMaxDepth_m))
          .unit("m")
          .fallback(1)
          .accepting("[0.01, depth_m]; at most 10⁷ grid cells (see Limits)")
          .to(into(&S::column, &WaterColumn::grid_m))
          .doc("integration / evaluation grid step"),
      key("water_column.x_min_m", K::kNumber).range(span_x).unit("m").doc("left edge of the grid"),
      key("water_column.x_max_m", K::kNumber)
          .range(span_x)
          .unit("m")
          .accepting("> x_min_m, in " + span_x.text())
          .shown_default("last sensor x + spacing (or + first sensor's margin for `positions`)")
          .doc("right edge (exclusive): 10 sensors 15 m apart give x = 0 … 164"),
      key("covariance.sigma_s", K::kNumber)
          .range(sigma)
          .unit("m")
          .fallback(5)
          .doc("horizontal (surface-distance) scale of eq. 3.11"),
      key("covariance.sigma_d", K::kNumber)
          .range(sigma)
          .unit("m")
          .fallback(4)
          .doc("vertical (depth) scale of eq. 3.11"),
      key("covariance.amplitude", K::kNumber).range(I::closed(1e-6, 1e6)).fallback(1).doc("A of eq. 3.11"),
      key("covariance.regions", K::kMappingList)
          .shown_default("none")
          .accepting("at most 250")
          .doc("regions of interest (§5.9.6): a point of interest inside uses the region's σs, σd (first match wins)"),
      key("covariance.regions[].x_min_m", K::kNumber).range(span_x).unit("m").doc("left edge of the region"),
      key("covariance.regions[].x_max_m", K::kNumber)
          .range(span_x)
          .unit("m")
          .accepting("> x_min_m, in " + span_x.text())
          .doc("right edge of the region"),
      key("covariance.regions[].z_min_m", K::kNumber).range(span_z).unit("m").doc("top of the region"),
      key("covariance.regions[].z_max_m", K::kNumber)
          .range(span_z)
          .unit("m")
          .shown_default("water_column.depth_m")
          .accepting("> z_min_m, in " + span_z.text())
          .doc("bottom of the region"),
      key("covariance.regions[].sigma_s", K::kNumber)
          .range(sigma)
          .unit("m")
          .shown_default("covariance.sigma_s")
          .doc("horizontal scale inside the region"),
      key("covariance.regions[].sigma_d", K::kNumber)
          .range(sigma)
          .unit("m")
          .shown_default("covariance.sigma_d")
          .doc("vertical scale inside the region"),
      key("sensors.spacing_m", K::kNumber)
          .range(Interval{0.0, lim::kMaxWireX_m, true, false})
          .unit("m")
          .fallback(15)
          .accepting("> 0; the last sensor's x at most 65535 x quanta (6553.5 with the default channel.x_quantum_m)")
          .doc("sensor i (1-based) at x = spacing_m · i"),
      key("sensors.depths_m", K::kNumberList)
          .unit("m")
          .shown_default("—")
          .accepting("each in " + in_column + "; at most 32767 sensors")
          .doc("one initial depth per sensor"),
      key("sensors.positions", K::kMappingList)
          .shown_default("—")
          .accepting("non-empty, ascending x; at most 32767")
          .doc("instead of spacing_m / depths_m"),
      key("sensors.positions[].x_m", K::kNumber)
          .range(wire_x)
          .unit("m")
          .accepting(">= 0" + on_wire)
          .shown_default("required")
          .doc("the sensor's x"),
      key("sensors.positions[].z_m", K::kNumber)
          .unit("m")
          .shown_default("required")
          .accepting(in_column)
          .doc("the sensor's initial depth"),
      key("sensors.count", K::kInteger)
          .range(I::closed(1, lim::kMaxSensors))
          .shown_default("—")
          .doc("optional check: must equal the number of depths / positions"),
      key("sensors.missing", K::kIntegerList)
          .range(I::closed(1, lim::kMaxSensors))
          .shown_default("[]")
          .accepting("distinct sensor ids, 1-based")
          .doc("absent sensors (§5.9.5); their waypoints stay"),
      key("robot_waypoints.per_gap", K::kInteger)
          .range(I::closed(0, 1000))
          .fallback(3)
          .to(into(&S::waypoints_per_gap))
          .doc("V waypoints evenly spaced in x between neighbouring deployed sensors"),
      key("robot_waypoints.depths_m", K::kNumberOrList)
          .unit("m")
          .shown_default("10 (depth_m if shallower)")
          .accepting("each in " + in_column + "; one for all, or one per waypoint (at most 32768 waypoints)")
          .doc("initial waypoint depths"),
      key("algorithm", K::kChoice)
          .choices(algorithm_names())
          .fallback(1)
          .to(into(&S::algorithm))
          .doc("what `run` executes without `--algorithm`"),
      key("adaptive.alpha", K::kNumber)
          .range(ad::kAlpha)
          .fallback(0.1)
          .to(into(&S::adaptive, &AdaptiveParams::alpha))
          .doc("weight of the path cost (eq. 4.23)"),
      key("adaptive.k", K::kNumber)
          .range(Interval{0.0, 1e12, true, false})
          .fallback(2000)
          .to(into(&S::adaptive, &AdaptiveParams::k))
          .doc("controller gain (eq. 3.9)"),
      key("adaptive.hops", K::kInteger)
          .range(ad::kHops)
          .fallback(1)
          .to(into(&S::adaptive, &AdaptiveParams::hops))
          .doc("neighbourhood size (§4.4.8; see algorithms.md)"),
      key("adaptive.max_step_m", K::kNumber)
          .range(length_m)
          .unit("m")
          .fallback(2)
          .to(into(&S::adaptive, &AdaptiveParams::max_step_m))
          .doc("per-iteration step cap"),
      key("adaptive.min_iterations", K::kInteger)
          .range(ad::kMinIterations)
          .fallback(20)
          .to(into(&S::adaptive, &AdaptiveParams::min_iterations))
          .doc("the thesis' threshold_lim as chapter 5 uses it (the wire carries a 16-bit iteration)"),
      key("adaptive.patience", K::kInteger)
          .range(ad::kPatience)
          .fallback(5)
          .to(into(&S::adaptive, &AdaptiveParams::patience))
          .doc("the thesis' turns_lim"),
      key("adaptive.tolerance", K::kNumber)
          .range(I::closed(0, 1))
          .fallback(1e-5)
          .to(into(&S::adaptive, &AdaptiveParams::tolerance))
          .doc("an iteration is quiet when it improves the best normalized objective by at most this"),
      key("adaptive.max_iterations", K::kInteger)
          .range(ad::kMaxIterations)
          .fallback(300)
          .to(into(&S::adaptive, &AdaptiveParams::max_iterations))
          .doc("stop unconverged after this many (the wire carries a 16-bit iteration)"),
      key("adaptive.schedule", K::kChoice)
          .choices({"sequential", "synchronous", "parallel"})
          .fallback(0)
          .to(into(&S::adaptive, &AdaptiveParams::schedule))
          .doc("one node after another as a token visits them (sensors in ascending x, then waypoints in descending "
               "x; see algorithms.md), every node from the iteration's previous state, or rounds of two colours "
               "on a spatial-reuse TDMA schedule with local termination (see network.md)"),
      key("adaptive.slot_guard_s", K::kNumber)
          .range(ad::kSlotGuard_s)
          .unit("s")
          .fallback(0.05)
          .to(into(&S::adaptive, &AdaptiveParams::slot_guard_s))
          .doc("parallel: guard time of a TDMA slot, beyond the longest frame's air time and the longest "
               "propagation delay in range"),
      key("adaptive.heartbeat_rounds", K::kInteger)
          .range(ad::kHeartbeatRounds)
          .fallback(5)
          .to(into(&S::adaptive, &AdaptiveParams::heartbeat_rounds))
          .doc("parallel: a sensor with no news still transmits at least every this many of its turns, so its "
               "neighbours know it is alive"),
      key("adaptive.lost_after_heartbeats", K::kInteger)
          .range(ad::kLostAfterHeartbeats)
          .fallback(5)
          .to(into(&S::adaptive, &AdaptiveParams::lost_after_heartbeats))
          .doc("parallel: a chain neighbour not known final and unheard for (this · (heartbeat_rounds + 1) + 1) TDMA "
               "cycles is lost and the chain re-linked round it; the robot gives up on a sensor after this many "
               "unanswered queries (see faults.md)"),
      key("tanbug.r_s_m", K::kNumber)
          .range(I::closed(0.01, lim::kMaxX_m))
          .unit("m")
          .fallback(5)
          .to(into(&S::tanbug, &TanBugParams::r_s_m))
          .doc("sensor bubble radius"),
      key("tanbug.r_r_m", K::kNumber)
          .range(I::closed(0.01, lim::kMaxX_m))
          .unit("m")
          .fallback(5)
          .to(into(&S::tanbug, &TanBugParams::r_r_m))
          .doc("robot look-ahead radius"),
      key("tanbug.interval_m", K::kNumber)
          .range(I::closed(0.01, lim::kMaxX_m))
          .unit("m")
          .fallback(1)
          .to(into(&S::tanbug, &TanBugParams::interval_m))
          .doc("step along the direction of travel (clamped to r_r_m)"),
      key("tanbug.n_sense", K::kInteger)
          .range(tb::kNSense)
          .fallback(9)
          .to(into(&S::tanbug, &TanBugParams::n_sense))
          .doc("the robot senses at every floor(N_path / n_sense)-th path point"),
      key("voronoi.points_per_edge", K::kInteger)
          .range(vo::kPointsPerEdge)
          .fallback(0)
          .to(into(&S::voronoi, &VoronoiOptions::points_per_edge))
          .doc("intermediate sensing points per path segment"),
      key("voronoi.spacing_m", K::kNumber)
          .range(I::closed(0, lim::kMaxX_m))
          .unit("m")
          .fallback(0)
          .accepting("0, or [0.01, 6553.5]; 0 when points_per_edge is set")
          .to(into(&S::voronoi, &VoronoiOptions::spacing_m))
          .doc("or one sensing point every spacing_m along the path (0: off)"),
      key("robot.speed_mps", K::kNumber)
          .range(I::closed(1e-3, 100))
          .unit("m/s")
          .fallback(1)
          .to(into(&S::robot, &RobotConfig::speed_mps))
          .doc("travel time = path length / speed"),
      key("robot.start.x_m", K::kNumber)
          .range(wire_x)
          .unit("m")
          .accepting(">= 0" + on_wire)
          .doc("the robot's start (without `robot.start`: VORONOI takes the first vertex, TANBUG the column's left "
               "end at the first sensor's depth)"),
      key("robot.start.z_m", K::kNumber).unit("m").accepting(in_column).doc("the robot's start depth"),
      key("robot.end.x_m", K::kNumber)
          .range(wire_x)
          .unit("m")
          .accepting(">= 0" + on_wire)
          .doc("the robot's end (without `robot.end`: the last vertex, or the column's right end at the last "
               "sensor's depth)"),
      key("robot.end.z_m", K::kNumber).unit("m").accepting(in_column).doc("the robot's end depth"),
      key("channel.ideal", K::kBool)
          .to(into(&S::channel, &ChannelConfig::ideal))
          .doc("network mode: infinite rate, zero delay, unlimited range, no loss"),
      key("channel.bit_rate_bps", K::kNumber)
          .range(I::closed(1, 1e9))
          .unit("bps")
          .fallback(300)
          .to(into(&S::channel, &ChannelConfig::bit_rate_bps))
          .doc("modem bit rate"),
      key("channel.frame_overhead_bytes", K::kInteger)
          .range(ch::kFrameOverhead_bytes)
          .unit("bytes")
          .fallback(8)
          .to(into(&S::channel, &ChannelConfig::frame_overhead_bytes))
          .doc("preamble, header, CRC per frame"),
      key("channel.sound_speed_mps", K::kNumber)
          .range(I::closed(1, 1e5))
          .unit("m/s")
          .fallback(1500)
          .to(into(&S::channel, &ChannelConfig::sound_speed_mps))
          .doc("propagation delay = distance / speed"),
      key("channel.range_m", K::kNumber)
          .range(Interval{0.0, 1e6, true, false})
          .unit("m")
          .fallback(40)
          .to(into(&S::channel, &ChannelConfig::range_m))
          .doc("frames beyond it are never delivered"),
      key("channel.loss.model", K::kChoice)
          .choices({"none", "fixed", "snr"})
          .fallback(0)
          .to(into(&S::channel, &ChannelConfig::loss))
          .doc("frame loss model"),
      key("channel.loss.probability", K::kNumber)
          .range(ch::kLossProbability)
          .fallback(0)
          .to(into(&S::channel, &ChannelConfig::loss_probability))
          .doc("`fixed`: loss probability per frame"),
      key("channel.loss.carrier_khz", K::kNumber)
          .range(ch::kCarrier_khz)
          .unit("kHz")
          .fallback(30)
          .to(into(&S::channel, &ChannelConfig::carrier_khz))
          .doc("`snr`: Thorp absorption at this carrier"),
      key("channel.loss.source_level_db", K::kNumber)
          .range(level_db)
          .unit("dB re 1 µPa at 1 m")
          .fallback(170)
          .to(into(&S::channel, &ChannelConfig::source_level_db))
          .doc("`snr`: source level"),
      key("channel.loss.noise_level_db", K::kNumber)
          .range(level_db)
          .unit("dB re 1 µPa")
          .fallback(70)
          .to(into(&S::channel, &ChannelConfig::noise_level_db))
          .doc("`snr`: noise level in the band"),
      key("channel.loss.snr_threshold_db", K::kNumber)
          .range(level_db)
          .unit("dB")
          .fallback(10)
          .to(into(&S::channel, &ChannelConfig::snr_threshold_db))
          .doc("`snr`: SNR at which half the frames are lost"),
      key("channel.codec", K::kChoice)
          .choices({"cdr", "packed"})
          .fallback(0)
          .to(into(&S::channel, &ChannelConfig::codec))
          .doc("on-air encoding: air time of the CDR sample, or bit-packed fields (core/net/codec.h) that the "
               "receivers decode; see network.md"),
      key("channel.x_quantum_m", K::kNumber)
          .range(ch::kXQuantum_m)
          .unit("m")
          .fallback(0.1)
          .to(into(&S::channel, &ChannelConfig::x_quantum_m))
          .doc("the quantum x travels in: the wire carries 0 … 65535 of them (decimetres: 6553.5 m); a longer "
               "layout needs a coarser one (see network.md, \"Positions on the wire\")"),
      key("faults", K::kMappingList)
          .shown_default("none")
          .accepting("at most 1000 entries")
          .doc("what goes wrong in a network run (docs/faults.md): sensors that crash or fall silent, loss bursts"),
      key("faults[].kind", K::kChoice)
          .choices({"crash", "silent", "restart", "loss_burst"})
          .shown_default("required")
          .doc("crash: radio and agent stop at at_s; silent: radio off over [from_s, to_s), state kept; "
               "loss_burst: every reception also lost with probability over [from_s, to_s); restart: a "
               "crashed sensor comes back at at_s, fresh, at the depth it stopped at, and rejoins"),
      key("faults[].sensor", K::kInteger)
          .range(I::closed(1, lim::kMaxSensors))
          .shown_default("—")
          .accepting("a present sensor's id (crash, silent, restart)")
          .doc("the sensor the fault hits"),
      key("faults[].node", K::kChoice)
          .choices({"robot"})
          .shown_default("—")
          .doc("instead of sensor: the robot (crash, silent)"),
      key("faults[].at_s", K::kNumber)
          .range(I::closed(0.0, 1e7))
          .unit("s")
          .shown_default("required (restart; crash: this or at_iteration)")
          .doc("simulated time of the crash (0: the sensor never starts), or of the restart (after a crash of "
               "that sensor listed before it)"),
      key("faults[].at_iteration", K::kInteger)
          .range(I::closed(1, 65535))
          .shown_default("— (crash: this or at_s)")
          .accepting("an iteration, 1 … 65535 (a crash; instead of at_s)")
          .doc("the sweep from which the sensor is gone: it takes part in iterations 1 … N-1 (Alg. 1 and ADAPTIVE, "
               "sequential schedule; VORONOI and TANBUG have none); see faults.md"),
      key("faults[].from_s", K::kNumber)
          .range(I::closed(0.0, 1e7))
          .unit("s")
          .shown_default("required (silent, loss_burst)")
          .doc("start of the window"),
      key("faults[].to_s", K::kNumber)
          .range(I::closed(0.0, 1e7))
          .unit("s")
          .shown_default("required (silent, loss_burst)")
          .accepting("> from_s, in [0, 1e7]")
          .doc("end of the window (excluded)"),
      key("faults[].probability", K::kNumber)
          .range(I::closed(0.0, 1.0))
          .shown_default("required (loss_burst)")
          .doc("loss probability added over the window, drawn from its own seeded stream"),
      key("faults_detection.give_up_after", K::kInteger)
          .range(I::closed(1, 30))
          .fallback(30)
          .to(into(&S::give_up_after))
          .doc("unanswered resends (exponential back-off, x16 at most) after which a sensor or the robot takes a "
               "sensor for lost and goes on without it (docs/faults.md); 30 is every resend a frame gets; too few "
               "take live sensors for lost (≤ 2 in the 10-sensor §5.9.5 network)"),
      key("comparison.per_gap", K::kIntegerList)
          .range(I::closed(1, 1000))
          .shown_default("none")
          .accepting("non-empty, each in [1, 1000]")
          .doc("`--algorithm all` runs the §5.10 protocol once per V and prints Table 5.13"),
  };
  return table;
}

const Entry* find_entry(const std::string& path) {
  for (const Entry& e : entries()) {
    if (e.key.path == path) return &e;
  }
  return nullptr;
}

/// Whether `path` names a mapping of the table (`channel`, `robot.start`, `covariance.regions[]`).
bool is_section(const std::string& path) {
  for (const Entry& e : entries()) {
    if (e.key.path.compare(0, path.size() + 1, path + ".") == 0) return true;
  }
  return false;
}

/// The keys of a list's elements, for a message: "{x_m, z_m}".
std::string element_keys(const std::string& list_path) {
  std::string out;
  const std::string prefix = list_path + "[].";
  for (const Entry& e : entries()) {
    if (e.key.path.compare(0, prefix.size(), prefix) != 0) continue;
    out += (out.empty() ? "" : ", ") + e.key.path.substr(prefix.size());
  }
  return "{" + out + "}";
}

std::string text(const YAML::Node& n) {
  std::ostringstream out;
  out << n;
  return out.str();
}

/// The scenario's values after the table's checks, by the dotted path of each (with indices:
/// `sensors.depths_m[2]`): types, ranges and unknown keys are refused while they are read.
class Values {
 public:
  Values(const YAML::Node& root, std::string source) : source_(std::move(source)) { read_mapping(root, "", ""); }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(source_ + ": " + key + ": " + what);
  }
  /// Whether the key (or section) is there and not null.
  bool present(const std::string& path) const { return present_.count(path) > 0; }
  /// The value at `path`, or `fallback` when absent.
  double at(const std::string& path, double fallback) const {
    const auto it = numbers_.find(path);
    return it == numbers_.end() ? fallback : it->second;
  }
  /// The value of a table key, or its default.
  double value(const std::string& path) const { return at(path, find_entry(path)->key.fallback); }
  /// The number of elements of a list (0 when absent).
  size_t size(const std::string& path) const {
    const auto it = sizes_.find(path);
    return it == sizes_.end() ? 0 : it->second;
  }
  /// Whether the value at `path` was given as a list.
  bool is_list(const std::string& path) const { return sizes_.count(path) > 0; }

 private:
  void read_mapping(const YAML::Node& node, const std::string& table_path, const std::string& path) {
    const std::string here = path.empty() ? "(top level)" : path;
    if (!node.IsMap()) fail(here, "must be a mapping");
    std::map<std::string, YAML::Mark> seen;  // most tools take a duplicate's last value, yaml-cpp its first
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(here, "'" + text(kv.first) + "' is not a key name (keys are plain names)");
      const std::string k = kv.first.as<std::string>();
      const auto [first, fresh] = seen.emplace(k, kv.first.Mark());
      const std::string tp = table_path.empty() ? k : table_path + "." + k;
      const std::string p = path.empty() ? k : path + "." + k;
      if (!fresh) fail(p, "duplicate key" + lines(first->second, kv.first.Mark()));
      const Entry* e = find_entry(tp);
      if (!e && !is_section(tp)) fail(p, "unknown key (see docs/scenario.md for the accepted keys)");
      if (!kv.second || kv.second.IsNull()) continue;  // null: as if absent
      present_.insert(p);
      if (e) {
        read(e->key, kv.second, p);
      } else {
        read_mapping(kv.second, tp, p);
      }
    }
  }

  void read(const ScenarioKey& key, const YAML::Node& n, const std::string& path) {
    switch (key.type) {
      case KeyType::kNumber:
        return store(key, path, number(n, path));
      case KeyType::kInteger:
        return store(key, path, integer(n, path));
      case KeyType::kBool:
        return store(key, path, boolean(n, path));
      case KeyType::kChoice:
        return store(key, path, choice(key, n, path));
      case KeyType::kNumberOrList:
        if (!n.IsSequence()) return store(key, path, number(n, path));
        [[fallthrough]];
      case KeyType::kNumberList:
      case KeyType::kIntegerList: {
        if (!n.IsSequence()) fail(path, "'" + text(n) + "' is not a list");
        for (size_t i = 0; i < n.size(); ++i) {
          const std::string p = path + "[" + std::to_string(i) + "]";
          store(key, p, key.type == KeyType::kIntegerList ? integer(n[i], p) : number(n[i], p));
        }
        sizes_[path] = n.size();
        return;
      }
      case KeyType::kMappingList:
        if (!n.IsSequence()) fail(path, "'" + text(n) + "' is not a list of " + element_keys(key.path));
        for (size_t i = 0; i < n.size(); ++i) read_mapping(n[i], key.path + "[]", path + "[" + std::to_string(i) + "]");
        sizes_[path] = n.size();
        return;
    }
  }

  void store(const ScenarioKey& key, const std::string& path, double v) {
    if (!key.range.contains(v)) {
      const bool whole = key.type == KeyType::kInteger || key.type == KeyType::kIntegerList;
      fail(path, (whole ? std::to_string(static_cast<long long>(v)) : show(v)) + " is out of range: must be " +
                     key.range.requirement());
    }
    numbers_[path] = v;
  }

  double number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(path, "'" + text(n) + "' is not a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(path, "'" + text(n) + "' is not a number");
    }
    if (!std::isfinite(v)) fail(path, "'" + text(n) + "' is not a finite number");
    return v;
  }
  double integer(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v != std::floor(v)) fail(path, "'" + text(n) + "' is not a whole number");
    if (std::abs(v) > scenario_limits::kMaxWhole) {
      fail(path, "'" + text(n) + "' is out of range: whole numbers must lie in [-9e15, 9e15]");
    }
    return v;
  }
  /// " (lines 3 and 7)" from the marks of two nodes, or "" when yaml-cpp gave none.
  static std::string lines(const YAML::Mark& a, const YAML::Mark& b) {
    if (a.is_null() || b.is_null()) return "";
    return " (lines " + std::to_string(a.line + 1) + " and " + std::to_string(b.line + 1) + ")";
  }
  double boolean(const YAML::Node& n, const std::string& path) const {
    try {
      if (n.IsScalar()) return n.as<bool>() ? 1.0 : 0.0;
    } catch (const YAML::Exception&) {
    }
    fail(path, "'" + text(n) + "' is not true or false");
  }
  double choice(const ScenarioKey& key, const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(path, "'" + text(n) + "' is not a string");
    const std::string name = n.as<std::string>();
    const auto it = std::find(key.choices.begin(), key.choices.end(), name);
    if (it == key.choices.end()) {
      std::string names;
      for (const std::string& c : key.choices) names += (names.empty() ? "" : " | ") + c;
      fail(path, "'" + name + "' is not one of: " + names);
    }
    return static_cast<double>(it - key.choices.begin());
  }

  std::string source_;
  std::map<std::string, double> numbers_;
  std::map<std::string, size_t> sizes_;
  std::set<std::string> present_;
};

void require_in_column(const Values& v, const WaterColumn& column, const std::string& key, double z_m) {
  if (!(z_m >= 0.0 && z_m <= column.depth_m)) {
    v.fail(key, show(z_m) + " is out of range: must lie in the water column [0, " + show(column.depth_m) + "] m");
  }
}

/// V waypoints evenly spaced in x between each pair of neighbouring sensors at `xs`, all at z_m.
std::vector<Point> evenly_spaced_waypoints(const std::vector<double>& xs, int per_gap, double z_m) {
  std::vector<Point> out;
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    for (int v = 1; v <= per_gap; ++v) {
      const double t = static_cast<double>(v) / static_cast<double>(per_gap + 1);
      out.push_back({xs[i] + t * (xs[i + 1] - xs[i]), z_m});
    }
  }
  return out;
}

/// The covariance model: the base sigmas and amplitude, and the regions with their own.
void read_covariance(const Values& v, Scenario& sc) {
  const Sigmas base{v.value("covariance.sigma_s"), v.value("covariance.sigma_d")};
  std::vector<Region> regions;
  for (size_t i = 0; i < v.size("covariance.regions"); ++i) {
    const std::string r = "covariance.regions[" + std::to_string(i) + "].";
    Region out;
    out.x_min_m = v.at(r + "x_min_m", 0.0);
    out.x_max_m = v.at(r + "x_max_m", 0.0);
    out.z_min_m = v.at(r + "z_min_m", 0.0);
    out.z_max_m = v.at(r + "z_max_m", sc.column.depth_m);
    out.sigmas = {v.at(r + "sigma_s", base.sigma_s), v.at(r + "sigma_d", base.sigma_d)};
    if (!(out.x_max_m > out.x_min_m)) v.fail(r + "x_max_m", show(out.x_max_m) + " is out of range: must be > x_min_m");
    if (!(out.z_max_m > out.z_min_m)) v.fail(r + "z_max_m", show(out.z_max_m) + " is out of range: must be > z_min_m");
    regions.push_back(out);
  }
  if (regions.size() > 250) v.fail("covariance.regions", "at most 250 regions");
  sc.covariance = CovarianceModel(base, regions, v.value("covariance.amplitude"));
}

/// Every deployed sensor, missing ones included: by `positions`, or by `spacing_m` and `depths_m`.
std::vector<Point> read_sensors(const Values& v, Scenario& sc) {
  if (!v.present("sensors")) v.fail("sensors", "missing: give spacing_m and depths_m, or positions");
  std::vector<Point> all;
  const bool by_position = v.present("sensors.positions");
  if (by_position) {
    if (v.present("sensors.depths_m") || v.present("sensors.spacing_m")) {
      v.fail("sensors.positions", "give either positions or spacing_m/depths_m, not both");
    }
    if (v.size("sensors.positions") == 0) v.fail("sensors.positions", "must be a non-empty list of {x_m, z_m}");
    for (size_t i = 0; i < v.size("sensors.positions"); ++i) {
      const std::string p = "sensors.positions[" + std::to_string(i) + "].";
      for (const char* k : {"x_m", "z_m"}) {
        if (!v.present(p + k)) v.fail(p + k, "missing: every position needs x_m and z_m");
      }
      const Point pt{v.at(p + "x_m", 0.0), v.at(p + "z_m", 0.0)};
      require_in_column(v, sc.column, p + "z_m", pt.z_m);
      if (i > 0 && !(pt.x_m > all.back().x_m)) {
        v.fail(p + "x_m", show(pt.x_m) + " is out of range: positions must be in ascending x");
      }
      all.push_back(pt);
    }
    sc.sensor_spacing_m = 0.0;
  } else {
    sc.sensor_spacing_m = v.value("sensors.spacing_m");
    if (v.size("sensors.depths_m") == 0) v.fail("sensors.depths_m", "must be a non-empty list, one depth per sensor");
    const double last_x_m = sc.sensor_spacing_m * static_cast<double>(v.size("sensors.depths_m"));
    if (v.size("sensors.depths_m") <= scenario_limits::kMaxSensors && last_x_m > scenario_limits::kMaxWireX_m) {
      v.fail("sensors.spacing_m", show(sc.sensor_spacing_m) + " puts sensor " +
                                      std::to_string(v.size("sensors.depths_m")) + " at x = " + show(last_x_m) +
                                      ": the wire carries x up to " + show(scenario_limits::kMaxWireX_m) +
                                      " m with the coarsest channel.x_quantum_m");
    }
    for (size_t i = 0; i < v.size("sensors.depths_m"); ++i) {
      const std::string k = "sensors.depths_m[" + std::to_string(i) + "]";
      require_in_column(v, sc.column, k, v.at(k, 0.0));
      all.push_back({sc.sensor_spacing_m * static_cast<double>(i + 1), v.at(k, 0.0)});
    }
  }
  if (static_cast<double>(all.size()) > scenario_limits::kMaxSensors) {
    v.fail(by_position ? "sensors.positions" : "sensors.depths_m",
           std::to_string(all.size()) + " sensors: at most 32767 (the wire's sensor ids)");
  }
  const long long count = static_cast<long long>(v.value("sensors.count"));
  if (v.present("sensors.count") && count != static_cast<long long>(all.size())) {
    v.fail("sensors.count", std::to_string(count) + " disagrees with the " + std::to_string(all.size()) +
                                (by_position ? " positions" : " depths_m") + " given");
  }
  for (size_t i = 0; i < v.size("sensors.missing"); ++i) {
    const std::string k = "sensors.missing[" + std::to_string(i) + "]";
    const long long id = static_cast<long long>(v.at(k, 0.0));
    if (id < 1 || id > static_cast<long long>(all.size())) {
      v.fail(k,
             std::to_string(id) + " is out of range: must be a sensor id in [1, " + std::to_string(all.size()) + "]");
    }
    if (std::count(sc.missing.begin(), sc.missing.end(), id)) v.fail(k, std::to_string(id) + " is listed twice");
    sc.missing.push_back(static_cast<int>(id));
  }
  if (sc.missing.size() >= all.size()) v.fail("sensors.missing", "leaves no sensor in the network");
  for (const Point& p : all) sc.deployment_x_m.push_back(p.x_m);
  return all;
}

/// The grid's x range: x = 0 … x_last + spacing - 1 (thesis §5.5), unless given; every sensor inside.
void set_column_x(const Values& v, const std::vector<Point>& all, Scenario& sc) {
  sc.column.x_min_m = v.at("water_column.x_min_m", 0.0);
  const double margin = sc.sensor_spacing_m == 0.0 ? all.front().x_m - sc.column.x_min_m : sc.sensor_spacing_m;
  sc.column.x_max_m = v.at("water_column.x_max_m", all.back().x_m + std::max(margin, sc.column.grid_m));
  if (!(sc.column.x_max_m > sc.column.x_min_m)) {
    v.fail("water_column.x_max_m", show(sc.column.x_max_m) + " is out of range: must be > x_min_m");
  }
  // The grid's size budget, before anything allocates it (Grid refuses the same).
  const auto [nx, nz] = Grid::axis_counts(sc.column);
  if (!(nx >= 1.0 && nz >= 1.0 && nx * nz <= Grid::kMaxCells)) {
    v.fail("water_column.grid_m", show(sc.column.grid_m) + " m over x in [" + show(sc.column.x_min_m) + ", " +
                                      show(sc.column.x_max_m) + ") and depth " + show(sc.column.depth_m) + " m gives " +
                                      show(nx) + " x " + show(nz) +
                                      " grid cells: must be at least 1 and at most 1e7 (see docs/scenario.md, Limits)");
  }
  for (size_t i = 0; i < all.size(); ++i) {
    const double x = all[i].x_m;
    if (x < sc.column.x_min_m || x > sc.column.x_max_m) {
      v.fail("sensors", "sensor " + std::to_string(i + 1) + " at x = " + show(x) +
                            " lies outside water_column x range [" + show(sc.column.x_min_m) + ", " +
                            show(sc.column.x_max_m) + "]");
    }
  }
}

/// The initial layout: the present sensors, and V waypoints per gap of the full deployment
/// (missing sensors leave their waypoints in place, thesis §5.9.5) at the given depths.
void set_layout(const Values& v, const std::vector<Point>& all, Scenario& sc) {
  const std::string key = "robot_waypoints.depths_m";
  if (!v.present(key)) sc.waypoint_start_depth_m = std::min(10.0, sc.column.depth_m);
  if (v.present(key) && !v.is_list(key)) sc.waypoint_start_depth_m = v.at(key, 0.0);
  const double n_waypoints =
      static_cast<double>(sc.waypoints_per_gap) * static_cast<double>(sc.deployment_x_m.size() - 1);
  if (n_waypoints > scenario_limits::kMaxWaypoints) {
    v.fail("robot_waypoints.per_gap", std::to_string(sc.waypoints_per_gap) + " per gap gives " + show(n_waypoints) +
                                          " waypoints: at most 32768 (the wire's waypoint indices)");
  }
  std::vector<Point> waypoints =
      evenly_spaced_waypoints(sc.deployment_x_m, sc.waypoints_per_gap, sc.waypoint_start_depth_m);
  if (v.is_list(key)) {
    if (v.size(key) != waypoints.size()) {
      v.fail(key, "has " + std::to_string(v.size(key)) + " depths for " + std::to_string(waypoints.size()) +
                      " waypoints (per_gap x gaps); give one number for all or one per waypoint");
    }
    for (size_t i = 0; i < waypoints.size(); ++i) waypoints[i].z_m = v.at(key + "[" + std::to_string(i) + "]", 0.0);
  }
  for (size_t i = 0; i < waypoints.size(); ++i) {
    require_in_column(v, sc.column, v.is_list(key) ? key + "[" + std::to_string(i) + "]" : key, waypoints[i].z_m);
  }
  for (size_t i = 0; i < all.size(); ++i) {
    const int id = static_cast<int>(i + 1);
    if (std::count(sc.missing.begin(), sc.missing.end(), id)) continue;
    sc.layout.sensors.push_back(all[i]);
    sc.layout.sensor_ids.push_back(id);
  }
  sc.layout.waypoints = waypoints;
}

/// Every x a node sends fits the wire with the run's x quantum: the last deployed sensor (and so
/// every waypoint) and the robot's route ends. The column's right margin may reach beyond; a robot
/// there sends the largest x the wire carries, as it always has.
void check_wire_x(const Values& v, const Scenario& sc) {
  const double quantum = sc.channel ? sc.channel->x_quantum_m : kDefaultXQuantum_m;
  const std::string last = std::to_string(sc.deployment_x_m.size());
  std::string what = sc.sensor_spacing_m == 0.0
                         ? "sensors.positions[" + std::to_string(sc.deployment_x_m.size() - 1) + "].x_m"
                         : "sensor " + last + " (sensors.spacing_m x " + last + ")";
  double x = sc.deployment_x_m.back();
  for (const auto& [name, end] :
       {std::pair{"robot.start.x_m", sc.robot.start}, std::pair{"robot.end.x_m", sc.robot.end}}) {
    if (end && end->x_m > x) what = name, x = end->x_m;
  }
  if (x_fits_wire(x, quantum)) return;
  v.fail("channel.x_quantum_m", show(quantum) + " m carries x up to " + show(max_wire_x(quantum)) +
                                    " m (65535 quanta), but " + what + " is at x = " + show(x) +
                                    " m: set channel.x_quantum_m to at least " + show(smallest_x_quantum(x)) + " m");
}

/// `faults`: each entry's kind, what it hits and its times, checked together.
void read_faults(const Values& v, Scenario& sc) {
  const size_t count = v.size("faults");
  if (count > 1000) v.fail("faults", std::to_string(count) + " entries: at most 1000");
  for (size_t i = 0; i < count; ++i) {
    const std::string f = "faults[" + std::to_string(i) + "]";
    const std::string p = f + ".";
    if (!v.present(p + "kind"))
      v.fail(p + "kind", "missing: every fault needs a kind (crash | silent | restart | loss_burst)");
    const std::string kind = kFaultKinds[static_cast<int>(v.at(p + "kind", 0.0))];
    const auto need = [&](const char* k) {
      if (!v.present(p + k)) v.fail(p + k, std::string("missing: a ") + kind + " fault needs " + k);
    };
    const auto refuse = [&](const char* k) {
      if (v.present(p + k)) v.fail(p + k, std::string("does not apply to a ") + kind + " fault");
    };
    NodeFault out;
    if (kind == "restart" && v.present(p + "node")) v.fail(p + "node", "a restart applies to a sensor only");
    if (kind == "loss_burst") {
      refuse("sensor");
      refuse("node");
      refuse("at_s");
      need("probability");
      out.kind = NodeFault::Kind::kLossBurst;
      out.probability = v.at(p + "probability", 0.0);
    } else {
      refuse("probability");
      if (v.present(p + "sensor") == v.present(p + "node")) {
        v.fail(f, "give exactly one of sensor (an id) or node (robot)");
      }
      if (v.present(p + "sensor")) {
        const int id = static_cast<int>(v.at(p + "sensor", 0.0));
        if (std::find(sc.layout.sensor_ids.begin(), sc.layout.sensor_ids.end(), id) == sc.layout.sensor_ids.end()) {
          v.fail(p + "sensor", std::to_string(id) + " is not a present sensor (ids 1 … " +
                                   std::to_string(sc.deployment_x_m.size()) + ", sensors.missing excluded)");
        }
        out.node = static_cast<NodeId>(id);
      } else {
        out.node = kRobotId;
      }
      out.kind = kind == "crash"     ? NodeFault::Kind::kCrash
                 : kind == "restart" ? NodeFault::Kind::kRestart
                                     : NodeFault::Kind::kSilent;
    }
    if (kind == "crash" && v.present(p + "at_iteration")) {
      if (v.present(p + "at_s")) v.fail(f, "give exactly one of at_s (a time) or at_iteration (a sweep)");
      if (out.node == kRobotId) v.fail(p + "at_iteration", "applies to a sensor only (the robot has no iterations)");
      if (sc.adaptive.schedule == Schedule::kParallel) {
        v.fail(p + "at_iteration",
               "needs the token sweep's iterations: the parallel schedule (adaptive.schedule) has none; use at_s");
      }
      refuse("from_s");
      refuse("to_s");
      out.at_iteration = static_cast<int>(v.at(p + "at_iteration", 0.0));
    } else if (kind == "crash" || kind == "restart") {
      refuse("at_iteration");
      if (kind == "crash" && !v.present(p + "at_s"))
        v.fail(p + "at_s", "missing: a crash fault needs at_s or at_iteration");
      need("at_s");
      refuse("from_s");
      refuse("to_s");
      out.from_s = v.at(p + "at_s", 0.0);
      out.to_s = out.from_s;
    } else {
      refuse("at_iteration");
      refuse("at_s");
      need("from_s");
      need("to_s");
      out.from_s = v.at(p + "from_s", 0.0);
      out.to_s = v.at(p + "to_s", 0.0);
      if (!(out.to_s > out.from_s)) v.fail(p + "to_s", show(out.to_s) + " is out of range: must be > from_s");
    }
    if (out.kind == NodeFault::Kind::kRestart && !restarts_after_a_crash(sc.faults, out)) {
      v.fail(p + "at_s",
             show(out.from_s) + ": sensor " + std::to_string(out.node) +
                 " has no crash before it to restart from (list its crash entry first, at an earlier at_s; a crash "
                 "at_iteration is not restarted)");
    }
    sc.faults.push_back(out);
  }
}

/// The posterior's memory budget (PosteriorError::kMaxDoubles) for the layout with V waypoints per
/// gap, V the scenario's own and every one of comparison.per_gap, before any run allocates it.
void check_posterior_budget(const Values& v, const Scenario& sc) {
  // Not a structured binding: the lambda below uses nz (C++17 cannot capture a binding).
  const auto counts = Grid::axis_counts(sc.column);
  const auto nx = counts.first, nz = counts.second;
  const double cells = nx * nz;
  const double gaps = static_cast<double>(sc.deployment_x_m.size() - 1);
  auto check = [&](const std::string& key, double per_gap) {
    const double waypoints = per_gap * gaps;
    const double points = static_cast<double>(sc.layout.sensors.size()) + waypoints;
    // What the evaluation PosteriorError picks would hold: dense, or local (banded) beyond.
    double doubles = PosteriorError::doubles_needed(points, cells);
    if (doubles > PosteriorError::kDenseAutoDoubles && waypoints <= scenario_limits::kMaxWaypoints) {
      std::vector<double> xs;
      for (const Point& s : sc.layout.sensors) xs.push_back(s.x_m);
      for (const Point& w : evenly_spaced_waypoints(sc.deployment_x_m, static_cast<int>(per_gap), 0.0))
        xs.push_back(w.x_m);
      const PosteriorError posterior(sc.column, sc.covariance);
      doubles = PosteriorError::doubles_needed_local(points, static_cast<double>(posterior.band_of(xs)), nz);
    }
    if (waypoints > scenario_limits::kMaxWaypoints) {
      v.fail(key, show(per_gap) + " per gap gives " + show(waypoints) +
                      " waypoints: at most 32768 (the wire's waypoint indices)");
    }
    if (!(doubles <= PosteriorError::kMaxDoubles)) {
      v.fail(key, show(per_gap) + " per gap gives " + show(points) + " sensing points over " + show(cells) +
                      " grid cells: the posterior would hold " + show(doubles) +
                      " doubles, more than its budget of 2^29 (4 GiB; see docs/scenario.md, Limits)");
    }
  };
  check("robot_waypoints.per_gap", sc.waypoints_per_gap);
  for (size_t i = 0; i < v.size("comparison.per_gap"); ++i) {
    const std::string k = "comparison.per_gap[" + std::to_string(i) + "]";
    check(k, v.at(k, 0.0));
  }
}

/// The robot's route ends, when given.
void set_robot_ends(const Values& v, Scenario& sc) {
  for (const auto& [name, end] : {std::pair{"robot.start", &sc.robot.start}, std::pair{"robot.end", &sc.robot.end}}) {
    const std::string k = name;
    if (v.present(k)) *end = Point{v.at(k + ".x_m", 0.0), v.at(k + ".z_m", 0.0)};
  }
}

/// Each component's own validation (the planners', the model's, the channel's): the one rule it
/// applies itself. The table holds the same intervals, so this catches the cross-field rules.
void validate_components(const Values& v, const Scenario& sc) {
  auto check = [&](const std::string& section, const std::optional<FieldError>& error) {
    if (!error) return;
    v.fail(section + "." + error->field, show(error->value) + " is out of range: must be " + error->accepted);
  };
  check("adaptive", validate(sc.adaptive));
  check("tanbug", validate(sc.tanbug));
  check("voronoi", validate(sc.voronoi));
  check("robot", validate(sc.robot, sc.column));
  if (sc.channel) check("channel", validate(*sc.channel));
}

std::string type_name(KeyType t) {
  switch (t) {
    case KeyType::kNumber:
      return "number";
    case KeyType::kInteger:
      return "integer";
    case KeyType::kBool:
      return "bool";
    case KeyType::kChoice:
      return "choice";
    case KeyType::kNumberList:
      return "list of numbers";
    case KeyType::kIntegerList:
      return "list of integers";
    case KeyType::kNumberOrList:
      return "number or list";
    case KeyType::kMappingList:
      return "list of mappings";
  }
  return "?";
}

std::string default_text(const ScenarioKey& k) {
  if (!k.default_text.empty()) return k.default_text;
  if (k.type == KeyType::kBool) return k.fallback != 0.0 ? "true" : "false";
  if (k.type == KeyType::kChoice) return k.choices.at(static_cast<size_t>(k.fallback));
  return show_default(k.fallback);
}

std::string accepted_text(const ScenarioKey& k) {
  if (!k.accepted_text.empty()) return k.accepted_text;
  if (k.type == KeyType::kBool) return "true, false";
  if (k.type == KeyType::kChoice) {
    std::string out;
    for (const std::string& c : k.choices) out += (out.empty() ? "" : ", ") + c;
    return out;
  }
  return k.range.unbounded() ? "any" : k.range.text();
}

}  // namespace

const std::vector<ScenarioKey>& scenario_keys() {
  static const std::vector<ScenarioKey> keys = [] {
    std::vector<ScenarioKey> out;
    for (const Entry& e : entries()) out.push_back(e.key);
    return out;
  }();
  return keys;
}

std::string scenario_keys_table(bool markdown) {
  const std::vector<std::string> header = {"key", "type", "default", "accepted", "unit", "meaning"};
  std::vector<std::vector<std::string>> rows;
  for (const ScenarioKey& k : scenario_keys()) {
    rows.push_back(
        {markdown ? "`" + k.path + "`" : k.path, type_name(k.type), default_text(k), accepted_text(k), k.unit, k.doc});
  }
  std::ostringstream out;
  if (markdown) {
    auto line = [&](const std::vector<std::string>& cells) {
      for (const std::string& c : cells) out << "| " << c << " ";
      out << "|\n";
    };
    line(header);
    out << "|---|---|---|---|---|---|\n";
    for (const auto& r : rows) line(r);
    return out.str();
  }
  // Aligned columns, the meaning last and unpadded (widths in bytes: good enough for a terminal).
  std::vector<size_t> width(header.size() - 1, 0);
  for (const auto& r : rows) {
    for (size_t i = 0; i + 1 < r.size(); ++i) width[i] = std::max({width[i], r[i].size(), header[i].size()});
  }
  rows.insert(rows.begin(), header);
  for (const auto& r : rows) {
    for (size_t i = 0; i + 1 < r.size(); ++i) out << std::left << std::setw(static_cast<int>(width[i] + 2)) << r[i];
    out << r.back() << "\n";
  }
  return out.str();
}

std::string to_string(Algorithm a) {
  switch (a) {
    case Algorithm::kDepth:
      return "depth";
    case Algorithm::kAdaptive:
      return "adaptive";
    case Algorithm::kVoronoi:
      return "voronoi";
    case Algorithm::kTanBug:
      return "tanbug";
    case Algorithm::kAll:
      return "all";
  }
  return "?";
}

Algorithm parse_algorithm(const std::string& name, const std::string& key) {
  for (Algorithm a : kAlgorithms) {
    if (name == to_string(a)) return a;
  }
  throw ScenarioError(key + ": '" + name + "' is not an algorithm: depth | adaptive | voronoi | tanbug | all");
}

namespace {
/// How many YAML documents `text` holds, counting no further than `cap`. Not YAML::LoadAll:
/// yaml-cpp 0.7's loops forever, allocating, on some malformed streams (",": its issue 1040;
/// found by tests/fuzz/fuzz_scenario).
std::size_t count_documents(const std::string& text, std::size_t cap) {
  struct Ignore : YAML::EventHandler {
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  } ignore;
  std::istringstream in(text);
  YAML::Parser parser(in);
  std::size_t n = 0;
  while (n < cap && parser.HandleNextDocument(ignore)) ++n;
  return n;
}

YAML::Node load_root(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    if (count_documents(yaml_text, 2) > 1) {
      throw ScenarioError(source + ": holds 2 YAML documents or more (separated by ---): a scenario is one document");
    }
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ": not valid YAML: " + e.what());
  }
  if (!root || root.IsNull()) throw ScenarioError(source + ": empty scenario");
  return root;
}

/// Sets `path` (dotted) in `root` to the YAML value `text`, creating the sections on the way.
void apply_override(YAML::Node& root, const KeyOverride& o) {
  const Entry* e = find_entry(o.path);
  if (!e || o.path.find("[]") != std::string::npos) {
    throw ScenarioError(o.path + ": not a scenario key that can be set (see aquapath-sim scenario-keys)");
  }
  if (e->key.type == KeyType::kMappingList) {
    throw ScenarioError(o.path + ": a list of mappings cannot be set from the command line");
  }
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& ex) {
    throw ScenarioError(o.path + ": '" + o.value + "' is not a valid YAML value: " + ex.what());
  }
  std::vector<std::string> parts;
  std::stringstream in(o.path);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  // yaml-cpp's operator[] on a non-const node returns a handle that writes through.
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
      throw ScenarioError(o.path + ": the scenario's '" + parts[i] + "' is not a mapping, so it cannot be set");
    }
    if (!next.IsDefined() || next.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(chain.back()[parts[i]]);  // operator= would write into the node, reset rebinds
    }
    chain.push_back(next);
  }
  chain.back()[parts.back()] = value;
  // A network of another size: the depth list follows sensors.count (the last depth repeated).
  if (o.path == "sensors.count" && value.IsScalar() && root["sensors"]["depths_m"].IsSequence()) {
    YAML::Node depths = root["sensors"]["depths_m"];
    long long count = 0;
    try {
      count = value.as<long long>();
    } catch (const YAML::Exception&) {
      return;  // the table refuses the value with its own message
    }
    if (count < 1 || count > static_cast<long long>(scenario_limits::kMaxSensors) || depths.size() == 0) return;
    const YAML::Node last = YAML::Clone(depths[depths.size() - 1]);
    YAML::Node resized(YAML::NodeType::Sequence);
    for (long long i = 0; i < count; ++i) {
      resized.push_back(i < static_cast<long long>(depths.size()) ? YAML::Clone(depths[i]) : YAML::Clone(last));
    }
    root["sensors"]["depths_m"] = resized;
  }
}

Scenario parse_root(const YAML::Node& root, const std::string& source) {
  const Values values(root, source);  // the table: types, ranges, unknown keys
  Scenario sc;
  sc.source = source;
  if (values.present("channel")) sc.channel.emplace();
  for (const Entry& e : entries()) {
    if (e.assign) e.assign(sc, values.value(e.key.path));
  }
  // The cross-key rules.
  if (!(sc.column.grid_m <= sc.column.depth_m)) {
    values.fail("water_column.grid_m", show(sc.column.grid_m) + " is out of range: must be > 0 and <= depth_m");
  }
  read_covariance(values, sc);
  const std::vector<Point> sensors = read_sensors(values, sc);
  set_column_x(values, sensors, sc);
  set_layout(values, sensors, sc);
  check_posterior_budget(values, sc);
  set_robot_ends(values, sc);
  validate_components(values, sc);
  check_wire_x(values, sc);
  read_faults(values, sc);
  if (sc.voronoi.spacing_m > 0.0 && sc.voronoi.spacing_m < 0.01) {
    values.fail("voronoi.spacing_m", show(sc.voronoi.spacing_m) + " is out of range: must be 0 (off) or at least 0.01");
  }
  for (size_t i = 0; i < values.size("comparison.per_gap"); ++i) {
    sc.comparison_per_gap.push_back(static_cast<int>(values.at("comparison.per_gap[" + std::to_string(i) + "]", 0.0)));
  }
  if (values.present("comparison.per_gap") && sc.comparison_per_gap.empty()) {
    values.fail("comparison.per_gap", "must be a non-empty list of waypoints-per-gap values");
  }
  return sc;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  return parse_root(load_root(yaml_text, source), source);
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::vector<KeyOverride>& overrides) {
  YAML::Node root = load_root(yaml_text, source);
  for (const KeyOverride& o : overrides) apply_override(root, o);
  return parse_root(root, source);
}

const ScenarioKey* find_scenario_key(const std::string& path) {
  for (const ScenarioKey& k : scenario_keys()) {
    if (k.path == path) return &k;
  }
  return nullptr;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

Scenario with_waypoints_per_gap(const Scenario& scenario, int per_gap) {
  Scenario out = scenario;
  out.waypoints_per_gap = per_gap;
  out.layout.waypoints = evenly_spaced_waypoints(scenario.deployment_x_m, per_gap, scenario.waypoint_start_depth_m);
  return out;
}

Scenario load_scenario(const std::string& path) { return parse_scenario(read_text_file(path), path); }

}  // namespace aquapath::core
