#pragma once
/// What a run produces (SCENARIO.md "Report"): one record per algorithm, JSON and Markdown.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/model/adaptive.h"
#include "core/net/ledger.h"

namespace aquapath::core {

/// One algorithm's outcome.
struct RunRecord {
  std::string algorithm;
  std::string status = "ok";  ///< ok | no_path | failed (with message)
  std::string message;
  bool converged = false;
  int iterations = 0;
  double posterior_initial = 0.0;
  double posterior_final = 0.0;
  double posterior_final_without_robot = 0.0;
  double objective_initial = 0.0;
  double objective_final = 0.0;
  double path_length_m = 0.0;          ///< length of robot_path (start and end included when given)
  double sensing_path_length_m = 0.0;  ///< through the sensing points only (the thesis' "total distance")
  double travel_time_s = 0.0;          ///< path_length_m / robot speed
  std::vector<int> sensor_ids;
  std::vector<Point> sensors_initial;
  std::vector<Point> sensors;  ///< final
  std::vector<Point> waypoints_initial;
  std::vector<Point> robot_path;
  std::vector<Point> sensing_points;
  std::vector<IterationRecord> history;
  LedgerTotals ledger;
  double sim_time_s = 0.0;
  std::string mode = "reference";
  int waypoints_per_gap = 0;  ///< V of the run (the §5.10 sweep runs several)
  // network mode only
  nlohmann::json ledger_breakdown;    ///< per node, per message type, per phase
  double sim_time_converged_s = 0.0;  ///< when the network decided it had converged
  double sim_time_dive_s = 0.0;       ///< when the robot set off
  double sim_time_end_s = 0.0;        ///< when the last node fell silent (retries included)
  long long frames_rejected = 0;      ///< malformed or foreign frames the agents refused
  /// Sensors lost during the run (faults: crashed, or their process killed), with the simulated
  /// time; non-empty makes an otherwise ok run `degraded` (not in the JSON when empty).
  std::vector<std::pair<int, double>> lost_sensors;
  /// Per entry of lost_sensors (or empty: none): the iteration of the crash at_iteration that took
  /// it, 0 for the others (`lost_at_iteration` in its entry; a reference run, which has no clock,
  /// gives no `lost_at_s` for it).
  std::vector<int> lost_at_iteration;
  /// Sensors that restarted after a crash (`restart` faults), with the simulated time: the k-th
  /// restart of a sensor ends its k-th entry in lost_sensors (`restarted_at_s` there).
  std::vector<std::pair<int, double>> restarted_sensors;
  // the parallel schedule only (not in the JSON otherwise)
  std::string schedule;                     ///< "parallel", or empty for the token schedules
  int rounds_to_quiet = 0;                  ///< rounds until every sensor was Final
  std::vector<int> sensor_rounds_to_quiet;  ///< per sensor, the round it became Final (0: never)
};

/// A whole run of a scenario.
struct Report {
  std::string scenario;
  std::vector<RunRecord> runs;
};

/// report.json text; throws std::domain_error if any number is not finite (never NaN or Infinity).
std::string to_json(const Report& report);
/// Throws std::domain_error naming the first null or non-finite value in `j` (JSON has neither;
/// nlohmann would print NaN as null). Every JSON aquapath writes goes through it.
void require_no_null(const nlohmann::json& j, const std::string& where);
/// Table 5.13 of the thesis with the posterior errors beside it: one row per V, for the runs of
/// a §5.10 sweep (voronoi, tanbug and adaptive at each V).
std::string comparison_markdown(const Report& report);
/// A Markdown table of the runs, one row per algorithm.
std::string to_markdown(const Report& report);
/// Writes `text` to `path` atomically (a temporary in the same folder, then rename), so a
/// reader never sees a half-written file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace aquapath::core
