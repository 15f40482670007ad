#pragma once
/// Chapter 5's experiments (`aquapath-sim reproduce`): each is a scenario file under
/// deploy/experiments/ (ID.yaml) and a sidecar (ID.json) that names the thesis' table, rows and
/// figures, transcribes its values beside our metric names, and says how to judge them. Three
/// shapes: rows (a table: one scenario variant per row, thesis values per column), a grid (a
/// figure's parameter sweep on one layout, with the thesis' stated trends) and claims (a sweep
/// over random layouts that puts a statement of the thesis to the test).

#include <optional>
#include <string>
#include <vector>

#include "core/io/report.h"
#include "core/io/scenario.h"
#include "core/study/sweep.h"

namespace aquapath::core {

/// A bad experiment definition: the message names the file and the key.
class ExperimentError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

/// A column of a table: our metric of one run of the row, beside the thesis' value.
struct ExperimentColumn {
  std::string name;                 ///< as the thesis heads it
  std::string metric;               ///< a name of run_metrics()
  std::string run;                  ///< which run of the row (its label), empty: the row's algorithm
  std::optional<double> tolerance;  ///< |ours − thesis| within it reproduces; none: compared, not judged
  std::string why;                  ///< when the thesis' value cannot be reproduced: the documented reason
};

/// A row: the scenario with some keys set, one algorithm, the thesis' values per column.
struct ExperimentRow {
  std::string label;
  std::vector<KeyOverride> set;
  std::string algorithm;  ///< depth | adaptive | voronoi | tanbug | all | layout (no algorithm: the layout's posterior)
  bool prelude_depth = false;                 ///< Algorithm 1 lays the sensors out first (§5.7 layout 3, §5.8)
  std::vector<std::optional<double>> thesis;  ///< per column; null where the thesis gives none
  Scenario scenario;                          ///< parsed and validated at load
};

/// A trend the thesis states: `metric` of `run` rises or falls along `along` (a varied key, or
/// "rows" for the order of the rows, or "V" for the runs of the §5.10 protocol).
struct Trend {
  std::string text;  ///< the thesis' words
  std::string metric;
  std::string run;
  std::string along;
  std::string direction;  ///< increasing | decreasing
  std::string column;     ///< rows: compare with the thesis' ranking of this column instead
};

/// A claim over random layouts, judged on paired 95 % CIs over the same layouts:
/// - `best`: the algorithm has the lowest metric in every group (same V);
/// - `monotone`: the metric moves in `direction` along `along` (V or a numeric key of `vary`);
/// - `lower`: at `along` = `value` the metric is lower than at `along` = `than` (a key of `vary`),
///   at every combination of the other keys and for every run; with `factor` f, lower than f times it;
/// - `within`: … it differs from it by at most `tolerance` (the CI inside ±tolerance);
/// - `slower_growth`: from the smallest to the largest `along` (a numeric key of `vary`), the metric
///   grows by a smaller factor at `by` = `value` than at `by` = `than` (the per-layout ratio of the
///   two growth factors below `factor`, default 1).
struct Claim {
  std::string text;
  std::string kind;
  std::string metric;
  std::string algorithm;
  std::string along;
  std::string direction;
  std::string by;
  std::string value;
  std::string than;
  std::optional<double> factor;
  double tolerance = 0.0;
};

/// A line chart of a row or grid experiment: `metric` against `x`, one series per value of the
/// other keys (thesis values dashed beside ours when the column has them).
struct ExperimentPlot {
  std::string x;
  std::string metric;  ///< a metric, or a column name (rows)
};

/// One experiment, loaded and validated.
struct Experiment {
  std::string id;
  std::string title;
  std::string section;
  std::vector<std::string> tables;
  std::vector<std::string> figures;
  std::string setup;       ///< what the thesis did (an extension: what it sets out to show)
  bool extension = false;  ///< this project's own experiment, not a thesis claim (verdicts: holds / does not hold)
  bool network = false;    ///< `mode: network`: the protocols over the simulated channel (bytes, air time)
  std::string ours;        ///< how we set it up, where it differs
  std::string reason;      ///< the documented reason where the numbers differ
  std::string scenario_path;
  std::string scenario_text;
  std::vector<ExperimentColumn> columns;
  std::vector<ExperimentRow> rows;
  std::vector<VaryAxis> grid;  ///< a grid experiment: one layout, every combination
  std::string grid_algorithm;
  std::vector<Trend> trends;
  std::vector<ExperimentPlot> plots;
  bool layout_figures = true;
  // claims
  int layouts = 0;  ///< > 0: a claim experiment over this many random layouts
  std::vector<VaryAxis> vary;
  std::string sweep_algorithm;
  RandomDepths random = RandomDepths::kSensors;
  std::vector<Claim> claims;
};

/// A chapter section the thesis does not state well enough to set up, and why (from
/// deploy/experiments/not-set-up.json).
struct NotSetUp {
  std::string what;
  std::string why;
};

/// Loads ID.json and ID.yaml from `dir`; throws ExperimentError naming the file and the key.
Experiment load_experiment(const std::string& dir, const std::string& id);
/// Every experiment of `dir` (sorted by id), or the `only` ones; unknown ids are an error.
std::vector<Experiment> load_experiments(const std::string& dir, const std::vector<std::string>& only);
/// The sections listed as not set up.
std::vector<NotSetUp> load_not_set_up(const std::string& dir);

/// The verdicts, in order of strength.
inline constexpr const char* kReproduced = "reproduced";
inline constexpr const char* kTrend = "trend reproduced";
inline constexpr const char* kDiffers = "differs";
inline constexpr const char* kShown = "shown";  ///< no thesis value to judge against
/// An extension's verdicts (it has no thesis value to reproduce): the claim holds, holds first
/// to last only (a monotone claim's trend), or does not hold.
inline constexpr const char* kHolds = "holds";
inline constexpr const char* kHoldsInPart = "holds in part";
inline constexpr const char* kDoesNotHold = "does not hold";

/// One table cell.
struct CellResult {
  std::optional<double> thesis;
  double ours = 0.0;
  std::string verdict;  ///< reproduced | differs | shown
};

/// One row's outcome.
struct RowResult {
  std::string label;
  std::vector<CellResult> cells;
  std::string verdict;
  Report report;  ///< every run of the row (figures)
};

/// A trend's or a claim's outcome.
struct CheckResult {
  std::string text;
  std::string verdict;
  std::string evidence;                         ///< one sentence with the numbers
  std::vector<std::vector<std::string>> table;  ///< evidence rows, first row the header
};

/// A figure of the page: file name, caption, SVG.
struct PageFigure {
  std::string name;
  std::string caption;
  std::string svg;
};

/// An experiment's outcome.
struct ExperimentResult {
  const Experiment* experiment = nullptr;
  std::vector<RowResult> rows;
  std::optional<SweepResult> sweep;  ///< grid and claim experiments
  std::vector<CheckResult> trends;
  std::vector<CheckResult> claims;
  std::vector<PageFigure> figures;
  std::string verdict;
  std::string summary;   ///< "3 of 4 rows within 0.002", …
  int layouts = 0;       ///< claims: the layouts actually run
  double seconds = 0.0;  ///< wall time, filled by the caller
};

/// How reproduce runs.
struct ReproduceOptions {
  int jobs = 1;
  int max_layouts = 0;       ///< > 0: claims over at most this many layouts (a quick check, CI)
  FrameSizer payload_bytes;  ///< network experiments: the IDL size of a frame (idl/wire.h's cdr_size)
};

/// Runs one experiment, in its mode (network experiments need options.payload_bytes).
ExperimentResult run_experiment(const Experiment& experiment, const ReproduceOptions& options,
                                const SweepProgress& progress = {});

}  // namespace aquapath::core
