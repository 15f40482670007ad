#include "core/study/experiments.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/io/figures.h"
#include "core/model/posterior.h"
#include "core/run/network_runner.h"
#include "core/run/runner.h"
#include "core/study/plots.h"

namespace aquapath::core {

namespace {

using json = nlohmann::json;

const std::vector<std::string> kRowAlgorithms = {"depth", "adaptive", "voronoi", "tanbug", "all", "layout"};

/// Reads a sidecar's keys; every failure names the file and the key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ExperimentError(file_ + ": " + key + ": " + what);
  }
  std::string text(const json& j, const std::string& key, const std::string& at, bool required = false) const {
    if (!j.contains(key) || j[key].is_null()) {
      if (required) fail(at + key, "missing");
      return "";
    }
    if (!j[key].is_string()) fail(at + key, "must be a string");
    return j[key].get<std::string>();
  }
  std::vector<std::string> texts(const json& j, const std::string& key, const std::string& at) const {
    std::vector<std::string> out;
    if (!j.contains(key)) return out;
    if (!j[key].is_array()) fail(at + key, "must be a list of strings");
    for (const json& e : j[key]) {
      if (!e.is_string()) fail(at + key, "must be a list of strings");
      out.push_back(e.get<std::string>());
    }
    return out;
  }
  void only_keys(const json& j, const std::set<std::string>& allowed, const std::string& at) const {
    if (!j.is_object()) fail(at.empty() ? "(top level)" : at.substr(0, at.size() - 1), "must be an object");
    for (const auto& [k, v] : j.items()) {
      if (!allowed.count(k)) {
        std::string names;
        for (const std::string& a : allowed) names += (names.empty() ? "" : ", ") + a;
        fail(at + k, "unknown key (accepted: " + names + ")");
      }
    }
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

std::string choice(const Reader& r, const std::string& value, const std::vector<std::string>& accepted,
                   const std::string& key) {
  if (std::find(accepted.begin(), accepted.end(), value) != accepted.end()) return value;
  std::string names;
  for (const std::string& a : accepted) names += (names.empty() ? "" : " | ") + a;
  r.fail(key, "'" + value + "' is not one of: " + names);
}

/// A JSON value as YAML text (JSON is YAML): strings as they are, the rest dumped.
std::string yaml_text(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::vector<KeyOverride> read_set(const Reader& r, const json& j, const std::string& at) {
  std::vector<KeyOverride> out;
  if (!j.is_object()) r.fail(at, "must be an object of scenario keys");
  for (const auto& [k, v] : j.items()) {
    if (!find_scenario_key(k)) r.fail(at + "." + k, "not a scenario key (aquapath-sim scenario-keys lists them)");
    out.push_back({k, yaml_text(v)});
  }
  return out;
}

Scenario parse_row(const Reader& r, const Experiment& e, const std::vector<KeyOverride>& set, const std::string& at) {
  try {
    return parse_scenario(e.scenario_text, e.scenario_path, set);
  } catch (const ScenarioError& ex) {
    r.fail(at, ex.what());
  }
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

int decimals_for(const std::string& metric) {
  if (metric.rfind("posterior", 0) == 0) return 4;
  if (metric == "iterations" || metric == "bytes_sent" || metric == "frames_sent") return 0;
  if (metric.rfind("objective", 0) == 0) return 4;
  return 2;
}

std::string label_of(Algorithm algorithm, const RunRecord& r) {
  if (algorithm == Algorithm::kAll && r.algorithm != "depth") {
    return r.algorithm + " V=" + std::to_string(r.waypoints_per_gap);
  }
  return r.algorithm;
}

/// The record of a layout as given: no algorithm, its posterior with and without the waypoints.
RunRecord layout_record(const Scenario& sc) {
  const PosteriorError posterior(sc.column, sc.covariance);
  RunRecord rec;
  rec.algorithm = "layout";
  rec.sensor_ids = sc.layout.sensor_ids;
  rec.sensors = rec.sensors_initial = sc.layout.sensors;
  rec.waypoints_initial = sc.layout.waypoints;
  rec.sensing_points = sc.layout.waypoints;
  rec.posterior_final = rec.posterior_initial = posterior.mean(sc.layout.nodes());
  rec.posterior_final_without_robot = posterior.mean(sc.layout.sensors);
  rec.waypoints_per_gap = sc.waypoints_per_gap;
  rec.converged = true;
  return rec;
}

/// A row's runs; `payload_bytes` set: in network mode (the protocols over the simulated channel).
Report run_row(const ExperimentRow& row, bool history, const FrameSizer& payload_bytes) {
  Scenario sc = row.scenario;
  Report report;
  report.scenario = sc.source;
  const AlgorithmRunner network = [&](Algorithm a, const Scenario& s, const std::vector<double>& xs) {
    return run_network_one(s, a, xs, payload_bytes);
  };
  if (row.prelude_depth) {
    RunRecord depth = payload_bytes ? network(Algorithm::kDepth, sc, {}) : run_depth(sc, {}, RunOptions{history});
    sc.layout.sensors = depth.sensors;
    report.runs.push_back(std::move(depth));
  }
  if (row.algorithm == "layout") {
    report.runs.push_back(layout_record(sc));
    return report;
  }
  const Algorithm algorithm = parse_algorithm(row.algorithm, "algorithm");
  Report rest =
      payload_bytes ? run_scenario(sc, algorithm, network) : run_reference(sc, algorithm, {}, RunOptions{history});
  for (RunRecord& r : rest.runs) report.runs.push_back(std::move(r));
  return report;
}

/// The run a column reads: by label, or the first run of the row's own algorithm.
const RunRecord* column_run(const ExperimentRow& row, const Report& report, const std::string& run) {
  const Algorithm alg = row.algorithm == "layout" ? Algorithm::kDepth : parse_algorithm(row.algorithm, "algorithm");
  for (const RunRecord& r : report.runs) {
    if (run.empty() ? r.algorithm == row.algorithm : label_of(alg, r) == run || r.algorithm == run) return &r;
  }
  return nullptr;
}

std::optional<double> key_number(const ExperimentRow& row, const std::string& key) {
  for (const KeyOverride& o : row.set) {
    if (o.path == key) {
      // A one-element list ("[3]", comparison.per_gap) counts as its element.
      std::string text = o.value;
      if (text.size() > 2 && text.front() == '[' && text.back() == ']' && text.find(',') == std::string::npos) {
        text = text.substr(1, text.size() - 2);
      }
      try {
        size_t used = 0;
        const double v = std::stod(text, &used);
        if (used == text.size()) return v;
      } catch (const std::exception&) {
      }
    }
  }
  return std::nullopt;
}

/// The other keys of a row than `x`: the series a row belongs to.
std::string series_of(const ExperimentRow& row, const std::string& x) {
  std::vector<KeyOverride> rest;
  for (const KeyOverride& o : row.set) {
    if (o.path != x) rest.push_back(o);
  }
  return rest.empty() ? "" : assignment_text(rest);
}

/// Our value of a metric (or a column's metric) in a row; NaN when absent.
double row_value(const Experiment& e, const ExperimentRow& row, const RowResult& res, const std::string& metric,
                 const std::string& run, std::optional<double>* thesis = nullptr) {
  for (size_t c = 0; c < e.columns.size(); ++c) {
    if (e.columns[c].name == metric) {
      if (thesis) *thesis = c < row.thesis.size() ? row.thesis[c] : std::nullopt;
      return res.cells[c].ours;
    }
  }
  const RunRecord* r = column_run(row, res.report, run);
  return r && r->status == "ok" ? find_run_metric(metric, "metric").of(*r) : NAN;
}

CheckResult check_trend(const Experiment& e, const Trend& t, const std::vector<RowResult>& rows) {
  CheckResult out;
  out.text = t.text;
  if (t.along == "rows" && t.column.empty()) {
    // Along the order of the rows, as the thesis lists them.
    std::vector<double> x, y;
    for (size_t i = 0; i < rows.size(); ++i) {
      const double v = row_value(e, e.rows[i], rows[i], t.metric, t.run);
      if (!std::isfinite(v)) continue;
      x.push_back(static_cast<double>(i));
      y.push_back(v);
    }
    const double rho = spearman(x, y);
    const double sign = t.direction == "increasing" ? 1.0 : -1.0;
    out.verdict = x.size() >= 3 && sign * rho >= 0.5 ? kTrend : kDiffers;
    out.evidence = "Spearman ρ of " + t.metric + " with the row order over " + std::to_string(x.size()) +
                   " rows: " + fmt(rho, 2) + " (trend reproduced when ρ is " + (sign > 0 ? "≥ 0.5" : "≤ −0.5") + ")";
    return out;
  }
  if (t.along == "rows") {
    // Our ranking of the rows against the thesis' ranking of a column.
    size_t c = 0;
    while (c < e.columns.size() && e.columns[c].name != t.column) ++c;
    std::vector<double> ours, theirs;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (c < e.rows[i].thesis.size() && e.rows[i].thesis[c] && std::isfinite(rows[i].cells[c].ours)) {
        ours.push_back(rows[i].cells[c].ours);
        theirs.push_back(*e.rows[i].thesis[c]);
      }
    }
    const double rho = spearman(ours, theirs);
    out.verdict = ours.size() >= 3 && rho >= 0.5 ? kTrend : kDiffers;
    out.evidence = "Spearman ρ between our and the thesis' \"" + t.column + "\" over " + std::to_string(ours.size()) +
                   " rows: " + fmt(rho, 2) + " (trend reproduced when ρ ≥ 0.5)";
    return out;
  }
  // Along a key: within each series (the rows' other keys), the rank correlation of the metric
  // with the key; the thesis' direction must hold in most series and on average.
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> series;
  std::vector<std::string> order;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto x = key_number(e.rows[i], t.along);
    const double y = row_value(e, e.rows[i], rows[i], t.metric, t.run);
    if (!x || !std::isfinite(y)) continue;
    const std::string s = series_of(e.rows[i], t.along);
    if (!series.count(s)) order.push_back(s);
    series[s].first.push_back(*x);
    series[s].second.push_back(y);
  }
  out.table.push_back({"series", "points", "Spearman ρ (" + t.metric + " vs " + t.along + ")", "direction holds"});
  const double sign = t.direction == "increasing" ? 1.0 : -1.0;
  int holding = 0;
  double sum = 0.0;
  for (const std::string& s : order) {
    const double rho = spearman(series[s].first, series[s].second);
    const bool holds = sign * rho > 0.0;
    holding += holds;
    sum += rho;
    out.table.push_back(
        {s.empty() ? "(all rows)" : s, std::to_string(series[s].first.size()), fmt(rho, 2), holds ? "yes" : "no"});
  }
  const double mean = order.empty() ? 0.0 : sum / static_cast<double>(order.size());
  out.verdict =
      !order.empty() && sign * mean >= 0.3 && 2 * holding > static_cast<int>(order.size()) ? kTrend : kDiffers;
  out.evidence = t.metric + " " + t.direction + " along " + t.along + " in " + std::to_string(holding) + " of " +
                 std::to_string(order.size()) + " series; mean ρ " + fmt(mean, 2) +
                 " (trend reproduced when the direction holds in most series and the mean |ρ| ≥ 0.3)";
  return out;
}

Summary paired(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d.push_back(a[i] - b[i]);
  return summarize(d);
}

std::string ci(const Summary& s, int decimals) {
  return fmt(s.mean, decimals) + " [" + fmt(s.ci_lo, decimals) + ", " + fmt(s.ci_hi, decimals) + "]";
}

CheckResult check_best(const Claim& c, const SweepResult& sweep) {
  CheckResult out;
  out.text = c.text;
  const size_t m = metric_index(c.metric);
  const int d = decimals_for(c.metric);
  out.table.push_back({"point", "run", "mean [95 % CI]", "wins", c.algorithm + " − run, paired [95 % CI]"});
  int groups = 0, holding = 0;
  std::string leaders;
  for (const SweepPoint& p : sweep.points) {
    std::map<int, std::vector<const SweepRun*>> by_v;
    for (const SweepRun& r : p.runs) {
      if (r.algorithm != "depth") by_v[r.waypoints_per_gap].push_back(&r);
    }
    for (const auto& [v, runs] : by_v) {
      const SweepRun* mine = nullptr;
      const SweepRun* lowest = nullptr;
      for (const SweepRun* r : runs) {
        if (r->algorithm == c.algorithm) mine = r;
        if (!lowest || r->summaries[m].mean < lowest->summaries[m].mean) lowest = r;
      }
      if (!mine) continue;
      ++groups;
      bool holds = true;
      const std::string point = p.assignment.empty()
                                    ? "V=" + std::to_string(v)
                                    : assignment_text(p.assignment) + (v ? ", V=" + std::to_string(v) : "");
      for (const SweepRun* r : runs) {
        std::string diff = "—";
        if (r != mine) {
          const Summary s = paired(mine->values[m], r->values[m]);
          holds = holds && s.ci_hi < 0.0;
          diff = ci(s, d);
        }
        out.table.push_back({point, r->label, ci(r->summaries[m], d),
                             std::to_string(c.metric == "posterior_final" ? r->wins_posterior : r->wins_path), diff});
      }
      holding += holds;
      leaders += (leaders.empty() ? "" : "; ") + point + ": lowest mean " + lowest->label;
    }
  }
  out.verdict = groups > 0 && holding == groups ? kReproduced : kDiffers;
  out.evidence = c.algorithm + " has the lowest " + c.metric + " with every paired 95 % CI below 0 in " +
                 std::to_string(holding) + " of " + std::to_string(groups) + " groups (" + leaders + ")";
  return out;
}

/// The value of `key` in an assignment ("" when absent).
std::string assigned(const std::vector<KeyOverride>& assignment, const std::string& key) {
  for (const KeyOverride& o : assignment) {
    if (o.path == key) return o.value;
  }
  return "";
}

/// The assignment without `keys`, as text (the group a point belongs to).
std::string others(const std::vector<KeyOverride>& assignment, const std::vector<std::string>& keys) {
  std::vector<KeyOverride> rest;
  for (const KeyOverride& o : assignment) {
    if (std::find(keys.begin(), keys.end(), o.path) == keys.end()) rest.push_back(o);
  }
  return rest.empty() ? "" : assignment_text(rest);
}

/// A sequence a monotone claim walks: (x, run) in x order, and the series it belongs to.
struct Walk {
  std::string series;  ///< the other keys' values (empty without them)
  std::vector<std::pair<double, const SweepRun*>> steps;
};

/// The sequences of one algorithm: along V, one per grid point; along a key, one per run label
/// and combination of the other keys.
std::vector<Walk> walks(const Claim& c, const SweepResult& sweep, const std::string& algorithm) {
  std::vector<Walk> out;
  auto by_x = [](const auto& a, const auto& b) { return a.first < b.first; };
  if (c.along == "V") {
    for (const SweepPoint& p : sweep.points) {
      Walk w{p.assignment.empty() ? "" : assignment_text(p.assignment), {}};
      for (const SweepRun& r : p.runs) {
        if (r.algorithm == algorithm) w.steps.emplace_back(r.waypoints_per_gap, &r);
      }
      std::sort(w.steps.begin(), w.steps.end(), by_x);
      out.push_back(std::move(w));
    }
    return out;
  }
  std::map<std::pair<std::string, std::string>, size_t> index;  // (rest, label) -> walk
  for (const SweepPoint& p : sweep.points) {
    const std::string x = assigned(p.assignment, c.along);
    if (x.empty()) continue;
    const std::string rest = others(p.assignment, {c.along});
    for (const SweepRun& r : p.runs) {
      if (r.algorithm != algorithm) continue;
      const auto key = std::make_pair(rest, r.label);
      if (!index.count(key)) {
        index[key] = out.size();
        out.push_back({rest, {}});
      }
      out[index[key]].steps.emplace_back(std::stod(x), &r);
    }
  }
  for (Walk& w : out) std::stable_sort(w.steps.begin(), w.steps.end(), by_x);
  return out;
}

CheckResult check_monotone(const Claim& c, const SweepResult& sweep) {
  CheckResult out;
  out.text = c.text;
  const size_t m = metric_index(c.metric);
  const int d = decimals_for(c.metric);
  const double sign = c.direction == "increasing" ? 1.0 : -1.0;
  std::vector<std::string> algorithms;
  if (!c.algorithm.empty()) {
    algorithms.push_back(c.algorithm);
  } else {
    for (const SweepRun& r : sweep.points.front().runs) {
      if (r.algorithm != "depth" && std::find(algorithms.begin(), algorithms.end(), r.algorithm) == algorithms.end()) {
        algorithms.push_back(r.algorithm);
      }
    }
  }
  out.table.push_back({"run", c.along, "mean [95 % CI]", "paired change from the previous [95 % CI]",
                       std::string("layouts where it ") + (sign > 0 ? "rose" : "fell")});
  int steps = 0, steps_holding = 0, ends_holding = 0, sequences = 0;
  for (const std::string& a : algorithms) {
    for (const Walk& w : walks(c, sweep, a)) {
      const auto& seq = w.steps;
      ++sequences;
      for (size_t i = 0; i < seq.size(); ++i) {
        std::string change = "—", share = "—";
        if (i > 0) {
          const Summary s = paired(seq[i].second->values[m], seq[i - 1].second->values[m]);
          ++steps;
          steps_holding += sign * (sign > 0 ? s.ci_lo : s.ci_hi) > 0.0;
          change = ci(s, d);
          int moving = 0, n = 0;
          for (size_t l = 0; l < seq[i].second->values[m].size(); ++l) {
            const double x = seq[i].second->values[m][l] - seq[i - 1].second->values[m][l];
            if (!std::isfinite(x)) continue;
            ++n;
            moving += sign * x > 0.0;
          }
          share = std::to_string(moving) + " of " + std::to_string(n);
        }
        char x[32];
        std::snprintf(x, sizeof x, "%g", seq[i].first);
        out.table.push_back({seq[i].second->label + (w.series.empty() ? "" : " (" + w.series + ")"), x,
                             ci(seq[i].second->summaries[m], d), change, share});
      }
      if (seq.size() >= 2) {
        const Summary s = paired(seq.back().second->values[m], seq.front().second->values[m]);
        ends_holding += sign * (sign > 0 ? s.ci_lo : s.ci_hi) > 0.0;
      }
    }
  }
  const bool all_ends = ends_holding == sequences;
  out.verdict = steps > 0 && steps_holding == steps ? kReproduced : (all_ends && steps > 0 ? kTrend : kDiffers);
  out.evidence = c.metric + " " + c.direction + " along " + c.along + ": " + std::to_string(steps_holding) + " of " +
                 std::to_string(steps) + " steps with the paired 95 % CI on the stated side of 0; first to last: " +
                 std::to_string(ends_holding) + " of " + std::to_string(sequences) + " runs";
  return out;
}

/// The point with `key` = `value` (and `key2` = `value2`) in the group `rest` of the other keys.
const SweepPoint* point_at(const SweepResult& sweep, const std::string& rest, const std::string& key,
                           const std::string& value, const std::string& key2 = "", const std::string& value2 = "") {
  for (const SweepPoint& p : sweep.points) {
    if (assigned(p.assignment, key) != value) continue;
    if (!key2.empty() && assigned(p.assignment, key2) != value2) continue;
    std::vector<std::string> keys{key};
    if (!key2.empty()) keys.push_back(key2);
    if (others(p.assignment, keys) == rest) return &p;
  }
  return nullptr;
}

const SweepRun* run_labelled(const SweepPoint& p, const std::string& label) {
  for (const SweepRun& r : p.runs) {
    if (r.label == label) return &r;
  }
  return nullptr;
}

/// The runs a comparison of grid points reads: the claim's algorithm, or every run but Algorithm 1's.
bool compared_run(const Claim& c, const SweepRun& r) {
  return c.algorithm.empty() ? r.algorithm != "depth" : r.algorithm == c.algorithm;
}

CheckResult check_compare(const Claim& c, const SweepResult& sweep) {
  CheckResult out;
  out.text = c.text;
  const size_t m = metric_index(c.metric);
  const int d = decimals_for(c.metric);
  const std::string a = c.along + "=" + c.value, b = c.along + "=" + c.than;
  const bool within = c.kind == "within";
  out.table.push_back({"point", "run", a + ": mean [95 % CI]", b + ": mean [95 % CI]", "difference, paired [95 % CI]",
                       "ratio of the means", "layouts where lower"});
  int pairs = 0, holding = 0;
  for (const SweepPoint& p : sweep.points) {
    if (assigned(p.assignment, c.along) != c.value) continue;
    const std::string rest = others(p.assignment, {c.along});
    const SweepPoint* q = point_at(sweep, rest, c.along, c.than);
    if (!q) continue;
    for (const SweepRun& r : p.runs) {
      const SweepRun* t = compared_run(c, r) ? run_labelled(*q, r.label) : nullptr;
      if (!t) continue;
      std::vector<double> than = t->values[m];
      if (c.factor) {
        for (double& v : than) v *= *c.factor;
      }
      const Summary diff = paired(r.values[m], than);
      const bool holds = within ? diff.n > 0 && diff.ci_lo >= -c.tolerance && diff.ci_hi <= c.tolerance
                                : diff.n > 0 && diff.ci_hi < 0.0;
      ++pairs;
      holding += holds;
      int lower = 0, n = 0;
      for (size_t l = 0; l < r.values[m].size(); ++l) {
        const double x = r.values[m][l] - t->values[m][l];
        if (!std::isfinite(x)) continue;
        ++n;
        lower += x < 0.0;
      }
      const double ratio = r.summaries[m].mean / t->summaries[m].mean;
      out.table.push_back({rest.empty() ? "(all)" : rest, r.label, ci(r.summaries[m], d), ci(t->summaries[m], d),
                           (c.factor ? "a − " + fmt(*c.factor, 2) + "·b: " : std::string()) + ci(diff, d),
                           fmt(ratio, 3), std::to_string(lower) + " of " + std::to_string(n)});
    }
  }
  out.verdict = pairs > 0 && holding == pairs ? kReproduced : kDiffers;
  const std::string rule = within ? "the paired 95 % CI of the difference inside ±" + fmt(c.tolerance, d)
                           : c.factor
                               ? "the paired 95 % CI of " + a + " − " + fmt(*c.factor, 2) + " × " + b + " below 0"
                               : "the paired 95 % CI of " + a + " − " + b + " below 0";
  out.evidence = c.metric + ": " + rule + " in " + std::to_string(holding) + " of " + std::to_string(pairs) +
                 " comparisons (every combination of the other keys and every run)";
  return out;
}

CheckResult check_growth(const Claim& c, const SweepResult& sweep) {
  CheckResult out;
  out.text = c.text;
  const size_t m = metric_index(c.metric);
  const int d = decimals_for(c.metric);
  std::vector<double> xs;
  for (const VaryAxis& axis : sweep.spec.vary) {
    if (axis.key != c.along) continue;
    for (const std::string& v : axis.values) xs.push_back(std::stod(v));
  }
  std::vector<std::string> names;
  for (const VaryAxis& axis : sweep.spec.vary) {
    if (axis.key != c.along) continue;
    names = axis.values;
  }
  const size_t lo = static_cast<size_t>(std::min_element(xs.begin(), xs.end()) - xs.begin());
  const size_t hi = static_cast<size_t>(std::max_element(xs.begin(), xs.end()) - xs.begin());
  const double span = std::log(xs[hi] / xs[lo]);
  const double limit = c.factor.value_or(1.0);
  const std::string a = c.by + "=" + c.value, b = c.by + "=" + c.than;
  out.table.push_back({"point", "run", a + ": mean [95 % CI]", b + ": mean [95 % CI]", "ratio of the means"});
  int groups = 0, holding = 0;
  std::string found;
  for (const SweepPoint& p : sweep.points) {
    if (assigned(p.assignment, c.along) != names[lo] || assigned(p.assignment, c.by) != c.value) continue;
    const std::string rest = others(p.assignment, {c.along, c.by});
    const SweepPoint* a_lo = &p;
    const SweepPoint* a_hi = point_at(sweep, rest, c.along, names[hi], c.by, c.value);
    const SweepPoint* b_lo = point_at(sweep, rest, c.along, names[lo], c.by, c.than);
    const SweepPoint* b_hi = point_at(sweep, rest, c.along, names[hi], c.by, c.than);
    if (!a_hi || !b_lo || !b_hi) continue;
    for (const SweepRun& r : a_lo->runs) {
      if (!compared_run(c, r)) continue;
      const SweepRun* r_hi = run_labelled(*a_hi, r.label);
      const SweepRun* t_lo = run_labelled(*b_lo, r.label);
      const SweepRun* t_hi = run_labelled(*b_hi, r.label);
      if (!r_hi || !t_lo || !t_hi) continue;
      const std::string where = (rest.empty() ? "" : rest + ", ") + r.label;
      for (size_t i = 0; i < names.size(); ++i) {
        const SweepPoint* pa = point_at(sweep, rest, c.along, names[i], c.by, c.value);
        const SweepPoint* pb = point_at(sweep, rest, c.along, names[i], c.by, c.than);
        const SweepRun* ra = pa ? run_labelled(*pa, r.label) : nullptr;
        const SweepRun* rb = pb ? run_labelled(*pb, r.label) : nullptr;
        if (!ra || !rb) continue;
        out.table.push_back({c.along + "=" + names[i] + (rest.empty() ? "" : ", " + rest), r.label,
                             ci(ra->summaries[m], d), ci(rb->summaries[m], d),
                             fmt(ra->summaries[m].mean / rb->summaries[m].mean, 3)});
      }
      // Per layout: log of each growth factor, and their difference.
      std::vector<double> ga, gb, diff;
      for (size_t l = 0; l < r.values[m].size(); ++l) {
        const double x0 = r.values[m][l], x1 = r_hi->values[m][l], y0 = t_lo->values[m][l], y1 = t_hi->values[m][l];
        if (!(x0 > 0 && x1 > 0 && y0 > 0 && y1 > 0) || !std::isfinite(x1 + y1)) continue;
        ga.push_back(std::log(x1 / x0));
        gb.push_back(std::log(y1 / y0));
        diff.push_back(ga.back() - gb.back());
      }
      const Summary sa = summarize(ga), sb = summarize(gb), sd = summarize(diff);
      const bool holds = sd.n > 0 && sd.ci_hi < std::log(limit);
      ++groups;
      holding += holds;
      auto growth = [&](const Summary& s) {
        return "×" + fmt(std::exp(s.mean), 2) + " [" + fmt(std::exp(s.ci_lo), 2) + ", " + fmt(std::exp(s.ci_hi), 2) +
               "], exponent " + fmt(s.mean / span, 2);
      };
      const std::string step = c.along + " " + names[lo] + " → " + names[hi];
      out.table.push_back({"growth " + step + " (geometric mean over " + std::to_string(sd.n) + " layouts)", r.label,
                           growth(sa), growth(sb),
                           "×" + fmt(std::exp(sd.mean), 3) + " [" + fmt(std::exp(sd.ci_lo), 3) + ", " +
                               fmt(std::exp(sd.ci_hi), 3) + "]"});
      found += (found.empty() ? "" : "; ") + where + ": ×" + fmt(std::exp(sa.mean), 2) + " against ×" +
               fmt(std::exp(sb.mean), 2);
    }
  }
  out.verdict = groups > 0 && holding == groups ? kReproduced : kDiffers;
  out.evidence = c.metric + " from " + c.along + " " + names[lo] + " to " + names[hi] + " grows by (" + a +
                 " against " + b + ") " + found + "; the paired 95 % CI of the ratio of the growth factors is below " +
                 fmt(limit, 2) + " in " + std::to_string(holding) + " of " + std::to_string(groups) +
                 " comparisons (exponent: b in " + c.metric + " ∝ " + c.along + "^b)";
  return out;
}

const VaryAxis* vary_axis(const Experiment& e, const std::string& key) {
  for (const VaryAxis& a : e.vary) {
    if (a.key == key) return &a;
  }
  return nullptr;
}

/// The keys a claim of its kind needs, checked against the experiment's `vary`.
void check_claim_keys(const Reader& r, const Experiment& e, const Claim& c, const std::string& at) {
  auto axis = [&](const std::string& name, const std::string& key, bool numeric) {
    if (key.empty()) r.fail(at + name, "missing: `" + c.kind + "` needs it");
    const VaryAxis* a = vary_axis(e, key);
    if (!a) r.fail(at + name, "'" + key + "' is not a key of `vary`");
    if (numeric && (!numeric_axis(*a) || a->values.size() < 2)) {
      r.fail(at + name, "'" + key + "' must be varied over at least two numbers");
    }
    return a;
  };
  auto value_of = [&](const VaryAxis* a, const std::string& name, const std::string& v) {
    if (std::find(a->values.begin(), a->values.end(), v) == a->values.end()) {
      std::string values;
      for (const std::string& x : a->values) values += (values.empty() ? "" : ", ") + x;
      r.fail(at + name, "'" + v + "' is not a value of " + a->key + " in `vary` (" + values + ")");
    }
  };
  if (c.kind == "best" && c.algorithm.empty()) r.fail(at + "algorithm", "`best` needs the algorithm");
  if (c.kind == "monotone") {
    choice(r, c.direction, {"increasing", "decreasing"}, at + "direction");
    if (c.along != "V" && !vary_axis(e, c.along))
      r.fail(at + "along", "'" + c.along + "' must be V or a key of `vary`");
    if (c.along != "V") axis("along", c.along, true);
  }
  if (c.kind == "lower" || c.kind == "within") {
    const VaryAxis* a = axis("along", c.along, false);
    value_of(a, "value", c.value);
    value_of(a, "than", c.than);
    if (c.value == c.than) r.fail(at + "than", "must differ from `value`");
  }
  if (c.kind == "slower_growth") {
    axis("along", c.along, true);
    const VaryAxis* b = axis("by", c.by, false);
    if (c.by == c.along) r.fail(at + "by", "must differ from `along`");
    value_of(b, "value", c.value);
    value_of(b, "than", c.than);
    if (c.value == c.than) r.fail(at + "than", "must differ from `value`");
  }
}

std::string caption_of(const ExperimentRow& row, const RunRecord& r, Algorithm alg) {
  return row.label + ": " + label_of(alg, r) + " (posterior " + fmt(r.posterior_final, 4) + ", without the robot " +
         fmt(r.posterior_final_without_robot, 4) + ")";
}

}  // namespace

Experiment load_experiment(const std::string& dir, const std::string& id) {
  const std::filesystem::path base = std::filesystem::path(dir) / id;
  const std::string file = base.string() + ".json";
  Reader r(file);
  std::ifstream in(file);
  if (!in) throw ExperimentError(file + ": cannot be read (no experiment '" + id + "')");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& ex) {
    throw ExperimentError(file + ": not valid JSON: " + ex.what());
  }
  r.only_keys(j, {"id",        "title", "section",        "tables",    "figures", "setup",   "ours",  "reason",
                  "extension", "mode",  "scenario",       "algorithm", "prelude", "columns", "rows",  "grid",
                  "trends",    "plots", "layout_figures", "layouts",   "vary",    "random",  "claims"},
              "");
  Experiment e;
  e.id = r.text(j, "id", "", true);
  if (e.id != id) r.fail("id", "'" + e.id + "' must equal the file name '" + id + "'");
  e.title = r.text(j, "title", "", true);
  e.section = r.text(j, "section", "", true);
  e.tables = r.texts(j, "tables", "");
  e.figures = r.texts(j, "figures", "");
  e.setup = r.text(j, "setup", "", true);
  e.ours = r.text(j, "ours", "");
  e.reason = r.text(j, "reason", "");
  if (j.contains("extension")) {
    if (!j["extension"].is_boolean()) r.fail("extension", "must be true (this project's experiment) or false");
    e.extension = j["extension"].get<bool>();
  }
  if (j.contains("mode")) e.network = choice(r, r.text(j, "mode", ""), {"reference", "network"}, "mode") == "network";
  const std::string scenario = r.text(j, "scenario", "");
  e.scenario_path = (scenario.empty() ? base.string() + ".yaml" : (std::filesystem::path(dir) / scenario).string());
  try {
    e.scenario_text = read_text_file(e.scenario_path);
    parse_scenario(e.scenario_text, e.scenario_path);
  } catch (const ScenarioError& ex) {
    r.fail("scenario", ex.what());
  }
  const std::string algorithm = r.text(j, "algorithm", "");
  if (!algorithm.empty()) choice(r, algorithm, kRowAlgorithms, "algorithm");
  const bool prelude = r.text(j, "prelude", "") == "depth";
  if (j.contains("prelude") && !prelude) r.fail("prelude", "must be \"depth\" (Algorithm 1 first) or absent");
  if (j.contains("layout_figures")) {
    if (!j["layout_figures"].is_boolean()) r.fail("layout_figures", "must be true or false");
    e.layout_figures = j["layout_figures"].get<bool>();
  }
  if (j.contains("columns")) {
    if (!j["columns"].is_array()) r.fail("columns", "must be a list");
    for (size_t i = 0; i < j["columns"].size(); ++i) {
      const json& c = j["columns"][i];
      const std::string at = "columns[" + std::to_string(i) + "].";
      r.only_keys(c, {"name", "metric", "run", "tolerance", "why"}, at);
      ExperimentColumn col{
          r.text(c, "name", at, true), r.text(c, "metric", at, true), r.text(c, "run", at), {}, r.text(c, "why", at)};
      try {
        find_run_metric(col.metric, r.file() + ": " + at + "metric");
      } catch (const ScenarioError& ex) {
        throw ExperimentError(ex.what());
      }
      if (c.contains("tolerance")) {
        if (!c["tolerance"].is_number() || c["tolerance"].get<double>() < 0) r.fail(at + "tolerance", "must be >= 0");
        col.tolerance = c["tolerance"].get<double>();
      }
      e.columns.push_back(col);
    }
  }
  if (j.contains("rows")) {
    if (!j["rows"].is_array() || j["rows"].empty()) r.fail("rows", "must be a non-empty list");
    for (size_t i = 0; i < j["rows"].size(); ++i) {
      const json& row = j["rows"][i];
      const std::string at = "rows[" + std::to_string(i) + "].";
      r.only_keys(row, {"label", "set", "algorithm", "prelude", "thesis"}, at);
      ExperimentRow out;
      out.label = r.text(row, "label", at, true);
      if (row.contains("set")) out.set = read_set(r, row["set"], at + "set");
      out.algorithm = r.text(row, "algorithm", at);
      if (out.algorithm.empty()) out.algorithm = algorithm;
      if (out.algorithm.empty()) r.fail(at + "algorithm", "missing (and no experiment-wide `algorithm`)");
      choice(r, out.algorithm, kRowAlgorithms, at + "algorithm");
      out.prelude_depth = row.contains("prelude") ? r.text(row, "prelude", at) == "depth" : prelude;
      if (row.contains("thesis")) {
        const json& t = row["thesis"];
        if (!t.is_array() || t.size() != e.columns.size()) {
          r.fail(at + "thesis", "must list one value (or null) per column: " + std::to_string(e.columns.size()));
        }
        for (const json& v : t) {
          if (!v.is_null() && !v.is_number()) r.fail(at + "thesis", "values must be numbers or null");
          out.thesis.push_back(v.is_null() ? std::nullopt : std::optional<double>(v.get<double>()));
        }
      }
      out.scenario = parse_row(r, e, out.set, at + "set");
      e.rows.push_back(std::move(out));
    }
  }
  if (j.contains("grid")) {
    if (!e.rows.empty()) r.fail("grid", "give rows or a grid, not both");
    if (algorithm.empty()) r.fail("algorithm", "a grid needs the experiment-wide `algorithm`");
    for (const std::string& v : r.texts(j, "grid", "")) {
      try {
        e.grid.push_back(parse_vary(v, "grid"));
      } catch (const ScenarioError& ex) {
        r.fail("grid", ex.what());
      }
    }
    std::vector<std::vector<KeyOverride>> points{{}};
    for (const VaryAxis& axis : e.grid) {
      std::vector<std::vector<KeyOverride>> next;
      for (const auto& p : points) {
        for (const std::string& v : axis.values) {
          next.push_back(p);
          next.back().push_back({axis.key, v});
        }
      }
      points = std::move(next);
    }
    for (const auto& p : points) {
      ExperimentRow row;
      row.label = assignment_text(p);
      row.set = p;
      row.algorithm = algorithm;
      row.prelude_depth = prelude;
      row.thesis.assign(e.columns.size(), std::nullopt);
      row.scenario = parse_row(r, e, p, "grid (" + row.label + ")");
      e.rows.push_back(std::move(row));
    }
    e.layout_figures = false;
  }
  if (j.contains("trends")) {
    for (size_t i = 0; i < j["trends"].size(); ++i) {
      const json& t = j["trends"][i];
      const std::string at = "trends[" + std::to_string(i) + "].";
      r.only_keys(t, {"text", "metric", "run", "along", "direction", "column"}, at);
      Trend out{r.text(t, "text", at, true),  r.text(t, "metric", at),    r.text(t, "run", at),
                r.text(t, "along", at, true), r.text(t, "direction", at), r.text(t, "column", at)};
      if (out.along == "rows" && out.column.empty()) {
        choice(r, out.direction, {"increasing", "decreasing"}, at + "direction");
        if (out.metric.empty()) r.fail(at + "metric", "missing: a trend along the rows needs a metric or a column");
      } else if (out.along == "rows") {
        bool found = false;
        for (const auto& c : e.columns) found = found || c.name == out.column;
        if (!found) r.fail(at + "column", "'" + out.column + "' is not a column of this experiment");
      } else {
        if (!find_scenario_key(out.along)) r.fail(at + "along", "'" + out.along + "' is not a scenario key or rows");
        choice(r, out.direction, {"increasing", "decreasing"}, at + "direction");
        bool column = false;
        for (const auto& c : e.columns) column = column || c.name == out.metric;
        if (!column) {
          try {
            find_run_metric(out.metric, r.file() + ": " + at + "metric");
          } catch (const ScenarioError& ex) {
            throw ExperimentError(ex.what());
          }
        }
      }
      e.trends.push_back(out);
    }
  }
  if (j.contains("plots")) {
    for (size_t i = 0; i < j["plots"].size(); ++i) {
      const json& p = j["plots"][i];
      const std::string at = "plots[" + std::to_string(i) + "].";
      r.only_keys(p, {"x", "metric"}, at);
      ExperimentPlot out{r.text(p, "x", at, true), r.text(p, "metric", at, true)};
      if (!find_scenario_key(out.x)) r.fail(at + "x", "'" + out.x + "' is not a scenario key");
      e.plots.push_back(out);
    }
  }
  if (j.contains("claims")) {
    if (!j.contains("layouts") || !j["layouts"].is_number_integer() || j["layouts"].get<int>() < 1) {
      r.fail("layouts", "a claim experiment needs layouts >= 1");
    }
    e.layouts = j["layouts"].get<int>();
    e.sweep_algorithm = algorithm.empty() ? "all" : algorithm;
    if (e.sweep_algorithm == "layout") r.fail("algorithm", "a claim sweep runs an algorithm, not `layout`");
    for (const std::string& v : r.texts(j, "vary", "")) {
      try {
        e.vary.push_back(parse_vary(v, "vary"));
      } catch (const ScenarioError& ex) {
        r.fail("vary", ex.what());
      }
    }
    if (j.contains("random")) {
      try {
        e.random = parse_random_depths(r.text(j, "random", ""), "random");
      } catch (const ScenarioError& ex) {
        r.fail("random", ex.what());
      }
    }
    for (size_t i = 0; i < j["claims"].size(); ++i) {
      const json& c = j["claims"][i];
      const std::string at = "claims[" + std::to_string(i) + "].";
      r.only_keys(
          c,
          {"text", "kind", "metric", "algorithm", "along", "direction", "by", "value", "than", "factor", "tolerance"},
          at);
      Claim out{r.text(c, "text", at, true),
                r.text(c, "kind", at, true),
                r.text(c, "metric", at, true),
                r.text(c, "algorithm", at),
                r.text(c, "along", at),
                r.text(c, "direction", at),
                r.text(c, "by", at),
                r.text(c, "value", at),
                r.text(c, "than", at),
                {},
                0.0};
      choice(r, out.kind, {"best", "monotone", "lower", "within", "slower_growth"}, at + "kind");
      if (c.contains("factor")) {
        if (!c["factor"].is_number() || !(c["factor"].get<double>() > 0)) r.fail(at + "factor", "must be a number > 0");
        out.factor = c["factor"].get<double>();
      }
      if (c.contains("tolerance")) {
        if (!c["tolerance"].is_number() || c["tolerance"].get<double>() < 0) r.fail(at + "tolerance", "must be >= 0");
        out.tolerance = c["tolerance"].get<double>();
      }
      check_claim_keys(r, e, out, at);
      try {
        find_run_metric(out.metric, r.file() + ": " + at + "metric");
      } catch (const ScenarioError& ex) {
        throw ExperimentError(ex.what());
      }
      e.claims.push_back(out);
    }
  }
  if (e.rows.empty() && e.claims.empty()) r.fail("rows", "an experiment needs rows, a grid or claims");
  return e;
}

std::vector<Experiment> load_experiments(const std::string& dir, const std::vector<std::string>& only) {
  std::vector<std::string> ids;
  if (!std::filesystem::is_directory(dir)) throw ExperimentError(dir + ": no such folder of experiments");
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::filesystem::path p = entry.path();
    if (p.extension() == ".json" && p.stem() != "not-set-up") ids.push_back(p.stem().string());
  }
  // Tables, then figures, then claims; numbers in natural order (table-5-2 before table-5-10).
  auto key = [](const std::string& id) {
    std::string out = id.rfind("table", 0) == 0 ? "0" : id.rfind("fig", 0) == 0 ? "1" : "2";
    for (size_t i = 0; i < id.size();) {
      if (std::isdigit(static_cast<unsigned char>(id[i]))) {
        size_t j = i;
        while (j < id.size() && std::isdigit(static_cast<unsigned char>(id[j]))) ++j;
        out += std::string(8 - std::min<size_t>(8, j - i), '0') + id.substr(i, j - i);
        i = j;
      } else {
        out += id[i++];
      }
    }
    return out;
  };
  std::sort(ids.begin(), ids.end(), [&](const std::string& a, const std::string& b) { return key(a) < key(b); });
  for (const std::string& id : only) {
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
      std::string names;
      for (const std::string& i : ids) names += (names.empty() ? "" : " ") + i;
      throw ExperimentError("--only " + id + ": no such experiment in " + dir + " (" + names + ")");
    }
  }
  std::vector<Experiment> out;
  for (const std::string& id : only.empty() ? ids : only) out.push_back(load_experiment(dir, id));
  return out;
}

std::vector<NotSetUp> load_not_set_up(const std::string& dir) {
  const std::string file = (std::filesystem::path(dir) / "not-set-up.json").string();
  std::ifstream in(file);
  if (!in) return {};
  Reader r(file);
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& ex) {
    throw ExperimentError(file + ": not valid JSON: " + ex.what());
  }
  if (!j.is_array()) r.fail("(top level)", "must be a list of {what, why}");
  std::vector<NotSetUp> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string at = "[" + std::to_string(i) + "].";
    r.only_keys(j[i], {"what", "why"}, at);
    out.push_back({r.text(j[i], "what", at, true), r.text(j[i], "why", at, true)});
  }
  return out;
}

namespace {

/// An extension has no thesis value to reproduce: its verdicts say whether its claim holds.
std::string as_extension(const std::string& verdict) {
  if (verdict == kReproduced) return kHolds;
  if (verdict == kTrend) return kHoldsInPart;
  if (verdict == kDiffers) return kDoesNotHold;
  return verdict;
}

ExperimentResult run_rows(const Experiment& e, const ReproduceOptions& options, const SweepProgress& progress);

ExperimentResult run_claims(const Experiment& e, const ReproduceOptions& options, const SweepProgress& progress) {
  ExperimentResult out;
  out.experiment = &e;
  SweepSpec spec;
  spec.scenario_path = e.scenario_path;
  spec.scenario_text = e.scenario_text;
  spec.layouts = options.max_layouts > 0 ? std::min(options.max_layouts, e.layouts) : e.layouts;
  spec.vary = e.vary;
  spec.jobs = options.jobs;
  spec.algorithm = parse_algorithm(e.sweep_algorithm, "algorithm");
  spec.random = e.random;
  spec.network = e.network;
  spec.payload_bytes = options.payload_bytes;
  out.sweep = run_sweep(spec, progress);
  out.layouts = spec.layouts;
  for (const Claim& c : e.claims) {
    if (c.kind == "best") {
      out.claims.push_back(check_best(c, *out.sweep));
    } else if (c.kind == "monotone") {
      out.claims.push_back(check_monotone(c, *out.sweep));
    } else if (c.kind == "slower_growth") {
      out.claims.push_back(check_growth(c, *out.sweep));
    } else {
      out.claims.push_back(check_compare(c, *out.sweep));
    }
  }
  // No grid: the one point's boxes; along a numeric key: the line charts; over named values
  // (a schedule): every point's boxes side by side.
  const std::string wanted = e.vary.empty() ? "box_" : numeric_axis(e.vary.front()) ? "line_" : "boxes_";
  for (auto& [name, svg] : sweep_figures(*out.sweep)) {
    if (name.rfind(wanted, 0) != 0) continue;
    const std::string caption =
        wanted == "line_"
            ? "mean and 95 % CI against " + e.vary.front().key + " over " + std::to_string(spec.layouts) + " layouts"
            : "distribution over " + std::to_string(spec.layouts) +
                  " layouts (box: quartiles, line: median, whiskers: min and max, dot: mean)";
    out.figures.push_back({e.id + "_" + name, caption, svg});
  }
  int reproduced = 0, trend = 0;
  for (const CheckResult& c : out.claims) {
    reproduced += c.verdict == kReproduced;
    trend += c.verdict == kTrend;
  }
  const int n = static_cast<int>(out.claims.size());
  out.verdict = reproduced == n ? kReproduced : reproduced + trend == n ? kTrend : kDiffers;
  out.summary = std::to_string(reproduced) + " of " + std::to_string(n) + " claims hold over " +
                std::to_string(spec.layouts) + " random layouts" + (e.network ? " (network mode)" : "");
  return out;
}

}  // namespace

ExperimentResult run_experiment(const Experiment& e, const ReproduceOptions& options, const SweepProgress& progress) {
  if (e.network && !options.payload_bytes) {
    throw std::invalid_argument("run_experiment: " + e.id + " runs in network mode and needs payload_bytes");
  }
  ExperimentResult out = e.claims.empty() ? run_rows(e, options, progress) : run_claims(e, options, progress);
  if (e.extension) {
    out.verdict = as_extension(out.verdict);
    for (auto* list : {&out.trends, &out.claims}) {
      for (CheckResult& c : *list) c.verdict = as_extension(c.verdict);
    }
    for (RowResult& row : out.rows) {
      row.verdict = as_extension(row.verdict);
      for (CellResult& cell : row.cells) cell.verdict = as_extension(cell.verdict);
    }
  }
  return out;
}

namespace {

ExperimentResult run_rows(const Experiment& e, const ReproduceOptions& options, const SweepProgress& progress) {
  ExperimentResult out;
  out.experiment = &e;
  const bool history = e.layout_figures;
  const FrameSizer network = e.network ? options.payload_bytes : FrameSizer{};
  std::vector<Report> reports(e.rows.size());
  parallel_for(
      e.rows.size(), options.jobs, [&](size_t i) { reports[i] = run_row(e.rows[i], history, network); }, progress);
  int judged = 0, within = 0;
  for (size_t i = 0; i < e.rows.size(); ++i) {
    const ExperimentRow& row = e.rows[i];
    RowResult res;
    res.label = row.label;
    res.report = std::move(reports[i]);
    bool any = false, all = true;
    for (size_t c = 0; c < e.columns.size(); ++c) {
      const ExperimentColumn& col = e.columns[c];
      CellResult cell;
      cell.thesis = c < row.thesis.size() ? row.thesis[c] : std::nullopt;
      const RunRecord* run = column_run(row, res.report, col.run);
      cell.ours = run && run->status == "ok" ? find_run_metric(col.metric, "metric").of(*run) : NAN;
      if (cell.thesis && col.tolerance) {
        const bool ok = std::isfinite(cell.ours) && std::abs(cell.ours - *cell.thesis) <= *col.tolerance + 1e-12;
        cell.verdict = ok ? kReproduced : kDiffers;
        any = true;
        all = all && ok;
      } else {
        cell.verdict = kShown;
      }
      res.cells.push_back(cell);
    }
    res.verdict = any ? (all ? kReproduced : kDiffers) : kShown;
    judged += any;
    within += any && all;
    out.rows.push_back(std::move(res));
  }
  for (const Trend& t : e.trends) out.trends.push_back(check_trend(e, t, out.rows));
  // Figures: the layouts of each row's runs (not Algorithm 1's prelude), then the line charts.
  if (e.layout_figures) {
    for (size_t i = 0; i < e.rows.size(); ++i) {
      const Algorithm alg =
          e.rows[i].algorithm == "layout" ? Algorithm::kDepth : parse_algorithm(e.rows[i].algorithm, "algorithm");
      for (const RunRecord& r : out.rows[i].report.runs) {
        if (e.rows[i].prelude_depth && r.algorithm == "depth") continue;
        if (e.rows[i].algorithm == "all" && r.algorithm == "depth") continue;
        std::string name = e.id + "_row" + std::to_string(i + 1) + "_" + label_of(alg, r) + ".svg";
        std::replace(name.begin(), name.end(), ' ', '_');
        name.erase(std::remove(name.begin(), name.end(), '='), name.end());
        out.figures.push_back({name, caption_of(e.rows[i], r, alg),
                               layout_svg(r, e.rows[i].scenario.column, e.rows[i].scenario.covariance)});
      }
    }
  }
  for (const ExperimentPlot& p : e.plots) {
    std::map<std::string, Series> ours, theirs;
    std::vector<std::string> order;
    for (size_t i = 0; i < e.rows.size(); ++i) {
      const auto x = key_number(e.rows[i], p.x);
      if (!x) continue;
      const std::string s = series_of(e.rows[i], p.x);
      if (!ours.count(s)) {
        order.push_back(s);
        ours[s].name = (s.empty() ? std::string("ours") : "ours: " + s);
        theirs[s].name = (s.empty() ? std::string("thesis") : "thesis: " + s);
        theirs[s].dashed = true;
      }
      std::optional<double> thesis;
      const double y = row_value(e, e.rows[i], out.rows[i], p.metric, "", &thesis);
      ours[s].x.push_back(*x);
      ours[s].y.push_back(y);
      if (thesis) {
        theirs[s].x.push_back(*x);
        theirs[s].y.push_back(*thesis);
      }
    }
    std::vector<Series> series;
    for (const std::string& s : order) {
      series.push_back(ours[s]);
      if (!theirs[s].x.empty()) series.push_back(theirs[s]);
    }
    std::string name = e.id + "_" + p.metric + "_vs_" + p.x + ".svg";
    std::replace(name.begin(), name.end(), ' ', '_');
    std::replace(name.begin(), name.end(), '/', '_');
    out.figures.push_back({name, p.metric + " against " + p.x,
                           line_plot_svg(e.title + ": " + p.metric + " against " + p.x, p.x, p.metric, series)});
  }
  int trends = 0;
  for (const CheckResult& t : out.trends) trends += t.verdict == kTrend;
  const int n_trends = static_cast<int>(out.trends.size());
  const bool rows_ok = judged > 0 && within == judged, trends_ok = n_trends > 0 && trends == n_trends;
  if (judged == 0 && n_trends == 0) {
    out.verdict = kShown;
  } else if ((judged == 0 || rows_ok) && (n_trends == 0 || trends_ok)) {
    out.verdict = judged > 0 ? kReproduced : kTrend;
  } else {
    out.verdict = trends_ok ? kTrend : kDiffers;
  }
  out.summary = (judged ? std::to_string(within) + " of " + std::to_string(judged) + " judged rows within tolerance"
                        : std::string("no thesis values judged")) +
                (n_trends ? "; " + std::to_string(trends) + " of " + std::to_string(n_trends) + " trends reproduced"
                          : std::string());
  return out;
}

}  // namespace

}  // namespace aquapath::core
