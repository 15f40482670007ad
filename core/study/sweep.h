#pragma once
/// `aquapath-sim sweep`: one scenario over many random initial layouts, optionally over a grid of
/// scenario keys (--vary), every algorithm on each layout, paired results. Deterministic for a
/// seed whatever the number of threads: layout l of every grid point draws its depths from its
/// own generator, seeded from (seed, l), and results are stored by (point, layout) index.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/io/report.h"
#include "core/io/scenario.h"
#include "core/net/netsim.h"
#include "core/study/stats.h"

namespace aquapath::core {

/// One `--vary KEY=RANGE|LIST`: the key and its values as YAML text, in order.
struct VaryAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Parses `KEY=FROM:TO:STEP` (inclusive), `KEY=V1,V2,…` or, for a key with named choices,
/// `KEY=*` (every choice of the scenario key table). The key must be in scenario_keys() and each
/// value of the right type and range; throws ScenarioError naming `option` and the key.
VaryAxis parse_vary(const std::string& expression, const std::string& option = "--vary");

/// Which initial depths a sweep draws (uniform in [0, water_column.depth_m]).
enum class RandomDepths { kNone, kSensors, kNodes };

/// "none" | "sensors" | "nodes" and back; parse throws ScenarioError naming `option`.
std::string to_string(RandomDepths r);
RandomDepths parse_random_depths(const std::string& name, const std::string& option);

/// What to sweep.
struct SweepSpec {
  std::string scenario_path;                     ///< read once
  std::string scenario_text;                     ///< when not empty, used instead of reading the file
  int layouts = 100;                             ///< random initial layouts per grid point (>= 1)
  std::uint64_t seed = 1;                        ///< of the layout generator
  std::vector<VaryAxis> vary;                    ///< the grid: every combination, first axis slowest
  std::vector<KeyOverride> fixed;                ///< set at every point (an experiment's own keys)
  int jobs = 1;                                  ///< worker threads
  bool network = false;                          ///< network mode (ledger, simulated time)
  FrameSizer payload_bytes;                      ///< network mode: the CDR size of a frame
  std::optional<Algorithm> algorithm;            ///< default: the scenario's `algorithm`
  RandomDepths random = RandomDepths::kSensors;  ///< which depths are drawn
};

/// A metric of a run record, by name (`posterior_final`, `path_length_m`, …).
struct RunMetric {
  std::string name;
  std::string label;  ///< for tables and axes
  std::function<double(const RunRecord&)> of;
};

/// Every metric a sweep summarizes and an experiment can compare.
const std::vector<RunMetric>& run_metrics();
/// The metric named `name`; throws ScenarioError naming `key` and the accepted names.
const RunMetric& find_run_metric(const std::string& name, const std::string& key);

/// One run of the protocol (an algorithm, at one V for `all`) over every layout.
struct SweepRun {
  std::string label;      ///< "voronoi V=3", "adaptive", …
  std::string algorithm;  ///< RunRecord::algorithm
  int waypoints_per_gap = 0;
  std::vector<std::vector<double>> values;  ///< [metric of run_metrics()][layout]; NaN where the run failed
  int failed = 0;                           ///< layouts whose run's status was not ok
  std::vector<Summary> summaries;           ///< per metric
  int wins_posterior = 0;                   ///< layouts where it alone had the lowest posterior in its group
  int wins_path = 0;                        ///< … the shortest path through its sensing points
};

/// Paired difference a − b of a metric over the layouts, within a group (same V).
struct PairedDifference {
  std::string a, b, metric;
  Summary difference;
  int a_better = 0;  ///< layouts where a's value is lower
};

/// One grid point.
struct SweepPoint {
  std::vector<KeyOverride> assignment;  ///< the varied keys' values
  std::vector<SweepRun> runs;
  std::vector<PairedDifference> paired;  ///< posterior_final and sensing_path_length_m, every pair of a group
  Scenario scenario;                     ///< the point's scenario (first layout's depths)
  Report example;                        ///< the full report of layout 0 (figures)
  int ties_posterior = 0;                ///< layouts x groups without a single best
};

/// A finished sweep.
struct SweepResult {
  SweepSpec spec;
  std::vector<SweepPoint> points;
};

/// Progress: tasks done of the total, called from the worker threads (serialized).
using SweepProgress = std::function<void(size_t done, size_t total)>;

/// Runs task(0 … count-1) on `jobs` threads (the caller's among them); each task writes only its
/// own results, so the outcome does not depend on `jobs`. The first exception stops the rest and
/// is rethrown; `progress` is called after each task, serialized.
void parallel_for(size_t count, int jobs, const std::function<void(size_t)>& task, const SweepProgress& progress = {});

/// Runs the sweep; throws ScenarioError (naming the key) before any run when a grid point's
/// scenario is refused.
SweepResult run_sweep(const SweepSpec& spec, const SweepProgress& progress = {});

/// The index of `metric` in run_metrics(); throws std::out_of_range.
size_t metric_index(const std::string& metric);

/// sweep.json: the spec, and per point and run every metric's summary, win counts, paired
/// differences, and the per-layout samples of the posterior, path length and iterations.
nlohmann::json sweep_json(const SweepResult& result);
/// sweep.md: the same as tables.
std::string sweep_markdown(const SweepResult& result);
/// The figures: (file name, SVG) — box plots per point, line plots along the first varied axis.
std::vector<std::pair<std::string, std::string>> sweep_figures(const SweepResult& result);
/// Writes sweep.json, sweep.md and the figures into `out_dir` (each atomically); returns sweep.md.
std::string write_sweep(const SweepResult& result, const std::string& out_dir);

/// Whether every value of the axis is a number (a line chart can run along it).
bool numeric_axis(const VaryAxis& axis);

/// The metrics a network-mode sweep adds to its tables, samples and figures: bytes on air, frames
/// collided, simulated time and simulated time to converge.
const std::vector<std::string>& network_metrics();

/// The point's assignment as text: "adaptive.alpha=0.1, robot_waypoints.per_gap=3".
std::string assignment_text(const std::vector<KeyOverride>& assignment);

}  // namespace aquapath::core
