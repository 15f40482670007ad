#pragma once
/// Scenarios (../shared/SCENARIO.md): parsed from YAML and validated once, before anything runs.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/geometry/interval.h"
#include "core/model/adaptive.h"
#include "core/model/covariance.h"
#include "core/model/layout.h"
#include "core/model/robot.h"
#include "core/model/water_column.h"
#include "core/net/channel.h"
#include "core/net/netsim.h"
#include "core/planners/tanbug_path.h"
#include "core/planners/voronoi_path.h"

namespace aquapath::core {

/// A scenario that cannot be used: the message names the key, the value and what is accepted.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a scenario may ask for, so that every problem it states is representable and fits in
/// memory (docs/scenario.md, "Limits"); checked before anything is allocated.
namespace scenario_limits {
inline constexpr double kMaxX_m = 6553.5;  ///< the wire's x with the default quantum: uint16 decimetres
/// The wire's x with the coarsest quantum (channel_limits::kXQuantum_m); each scenario's own
/// bound is 65535 of its `channel.x_quantum_m`, checked across keys.
inline constexpr double kMaxWireX_m = 65535.0 * 10.0;
inline constexpr double kWireZ_m = 655.35;  ///< the wire's z: uint16 centimetres
/// The deepest column: 65534 cm, the wire's 65535 (core::kLostDepthCm) names a lost sensor.
inline constexpr double kMaxDepth_m = 655.34;
inline constexpr double kMaxWhole = 9e15;       ///< whole numbers: |v| <= 9e15 (exact in a double)
inline constexpr double kMaxSensors = 32767;    ///< sensor ids 1 … 32767 (below the wire's waypoint flag)
inline constexpr double kMaxWaypoints = 32768;  ///< waypoint indices 0 … 32767 on the wire
}  // namespace scenario_limits

/// Algorithms a run can execute.
enum class Algorithm { kDepth, kAdaptive, kVoronoi, kTanBug, kAll };

/// A whole scenario, validated.
struct Scenario {
  std::string source;  ///< the file it came from
  std::uint64_t seed = 1;
  WaterColumn column;
  CovarianceModel covariance;
  double sensor_spacing_m = 15.0;  ///< 0 when sensors were given by position
  std::vector<int> missing;        ///< 1-based ids of absent sensors
  Layout layout;                   ///< present sensors and the robot waypoints, initial depths
  int waypoints_per_gap = 3;       ///< V
  Algorithm algorithm = Algorithm::kAdaptive;
  AdaptiveParams adaptive;
  TanBugParams tanbug;     ///< start and end are set per run from the robot's route ends
  VoronoiOptions voronoi;  ///< start and end are the robot's (robot.start / robot.end)
  RobotConfig robot;
  std::optional<ChannelConfig> channel;
  std::vector<int> comparison_per_gap;   ///< `comparison.per_gap`: the V values of the §5.10 sweep
  std::vector<double> deployment_x_m;    ///< x of every deployed sensor, missing ones included
  double waypoint_start_depth_m = 10.0;  ///< the single start depth of the waypoints (when one was given)
  /// `faults`: what goes wrong during a network run (docs/faults.md), in the simulator's terms.
  std::vector<NodeFault> faults;
  /// `faults_detection.give_up_after`: unanswered resends after which a node takes a sensor for
  /// lost and goes on without it (ProtocolConfig::give_up_after).
  int give_up_after = 30;
};

/// The kinds `faults[].kind` names, in the key's order.
inline constexpr const char* kFaultKinds[] = {"crash", "silent", "restart", "loss_burst"};

/// The scenario with V waypoints per gap at `waypoint_start_depth_m` (the §5.10 sweep).
Scenario with_waypoints_per_gap(const Scenario& scenario, int per_gap);

/// Parses and validates a scenario file; throws ScenarioError naming the key on any bad value,
/// unknown key or wrong type.
Scenario load_scenario(const std::string& path);
/// The same from YAML text (`source` names it in messages).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);

/// One scenario key set to a value given as YAML text (`0.5`, `parallel`, `[10, 20]`): a sweep's
/// `--vary` point or an experiment's row.
struct KeyOverride {
  std::string path;   ///< a key of scenario_keys() (not a `[]` element, not a list of mappings)
  std::string value;  ///< YAML text
};

/// The scenario of `yaml_text` with each override applied before validation, so every value is
/// checked by the same table; throws ScenarioError naming the key. Setting `sensors.count`
/// resizes `sensors.depths_m` to that many sensors (the last depth repeated).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::vector<KeyOverride>& overrides);

/// A whole text file; throws ScenarioError when it cannot be read.
std::string read_text_file(const std::string& path);

/// The kind of value a scenario key takes.
enum class KeyType {
  kNumber,        ///< a finite number
  kInteger,       ///< a whole number
  kBool,          ///< true or false
  kChoice,        ///< one of a few names
  kNumberList,    ///< a list of numbers
  kIntegerList,   ///< a list of whole numbers
  kNumberOrList,  ///< one number, or a list of numbers
  kMappingList,   ///< a list of mappings, whose keys are described as `path[].key`
};

/// One scenario key, described once (as a ROS 2 parameter descriptor): this drives parsing,
/// validation, the error message and the table in docs/scenario.md.
struct ScenarioKey {
  std::string path;                  ///< dotted; `[]` stands for every element of a list
  KeyType type = KeyType::kNumber;   ///< what the value must be
  Interval range;                    ///< numbers and integers (each element, for lists)
  std::vector<std::string> choices;  ///< kChoice: the accepted names
  std::string unit;                  ///< "m", "bps", ...; empty when none
  double fallback = 0.0;             ///< the default: a number, 0/1 for a bool, the index of a choice
  std::string default_text;          ///< the default as documented, when `fallback` does not say it
  std::string accepted_text;         ///< what is accepted, when `range` does not say it all
  std::string doc;                   ///< one line: what the key means
};

/// Every scenario key, in the order docs/scenario.md lists them.
const std::vector<ScenarioKey>& scenario_keys();

/// The key of scenario_keys() with this dotted path, or nullptr.
const ScenarioKey* find_scenario_key(const std::string& path);

/// The key table from scenario_keys(): a Markdown table (docs/scenario.md), or aligned text.
std::string scenario_keys_table(bool markdown);

/// "depth", "adaptive", ... and back; parse throws ScenarioError.
std::string to_string(Algorithm a);
Algorithm parse_algorithm(const std::string& name, const std::string& key);

}  // namespace aquapath::core
