#pragma once
/// Scenarios (../shared/SCENARIO.md): parsed from YAML and validated once, before anything runs.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/adaptive.h"
#include "core/covariance.h"
#include "core/layout.h"
#include "core/water_column.h"

namespace aquapath::core {

/// A scenario that cannot be used: the message names the key, the value and what is accepted.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// TANBUG_PATH parameters (§4.3, §5.8).
struct TanBugConfig {
  double r_s_m = 5.0;       ///< sensor bubble radius r_S
  double r_r_m = 5.0;       ///< robot sensing / communication radius r_R
  double interval_m = 1.0;  ///< step along the direction of travel (clamped to r_R, §5.8.2)
  int n_sense = 9;          ///< the robot senses at every floor(N_path / n_sense)-th path point
};

/// VORONOI_PATH parameters (§4.2.1).
struct VoronoiConfig {
  int points_per_edge = 0;  ///< intermediate sensing points on each path segment
  double spacing_m = 0.0;   ///< or: a sensing point every spacing_m along the path (0: off)
};

/// The robot (§3.2).
struct RobotConfig {
  double speed_mps = 1.0;
  std::optional<Point> start;
  std::optional<Point> end;
};

/// Frame-loss model of the acoustic channel.
enum class LossModel { kNone, kFixed, kSnr };

/// The acoustic channel (SCENARIO.md `channel`); used by the network mode.
struct ChannelConfig {
  bool ideal = false;               ///< infinite rate, zero delay, unlimited range, no loss
  double bit_rate_bps = 300.0;
  int frame_overhead_bytes = 8;     ///< preamble, header, CRC per frame
  double sound_speed_mps = 1500.0;
  double range_m = 40.0;
  LossModel loss = LossModel::kNone;
  double loss_probability = 0.0;    ///< for `fixed`
  double carrier_khz = 30.0;        ///< for `snr`: Thorp absorption at this carrier (the thesis' modem)
  double source_level_db = 170.0;   ///< for `snr`: dB re 1 µPa at 1 m
  double noise_level_db = 70.0;     ///< for `snr`: dB re 1 µPa in the band
  double snr_threshold_db = 10.0;   ///< for `snr`: SNR at which half the frames are lost
};

/// Algorithms a run can execute.
enum class Algorithm { kDepth, kAdaptive, kVoronoi, kTanBug, kAll };

/// A whole scenario, validated.
struct Scenario {
  std::string source;  ///< the file it came from
  std::uint64_t seed = 1;
  WaterColumn column;
  CovarianceModel covariance;
  double sensor_spacing_m = 15.0;   ///< 0 when sensors were given by position
  std::vector<int> missing;         ///< 1-based ids of absent sensors
  Layout layout;                    ///< present sensors and the robot waypoints, initial depths
  int waypoints_per_gap = 3;        ///< V
  Algorithm algorithm = Algorithm::kAdaptive;
  AdaptiveParams adaptive;
  TanBugConfig tanbug;
  VoronoiConfig voronoi;
  RobotConfig robot;
  std::optional<ChannelConfig> channel;
  std::vector<int> comparison_per_gap;  ///< `comparison.per_gap`: the V values of the §5.10 sweep
  std::vector<double> deployment_x_m;   ///< x of every deployed sensor, missing ones included
  double waypoint_start_depth_m = 10.0; ///< the single start depth of the waypoints (when one was given)
};

/// The robot's start and end: the scenario's, else the column's ends at the first and last
/// sensor's depth.
std::pair<Point, Point> robot_route_ends(const Scenario& scenario, const std::vector<Point>& sensors);

/// The scenario with V waypoints per gap at `waypoint_start_depth_m` (the §5.10 sweep).
Scenario with_waypoints_per_gap(const Scenario& scenario, int per_gap);

/// Parses and validates a scenario file; throws ScenarioError naming the key on any bad value,
/// unknown key or wrong type.
Scenario load_scenario(const std::string& path);
/// The same from YAML text (`source` names it in messages).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);

/// "depth", "adaptive", ... and back; parse throws ScenarioError.
std::string to_string(Algorithm a);
Algorithm parse_algorithm(const std::string& name, const std::string& key);

}  // namespace aquapath::core
